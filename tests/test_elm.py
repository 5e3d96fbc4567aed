"""ELM gait plugin: RLS, controller, robot model, evaluation rules, and a regenerated slice of data/elm."""
import numpy as np
import pandas as pd
import pytest

from locolab import errors, logs, paths, runner
from _close import assert_close
from locolab.elm import ELMController, EpisodeConfig, check_sensors, load_sensor_log, n_rls, run_episode
from locolab.gait_eval import evaluate
from locolab.rls import RLS, DenseRLS, PanelRLS, RLSDiverged

DATA = paths.DATA / "elm"


# ----------------------------------------------------------------------------------------------- RLS
def test_packed_symmetric_rls_equals_dense_update():
    rng = np.random.default_rng(3)
    n, m = 41, 12
    a, b = RLS(n, m), DenseRLS(n, m)
    for _ in range(200):
        x = np.tanh(rng.standard_normal(n))
        y = rng.standard_normal(m)
        ea, eb = a.update(x, y), b.update(x, y)
        np.testing.assert_allclose(ea, eb, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.W, b.W, rtol=1e-8, atol=1e-12)
    P = a.P
    np.testing.assert_allclose(P, b.P, rtol=1e-8, atol=1e-12)
    assert np.array_equal(P, P.T)
    assert np.all(np.linalg.eigvalsh(P) > 0)


