"""Training: exact resume from checkpoints, byte-stable model files, slices of the committed runs,
and clear errors for bad model files."""
import hashlib
import shutil
import warnings
import zipfile

import numpy as np
import pytest

from locolab import logs, paths, rl_training as rt
from _close import assert_close
from locolab.errors import LogError

DATA = paths.DATA / "rl"
SMALL_BUFFER = {"buffer_size": 20_000}


def _sha(p):
    return hashlib.sha256(open(p, "rb").read()).hexdigest()


def _run(tmp_path, algo, task_id, **kw):
    return rt.train(algo, 0, task_id=task_id, data_dir=tmp_path / "data", models_dir=tmp_path / "models",
                    scratch=tmp_path / "scratch", tensorboard=False, **kw)


def _same_outputs(tmp_path, a, b):
    for kind in ("curve", "episodes"):
        x = logs.read_table(tmp_path / "data" / f"{a}-{kind}.parquet")
        y = logs.read_table(tmp_path / "data" / f"{b}-{kind}.parquet")
        assert len(x) > 0 and x.equals(y), kind
        assert _sha(tmp_path / "data" / f"{a}-{kind}.parquet") == _sha(tmp_path / "data" / f"{b}-{kind}.parquet")
    assert _sha(tmp_path / "models" / f"{a}.zip") == _sha(tmp_path / "models" / f"{b}.zip")


@pytest.mark.parametrize("algo, total, every, hp", [("ppo", 4096, 2048, None), ("td3", 1000, 500, SMALL_BUFFER),
                                                   ("ppo", 4096, 2048, rt.VARIANTS["ppo4n"][1]),
                                                   ("ppo", 4096, 2048, rt.VARIANTS["ppor"][1]),
                                                   ("ppo", 4096, 2048, rt.VARIANTS["ppovr"][1]),
                                                   ("ppo", 4096, 2048, rt.VARIANTS["ppof"][1]),
                                                   ("ppo", 4096, 2048, rt.VARIANTS["ppo1"][1])])
def test_interrupted_run_resumes_to_the_same_result(tmp_path, algo, total, every, hp):
    """ppo4n: the running observation statistics are in the checkpoint too; ppor: each environment's
    current ground friction; ppovr: also the positions behind the measured velocity; ppof: the numpy
    update's Adam moments and step count (views that SB3's save writes); ppo1: the numpy update reading the
    filter's statistics from the loaded model."""
    kw = dict(total_timesteps=total, checkpoint_every=every, hp_overrides=hp)
    a = _run(tmp_path, algo, "a", **kw)
    killed = _run(tmp_path, algo, "b", kill_after_checkpoint=every, **kw)
    assert killed["killed"] and killed["steps"] < total
    assert (tmp_path / "scratch" / "b" / "ckpt" / "state.pkl").exists()
    if algo != "ppo":
        assert (tmp_path / "scratch" / "b" / "ckpt" / "replay_buffer.pkl").exists()
    b = _run(tmp_path, algo, "b", **kw)
    assert b["resumed_from"] == every and a["steps"] == b["steps"] == total
    _same_outputs(tmp_path, "a", "b")
    if hp and hp.get("obs_norm"):   # the statistics of the rollouts before the last one (4096 - 2048 steps)
        with warnings.catch_warnings():       # a zip outside models/ warns; this one is the test's own
            warnings.simplefilter("ignore")
            fe = rt.load_model(tmp_path / "models" / "b.zip", "ppo").policy.features_extractor
        assert fe.count.item() == pytest.approx(total - 2048, abs=1e-3) and (fe.var.numpy() != 1.0).all()


def test_obs_norm_is_refused_for_off_policy_algorithms(tmp_path):
    from locolab.errors import UsageError
    with pytest.raises(UsageError, match="PPO only"):
        _run(tmp_path, "td3", "x", total_timesteps=200, hp_overrides=dict(SMALL_BUFFER, obs_norm=True))


def test_lr_schedule_switches_at_three_quarters():
    s = rt.StepLR(3e-4, 3e-5, 750_000, 1_000_000)
    assert s(1.0) == 3e-4 and s(0.26) == 3e-4 and s(0.25) == 3e-5 and s(0.0) == 3e-5


def test_ppo_task_trains_its_own_steps_with_the_schedule_scaled(monkeypatch, tmp_path):
    """Every task passes its own steps (train scales the schedule's switch to them, to ppo.yml's own at 10^6:
    test_exp_rl_lag checks a committed 2 x 10^6-step run's and a 10^6-step run's)."""
    from types import SimpleNamespace
    seen = []
    monkeypatch.setattr(rt, "train", lambda *a, **kw: seen.append(kw["total_timesteps"]) or {})
    out = SimpleNamespace(data=tmp_path, models=tmp_path, scratch=tmp_path)
    for steps in (1_000_000, 2_000_000, 4096):
        rt.train_ppo_task({"id": "x", "seed": 0, "steps": steps, "hp": {}}, out)
    assert seen == [1_000_000, 2_000_000, 4096]


