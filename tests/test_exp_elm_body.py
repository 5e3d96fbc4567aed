"""Experiment elm-body: the robot's compliances, the sweep over bodies and its table."""
import numpy as np
import pytest

from locolab import exp_elm, exp_elm_body as eb, exp_elm_stop, logs, quadruped
from locolab.elm import EpisodeConfig, run_episode
from _close import check_elm_run, elm_summary

SHORT = dict(run_s=0.3, cut_s=0.1, recover_s=0.1, qpos_every=0)


def _hip_force(robot, offset_rad: float) -> np.ndarray:
    """Hip servo forces (N m) at rest with every hip `offset_rad` away from its command of 0."""
    import mujoco
    robot.command(np.zeros(12))
    robot.data.qpos[[robot.model.joint(f"{leg}_hip").qposadr[0] for leg in quadruped.LEGS]] = offset_rad
    robot.data.qvel[:] = 0.0
    mujoco.mj_forward(robot.model, robot.data)
    return robot.data.actuator_force[quadruped.HIP_ACT].copy()


def test_hip_kp_scales_the_hip_servo_restoring_torque_and_nothing_else():
    base, stiff = quadruped.Quadruped(), quadruped.Quadruped(hip_kp_nm_rad=80.0)
    f0, f1 = _hip_force(base, 0.02), _hip_force(stiff, 0.02)
    assert np.allclose(f0, -40.0 * 0.02) and np.allclose(f1, 2 * f0)       # kp 40 -> 80 N m/rad, below the 4 N m limit
    others = np.setdiff1d(np.arange(12), quadruped.HIP_ACT)
    assert np.array_equal(base.model.actuator_gainprm[others], stiff.model.actuator_gainprm[others])
    assert np.array_equal(base.model.actuator_biasprm[others], stiff.model.actuator_biasprm[others])
    stiff.set_power(False)                                                  # limp: no servo torque at all
    assert np.allclose(_hip_force(stiff, 0.02), 0.0)
    stiff.set_power(True)                                                   # and back to the stiffer servo
    assert np.allclose(_hip_force(stiff, 0.02), f1)


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf")])
def test_bad_hip_kp_is_a_clear_error(bad):
    with pytest.raises(ValueError, match="hip servo"):
        quadruped.Quadruped(hip_kp_nm_rad=bad)


def test_bodies_change_one_compliance_each_and_the_mjcf_body_is_the_papers_episode():
    assert eb.body_config("mjcf") == {}
    assert "hip_kp_nm_rad" not in EpisodeConfig().to_dict()          # elm's committed configs stay as they were
    changed = {b: set(eb.body_config(b)) for b in eb.BODY_PARAMS if b != "mjcf"}
    assert all(len(v) == 1 for v in changed.values())
    assert eb.body_config("knee-stiff") == {"knee_spring": (eb.KNEE_REST_RAD, 50.0)}
    with pytest.raises(KeyError, match="unknown body"):
        eb.body_config("rigid")
    a, _, _ = run_episode(EpisodeConfig(H=12, B=0, seed=3, train1_s=1.0, train2_s=1.0, **SHORT))
    b, _, _ = run_episode(EpisodeConfig(H=12, B=0, seed=3, train1_s=1.0, train2_s=1.0, hip_kp_nm_rad=40.0, **SHORT))
    c, _, _ = run_episode(EpisodeConfig(H=12, B=0, seed=3, train1_s=1.0, train2_s=1.0, hip_kp_nm_rad=80.0, **SHORT))
    assert a.equals(b) and not a.equals(c)    # the MJCF's kp set explicitly is the same run; another is not


def test_task_list():
    full = eb.tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids)) == len(eb.BODY_PARAMS) * len(eb.CONTROLLERS) * len(eb.SEEDS)
    used = set().union(*(set(sw["seeds"]) for sw in exp_elm.SWEEPS.values())) | set(exp_elm_stop.SEEDS)
    assert not used & set(eb.SEEDS)                                     # seeds no other sweep uses
    quick = eb.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


def test_logistic_n50_finds_the_crossing():
    rng = np.random.default_rng(1)
    n = np.repeat([50.0, 100, 150, 200, 300, 400], 40)
    y = (rng.random(n.size) < 1 / (1 + (150 / n) ** 4)).astype(float)    # half stable at N = 150
    assert eb._logistic_n50(np.log(n), y) == pytest.approx(150, rel=0.15)
    all_stable = eb._logistic_n50(np.log(n), np.ones_like(n))          # all stable: none inside the N tried
    assert np.isnan(all_stable) or all_stable < 50
    assert np.isnan(eb._logistic_n50(np.log(n), 1.0 - y))               # a falling fit has no N50


@pytest.mark.parametrize("task_id", ["hip-stiff-H200-B0-s701", "knee-soft-H50-B5-s702"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    new, committed = check_elm_run(tmp_path, eb.NAME, task_id, eb.DATA)
    assert logs.read_metadata(new)["config"] == logs.read_metadata(committed)["config"]


def test_summary_rates_and_n50_are_the_runs():
    s = elm_summary(eb)
    for body, (knee, hip) in eb.BODY_PARAMS.items():
        cfg = logs.read_metadata(eb.DATA / "runs" / f"{eb.task_id(body, 50, 5, 700)}.parquet")["config"]
        assert cfg.get("knee_spring", [eb.KNEE_REST_RAD, eb.KNEE_SPRING_NM_RAD])[1] == knee
        assert cfg.get("hip_kp_nm_rad", eb.HIP_KP_NM_RAD) == hip
    log = logs.read_table(eb.DATA / "runs" / f"{eb.task_id('mjcf', 50, 5, 700)}.parquet", finite=False)
    step = float(np.median(np.diff(log["time_s"].to_numpy(np.float64))))
    assert step == pytest.approx(eb.COMPACT_EVERY * 0.0082, rel=0.05)   # every 18th controller step kept
    r = eb.rates(s)
    assert len(r) == len(eb.BODY_PARAMS) * len(eb.CONTROLLERS)
    for row in r.itertuples():
        g = s[(s["body"] == row.body) & (s["H"] == row.H) & (s["B"] == row.B)]
        assert row.seeds == len(g) == len(eb.SEEDS) and row.stable == int(g["stable"].sum())
    t = eb.elm_body_table()
    assert list(t.columns) == eb.TABLE_COLS and (t["stable_seeds"] == r["stable"]).all()
    n = eb.n50(s, n_boot=50)
    assert list(n["body"]) == list(eb.BODY_PARAMS)
    assert (n["stable_B0"] == [int(s[(s["body"] == b) & (s["B"] == 0)]["stable"].sum()) for b in n["body"]]).all()
    inside = n[n["where"] == "inside"]
    assert ((inside["N50"] >= 101) & (inside["N50"] <= 301)).all() and n.loc[n["where"] != "inside", "N50"].isna().all()
    ok = n.dropna(subset=["N50_lo", "N50_hi"])
    assert ((ok["N50_lo"] <= ok["N50"]) & (ok["N50"] <= ok["N50_hi"])).all()
    p = eb.paired(s)
    assert len(p) == 2 * (len(eb.BODY_PARAMS) - 1)
    for row in p.itertuples():
        o = s[(s["body"] == row.body) & ((s["B"] == 0) if row.controllers.startswith("B = 0") else (s["B"] == 5))]
        assert row.stable_body == int(o["stable"].sum()) and row.runs == len(o)
        assert row.stable_body - row.stable_mjcf == row.only_body - row.only_mjcf     # discordant runs add up