@pytest.mark.parametrize("n, nb", [(130, 32), (64, 64), (7, 3)])
def test_panel_kernel_equals_packed_kernel(n, nb):
    rng = np.random.default_rng(5)
    a, b = PanelRLS(n, 12, nb=nb), RLS(n, 12)
    for _ in range(80):
        x = np.tanh(rng.standard_normal(n))
        y = rng.standard_normal(12)
        np.testing.assert_allclose(a.update(x, y), b.update(x, y), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.W, b.W, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(a.P, b.P, rtol=1e-8, atol=1e-12)
    a.panels[-1][0, 0] = np.nan
    with pytest.raises(RLSDiverged):
        a.update(np.ones(n), np.zeros(12))


def test_rls_equals_ridge_regression_with_unit_prior():
    # RLS from P = I, W = 0 is exactly ridge regression with lambda = 1 on all samples seen so far
    rng = np.random.default_rng(0)
    W_true = rng.standard_normal((3, 10))
    X = rng.standard_normal((300, 10))
    r = RLS(10, 3)
    for x in X:
        r.update(x, W_true @ x)
    ridge = np.linalg.solve(X.T @ X + np.eye(10), X.T @ (X @ W_true.T)).T
    np.testing.assert_allclose(r.W, ridge, atol=1e-10)
    np.testing.assert_allclose(r.W, W_true, atol=0.05)


@pytest.mark.parametrize("p0", [10.0, 0.1])
def test_rls_from_p0_identity_is_ridge_regression_with_lambda_one_over_p0(p0):
    # P = p0 I at the start: ridge regression with lambda = 1 / p0, in all three kernels
    rng = np.random.default_rng(1)
    X = rng.standard_normal((60, 8))
    Y = rng.standard_normal((60, 2))
    ridge = np.linalg.solve(X.T @ X + np.eye(8) / p0, X.T @ Y).T
    for r in (RLS(8, 2, p0=p0), DenseRLS(8, 2, p0=p0), PanelRLS(8, 2, nb=3, p0=p0)):
        np.testing.assert_allclose(r.P, np.eye(8) * p0)
        for x, y in zip(X, Y):
            r.update(x, y)
        np.testing.assert_allclose(r.W, ridge, atol=1e-9)
    unit = RLS(8, 2)
    for x, y in zip(X, Y):
        unit.update(x, y)
    assert np.abs(unit.W - ridge).max() > 1e-3         # the paper's P = I is another regression
    for bad in (0.0, -1.0, float("inf"), None, True):
        with pytest.raises(ValueError, match="p0"):
            RLS(8, 2, p0=bad)


def test_p0_reaches_the_controller_and_is_recorded_only_when_set():
    c = ELMController(50, 5, np.random.default_rng(3), p0=10.0)
    assert np.allclose(np.diag(c.rls.P), 10.0)
    assert "p0" not in EpisodeConfig().to_dict()
    assert EpisodeConfig(p0=10.0).to_dict()["p0"] == 10.0


def test_rls_agrees_with_reservoirpy():
    from locolab.exp_elm import reservoirpy_agreement
    a = reservoirpy_agreement(N=31, steps=60)
    assert a["rel_W"] <= 1e-8 and a["rel_P"] <= 1e-8


def test_rls_non_finite_stops_with_a_message():
    r = RLS(5, 2)
    r.ap[0] = np.nan
    with pytest.raises(RLSDiverged, match="non-finite"):
        r.update(np.ones(5), np.zeros(2))
    r = RLS(5, 2)
    with pytest.raises(ValueError, match="non-finite"):
        r.update(np.array([1.0, np.nan, 0, 0, 0]), np.zeros(2))
    r.ap[:] = -1.0  # not positive definite: 1 + x'Px <= 0
    with pytest.raises(RLSDiverged):
        r.update(np.ones(5), np.zeros(2))


@pytest.mark.parametrize("kernel", [RLS, PanelRLS])
def test_unchecked_update_with_a_nan_target_stops_before_w(kernel):
    # the controller's hot path skips the input checks (check=False); a NaN target must still not reach W
    r = kernel(5, 2)
    r.update(np.ones(5), np.array([0.5, -0.5]), check=False)
    W = r.W.copy()
    with pytest.raises(RLSDiverged, match="a priori error .* non-finite at output 1"):
        r.update(np.ones(5), np.array([0.0, np.nan]), check=False)
    np.testing.assert_array_equal(r.W, W)


# ------------------------------------------------------------------------------------------ controller
def test_bad_sizes_are_clear_errors():
    rng = np.random.default_rng(0)
    with pytest.raises(errors.UsageError, match="H must be"):
        ELMController(0, 5, rng)
    with pytest.raises(errors.UsageError, match="B must be"):
        ELMController(10, -1, rng)
    with pytest.raises(errors.UsageError):
        run_episode(EpisodeConfig(H=0))


def test_buffer_holds_the_last_B_hidden_vectors_and_a_bias():
    rng = np.random.default_rng(1)
    H, B = 4, 3
    c = ELMController(H, B, rng)
    assert c.N == n_rls(H, B) == (B + 1) * H + 1
    c.set_normalization(rng.standard_normal((50, 8)))
    hs = []
    for _ in range(6):
        s = rng.standard_normal(8)
        x = c.features(s).copy()
        hs.append(np.tanh(c.W_hidden @ ((s - c.mean) / c.sd) + c.w_bias))
    for k in range(B + 1):
        np.testing.assert_allclose(x[k * H:(k + 1) * H], hs[-1 - k])
    assert x[-1] == 1.0


def test_sensor_input_errors(tmp_path):
    c = ELMController(5, 0, np.random.default_rng(0))
    c.set_normalization(np.random.default_rng(1).standard_normal((20, 8)))
    with pytest.raises(ValueError, match="shape"):
        c.features(np.zeros(7))
    with pytest.raises(ValueError, match="NaN"):
        c.features(np.array([0, 0, np.nan, 0, 0, 0, 0, 0.0]))
    with pytest.raises(errors.LogError, match="encoder columns"):
        check_sensors(np.zeros((10, 9)), "x.parquet")
    with pytest.raises(errors.LogError, match="zero standard deviation"):
        c.set_normalization(np.ones((10, 8)))
    p = tmp_path / "log.parquet"
    logs.write_table(pd.DataFrame({f"enc_{i}": np.arange(4.0) for i in range(7)}), p)
    with pytest.raises(errors.LogError) as exc:
        load_sensor_log(p)
    assert "log.parquet" in str(exc.value) and "expected 8 encoder columns" in str(exc.value)
    df = pd.DataFrame({f"enc_{i}": np.arange(4.0) for i in range(8)})
    df.loc[2, "enc_5"] = np.nan
    logs.write_table(df, p)
    with pytest.raises(errors.LogError, match="encoder 5"):
        load_sensor_log(p)


# ------------------------------------------------------------------------------------------- robot
def test_robot_has_the_published_structure():
    from locolab.quadruped import ACTUATORS, ENCODERS, KNEE_ACT, Quadruped
    q = Quadruped()
    m = q.model
    assert m.nu == 12 == len(ACTUATORS) and len(ENCODERS) == 8 and m.nsensor == 8
    assert abs(m.body_subtreemass[1] - 5.1) < 1e-6            # Oncilla: 5.1 kg
    assert np.all(m.actuator_forcerange[KNEE_ACT, 1] == 0.0)   # the knee cable can only pull (flex)
    assert np.all(m.jnt_stiffness[[m.joint(f"{l}_knee").id for l in ("LF", "RF", "LH", "RH")]] > 0)
    q.set_power(False)
    assert np.all(m.actuator_gainprm[:, 0] == 0)
    q.set_power(True)
    assert np.all(m.actuator_gainprm[:, 0] > 0)


# ------------------------------------------------------------------------------------------ evaluation
def _synthetic_log(run_fn, rec_fn):
    """A log whose encoders equal the commands; teacher = trot targets; run/recover from run_fn/rec_fn."""
    from locolab.elm import PHASES
    from locolab.quadruped import ACTUATORS, ENCODERS, GAITS
    g = GAITS["trot"]
    spans = [("train1", 5, 15), ("run", 25, 55), ("cut", 55, 56), ("recover", 56, 66)]
    rows = []
    for ph, a, b in spans:
        for t in np.arange(a, b, 0.0082):
            y = g.targets(t)
            u = y if ph == "train1" else (run_fn(t) if ph == "run" else (rec_fn(t) if ph == "recover" else y * 0))
            enc = u[[1, 2, 4, 5, 7, 8, 10, 11]]
            rows.append([t, PHASES[ph], *enc, *u, *y, 0.0, 0.3 * t, 0.0, 0.24, 1.0])
    cols = (["time_s", "phase"] + [f"enc_{n}" for n in ENCODERS] + [f"cmd_{n}" for n in ACTUATORS]
            + [f"teach_{n}" for n in ACTUATORS] + ["mse", "trunk_x_m", "trunk_y_m", "trunk_z_m", "trunk_up"])
    return pd.DataFrame(rows, columns=cols)


def test_failure_kinds_follow_the_stated_rules():
    from locolab.quadruped import GAITS
    g = GAITS["trot"]
    const = lambda t: g.targets(0.3)  # noqa: E731
    assert evaluate(_synthetic_log(g.targets, g.targets), 1.7)["kind"] == "stable"
    assert evaluate(_synthetic_log(const, g.targets), 1.7)["kind"] == "fixed_point"
    fast = lambda t: g.targets(1.6 * t)  # noqa: E731  (wrong limit cycle: 2.7 Hz)
    assert evaluate(_synthetic_log(fast, g.targets), 1.7)["kind"] == "erratic"
    def swapped(t):   # knees half a period out of phase with the hips: the wrong cycle
        u = g.targets(t)
        u[2::3] = g.targets(t + 0.5 / 1.7)[2::3]
        return u
    assert evaluate(_synthetic_log(swapped, g.targets), 1.7)["kind"] == "erratic"   # knee out of phase
    assert evaluate(_synthetic_log(g.targets, const), 1.7)["kind"] == "no_return"


def test_speed_counts_ground_distance_in_any_direction():
    from locolab.quadruped import GAITS
    g = GAITS["trot"]
    log = _synthetic_log(g.targets, g.targets)          # trunk moves along +x at 0.3 m/s
    assert abs(evaluate(log, 1.7)["run_speed_m_s"] - 0.3) < 1e-6
    log["trunk_x_m"], log["trunk_y_m"] = 1.0, -0.2 * log["time_s"]           # turned right: along -y at 0.2 m/s
    assert abs(evaluate(log, 1.7)["run_speed_m_s"] - 0.2) < 1e-6


# ------------------------------------------------------------------------------- committed data
def _need(path):
    if not path.exists():
        pytest.skip(f"{path} not committed yet (python -m locolab regenerate elm)")


def test_committed_episode_timing_and_phases():
    p = DATA / "runs" / "trot-H50-B5-T10-s0.parquet"
    _need(p)
    log = logs.read_table(p, ["time_s", "phase"], increasing="time_s", finite=False)
    dt = np.diff(log["time_s"].to_numpy(np.float64))
    assert dt.min() >= 0.0082 * 0.85 - 1e-4 and dt.max() <= 0.0082 * 1.15 + 1e-4
    assert dt.std() > 0.0082 * 0.05            # the jitter is really there
    assert abs(dt.mean() - 0.0082) < 2e-4
    meta = logs.read_metadata(p)
    assert meta["t_phases"][:3] == [5.0, 15.0, 25.0]
    ph = log["phase"].to_numpy()
    assert np.all(np.diff(ph) >= 0)
    mse = log["mse"].to_numpy()
    assert np.all(np.isnan(mse[(ph == 0) | (ph >= 3)])) and np.all(np.isfinite(mse[(ph == 1) | (ph == 2)]))


@pytest.mark.parametrize("task_id", ["trot-H50-B5-T10-s0", "map-H12-B2-T10-s1",
                                     "sensitivity-servo-6-H50-B5-T10-s500",
                                     "sensitivity-whid-0.5-H50-B5-T10-s501",
                                     "sensitivity-teacher-knee-0.22-H50-B5-T10-s502",
                                     "sensitivity-knee-pretension-H50-B5-T10-s503"])
def test_regenerated_task_matches_committed_bytes(tmp_path, task_id):
    committed = DATA / "runs" / f"{task_id}.parquet"
    _need(committed)
    runner.regenerate("elm", only=[task_id], root=tmp_path)
    new = tmp_path / "data" / "elm" / "runs" / f"{task_id}.parquet"
    if new.read_bytes() == committed.read_bytes():      # on the machine that wrote the data
        pose = DATA / "poses" / f"{task_id}.parquet"
        if pose.exists():
            assert (tmp_path / "data" / "elm" / "poses" / f"{task_id}.parquet").read_bytes() == pose.read_bytes()
        return
    # another CPU (tests/_close.py): the same run through normalisation and both training phases; the
    # closed-loop run after it drifts, and its judged outcome can differ (notebook 06)
    ours, theirs = logs.read_table(new, finite=False), logs.read_table(committed, finite=False)
    assert len(ours) == len(theirs)
    train = (theirs["phase"] >= 1) & (theirs["phase"] <= 2)
    assert train.sum() > 500              # compact sweep logs keep every 4th row
    assert_close(ours[theirs["phase"] <= 2], theirs[theirs["phase"] <= 2])


def test_table_matches_the_summary():
    _need(DATA / "summary.parquet")
    from locolab.exp_elm import elm_table, load_summary, tasks
    s = load_summary()
    assert sorted(s["id"]) == sorted(t["id"] for t in tasks(False))
    assert set(s["kind"]) <= {"stable", "fixed_point", "erratic", "no_return"}
    t = elm_table()
    assert list(t.columns) == ["experiment", "gait", "H", "B", "train_s_per_stage", "seeds", "stable_seeds", "paper_value"]
    row = t.set_index("experiment").loc["trot"]
    trot = s[s["experiment"] == "trot"]
    assert row["seeds"] == len(trot) >= 5 and row["stable_seeds"] == int(trot["stable"].sum())
    assert (t["stable_seeds"] <= t["seeds"]).all()


def test_missing_data_is_a_clear_error(tmp_path):
    from locolab.exp_elm import load_summary
    with pytest.raises(errors.DataMissing, match="regenerate elm"):
        load_summary(tmp_path)


def test_task_list_and_bench_helpers():
    from locolab.exp_elm import controller_step_time, tasks
    full = tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids))
    assert sum(t["experiment"] == "trot" for t in full) >= 5
    assert {t["experiment"] for t in tasks(True)} == {t["experiment"] for t in full}
    assert all(t["run_s"] < 30 for t in tasks(True))
    t, N, med = controller_step_time(101, n_steps=5, B=4)
    assert N == (4 + 1) * 20 + 1 == 101 and 0 < t <= med