def test_hyperparameter_files_hold_the_papers_settings():
    for algo in rt.ALGOS:
        hp = rt.load_hparams(algo)
        assert hp["gamma"] == 0.99 and hp["net_arch"] == [64, 64] and hp["activation"] == "tanh"
        assert hp["lr"] == {"initial": 3e-4, "final": 3e-5, "switch_at": 750_000}
        assert hp["total_timesteps"] == 1_000_000
    ppo = rt.load_hparams("ppo")
    assert ppo["n_steps"] * ppo["n_envs"] == 2048 and ppo["batch_size"] == 64
    assert rt.algo_of("ppo4-s2") == "ppo" and rt.algo_of("ddpg-s0") == "ddpg"


@pytest.mark.parametrize("task, algo, steps", [("ppo-s0", "ppo", 4096), ("ppo4-s0", "ppo", 4096),
                                               ("ppo4n-s0", "ppo", 4096), ("ppor-s0", "ppo", 4096),
                                               ("ppovr-s0", "ppo", 4096), ("ppof-s0", "ppo", 4096), ("ppo1-s0", "ppo", 4096),
                                               ("sac-s0", "sac", 2000)])
def test_slice_matches_committed_run(tmp_path, task, algo, steps):
    """The first `steps` of the committed 10^6-step run, regenerated: the same logged values."""
    committed = DATA / f"{task}-curve.parquet"
    if not committed.exists():
        pytest.skip(f"{committed} not regenerated yet")
    hp = SMALL_BUFFER if algo != "ppo" else rt.VARIANTS.get(task.split("-")[0], (None, None))[1]
    _run(tmp_path, algo, task, stop_at=steps, hp_overrides=hp)
    ours = logs.read_table(tmp_path / "data" / f"{task}-curve.parquet")
    full = logs.read_table(committed)
    assert len(ours) >= 1
    eo = logs.read_table(tmp_path / "data" / f"{task}-episodes.parquet")
    ef = logs.read_table(DATA / f"{task}-episodes.parquet")
    ef = ef[ef["step"] <= steps].reset_index(drop=True)
    if ours.equals(full.iloc[:len(ours)].reset_index(drop=True)) and eo.equals(ef.iloc[:len(eo)]):
        return                                        # the machine that wrote the data: the same values
    # another CPU (tests/_close.py): the same values to ~1e-6 while the policy is the initial one (PPO's
    # first 2048-step rollout); after the first update the runs drift apart by an episode end or so
    upto = 2048 if algo == "ppo" else steps
    assert_close(ours[ours["step"] <= upto], full.iloc[:len(ours)][full["step"].iloc[:len(ours)] <= upto])
    eo, ef = eo[eo["step"] <= upto], ef[ef["step"] <= upto]
    assert len(eo) == len(ef) > 0
    assert_close(eo, ef)


def test_model_zip_has_fixed_dates(tmp_path):
    _run(tmp_path, "ppo", "a", total_timesteps=2048)
    with zipfile.ZipFile(tmp_path / "models" / "a.zip") as z:
        assert {i.date_time for i in z.infolist()} == {rt.ZIP_DATE}
        assert "start_time" not in z.read("data").decode()
        # no memory address (they differ between processes), and the optimiser as SB3 builds it
        assert " at 0x" not in z.read("data").decode()
        import io
        import torch
        opt = torch.load(io.BytesIO(z.read("policy.optimizer.pth")), weights_only=False)
        assert {g["foreach"] for g in opt["param_groups"]} == {None}


def test_committed_model_zips_hold_no_memory_address():
    for p in sorted((paths.MODELS / "rl").glob("*.zip")):
        with zipfile.ZipFile(p) as z:
            assert b" at 0x" not in z.read("data"), p


# -- loading ------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_model(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("m")
    _run(tmp, "ppo", "ppo-x", total_timesteps=2048)
    return tmp / "models" / "ppo-x.zip"


def test_outside_models_warns_inside_does_not(small_model, monkeypatch, tmp_path):
    with pytest.warns(UserWarning, match="outside"):
        m = rt.load_model(small_model)
    assert m.observation_space.shape == (23,)
    monkeypatch.setattr(paths, "MODELS", small_model.parent)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rt.load_model(small_model)


