"""Experiment rl-mirror: rl-aim's procedure with each policy mirrored on paths that first turn right."""
import math

import numpy as np
import pytest

from locolab import exp_rl_aim as ra, exp_rl_lag, exp_rl_mirror as rm, serpenoid as sp, snake_tracking as st
from locolab.errors import UsageError
from _close import assert_close, check_regenerated_rollouts, need


def test_a_wave_started_at_pi_commands_the_mirror_image_of_the_mirrored_parameters():
    rng = np.random.default_rng(0)
    p = np.concatenate([rng.uniform(0, 1, 8), rng.uniform(-1.2, 1.2, 8), [0.2]])
    q = p.copy()
    q[-1] = -p[-1]
    for k in (0, 1, 17):
        assert sp.joint_angles(p, k, 0.2, math.pi) == pytest.approx(-sp.joint_angles(q, k, 0.2), abs=1e-12)
    assert np.array_equal(sp.joint_angles(p, 5, 0.2, 0.0), sp.joint_angles(p, 5, 0.2))   # phase 0: eq. 5 itself
    with pytest.raises(UsageError, match="wave_phase_rad"):
        st.SnakeTrackingEnv(wave_phase_rad=7.0)
    with pytest.raises(UsageError, match="drive='eq5'"):
        st.SnakeTrackingEnv(wave_phase_rad=1.0, drive="cpg")
    env = st.SnakeTrackingEnv(phase_obs=True, omega=0.2, wave_phase_rad=math.pi)
    env.reset(seed=0)
    assert env.phase() == pytest.approx((0.0, -1.0), abs=1e-12)


class _probe:
    """A controller that records what it reads and answers with a fixed action."""
    n_joints, omega = 8, 0.2

    def __init__(self, **flags):
        for k, v in flags.items():
            setattr(self, k, v)
        self.seen = None

    def __call__(self, obs):
        self.seen = np.array(obs)
        return np.linspace(-1, 1, 17, dtype=np.float32)


def test_mirrored_flips_the_state_and_the_offset_and_moves_the_phase():
    probe = _probe(phase_obs=True, corner_obs=True)
    m = rm.mirrored(probe)
    assert m.wave_phase_rad == pytest.approx(math.pi) and m.phase_obs and m.corner_obs
    obs = np.arange(1, 28, dtype=np.float32)                 # 17 + 6 + 2 (phase) + 2 (corner) values
    a = m(obs)
    sign = np.ones(27)
    sign[[16, 19, 20, 21, 22, 23, 24, 25]] = -1              # gamma, e_y, e_theta, theta, vartheta, sin, cos, turn
    assert np.array_equal(probe.seen, obs * sign)
    assert np.array_equal(a[:16], probe(obs)[:16]) and a[16] == -probe(obs)[16]
    twice = rm.mirrored(m)
    assert twice.wave_phase_rad == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="CPG"):
        rm.mirrored(_probe(cpg_obs=True))
    speed = rm.mirrored(_probe(speed_obs=True))
    assert list(np.flatnonzero(speed.obs_sign < 0)) == [16, 19, 20, 21, 22, 24]     # ... and v_y


def test_the_rule_mirrors_right_turns_only():
    act = _probe()
    assert rm.mirror_rule(act, st.TEST_TRAJECTORIES["-22.5"]).act is act
    for t in ("0", "+22.5", "combined"):
        assert rm.mirror_rule(act, st.TEST_TRAJECTORIES[t]) is act
    assert rm.mirror_spec([(10.0, 1.0), (-5.0, 0.5)]) == [(-10.0, 1.0), (5.0, 0.5)]


def test_a_mirrored_policy_drives_the_mirror_image_of_the_policy():
    """On a training-angle path: the mirrored policy on -30 deg and the policy on +30 deg, the same to 1e-9 m."""
    need(exp_rl_lag.paths.MODELS / exp_rl_lag.NAME / "ppow2trail30e6p-s0.zip")
    c = rm.symmetry_check("ppow2trail30e6p-s0", [(-30.0, 1.0)], 0.01)
    assert c["steps"] == c["mirror_steps"] > 100
    assert c["max_dx_m"] < 1e-9 and c["max_dy_m"] < 1e-9
    assert c["max_err"] == pytest.approx(c["mirror_max_err"], abs=1e-9)


def test_regenerated_task_matches_committed(tmp_path):
    check_regenerated_rollouts(tmp_path, rm.NAME, "ppow2trail30e6-s2-x", rm.DATA, (ra.VALIDATION_COLUMNS, ra.TEST_COLUMNS),
                               kinds=("-validation", "-test"))


def test_paths_the_rule_leaves_alone_are_rl_aims_rollouts():
    need(rm.DATA / f"{rm.tasks(False)[-1]['id']}-test.parquet")
    for s, x in rm.STARTS.items():
        t = rm.load("test")
        t = t[(t.start == s) & (t.trajectory != "-22.5")].drop(columns=["start", "chosen"]).reset_index(drop=True)
        old = ra.load_test(chosen_only=False, experiment=x)
        old = old[old.trajectory != "-22.5"].drop(columns=["chosen"]).reset_index(drop=True)
        assert_close(t, old)
        v = rm.load("validation")
        v = v[v.start == s].drop(columns=["start"])
        ov = ra.load_validation(experiment=x)
        left = [i for i, p in enumerate(ra.validation_paths()) if rm.first_turn(p) != "right"]
        assert_close(v[v.path.isin(left)].reset_index(drop=True), ov[ov.path.isin(left)].reset_index(drop=True))


def test_table_is_the_rule_over_the_committed_rollouts():
    need(rm.DATA / f"{rm.tasks(False)[-1]['id']}-test.parquet")
    t = rm.mirror_table().set_index("start")
    for s, x in rm.STARTS.items():
        p = rm.pairs(s)
        assert len(p) == len(ra.TURN_POLICIES) * len(ra.AIMS_M) and p.chosen.sum() == len(ra.TURN_POLICIES)
        v = rm.load("validation")
        for c, g in v[v.start == s].groupby("controller"):
            assert p[(p.controller == c) & p.chosen].aim_m.item() == ra.choose_aim(g)
        at = p[p.chosen]
        assert t.loc[s, "policies_sum"] == at.test_below_paper.sum()
        assert t.loc[s, "plain_sum"] == ra.aim_table(experiment=x).test_below_paper.sum()
        pick = p.sort_values(["under_bars", "worst_over_bar", "aim_m"], ascending=[False, True, True], kind="mergesort").iloc[0]
        assert (t.loc[s, "chosen"], t.loc[s, "chosen_test_below_paper"]) == (pick.controller, pick.test_below_paper)
    e = rm.errors()
    assert (e.groupby(["controller", "start"]).below_paper.sum() >= 3).all()