def _summary_rows(rows):
    from locolab.exp_elm import SUMMARY_COLS
    base = {c: np.nan for c in SUMMARY_COLS}
    return pd.DataFrame([{**base, **r} for r in rows], columns=SUMMARY_COLS)


def test_map_counts_a_run_shared_by_two_experiments_once():
    from locolab.elm_figures import map_frame, mse_by_kind
    rows = [dict(id=f"{e}-H50-B5-T10-s{k}", experiment=e, gait="trot", H=50, B=5, N=301, train_s=10.0, seed=k,
                 kind="stable" if k else "erratic", stable=bool(k), train_mse_last_period=1e-4)
            for e in ("map", "trot") for k in range(3)]
    rows += [dict(id="trot-H50-B5-T10-s7", experiment="trot", gait="trot", H=50, B=5, N=301, train_s=10.0, seed=7,
                  kind="stable", stable=True, train_mse_last_period=1e-4)]
    m = map_frame(_summary_rows(rows))
    assert m[["seeds", "stable"]].values.tolist() == [[4, 3]]
    assert mse_by_kind(_summary_rows(rows))["count"].to_dict() == {"erratic": 1, "stable": 3}


def test_equal_n_table_compares_memoryless_with_buffered_at_the_same_n():
    from scipy.stats import fisher_exact
    from locolab.elm_figures import equal_n_pooled, equal_n_table

    def run(e, H, B, k, ok):
        return dict(id=f"{e}-H{H}-B{B}-T10-s{k}", experiment=e, gait="trot", H=H, B=B, N=(B + 1) * H + 1,
                    train_s=10.0, seed=k, kind="stable" if ok else "erratic", stable=ok)
    rows = [run("equalN", 300, 0, k, k == 0) for k in range(4)]          # N = 301: 1/4 memoryless
    rows += [run("map", 50, 5, k, True) for k in range(4)]               # 4/4 and 3/4 buffered
    rows += [run("map", 100, 2, k, k < 3) for k in range(4)]
    rows += [run("map", 25, 5, k, True) for k in range(3)]               # N = 151: no memoryless run, left out
    t = equal_n_table(_summary_rows(rows))
    assert t[["N", "H", "B", "stable"]].values.tolist() == [[301, 300, 0, "1/4"], [301, 100, 2, "3/4"], [301, 50, 5, "4/4"]]
    p = fisher_exact([[1, 3], [7, 1]])[1]
    assert (t["fisher_p_B0_vs_buffered"] == round(p, 4)).all() and p < 0.1
    pooled = equal_n_pooled(_summary_rows(rows))      # one N here, so pooling gives the same test
    assert pooled[["kind", "configurations", "stable"]].values.tolist() == [["B=0", 1, "1/4"], ["B>0", 2, "7/8"]]
    assert (pooled["fisher_p"] == round(p, 4)).all()


