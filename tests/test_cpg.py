"""The central pattern generator (locolab.cpg) and SnakeTrackingEnv(drive="cpg")."""
import math

import numpy as np
import pytest

from locolab import cpg, rl_analysis, rl_training as rt, serpenoid as sp, snake_tracking as st
from locolab.errors import UsageError

PARAMS = np.concatenate([np.linspace(0.2, 0.6, 8), np.linspace(0.5, 1.0, 8), [0.1]])


def test_fixed_point_is_eq5():
    c = cpg.SerpenoidCPG()
    c.reset(PARAMS)
    for k in range(200):
        assert np.allclose(c.angles(k), sp.joint_angles(PARAMS, k), atol=1e-12)
        c.step(PARAMS)
    assert np.allclose(c.psi, np.cumsum(PARAMS[8:16]), atol=1e-12) and np.allclose(c.r, PARAMS[:8])


def test_a_parameter_step_is_followed_smoothly_and_settles():
    c = cpg.SerpenoidCPG()
    c.reset(sp.PARAMS0)
    target = sp.PARAMS0.copy()
    target[:8] += 0.3                                   # amplitudes up
    target[8:16] -= 0.4                                 # phase biases down: the head joint's phase -3.2 rad
    target[16] = 0.2
    r, psi, prev = [], [], c.angles(0)
    jumps = []
    for k in range(1, 100):
        c.step(target)
        now = c.angles(k)
        jumps.append(np.abs(now - prev).max())
        prev = now
        r.append(c.r.copy())
        psi.append(c.psi.copy())
    r = np.array(r)
    assert (np.diff(r, axis=0) >= -1e-12).all()                        # critically damped: no overshoot
    assert np.allclose(r[-1], target[:8], atol=1e-4) and abs(c.x - 0.2) < 1e-4
    assert np.allclose(psi[-1], np.cumsum(target[8:16]), atol=1e-3)  # locked to the new phase biases
    # eq. 5 would jump the head joint's phase by 3.2 rad at once; the CPG's commands move by at most what the
    # amplitude-(0.7)-wave's own rate and the phase links' rate allow in one step
    assert max(jumps) < 0.7 * (sp.OMEGA_RAD_PER_STEP + cpg.W_PHASE_1_S * sp.CONTROL_DT_S) + 0.2


def test_unstable_integration_is_refused():
    with pytest.raises(ValueError, match="unstable"):
        cpg.SerpenoidCPG(w_phase=100.0)


def test_zero_action_drives_the_robot_exactly_as_eq5():
    a, b = st.SnakeTrackingEnv(drive="eq5"), st.SnakeTrackingEnv(drive="cpg")
    a.reset(seed=0)
    b.reset(seed=0)
    for _ in range(150):
        a.step(np.zeros(17))
        b.step(np.zeros(17))
    assert np.array_equal(a.data.qpos, b.data.qpos)


def test_actions_go_through_the_cpg():
    acts = np.random.default_rng(1).uniform(-1, 1, (40, 17))
    a, b = st.SnakeTrackingEnv(drive="eq5"), st.SnakeTrackingEnv(drive="cpg")
    a.reset(seed=0)
    b.reset(seed=0)
    first = [None, None]
    for x in acts:
        a.step(x)
        b.step(x)
        if first[0] is None:
            first = [a.data.ctrl.copy(), b.data.ctrl.copy()]
    assert np.array_equal(a.params, b.params)                        # the same parameters (the state's)
    # ... but the CPG's command at the first step is the reset's wave: the change shows one step later
    assert np.array_equal(first[1], sp.joint_angles(sp.PARAMS0, 0)[::-1]) and not np.array_equal(*first)
    assert not np.allclose(a.data.qpos, b.data.qpos)


