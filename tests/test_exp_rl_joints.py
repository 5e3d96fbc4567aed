"""Experiment rl-joints: PPO and LOS on snakes of other numbers of joints."""
import numpy as np
import pytest

from locolab import exp_rl_joints as rj, logs, los_guidance as los, paths, rl_analysis as ra, rl_training as rt
from locolab import serpenoid as sp, snake_tracking as st
from locolab.errors import DataMissing, LogError, UsageError
from _close import assert_close, check_trained_slice, need, quick_regenerate, sha

DATA = paths.DATA / rj.NAME
MODELS = paths.MODELS / rj.NAME



def test_tasks_cover_every_size_and_seed_with_the_papers_settings():
    tasks = rj.tasks(False)
    assert [t["id"] for t in tasks] == [f"ppoj{n}-s{s}" for s in rj.SEEDS for n in rj.JOINTS]
    for t in tasks:
        assert t["algo"] == "ppo" and t["steps"] == 1_000_000
        assert t["hp"] == {"update": "numpy", "env_kwargs": {"n_joints": t["joints"]}}
    assert 8 not in rj.JOINTS                             # the paper's 8 are experiment rl's ppof runs
    assert rt.VARIANTS["ppof"][1] == {"update": "numpy"}  # ... trained with the same update
    quick = rj.tasks(True)[0]
    full = next(t for t in tasks if t["id"] == quick["id"])
    assert {k: v for k, v in quick.items() if k != "steps"} == {k: v for k, v in full.items() if k != "steps"}
    assert quick["steps"] < full["steps"]


def test_fingerprint_covers_the_module_builder_only_for_other_sizes():
    base = rt.fingerprint("ppo", {"update": "numpy"})
    assert rt.fingerprint("ppo", {"update": "numpy", "env_kwargs": {"n_joints": 8}}) == base
    assert rt.fingerprint("ppo", rj.hp(4)) != base


@pytest.mark.parametrize("task", ["ppoj4-s0", "ppoj12-s0"])
def test_slice_matches_committed_run(tmp_path, task):
    """The first 4096 steps of the committed run, regenerated: the same logged values and episodes."""
    n = int(task[len("ppoj"):].split("-")[0])
    check_trained_slice(tmp_path, task, rj.hp(n), DATA, seed=0)


@pytest.mark.parametrize("controller, traj", [("los-j4", "+22.5"), ("los-j12", "combined"), ("ppoj6-s0", "0")])
def test_evaluation_rollout_regenerates_committed_file(tmp_path, controller, traj):
    committed = need(DATA / f"eval-{controller}-{ra.TRAJ_FILE[traj]}.parquet")
    if not controller.startswith("los"):
        need(MODELS / f"{controller}.zip")
    act = rj.controller(controller, MODELS)
    df = ra.rollout(act, st.TEST_TRAJECTORIES[traj])
    assert list(df.columns) == ra.eval_columns(act.n_joints)
    p = logs.write_table(df, tmp_path / committed.name, logs.read_metadata(committed))
    if sha(p) != sha(committed):          # another CPU's float kernels: the same rollout to ~1e-6
        assert_close(logs.read_table(p, finite=False), logs.read_table(committed, finite=False))


def test_los_for_eight_joints_is_the_papers_baseline_and_steers_any_snake():
    rng = np.random.default_rng(0)
    obs = rng.uniform(-0.5, 0.5, 23).astype(np.float32)
    assert np.array_equal(los.Controller(8)(obs), los.action(obs))
    for n in (4, 12):
        low, high, delta, p0 = sp.vectors(n)
        obs = np.zeros(2 * n + 7, dtype=np.float32)
        obs[:2 * n + 1] = p0
        obs[2 * n + 4] = 0.5                     # heading error: path to the left -> gamma target below 0
        obs[2 * n + 2] = 0.3                     # reference ahead -> smaller beta (a faster wave)
        a = los.Controller(n)(obs)
        assert a.shape == (2 * n + 1,) and a[2 * n] < 0 and np.all(a[n:2 * n] < 0) and np.abs(a[:n]).max() < 1e-5


def test_a_model_of_other_joints_loads_and_a_wrong_state_size_is_refused(tmp_path):
    rt.train("ppo", 0, task_id="ppoj4-x", data_dir=tmp_path / "data", models_dir=tmp_path / "models",
             scratch=tmp_path / "scratch", tensorboard=False, total_timesteps=2048, hp_overrides=rj.hp(4))
    with pytest.warns(UserWarning, match="outside"):
        act = ra.policy_controller(rt.load_model(tmp_path / "models" / "ppoj4-x.zip", algo="ppo"))
    assert act.n_joints == 4 and not act.speed_obs
    assert len(ra.rollout(act, [(0.0, 1.0)], max_steps=10)) == 11
    import gymnasium as gym
    from stable_baselines3 import PPO

    class Wrong(gym.Env):                        # a 4-joint action with the 8-joint state
        observation_space = gym.spaces.Box(-1, 1, (23,), np.float32)
        action_space = gym.spaces.Box(-1, 1, (9,), np.float32)
    PPO("MlpPolicy", Wrong(), n_steps=64, batch_size=64, device="cpu").save(tmp_path / "ppo-wrong.zip")
    with pytest.warns(UserWarning), pytest.raises(LogError, match=r"observation_space.*\(23,\).*\(15,\).*4 joints"):
        rt.load_model(tmp_path / "ppo-wrong.zip")