def test_heldout_seeds_were_never_used_for_tuning():
    from locolab.exp_elm import SWEEPS
    held = set(SWEEPS["heldout"]["seeds"])
    assert len(held) >= 30
    tuning = set(range(100, 120))        # the robot's gains were chosen on these (models/mjcf/oncilla.xml)
    assert "100-119" in (paths.MJCF / "oncilla.xml").read_text()
    others = set().union(*(set(v["seeds"]) for k, v in SWEEPS.items() if k != "heldout"))
    assert not held & (tuning | others)
    sens = set(SWEEPS["sensitivity"]["seeds"])     # the sensitivity sweep has seeds of its own too
    assert not sens & (tuning | held | set().union(*(set(v["seeds"]) for k, v in SWEEPS.items() if k != "sensitivity")))


def test_wilson_interval():
    from locolab.elm_figures import wilson_interval
    lo, hi = wilson_interval(25, 30)
    assert abs(lo - 0.6644) < 1e-3 and abs(hi - 0.9266) < 1e-3
    lo, hi = wilson_interval(10, 10)
    assert hi == pytest.approx(1.0) and 0.7 < lo < 0.73


def test_heldout_rates_are_the_summary_counts():
    _need(DATA / "summary.parquet")
    from locolab.elm_figures import heldout_rates, wilson_interval
    from locolab.exp_elm import load_summary
    s = load_summary()
    h = heldout_rates(s)
    assert h["train_s_per_stage"].tolist() == [10.0, 20.0]
    for r in h.itertuples():
        sel = s[(s["experiment"] == "heldout") & (s["train_s"] == r.train_s_per_stage)]
        assert r.seeds == len(sel) == 30 and r.stable == int(sel["stable"].sum())
        assert r.failed.count(",") + 1 == r.seeds - r.stable or (r.failed == "-" and r.seeds == r.stable)
        lo, hi = wilson_interval(r.stable, r.seeds)
        assert r.ci95 == f"{lo:.2f}-{hi:.2f}"