def test_cpg_state_round_trip_is_exact_and_mismatches_are_refused():
    acts = np.random.default_rng(3).uniform(-1, 1, (60, 17))
    a = st.SnakeTrackingEnv(drive="cpg")
    a.reset(seed=8)
    for x in acts[:25]:
        a.step(x)
    state = a.get_state()
    ya = [a.step(x)[0] for x in acts[25:]]
    b = st.SnakeTrackingEnv(drive="cpg")
    b.reset(seed=8)
    b.set_state(state)
    yb = [b.step(x)[0] for x in acts[25:]]
    assert np.array_equal(np.array(ya), np.array(yb))
    with pytest.raises(UsageError, match="drive='eq5'"):
        st.SnakeTrackingEnv().set_state(state)
    with pytest.raises(UsageError, match="drive='cpg'"):
        b.set_state(st.SnakeTrackingEnv().get_state())


def test_bad_drive_is_a_clear_error():
    with pytest.raises(UsageError, match="drive='wave'.*eq5, cpg"):
        st.SnakeTrackingEnv(drive="wave")


def test_fingerprint_covers_the_cpg_only_when_driven_by_it():
    base = rt.fingerprint("ppo", {"update": "numpy"})
    assert rt.fingerprint("ppo", {"update": "numpy", "env_kwargs": {"drive": "eq5"}}) == base
    assert rt.fingerprint("ppo", {"update": "numpy", "env_kwargs": {"drive": "cpg"}}) != base


def test_effort_columns_measure_the_wave():
    """The reset wave's commands u = alpha sin(k omega + phi): RMS rate 2 alpha sin(omega / 2) / (dt sqrt 2)."""
    from locolab import exp_rl_cpg as rc
    df = rl_analysis.rollout(rl_analysis.zero_controller(), st.TEST_TRAJECTORIES["0"], max_steps=630,
                             end_on_pass=False, effort=True)
    u = df[[f"u{i}_rad" for i in range(1, 9)]].to_numpy()
    assert np.allclose(u[5], sp.joint_angles(sp.PARAMS0, 4))        # row k: the command held over step k - 1 -> k
    e = rc.effort(df)
    expect = 2 * sp.ALPHA0_RAD * math.sin(sp.OMEGA_RAD_PER_STEP / 2) / (sp.CONTROL_DT_S * math.sqrt(2))
    assert e["cmd_rate_rms_rad_s"] == pytest.approx(expect, rel=0.02)
    w = sp.OMEGA_RAD_PER_STEP / sp.CONTROL_DT_S                       # rad/s
    assert e["cmd_accel_rms_rad_s2"] == pytest.approx(sp.ALPHA0_RAD * w ** 2 / math.sqrt(2), rel=0.02)
    assert e["cmd_accel_max_rad_s2"] == pytest.approx(sp.ALPHA0_RAD * w ** 2, rel=0.02)
    assert e["power_w"] > 0 and 0 < e["cost_of_transport"] < 100
    # the power: sum |force x joint velocity| of the row's state
    assert (df["power_w"] >= 0).all() and df["power_w"].iloc[0] == 0.0


def test_cpg_obs_shows_the_wave_the_joints_receive():
    acts = np.random.default_rng(1).uniform(-1, 1, (30, 17))
    for drive in ("eq5", "cpg"):
        a, b = st.SnakeTrackingEnv(drive=drive), st.SnakeTrackingEnv(drive=drive, cpg_obs=True)
        oa, ob = a.reset(seed=0)[0], b.reset(seed=0)[0]
        assert np.array_equal(oa, ob)                                  # at the fixed point both are eq. 5's
        for x in acts:
            oa, ob = a.step(x)[0], b.step(x)[0]
        assert np.array_equal(a.data.qpos, b.data.qpos)                # the state does not change the physics
        if drive == "eq5":
            assert np.array_equal(oa, ob)                              # eq. 5: the wave is the parameters
        else:
            c = b.cpg
            assert np.allclose(ob[:8], c.r, atol=1e-6) and np.allclose(np.cumsum(ob[8:16]), c.psi, atol=1e-5)
            assert np.array_equal(oa[17:], ob[17:]) and not np.allclose(oa[:17], ob[:17], atol=1e-3)


def test_robot_mass_is_the_papers():
    from locolab import exp_rl_cpg as rc
    assert rc.robot_mass_kg() == pytest.approx(0.5 + 8 * 0.1)