def test_a_four_joint_snake_is_too_short_to_keep_up_open_loop():
    """Under the reset serpenoid the 4-joint snake crawls at under half the 8-joint one's speed, which
    is close to the reference's 0.1 m/s; 6 and 12 joints are within 15 % of the 8."""
    v = {n: rj.open_loop_speed(n) for n in (4, 6, 8, 12)}
    assert v[4] < 0.5 * v[8] and 0.085 < v[8] < 0.105
    assert abs(v[6] - v[8]) < 0.15 * v[8] and abs(v[12] - v[8]) < 0.15 * v[8]
    # no uniform wave of the grid gets it to the reference's speed; its best is inside the grid, not at an edge
    best = rj.fastest_wave(4)
    assert best["speed_m_s"] < st.V_REF_M_S and 0.2 < best["alpha"] < 1.0 and 0.3 < best["beta"] < 1.2
    assert rj.open_loop_speed(4, best["alpha"], best["beta"]) == best["speed_m_s"] > v[4]


def test_rollouts_and_summary_are_the_committed_evaluations():
    need(DATA / f"eval-los-j{rj.JOINTS[0]}-0.parquet")
    roll = rj.rollouts()
    summ = rj.summary()
    assert len(summ) == 2 * (len(rj.JOINTS) + 1)
    for r in summ.itertuples():
        sel = roll[(roll.joints == r.joints) & roll.controller.str.startswith(r.controller)]
        assert r.rollouts == len(sel) == 4 * r.runs
        assert r.reached_end == int((sel.cause == "end").sum()) and r.below_paper <= r.reached_end
        assert r.max_err_x_m == pytest.approx(sel.max_err_x_m.mean())
    # the paper's 8 joints: the error table's own rows for ppof-s0..s2 and los
    err = ra.errors_table().set_index(["trajectory", "controller"])
    for r in roll[roll.joints == 8].itertuples():
        key = (r.trajectory, "ppo" if r.controller == "ppo-s0" else r.controller)
        assert (r.max_err_x_m, r.max_err_y_m) == pytest.approx(tuple(err.loc[key, ["max_err_x_m", "max_err_y_m"]]))
    # a PPO row's reward statistic is the mean of each run's logged curve
    row = summ[(summ.joints == rj.JOINTS[0]) & (summ.controller == "ppo")].iloc[0]
    means = [ra.load_curve(c, DATA).ep_rew_mean.mean() for c in rj.controllers(rj.JOINTS[0])[:-1]]
    assert row.reward_mean == pytest.approx(np.mean(means))


def test_missing_model_names_the_command(tmp_path):
    with pytest.raises(DataMissing, match="regenerate rl-joints"):
        rj.controller("ppoj4-s0", tmp_path)
    for bad in ("los-j1", "los-jx"):
        with pytest.raises(UsageError, match="n_joints"):
            rj.controller(bad, tmp_path)
    with pytest.raises(DataMissing, match=r"ppoj4-s0-curve.parquet is missing: run .*regenerate rl-joints --only ppoj4-s0"):
        rj.summary(tmp_path)


def test_quick_run_through_the_runner(tmp_path):
    summaries, out = quick_regenerate(tmp_path, rj.NAME)
    assert summaries[0]["steps"] == rj.QUICK_STEPS and summaries[0]["complete"]
    evals = sorted(p.name for p in out.data.glob("eval-*.parquet"))
    assert evals == sorted(f"eval-{c}-{ra.TRAJ_FILE[t]}.parquet" for c in ("ppoj4-s0", "los-j4")
                           for t in st.TEST_TRAJECTORIES)
    df = ra.load_eval("ppoj4-s0", "0", out.data, n_joints=4)
    assert "q4_rad" in df and "q5_rad" not in df and "a8" in df and "a9" not in df


def test_bodies_are_drawn_from_each_sizes_logged_poses():
    import matplotlib
    matplotlib.use("Agg")
    need(rj.DATA / "eval-ppoj4-s0-0.parquet")
    fig = rj.plot_bodies("0", every=50)
    assert len(fig.axes) == len(rj.JOINTS) + 1
    for ax, n in zip(fig.axes, sorted((*rj.JOINTS, 8))):
        c = rj.REFERENCE[0] if n == 8 else rj.task_id(n, 0)
        df = ra.load_eval(c, "0", rj._eval_dir(n, rj.DATA), n_joints=n)
        bodies = [l for l in ax.lines if len(l.get_xdata()) == n + 2]
        assert len(bodies) == len(range(0, len(df), 50))
        first = ra.body_xy(df[[f"qpos{i}" for i in range(7 + n)]].to_numpy(np.float64)[0])
        assert np.allclose(bodies[0].get_xydata(), first)