def test_runs_shared_by_two_experiments_are_the_same_run():
    """The map counts a (gait, H, B, stage, seed, variant) run by two experiments once: they must agree."""
    _need(DATA / "summary.parquet")
    from locolab.elm_figures import map_frame
    from locolab.exp_elm import load_summary
    s = load_summary()
    key = ["gait", "H", "B", "train_s", "seed", "variant"]
    dup = s[s.duplicated(key, keep=False)]
    assert len(dup) >= 6
    cols = ["kind", "stable", "N", "run_shape_corr", "rec_shape_corr", "run_speed_m_s", "train_mse_last_period"]
    for _, g in dup.groupby(key):
        assert g[cols].nunique(dropna=False).max() == 1, g["id"].tolist()
    cell = map_frame(s).set_index(["H", "B"]).loc[(50, 5)]
    assert cell["seeds"] == len(set(s[(s.experiment.isin(["trot", "map"])) & (s.H == 50) & (s.B == 5)].seed))


def test_teacher_share_schedules():
    from locolab.elm import teacher_share
    for mix in ("linear", "cosine", "early"):
        assert teacher_share(0.0, mix) == pytest.approx(1.0) and teacher_share(1.0, mix) == pytest.approx(0.0)
    assert teacher_share(0.25, "linear") == pytest.approx(0.75)
    assert teacher_share(0.25, "cosine") == pytest.approx(0.8535534)      # (1 + cos(pi/4)) / 2
    assert teacher_share(0.3, "early") == pytest.approx(0.5) and teacher_share(0.7, "early") == 0.0
    with pytest.raises(errors.UsageError, match="unknown phase-2 schedule"):
        teacher_share(0.5, "quadratic")


def test_episode_variants_change_what_they_name():
    """jitter sets the spread of the controller period; mix the phase-2 commands; the paper's reading is
    the default (a short episode, seconds of simulated time)."""
    from locolab.elm import EpisodeConfig, PHASES, run_episode
    short = dict(train1_s=1.0, train2_s=1.0, run_s=0.5, cut_s=0.1, recover_s=0.2, qpos_every=0, seed=3)
    base, _, _ = run_episode(EpisodeConfig(**short))
    dt = np.diff(base["time_s"].to_numpy())
    assert dt.std() > 0.0082 * 0.05 and dt.max() > 0.0082 * 1.1
    flat, _, _ = run_episode(EpisodeConfig(**short, jitter=0.0))
    dtf = np.diff(flat["time_s"].to_numpy())
    assert dtf.max() - dtf.min() < 2e-3 * 0.0082 + 1e-6     # only the physics step's rounding is left
    cos, _, _ = run_episode(EpisodeConfig(**short, mix="cosine"))
    p1 = base["phase"].to_numpy() == PHASES["train1"]
    p2 = base["phase"].to_numpy() == PHASES["train2"]
    cmd = [c for c in base.columns if c.startswith("cmd_")]
    assert np.array_equal(base.loc[p1, cmd].to_numpy(), cos.loc[p1, cmd].to_numpy())   # phase 1: same
    assert not np.array_equal(base.loc[p2, cmd].to_numpy(), cos.loc[p2, cmd].to_numpy())
    with pytest.raises(errors.UsageError, match="jitter"):
        run_episode(EpisodeConfig(**short, jitter=-0.1))