def test_corrupted_zip_is_a_clear_error(small_model, tmp_path):
    bad = tmp_path / "ppo-bad.zip"
    raw = bytearray(small_model.read_bytes())
    bad.write_bytes(bytes(raw[: len(raw) // 2]))
    with pytest.warns(UserWarning), pytest.raises(LogError, match="ppo-bad.zip.*zip"):
        rt.load_model(bad)
    # flip bytes inside an entry: CRC mismatch
    with zipfile.ZipFile(small_model) as z:
        info = z.getinfo("policy.pth")
        off = info.header_offset + 30 + len(info.filename) + len(info.extra) + 20
    raw[off] ^= 0xFF
    raw[off + 1] ^= 0xFF
    bad.write_bytes(bytes(raw))
    with pytest.warns(UserWarning), pytest.raises(LogError, match="ppo-bad.zip.*corrupted"):
        rt.load_model(bad)
    junk = tmp_path / "ppo-junk.zip"
    junk.write_bytes(b"not a zip at all")
    with pytest.warns(UserWarning), pytest.raises(LogError, match="not a valid zip"):
        rt.load_model(junk)


def test_unknown_algorithm_is_a_clear_error(small_model, tmp_path):
    named = tmp_path / "mypolicy.zip"
    named.write_bytes(small_model.read_bytes())
    with pytest.warns(UserWarning), pytest.raises(LogError, match="mypolicy.zip.*unknown algorithm 'mypolicy'"):
        rt.load_model(named)
    with pytest.warns(UserWarning), pytest.raises(LogError, match="unknown algorithm 'xyz'.*ppo, sac"):
        rt.load_model(named, algo="xyz")
    with pytest.warns(UserWarning):
        assert rt.load_model(named, algo="PPO").observation_space.shape == (23,)


def test_wrong_observation_size_is_a_clear_error(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO
    model = PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, batch_size=64, device="cpu")
    path = tmp_path / "ppo-pendulum.zip"
    model.save(path)
    with pytest.warns(UserWarning), pytest.raises(LogError, match="observation_space.*\\(3,\\).*\\(23,\\)"):
        rt.load_model(path)


def test_speed_obs_model_loads_and_rolls_out_in_its_own_state(tmp_path):
    """A policy trained with speed_obs (25 values) loads, and rollout gives it the 25-value state."""
    from locolab import rl_analysis as ra
    _run(tmp_path, "ppo", "ppovr-x", total_timesteps=2048, hp_overrides=rt.VARIANTS["ppovr"][1])
    path = tmp_path / "models" / "ppovr-x.zip"
    with pytest.warns(UserWarning, match="outside"):
        model = rt.load_model(path)
    assert rt.layout_of("ppovr-x") == {"speed_obs": True, "phase_obs": False, "corner_obs": False}
    act = ra.policy_controller(model, rt.layout_of("ppovr-x"), source=path)
    assert act.model.observation_space.shape == (25,) and act.speed_obs and not act.phase_obs
    df = ra.rollout(act, [(0.0, 1.0)], max_steps=20)
    assert len(df) == 21
    # the size alone cannot say what the 25 values are: without a layout, or with one of another size, refused
    for layout in (None, {"speed_obs": True, "corner_obs": True}):
        with pytest.raises(LogError, match=f"ppovr-x.zip: field 'observation_space': shape \\(25,\\).*name the layout"):
            ra.policy_controller(model, layout, source=path)
    with pytest.raises(ValueError, match="unknown layout flags \\['velocity'\\]"):
        ra.policy_controller(model, {"velocity": True})


def test_missing_model_and_hyperparameters(tmp_path):
    with pytest.raises(LogError, match="does not exist"):
        rt.load_model(tmp_path / "ppo-none.zip")
    with pytest.raises(LogError, match="no hyperparameter file"):
        rt.load_hparams("a2c")


def test_committed_models_load_without_warning():
    zips = sorted((paths.MODELS / "rl").glob("*.zip"))
    if not zips:
        pytest.skip("no committed models yet")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for z in zips:
            m = rt.load_model(z)
            hp = rt.VARIANTS.get(z.stem.split("-")[0], (None, {}))[1]
            speed = hp.get("env_kwargs", {}).get("speed_obs", False)     # the 25-value state of speed_obs
            assert m.observation_space.shape == ((25,) if speed else (23,)), z
            a, _ = m.predict(np.zeros(m.observation_space.shape, dtype=np.float32), deterministic=True)
            assert a.shape == (17,)


@pytest.mark.parametrize("n_envs", [2, 4])
def test_threaded_vec_env_steps_exactly_like_dummy_vec_env(tmp_path, n_envs):
    """Environments stepped in two threads give DummyVecEnv's observations, rewards, dones and infos,
    resets included (large random actions end episodes early)."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv
    threaded = rt.make_vec_env(n_envs, tmp_path / "t")
    assert type(threaded) is not DummyVecEnv and isinstance(threaded, DummyVecEnv)
    assert len(threaded._threads) == rt.STEP_THREADS - 1
    plain = DummyVecEnv([lambda: Monitor(rt.SnakeTrackingEnv())] * n_envs)
    for v in (threaded, plain):
        v.seed(3)
    assert np.array_equal(threaded.reset(), plain.reset())
    acts = np.random.default_rng(0).uniform(-1, 1, (300, n_envs, 17)).astype(np.float32)
    dones = 0
    for a in acts:
        ot, rt_, dt, it = threaded.step(a)
        op, rp, dp, ip = plain.step(a)
        assert np.array_equal(ot, op) and np.array_equal(rt_, rp) and np.array_equal(dt, dp)
        assert not np.shares_memory(ot, threaded.buf_obs[None])     # a copy, as DummyVecEnv's
        for x, y in zip(it, ip):
            assert sorted(x) == sorted(y)
            assert all(np.array_equal(x[k], y[k]) for k in x if k != "episode")
            assert ("episode" in x) == ("episode" in y) and x.get("episode", {}).get("r") == y.get("episode", {}).get("r")
        dones += int(dp.sum())
    assert dones >= 2
    threaded.close()


@pytest.mark.parametrize("n_envs,broken_env", [(2, 0), (2, 1), (4, 2), (4, 3)])
def test_threaded_vec_env_raises_an_env_error_once_and_steps_on(tmp_path, n_envs, broken_env):
    """An error in any environment reaches the caller; every thread is waited for, so the next step
    works (and does not re-raise the old error), and closing twice is harmless."""
    venv = rt.make_vec_env(n_envs, tmp_path / "t")
    venv.reset()
    env = venv.envs[broken_env]
    real_step = env.step

    def broken(action):
        raise RuntimeError(f"env {broken_env} broke")
    env.step = broken
    with pytest.raises(RuntimeError, match=f"env {broken_env} broke"):
        venv.step(np.zeros((n_envs, 17), np.float32))
    env.step = real_step
    obs, rew, done, info = venv.step(np.zeros((n_envs, 17), np.float32))
    assert obs.shape == (n_envs, rt.OBS_DIM) and np.isfinite(rew).all()
    venv.close()
    venv.close()
    assert not any(t.is_alive() for t in venv._threads)


def test_env_kwargs_reach_every_environment_and_stay_out_of_the_model(tmp_path):
    venv = rt.make_vec_env(2, tmp_path / "m", env_kwargs=rt.VARIANTS["ppor"][1]["env_kwargs"])
    try:
        venv.seed(3)
        venv.reset()
        scales = [e.unwrapped.friction_scale for e in venv.envs]
        assert all(0.5 <= f <= 2.0 for s in scales for f in s) and scales[0] != scales[1]
        # env_kwargs is the environments' setting: PPO() would refuse it as an unknown argument
        model = rt.build_model(dict(rt.load_hparams("ppo"), **rt.VARIANTS["ppor"][1]), venv, 0, None)
        assert model.n_steps == 1024
    finally:
        venv.close()


def test_ppo_with_the_torch_update_steps_through_flat_adam(tmp_path):
    """SB3's update gets the flat Adam (bit-identical, faster); the numpy update keeps the plain Adam whose
    state it shares, and an off-policy algorithm's optimisers are left alone."""
    from locolab.flat_adam import FlatAdam
    import torch
    venv = rt.make_vec_env(2, tmp_path / "m")
    try:
        ppo = rt.build_model(rt.load_hparams("ppo"), venv, 0, None)
        assert type(ppo.policy.optimizer) is FlatAdam
        ppof = rt.build_model(dict(rt.load_hparams("ppo"), **rt.VARIANTS["ppof"][1]), venv, 0, None)
        assert type(ppof.policy.optimizer) is torch.optim.Adam
    finally:
        venv.close()
    venv = rt.make_vec_env(1, tmp_path / "s")
    try:
        td3 = rt.build_model(dict(rt.load_hparams("td3"), **SMALL_BUFFER), venv, 0, None)
        assert type(td3.actor.optimizer) is torch.optim.Adam and type(td3.critic.optimizer) is torch.optim.Adam
    finally:
        venv.close()


def test_a_resumed_ppo_run_steps_through_flat_adam_with_the_saved_state(tmp_path):
    from locolab.flat_adam import FlatAdam
    killed = _run(tmp_path, "ppo", "k", total_timesteps=4096, checkpoint_every=2048, kill_after_checkpoint=2048)
    assert killed["killed"]
    hp = rt.load_hparams("ppo")
    model, venv, _ = rt.load_checkpoint(hp, tmp_path / "scratch" / "k" / "ckpt", tmp_path / "mon", None)
    try:
        opt = model.policy.optimizer
        assert type(opt) is FlatAdam
        steps = {float(s["step"]) for s in opt.state_dict()["state"].values()}
        assert steps == {320.0}     # one update: 10 epochs x 32 minibatches of 64
    finally:
        venv.close()
