"""Experiment rl-lag: PPO trained with the error along the path charged."""
import pytest

from locolab import exp_rl_lag as rg, logs, rl_analysis, snake_tracking as st
from _close import check_regenerated_rollouts, need, quick_regenerate


def test_task_list():
    full = rg.tasks(False)
    evals = [t for t in full if "algo" not in t]
    assert [t["controller"] for t in evals] == list(rg.REFERENCE)
    train = [t for t in full if "algo" in t]
    prefixes = ("ppolag10", "ppoex10", "ppoexy10", "ppoalong10", "ppoalong30", "ppow2", "ppow2along30",
                "ppow2turns30", "ppow3turns30", "ppow2free30", "ppow2trail30", "ppow2trail30e6",
                "ppow2trail10e6", "ppow2trail30e6x2", "ppow2trail30e6v",
                "ppow2trail30e6h", "ppow2trail30e6p", "ppow2trail30e6px2", "ppow2trail30e6pc")
    assert [t["id"] for t in train] == [f"{p}-s{s}" for p in prefixes
                                        for s in {"ppow2free30": (0, 1, 2, 3, 4, 5),
                                                  "ppow2trail30e6": tuple(range(8)),
                                                  "ppow2trail30e6x2": tuple(range(5)),
                                                  "ppow2trail30e6v": tuple(range(4)),
                                                  "ppow2trail30e6h": tuple(range(4)),
                                                  "ppow2trail30e6p": tuple(range(8)),
                                                  "ppow2trail30e6px2": tuple(range(4)),
                                                  "ppow2trail30e6pc": tuple(range(4))}.get(p, (0, 1, 2))]
    assert [t["steps"] for t in train] == [2_000_000 if t["id"].split("-")[0] in ("ppow2trail30e6x2", "ppow2trail30e6px2")
                                           else 1_000_000
                                           for t in train]
    assert all(t["hp"]["update"] == "numpy" for t in train)
    assert [t["hp"]["env_kwargs"] for t in train] == (
        [{"lag_weight": 10.0}] * 3 + [{"lag_weight": 10.0, "lead_weight": 10.0}] * 3
        + [{"lag_weight": 10.0, "lead_weight": 10.0, "cross_weight": 10.0}] * 3
        + [{"lag_weight": 10.0, "lead_weight": 10.0, "cross_weight": 10.0, "pass_rule": "along"}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "along"}] * 3
        + [{"omega": 0.2}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "along", "omega": 0.2}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "along", "omega": 0.2,
            "train_paths": "turns"}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "along", "omega": 0.3,
            "train_paths": "turns"}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "none", "omega": 0.2,
            "train_paths": "turns"}] * 6
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "none", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03}] * 8
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.01}] * 3
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03}] * 5
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03, "speed_obs": True}] * 4
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03, "start_turn_deg": 45.0}] * 4
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03, "phase_obs": True}] * 12
        + [{"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "eq6", "omega": 0.2,
            "train_paths": "turns", "trail_m": 0.03, "phase_obs": True, "corner_obs": True}] * 4)
    assert [rg.trail_of(t) for t in ("ppof-s0", "ppow2free30-s1", "ppow2trail30-s2", "ppow2trail30e6-s0",
                                         "ppow2trail10e6-s1")] == [0.0, 0.0, 0.03, 0.03, 0.01]
    assert [tuple(rg.weights_of(t).values()) for t in ("ppof-s0", "ppolag10-s2", "ppoex10-s1", "ppoexy10-s0")] == [
        (0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (10.0, 10.0, 0.0), (10.0, 10.0, 10.0)]
    assert [rg.pass_rule_of(t) for t in ("ppof-s0", "ppoexy10-s1", "ppoalong10-s2", "ppow2free30-s0")] == [
        "eq6", "eq6", "along", "none"]
    assert [rg.omega_of(t) for t in ("ppof-s0", "ppoalong10-s2", "ppow2-s1")] == [0.1, 0.1, 0.2]
    assert [rg.train_paths_of(t) for t in ("ppof-s0", "ppow2along30-s1", "ppow2turns30-s2")] == [
        "straight", "straight", "turns"]
    assert rg.weights_of("ppow2-s0") == {"lag_weight": 0.0, "lead_weight": 0.0, "cross_weight": 0.0}


def test_regenerated_reference_matches_committed(tmp_path):
    check_regenerated_rollouts(tmp_path, rg.NAME, "ppof-s0", rg.DATA, rg.COLUMNS)


def test_reference_rows_are_the_error_tables():
    need(rg.DATA / "ppof-s0.parquet")
    df = rg.load()
    ref = df[df.controller.isin(rg.REFERENCE)]
    assert len(ref) == 4 * len(rg.REFERENCE)
    assert (ref[["lag_weight", "lead_weight", "cross_weight"]] == 0).all().all()
    for r in ref.itertuples():
        ev = rl_analysis.load_eval(r.controller, r.trajectory)
        ex, ey = rl_analysis.max_errors(ev)
        assert r.max_err_x_m == pytest.approx(ex, abs=1e-6) and r.max_err_y_m == pytest.approx(ey, abs=1e-6)
        assert r.mean_e_x_m == pytest.approx(float(ev["e_x_m"].mean()), abs=1e-6)
        assert r.mean_e_y_m == pytest.approx(float(ev["e_y_m"].mean()), abs=1e-6)
    t = rg.lag_table()
    assert list(t.controller) == list(dict.fromkeys(df.controller)) and (t.trajectories == 4).all()
    assert (t.reached_end + t.passed + t.lost == 4).all()
    assert list(t.train_steps) == [rg.steps_of(c) for c in t.controller]
    assert set(t.train_steps[t.controller.str.startswith("ppow2trail30e6x2-")]) == {2_000_000}
    e = rg.errors()
    assert len(e) == len(df) and e.paper_max_err_x_m.notna().all()


def _reads_its_own_state(name: str, trajectory: str, max_steps: int, **misread):
    """rl-lag policy `name` as exp_rl_lag.controller loads it: its committed evaluation on `trajectory` is what a
    fresh rollout gives, and with its state's flags set as in `misread` it drives the robot elsewhere over the
    first max_steps steps. Returns the controller, its flags as loaded."""
    import numpy as np
    from locolab import exp_rl_friction
    need(rg.paths.MODELS / rg.NAME / f"{name}.zip")
    c = rg.controller(name)
    ref = rg.load().query(f"controller == '{name}' and trajectory == '{trajectory}'").iloc[0]
    got = exp_rl_friction.first_and_whole(c, trajectory)
    assert (got["steps"], got["cause"]) == (ref.steps, ref.cause)
    assert got["max_err_x_m"] == pytest.approx(ref.max_err_x_m, abs=1e-6)
    assert got["max_err_y_m"] == pytest.approx(ref.max_err_y_m, abs=1e-6)
    own = rl_analysis.rollout(c, st.TEST_TRAJECTORIES[trajectory], max_steps=max_steps)
    loaded = {k: getattr(c, k) for k in misread}
    for k, v in misread.items():
        setattr(c, k, v)
    other = rl_analysis.rollout(c, st.TEST_TRAJECTORIES[trajectory], max_steps=max_steps)
    for k, v in loaded.items():
        setattr(c, k, v)
    n = min(len(own), len(other))                                   # either may end early, by a pass
    assert np.abs(own[["x_m", "y_m"]].to_numpy()[:n] - other[["x_m", "y_m"]].to_numpy()[:n]).max() > 1e-3
    return c


def test_corner_policy_reads_the_next_corner():
    """ppow2trail30e6pc-s0 reads 27 values, the phase and then the next corner (not the velocity and the phase,
    which the shape alone would suggest): its committed combined-path evaluation is what a fresh rollout gives,
    and without the corner (the velocity in its place) it drives the robot elsewhere."""
    c = _reads_its_own_state("ppow2trail30e6pc-s0", "combined", 120, speed_obs=True, corner_obs=False)
    assert c.phase_obs and c.corner_obs and not c.speed_obs and c.omega == 0.2 and c.trail_m == 0.03


def test_a_policy_loaded_without_its_layout_is_refused_not_misread():
    """rl_analysis.controller alone does not know rl-lag's variants: a 25- or 27-value policy loaded through it
    without a layout is refused, naming its file, instead of being read as experiment rl's velocity state."""
    from locolab.errors import LogError
    for name, shape in (("ppow2trail30e6p-s0", 25), ("ppow2trail30e6pc-s0", 27)):
        path = need(rg.paths.MODELS / rg.NAME / f"{name}.zip")
        with pytest.raises(LogError, match=f"{name}.zip: field 'observation_space': shape \\({shape},\\)"):
            rl_analysis.controller(name, path.parent, algo="ppo")
    flags = rl_analysis.controller("ppow2trail30e6-s0", path.parent, algo="ppo")     # the paper's 23: no doubt
    assert not (flags.speed_obs or flags.phase_obs or flags.corner_obs)


@pytest.mark.parametrize("task", list(rg.TRAINED))
def test_trained_slice_matches_committed_run(tmp_path, task):
    """The first 4096 steps of a committed run with the lag charged, regenerated: the same logged values."""
    from _close import check_trained_slice
    check_trained_slice(tmp_path, task, rg.train_hp(task.split("-")[0]), rg.DATA, seed=int(task.split("-s")[1]))


@pytest.mark.parametrize("short,long", [("ppow2trail30e6", "ppow2trail30e6x2"), ("ppow2trail30e6p", "ppow2trail30e6px2")])
def test_longer_runs_ran_their_steps_under_the_scaled_schedule(short, long):
    """ppow2trail30e6x2 (and the phase variant's px2): 2 x 10^6 steps, complete, the learning rate falling at
    1.5 x 10^6 (the curve's run record and the model's schedule), against 10^6 and 0.75 x 10^6 for the
    10^6-step runs."""
    from locolab import rl_training
    for name, total in ((f"{long}-s0", 2_000_000), (f"{short}-s0", 1_000_000)):
        run = logs.read_table(need(rg.DATA / f"{name}-run.parquet"))
        assert logs.read_metadata(rg.DATA / f"{name}-run.parquet")["total_timesteps"] == total
        assert bool(run.complete.iloc[0]) and total <= int(run.steps.iloc[0]) < total + 2048
        lr = rl_training.load_model(rg.paths.MODELS / rg.NAME / f"{name}.zip", "ppo").learning_rate
        step = lambda k: lr(1.0 - k / total)                       # SB3 passes the progress remaining
        assert step(0.75 * total - 1) == 3e-4 and step(0.75 * total) == 3e-5


@pytest.mark.parametrize("short,long", [("ppow2trail30e6", "ppow2trail30e6x2"), ("ppow2trail30e6p", "ppow2trail30e6px2")])
def test_longer_run_is_the_shorter_one_until_its_learning_rate_falls(short, long):
    """Same seed and settings: ppow2trail30e6x2-s0 logs ppow2trail30e6-s0's rewards while both learn at 3e-4
    (to 0.75 x 10^6 steps), and other rewards once the shorter run's rate has fallen; the same for the phase
    variant's pair."""
    import numpy as np
    a = logs.read_table(need(rg.DATA / f"{short}-s0-curve.parquet"))
    b = logs.read_table(need(rg.DATA / f"{long}-s0-curve.parquet"))
    n = int((a.step <= 750_000).sum())
    np.testing.assert_array_equal(a.ep_rew_mean[:n], b.ep_rew_mean[:n])
    assert not np.array_equal(a.ep_rew_mean[n + 10:], b.ep_rew_mean[n + 10:len(a)])


def test_reward_at_averages_the_window_before_each_step_count():
    r = rg.reward_at(("ppow2trail30e6-s2", "ppow2trail30e6x2-s1"), window=50_000).set_index("controller")
    c = logs.read_table(need(rg.DATA / "ppow2trail30e6x2-s1-curve.parquet"))
    assert r.loc["ppow2trail30e6x2-s1", "reward_at_2e6"] == pytest.approx(
        c.ep_rew_mean[(c.step > 1_950_000) & (c.step <= 2_000_000)].mean())
    assert r.loc["ppow2trail30e6-s2", "reward_at_2e6"] != r.loc["ppow2trail30e6-s2", "reward_at_2e6"]   # NaN
    assert list(r.train_steps) == [1_000_000, 2_000_000]


def test_lag_runs_train_on_another_reward_than_ppof(tmp_path):
    """The same seed and settings but the lag term: the first episodes' returns are lower, their lengths equal."""
    from locolab import rl_training
    for name, hp in (("a", rl_training.VARIANTS["ppof"][1]), ("b", rg.train_hp("ppolag10"))):
        rl_training.train("ppo", 0, task_id=name, data_dir=tmp_path / "data", models_dir=tmp_path / "models",
                          scratch=tmp_path / "scratch" / name, tensorboard=False, stop_at=2048, hp_overrides=hp)
    a = logs.read_table(tmp_path / "data" / "a-episodes.parquet")
    b = logs.read_table(tmp_path / "data" / "b-episodes.parquet")
    first = min(len(a), len(b))
    assert first > 0
    # the first episode of each environment runs on the same initial policy and actions: only the reward differs
    for env in (0, 1):
        ra_, rb_ = a[a.env == env].iloc[0], b[b.env == env].iloc[0]
        assert ra_.ep_length == rb_.ep_length and rb_.ep_return < ra_.ep_return


def test_quick_run_through_the_runner(tmp_path):
    _, out = quick_regenerate(tmp_path, rg.NAME)
    rows = rg.load(out.data.parent.parent)
    assert list(rows.controller) == ["ppoex10-s0"] and list(rows.trajectory) == ["0"]
    assert rows.lag_weight.iloc[0] == 10.0 == rows.lead_weight.iloc[0] and rows.steps.iloc[0] > 0
    assert (out.models / "ppoex10-s0.zip").exists()


def test_centred_average_keeps_the_slow_part_and_removes_one_period_of_sway():
    import numpy as np
    n = 63
    k = np.arange(400)
    slow = 0.001 * k                                        # a ramp: kept by a centred window, away from the ends
    e = slow + 0.03 * np.sin(2 * np.pi * k / n)
    avg = rg.centred_average(e, n)
    np.testing.assert_allclose(avg[n:-n], slow[n:-n], atol=1e-12)
    assert abs(e - avg)[n:-n].max() == pytest.approx(0.03, abs=1e-3)
    np.testing.assert_allclose(rg.centred_average(np.full(10, 2.5), n), 2.5)   # cut-off windows at the ends too


def test_sway_split_decomposes_each_maximum():
    need(rg.DATA / "ppof-s0.parquet")
    df = rg.sway_split(("ppof-s0",), ("0",))
    assert list(df.error) == ["e_x", "e_y"] and list(df.paper_max_m) == [0.093, 0.040]
    # |e| <= |slow| + |sway| at every step, so at the maxima too; and the maxima are the rollout's
    assert (df.max_abs_m <= df.max_abs_slow_m + df.max_abs_sway_m + 1e-12).all()
    ref = rg.errors().query("controller == 'ppof-s0' and trajectory == '0'").iloc[0]
    assert df.max_abs_m.tolist() == pytest.approx([ref.max_err_x_m, ref.max_err_y_m], abs=1e-6)


def test_open_loop_waves_measure_the_wave_they_are_given():
    w = rg.open_loop_waves(omegas=(0.1, 0.2), alphas=(0.3,), betas=(0.9,), steps=120, skip=40)
    assert list(w["omega_rad_per_step"]) == [0.1, 0.2]
    assert w["period_s"].tolist() == pytest.approx([4.02, 2.01], abs=0.01)       # 2 pi / omega control steps of 64 ms
    assert (w[["sway_y_m", "sway_x_m"]] >= 0).all().all() and (w["speed_m_s"] > 0).all()
    # the same shape of wave at twice the frequency crawls faster (the notebook's reason for ppow2)
    assert w["speed_m_s"].iloc[1] > 1.5 * w["speed_m_s"].iloc[0]


def test_wave_at_bounds_reads_the_committed_rollouts_parameters():
    import numpy as np
    w = rg.wave_at_bounds(("ppo-s0",), "0").iloc[0]
    ev = rl_analysis.load_eval("ppo-s0", "0")
    p = ev[[f"p{i}" for i in range(17)]].to_numpy(np.float64)[50:]
    assert w.steps == len(p) and w.omega_rad_per_step == 0.1
    assert w.mean_alpha_rad == pytest.approx(p[:, :8].mean(), abs=1e-6)
    assert w.alpha_at_bound == pytest.approx(((p[:, :8] <= 0.01) | (p[:, :8] >= 0.99)).mean(), abs=1e-9)
    assert w.beta_at_bound == pytest.approx((np.abs(p[:, 8:16]) >= 1.19).mean(), abs=1e-9)


def test_piece_errors_split_the_combined_rollout_by_the_piece_holding_the_point():
    need(rg.DATA / "ppow2along30-s2.parquet")
    df = rg.piece_errors(("ppow2along30-s2",))
    ref = rg.errors().query("controller == 'ppow2along30-s2' and trajectory == 'combined'").iloc[0]
    assert ref.cause == "end" and list(df.angle_deg) == [a for a, _ in st.TEST_TRAJECTORIES["combined"]]
    assert df.steps.sum() == 368 + 1                                   # every row of the rollout, reset included
    assert (df.steps > 80).all()                                       # 0.6 m at 0.1 m/s: ~94 steps of 64 ms each
    assert df.max_abs_e_x_m.max() == pytest.approx(ref.max_err_x_m, abs=1e-6)
    assert df.max_abs_e_y_m.max() == pytest.approx(ref.max_err_y_m, abs=1e-6)
    # let go on past the point, a rollout that eq. 6 ends by a pass covers every piece, with its whole_* maxima
    whole = rg.piece_errors(("ppof-s1",), end_on_pass=False)
    ref = rg.errors().query("controller == 'ppof-s1' and trajectory == 'combined'").iloc[0]
    assert ref.cause == "passed" and len(whole) == 4 and whole.steps.sum() == 368 + 1
    assert whole.max_abs_e_x_m.max() == pytest.approx(ref.whole_max_err_x_m, abs=1e-6)
    assert whole.max_abs_e_y_m.max() == pytest.approx(ref.whole_max_err_y_m, abs=1e-6)


def test_trailing_controller_reads_the_state_as_its_training_did():
    """exp_rl_lag.trailing hands the policy snake_tracking.trail_obs of the paper's state, keeps the policy's
    robot and wave, and controller() wraps exactly the variants trained with a trail."""
    import numpy as np
    seen = []

    def act(obs):
        seen.append(obs)
        return np.zeros(17)
    act.omega = 0.2
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 1.0)])
    obs, _ = env.reset(seed=0)
    t = rg.trailing(act, 0.03)
    t(obs)
    assert t.omega == 0.2 and np.array_equal(seen[0], st.trail_obs(obs, 0.03, 17))
    assert seen[0][18] == pytest.approx(obs[18] - 0.03, abs=1e-6)
    need(rg.paths.MODELS / rg.NAME / "ppow2trail30-s0.zip")
    c = rg.controller("ppow2trail30-s0")
    assert isinstance(c, rg.trailing) and c.trail_m == 0.03 and c.omega == 0.2
    assert not isinstance(rg.controller("ppow2free30-s0"), rg.trailing)