def test_sensitivity_rates_are_the_summary_counts():
    _need(DATA / "summary.parquet")
    from locolab.elm_figures import sensitivity_rates
    from locolab.exp_elm import SENSITIVITY, SWEEPS, load_summary
    s = load_summary()
    r = sensitivity_rates(s)
    assert r["variant"].tolist() == list(SENSITIVITY)
    sens = s[s["experiment"] == "sensitivity"]
    assert set(s.loc[s["experiment"] != "sensitivity", "variant"]) == {"paper"}
    for row in r.itertuples():
        sel = sens[sens["variant"] == row.variant]
        assert row.seeds == len(sel) == len(SWEEPS["sensitivity"]["seeds"])
        assert row.stable == int(sel["stable"].sum())
    assert r.set_index("variant").loc["paper", "same_as_paper"] == len(SWEEPS["sensitivity"]["seeds"])
    # the variants are different runs: each changes some seed's training MSE
    mse = sens.pivot(index="seed", columns="variant", values="train_mse_last_period")
    for v in SENSITIVITY:
        if v != "paper":
            assert not np.allclose(mse[v], mse["paper"])


def test_servo_speed_limit_slews_from_the_limp_pose():
    """With a servo speed limit, a set point within reach is the command itself; one out of reach moves
    by speed x period toward it; after a power cut it starts again from where the joints are."""
    from locolab.quadruped import HIP_ACT, Quadruped
    q = Quadruped(servo_speed_rad_s=6.0)
    dt = 0.0082
    u = q.command(q.data.qpos[q._act_qpos] + 0.01)
    q.advance(dt)
    np.testing.assert_array_equal(q.data.ctrl, u)                    # within reach of the start pose
    target = u.copy()
    target[HIP_ACT] = 1.0
    q.command(target)
    q.advance(dt)
    np.testing.assert_allclose(q.data.ctrl[HIP_ACT], u[HIP_ACT] + 6.0 * dt)   # out of reach: 6 rad/s x dt
    q.set_power(False)
    for _ in range(20):
        q.advance(dt)
    joints = q.data.qpos[q._act_qpos].copy()
    q.set_power(True)
    q.advance(dt)
    step = q.data.ctrl - joints
    assert np.all(np.abs(step) <= 6.0 * dt + 1e-12)
    assert np.all(np.abs(step[HIP_ACT]) > 0)                         # moving toward the far command


def test_no_servo_speed_limit_sends_the_command_at_once():
    from locolab.quadruped import HIP_ACT, Quadruped
    q = Quadruped()
    target = np.zeros(12)
    target[HIP_ACT] = 1.0
    u = q.command(target)
    q.advance(0.0082)
    np.testing.assert_array_equal(q.data.ctrl, u)
    with pytest.raises(ValueError, match="servo_speed_rad_s"):
        Quadruped(servo_speed_rad_s=0.0)


def test_episode_config_records_the_servo_limit_only_when_set():
    from locolab.elm import EpisodeConfig
    assert "servo_speed_rad_s" not in EpisodeConfig().to_dict()
    assert EpisodeConfig(servo_speed_rad_s=6.0).to_dict()["servo_speed_rad_s"] == 6.0


def test_w_scale_scales_the_same_draws_and_is_recorded_only_when_set():
    from locolab.elm import ELMController, EpisodeConfig
    a = ELMController(50, 5, np.random.default_rng(3))
    b = ELMController(50, 5, np.random.default_rng(3), w_scale=0.5)
    assert np.array_equal(b.W_hidden, 0.5 * a.W_hidden) and np.array_equal(b.w_bias, a.w_bias)
    assert "w_scale" not in EpisodeConfig().to_dict()
    assert EpisodeConfig(w_scale=0.5).to_dict()["w_scale"] == 0.5
    for bad in (0.0, None, float("nan")):
        with pytest.raises(errors.UsageError, match="w_scale"):
            ELMController(50, 5, np.random.default_rng(3), w_scale=bad)


