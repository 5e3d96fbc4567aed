"""The rl plugin: tasks, a quick run through the runner, tables and benchmark registered."""
import pytest

from locolab import logs, manifest, paths, registry, runner


def test_tasks_one_per_algorithm_and_seed():
    registry.load_plugins()
    exp = registry.EXPERIMENTS["rl"]
    tasks = exp.tasks(False)
    ids = [t["id"] for t in tasks]
    assert ids == ["ppo-s0", "ppo-s1", "ppo-s2", "sac-s0", "td3-s0", "ddpg-s0", "ppo4-s0", "ppo4-s1", "ppo4-s2",
                   "ppo4n-s0", "ppo4n-s1", "ppo4n-s2", "ppo4n-s3", "ppon-s0", "ppon-s1", "ppon-s2",
                   "ppor-s0", "ppor-s1", "ppor-s2", "ppovr-s0", "ppovr-s1", "ppovr-s2",
                   "ppov-s0", "ppov-s1", "ppov-s2", "ppof-s0", "ppof-s1", "ppof-s2", "ppofl-s0", "ppofl-s1",
                   "ppo1-s0", "ppo1-s1", "ppo1-s2", *(f"ppo1u-s{k}" for k in range(6))]
    ppo4 = [t for t in tasks if t["id"].startswith("ppo4")]
    assert all(t["algo"] == "ppo" and t["hp"]["n_envs"] * t["hp"]["n_steps"] == 2048 for t in ppo4)
    assert [t["id"] for t in ppo4 if t["hp"].get("obs_norm")] == ["ppo4n-s0", "ppo4n-s1", "ppo4n-s2", "ppo4n-s3"]
    # ppon: the paper's layout (the YAML's 2 x 1024, no override) with the observation filter
    assert [t["hp"] for t in tasks if t["id"].startswith("ppon")] == [{"obs_norm": True}] * 3
    # ppor: the paper's settings on a ground drawn per episode (friction factors in [0.5, 2])
    ppor = [t["hp"] for t in tasks if t["id"].startswith("ppor")]
    assert ppor == [{"env_kwargs": {"friction_range": [0.5, 2.0]}}] * 3
    # ppovr: the same, with the measured velocity in the state
    ppovr = [t["hp"] for t in tasks if t["id"].startswith("ppovr")]
    assert ppovr == [{"env_kwargs": {"friction_range": [0.5, 2.0], "speed_obs": True}}] * 3
    assert [t["hp"] for t in tasks if t["id"].startswith("ppov-")] == [{"env_kwargs": {"speed_obs": True}}] * 3
    # ppof: the paper's settings with the numpy update
    assert [t["hp"] for t in tasks if t["id"].startswith("ppof-")] == [{"update": "numpy"}] * 3
    # ppofl: so, three times as long, the learning rate dropping at three quarters of the run
    longs = [t for t in tasks if t["id"].startswith("ppofl")]
    assert len(longs) == 2 and all(t["steps"] == t["hp"]["total_timesteps"] == 4 * t["hp"]["lr"]["switch_at"] // 3
                                   == 3_000_000 for t in longs)
    # ppo1: the original PPO code's settings where SB3's differ, through the numpy update
    assert [t["hp"] for t in tasks if t["id"].startswith("ppo1-")] == [
        {"update": "numpy", "obs_norm": True, "adv_norm": "rollout", "max_grad_norm": None, "vf_coef": 1.0}] * 3
    assert [t["hp"] for t in tasks if t["id"].startswith("ppo1u")] == [
        {"update": "numpy", "adv_norm": "rollout", "max_grad_norm": None, "vf_coef": 1.0}] * 6
    assert all(isinstance(t["seed"], int) and t["steps"] == 1_000_000 for t in tasks if t not in longs)
    assert all(t["steps"] < 10_000 for t in exp.tasks(True))
    assert {"rl-rewards", "rl-errors"} <= set(registry.TABLES) and "rl" in registry.BENCHES


def test_quick_run_through_the_runner(tmp_path):
    before = manifest.load()
    summaries = runner.regenerate("rl", quick=True, only=["ppo-s0"], root=tmp_path)
    assert summaries[0]["steps"] == 4096 and summaries[0]["complete"]
    out = runner.outputs_for("rl", True, tmp_path)
    data = out.data
    curve = logs.read_table(data / "ppo-s0-curve.parquet", ["step", "ep_rew_mean"], increasing="step")
    assert list(curve["step"]) == [2048, 4096]              # one value per 2048-step rollout
    assert (out.models / "ppo-s0.zip").exists()
    evals = sorted(p.name for p in data.glob("eval-*.parquet"))
    assert "eval-los-combined.parquet" in evals and "eval-ppo-s0-p22.5.parquet" in evals
    assert manifest.load() == before                       # a run under root= records nothing


def test_unknown_task_is_a_usage_error(tmp_path):
    from locolab.errors import UsageError
    with pytest.raises(UsageError, match="no task"):
        runner.regenerate("rl", quick=True, only=["a2c-s0"], root=tmp_path)