def test_velocity_policy_reads_the_velocity_over_one_period_of_its_own_wave(monkeypatch):
    """ppow2trail30e6v-s1 reads 25 values, its wave's 31-step speed window among them (omega 0.2): its committed
    0 deg evaluation is what a fresh rollout gives, and a 63-step window (our wave's) would not give it."""
    import numpy as np
    from locolab import exp_rl_friction
    need(rg.paths.MODELS / rg.NAME / "ppow2trail30e6v-s1.zip")
    c = rg.controller("ppow2trail30e6v-s1")
    assert c.speed_obs and c.omega == 0.2 and c.trail_m == 0.03
    assert st.SnakeTrackingEnv(speed_obs=True, omega=c.omega).speed_window == 31
    ref = rg.load().query("controller == 'ppow2trail30e6v-s1' and trajectory == '0'").iloc[0]
    got = exp_rl_friction.first_and_whole(c, "0")
    assert (got["steps"], got["cause"]) == (ref.steps, ref.cause)
    assert got["max_err_x_m"] == pytest.approx(ref.max_err_x_m, abs=1e-6)
    assert got["max_err_y_m"] == pytest.approx(ref.max_err_y_m, abs=1e-6)
    own = rl_analysis.rollout(c, st.TEST_TRAJECTORIES["0"], max_steps=60)      # the same run ...
    monkeypatch.setattr(st, "speed_window_steps", lambda omega: st.SPEED_WINDOW_STEPS)   # ... our wave's window
    other = rl_analysis.rollout(c, st.TEST_TRAJECTORIES["0"], max_steps=60)
    assert np.abs(own[["x_m", "y_m"]].to_numpy() - other[["x_m", "y_m"]].to_numpy()).max() > 1e-3


def test_phase_policy_reads_the_phase_of_its_own_wave():
    """ppow2trail30e6p-s0 reads 25 values, the last two its wave's phase (not a velocity, which the shape alone
    would suggest): its committed 0 deg evaluation is what a fresh rollout gives, and read as a velocity it
    drives the robot elsewhere."""
    c = _reads_its_own_state("ppow2trail30e6p-s0", "0", 60, speed_obs=True, phase_obs=False)
    assert c.phase_obs and not c.speed_obs and c.omega == 0.2 and c.trail_m == 0.03