def test_knee_variants_change_the_teacher_and_the_springs_and_are_recorded_only_when_set():
    from locolab.elm import EpisodeConfig, run_episode
    from locolab.quadruped import KNEE_ACT, LEGS, Quadruped, set_knee_spring, load_model
    d = EpisodeConfig().to_dict()
    assert "knee_stance_rad" not in d and "knee_spring" not in d
    assert EpisodeConfig(knee_stance_rad=-0.22).to_dict()["knee_stance_rad"] == -0.22
    assert EpisodeConfig(knee_spring=(-0.05, 10.0)).to_dict()["knee_spring"] == [-0.05, 10.0]
    short = dict(train1_s=0.5, train2_s=0.5, run_s=0.2, cut_s=0.1, recover_s=0.1, qpos_every=0, seed=3)
    base, _, _ = run_episode(EpisodeConfig(**short))
    hi, _, _ = run_episode(EpisodeConfig(**short, knee_stance_rad=-0.22))
    knees = [f"teach_{leg}_knee" for leg in LEGS]
    # the teacher's knee command is its stance angle minus the lift: moved by exactly 0.08 rad
    np.testing.assert_allclose(hi[knees].to_numpy() - base[knees].to_numpy(), 0.08, atol=1e-12)
    q = Quadruped(knee_spring=(-0.05, 10.0))
    for leg in LEGS:
        j = q.model.joint(f"{leg}_knee")
        assert q.model.qpos_spring[j.qposadr[0]] == -0.05 and q.model.jnt_stiffness[j.id] == 10.0
    # with the pretensioned spring, a knee commanded to -0.2 rad is held by the cable (it pulls), while the
    # MJCF spring (rest -0.25) leaves the cable slack there
    pulls = []
    for ks in (None, (-0.05, 10.0)):
        r = Quadruped(knee_spring=ks)
        r.model.opt.gravity[:] = 0.0             # no load on the legs
        u = np.zeros(12)
        u[KNEE_ACT] = -0.2
        for _ in range(200):
            r.command(u)
            r.advance(0.005)
        pulls.append(float(r.data.actuator_force[KNEE_ACT].min()))
    assert pulls[0] == pytest.approx(0.0, abs=1e-9) and pulls[1] < -0.5
    for bad in ((0.5, 10.0), (-0.05, 0.0), (float("nan"), 10.0)):
        with pytest.raises(ValueError, match="knee spring"):
            set_knee_spring(load_model(), *bad)


def test_failure_causes_are_the_summary_counts():
    from locolab.elm_figures import failure_causes
    from locolab.exp_elm import load_summary
    s = load_summary()
    if "servo-6" not in set(s["variant"]):
        pytest.skip("servo-6 variant not regenerated yet")
    r = failure_causes(s)
    paper_runs = s[(s["H"] == 50) & (s["B"] == 5) & (s["train_s"] == 10.0) & (s["variant"] == "paper")
                   & s["experiment"].isin(["trot", "heldout", "sensitivity"])]
    p = r[r["variant"] == "paper"].set_index("kind")
    assert p["runs"].sum() == len(paper_runs) == 10 + 30 + 40
    assert p.loc["stable", "runs"] == int(paper_runs["stable"].sum())
    assert p.loc["stable", "fell_over"] == 0
    nr = paper_runs[paper_runs["kind"] == "no_return"]
    assert p.loc["no_return", "fell_over"] == int((~nr["rec_upright"].astype(bool)).sum())
    assert r[r["variant"] == "servo-6"]["runs"].sum() == 40


def test_fixed_point_poses_are_the_logged_run_windows():
    import xml.etree.ElementTree as ET
    from locolab.elm_figures import fixed_point_poses, knee_spring_rest_rad, unique_runs
    from locolab.exp_elm import load_run, load_summary
    from locolab.gait_eval import phase_window
    s = load_summary()
    f = fixed_point_poses(s)
    assert len(f) == len(unique_runs(s[s["kind"] == "fixed_point"])) > 0
    r = f.iloc[-1]
    w = phase_window(load_run(r["id"])[0], "run")
    assert r["knee_rad"] == pytest.approx(w["enc_RH_knee"].mean())
    assert r["hip_rad"] == pytest.approx(w["enc_RH_hip"].mean())
    knee_class = ET.parse(paths.MJCF / "oncilla.xml").find(".//default[@class='knee']/joint")
    rest = float(knee_class.get("springref"))
    assert knee_spring_rest_rad() == pytest.approx(rest)
    rests = [-0.05 if i.startswith("sensitivity-knee-pretension-") else rest for i in f["id"]]
    assert f["spring_rest_rad"].tolist() == pytest.approx(rests)
    assert (f["knee_at_spring_rest"] == ((f["knee_rad"] - f["spring_rest_rad"]).abs() <= 0.02)).all()


def test_smaller_input_weights_saturate_fewer_units():
    from locolab.elm_figures import tanh_saturation
    _need(DATA / "runs" / "trot-H50-B5-T10-s0.parquet")
    t = tanh_saturation(scales=(0.25, 0.5, 1.0))
    assert (np.diff(t["saturated_share"]) > 0).all() and (np.diff(t["preactivation_sd"]) > 0).all()
    assert 2.5 < t["preactivation_sd"].iloc[-1] < 4.0      # the notebook's "SD about 3" for N(0, 1) weights
    with pytest.raises(errors.DataMissing, match="full log"):
        tanh_saturation("trot-H50-B5-T10-s1")


def test_leg_stalls_are_the_run_windows_where_the_hip_stops():
    from locolab.elm import PHASES
    from locolab.elm_figures import knee_spring_rest_rad, leg_stalls
    from locolab.exp_elm import load_run
    from locolab.gait_eval import phase_window
    _need(DATA / "runs" / "trot-H50-B5-T10-s4.parquet")
    assert len(leg_stalls("trot-H50-B5-T10-s0")) == 0
    st = leg_stalls("trot-H50-B5-T10-s4")
    assert len(st) > 0
    log = load_run("trot-H50-B5-T10-s4")[0]
    ref = phase_window(log, "train1")["enc_RH_hip"].std()
    run = log[log["phase"] == PHASES["run"]]
    t = run["time_s"].to_numpy() - run["time_s"].iloc[0]
    for r in st.itertuples():
        w = run[(t >= r.run_s) & (t < r.run_s + 1.0)]
        assert w["enc_RH_hip"].std() / ref == pytest.approx(r.hip_sd_ratio) and r.hip_sd_ratio < 0.3
        assert r.knee_minus_rest_rad == pytest.approx(w["enc_RH_knee"].mean() - knee_spring_rest_rad())
    # a stricter threshold finds a subset of the windows
    assert set(leg_stalls("trot-H50-B5-T10-s4", frac=0.05)["run_s"]) < set(st["run_s"])


@pytest.mark.parametrize("task_id", ["trot-H50-B5-T10-s0", "trot-H50-B5-T10-s4"])   # a full and a compact log
def test_a_run_log_with_bad_encoders_is_refused(tmp_path, task_id):
    from locolab.exp_elm import load_run
    src = DATA / "runs" / f"{task_id}.parquet"
    _need(src)
    log, meta = load_run(task_id)
    enc = [c for c in log.columns if c.startswith("enc_")]
    assert len(enc) == (8 if meta["task"]["full"] else 2)
    (tmp_path / "runs").mkdir()
    bad = tmp_path / "runs" / f"{task_id}.parquet"
    logs.write_table(log.drop(columns=[enc[0]]), bad, metadata=meta)
    with pytest.raises(errors.LogError, match=f"{task_id}.parquet.*enc_\\*.*found {len(enc) - 1}"):
        load_run(task_id, tmp_path)
    col = log[enc[-1]].to_numpy().copy()
    col[7] = np.nan
    logs.write_table(log.assign(**{enc[-1]: col}), bad, metadata=meta)
    with pytest.raises(errors.LogError, match=f"{enc[-1]}.*non-finite"):
        load_run(task_id, tmp_path)


def test_encoder_spread_reads_the_training_encoders():
    from locolab.elm import PHASES
    from locolab.elm_figures import encoder_spread
    from locolab.exp_elm import load_run
    _need(DATA / "runs" / "walk-H50-B12-T30-s0.parquet")
    t = encoder_spread().set_index("gait")
    assert list(t.index) == ["trot", "walk"] and (t["encoders"] == 8).all()
    # the trot moves its diagonal legs together, the walk each leg on its own
    assert (t.loc["trot", ["r_hip_LF_RH", "r_hip_RF_LH", "r_knee_LF_RH"]] > 0.9).all()
    assert (t.loc["walk", ["r_hip_LF_RH", "r_hip_RF_LH"]].abs() < 0.5).all()
    log = load_run("trot-H50-B5-T10-s0")[0]
    x = log.loc[log["phase"] == PHASES["train1"], "enc_LF_hip":"enc_RH_knee"]
    assert t.loc["trot", "r_hip_LF_RH"] == pytest.approx(np.corrcoef(x["enc_LF_hip"], x["enc_RH_hip"])[0, 1], abs=1e-3)
    ev = np.linalg.eigvalsh(np.corrcoef(x.to_numpy(float).T))[::-1]     # the standardised encoders' spectrum
    assert t.loc["trot", "components_99pct"] == int(np.searchsorted(np.cumsum(ev) / ev.sum(), 0.99) + 1)
    assert t.loc["trot", "first_share"] == pytest.approx(ev[0] / ev.sum(), abs=1e-3)


def test_teacher_support_counts_the_feet_on_the_floor():
    from locolab.elm_figures import teacher_support
    from locolab.quadruped import Gait
    stand = Gait("stand", 1.7, (0.0, 0.0, 0.0, 0.0), hip_amp_rad=0.0, knee_lift_rad=0.0)
    t = teacher_support(("trot", stand), seconds=4.0, settle_s=2.0).set_index("gait")
    feet = [f"feet_{k}" for k in range(5)]
    assert t[feet].sum(axis=1).to_numpy() == pytest.approx([1.0, 1.0], abs=2e-3)
    assert t.loc["stand", "feet_4"] == 1.0 and t.loc["stand", "roll_sd_deg"] < 0.1    # standing still
    assert t.loc["trot", "feet_4"] < 0.1 and t.loc["trot", "roll_sd_deg"] > 0.5       # two legs swing at a time
