"""The planar snake model, its anisotropic friction, and the SnakeTracking-v0 environment."""
import math

import numpy as np
import pytest

import locolab  # noqa: F401
import gymnasium as gym
import mujoco

from locolab import paths, serpenoid as sp, snake_tracking as st
from locolab.errors import UsageError

XML = paths.MJCF / "planar_snake.xml"


def test_snake_model_masses_joints_and_control_step():
    m = mujoco.MjModel.from_xml_path(str(XML))
    masses = [m.body_mass[m.body(f"seg{i}").id] for i in range(9)]
    assert masses[0] == pytest.approx(0.5) and masses[1:] == pytest.approx([0.1] * 8)
    assert m.njnt == 9 and m.nu == 8                       # free root + 8 yaw joints, 8 position servos
    assert all(m.jnt_axis[j][2] == 1 for j in range(1, 9))
    assert m.opt.timestep * st.FRAME_SKIP == pytest.approx(0.064)
    assert m.npair == 9
    mu = m.pair_friction[:, :2]
    assert np.all(mu[:, 0] < mu[:, 1])                     # lower along a segment than across it


def _one_capsule(yaw):
    m = mujoco.MjModel.from_xml_path(str(XML))
    mu_ax, mu_lat = m.pair_friction[0, :2]
    xml = f"""<mujoco><compiler angle="radian"/><option timestep="0.002" cone="pyramidal"/>
      <worldbody><geom name="floor" type="plane" size="5 5 .1" contype="0" conaffinity="0"/>
        <body name="c" pos="0 0 0.02" euler="0 0 {yaw}">
          <joint type="slide" axis="1 0 0"/><joint type="slide" axis="0 1 0"/><joint type="slide" axis="0 0 1"/>
          <joint type="hinge" axis="0 0 1"/>
          <geom name="cap" type="capsule" fromto="0.05 0 0 -0.05 0 0" size="0.02" mass="0.1" contype="0" conaffinity="0"/>
        </body></worldbody>
      <contact><pair geom1="cap" geom2="floor" condim="3" friction="{mu_ax} {mu_lat} 0.005 0.0001 0.0001"/></contact>
    </mujoco>"""
    cm = mujoco.MjModel.from_xml_string(xml)
    return cm, mujoco.MjData(cm), mu_ax, mu_lat


@pytest.mark.parametrize("yaw", [0.0, 0.5, math.pi / 4, 1.2, math.pi / 2, 2.5])
def test_friction_follows_the_capsule_axis(yaw):
    """Drag one capsule with a horizontal force of 0.5 m g: along its axis it slides with the axial
    coefficient's deceleration; across its axis (mu_lat > 0.5) it does not move; at every yaw angle.
    (Roll and pitch are locked: a free capsule pushed sideways would roll instead of sliding.)"""
    g = 9.81
    for across in (False, True):
        m, d, mu_ax, mu_lat = _one_capsule(yaw)
        mujoco.mj_step(m, d, 200)                          # settle on the plane
        p0 = d.xpos[1, :2].copy()
        ang = yaw + (math.pi / 2 if across else 0.0)
        f = 0.5 * 0.1 * g
        steps = 250                                        # 0.5 s
        for _ in range(steps):
            d.xfrc_applied[1, :2] = f * math.cos(ang), f * math.sin(ang)
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        disp = d.xpos[1, :2] - p0
        if across:
            assert np.linalg.norm(disp) < 1e-3
        else:
            t = steps * m.opt.timestep
            expect = 0.5 * (0.5 - mu_ax) * g * t ** 2      # constant acceleration (F - mu_ax m g) / m
            along = disp @ np.array([math.cos(ang), math.sin(ang)])
            assert along == pytest.approx(expect, rel=0.1)
            assert abs(disp @ np.array([-math.sin(ang), math.cos(ang)])) < 0.02 * along


def test_env_is_registered_and_passes_check_env():
    from gymnasium.utils.env_checker import check_env
    env = gym.make("locolab/SnakeTracking-v0")
    assert env.observation_space.shape == (23,) and env.action_space.shape == (17,)
    check_env(env.unwrapped, skip_render_check=True)


def test_eq5_cumulative_phase_and_joint_order():
    p = sp.PARAMS0.copy()
    p[:8] = np.arange(1, 9) * 0.1
    p[8:16] = 0.2
    p[16] = 0.05
    k = 7
    th = sp.joint_angles(p, k)
    expect = [p[i] * math.sin(k * sp.OMEGA_RAD_PER_STEP + 0.2 * (i + 1)) + 0.05 for i in range(8)]
    assert th == pytest.approx(expect)


def test_positive_beta_moves_the_snake_head_first():
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 5.0)])
    env.reset(seed=0)
    x0 = env.com_xy()[0]
    for _ in range(100):
        env.step(np.zeros(17))
    assert env.com_xy()[0] - x0 > 0.3                      # ~0.1 m/s forward (+x, the head's side)


def test_reward_eq6_and_failure_rules():
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)])
    env.reset(seed=0)
    obs, r, term, trunc, _ = env.step(np.zeros(17))
    ed, eth = obs[17], obs[20]
    assert not term and r == pytest.approx(-((ed * 1e3) ** 2 / 1e6 + 0.2 * (eth * 1e3) ** 2 / 1e6), rel=1e-5)
    err = env.errors()
    assert r == st.tracking_reward(err[0], err[3])          # the step's reward is tracking_reward's, exactly
    assert st.tracking_reward(0.1, 0.0) == pytest.approx(-0.01) and st.tracking_reward(0.0, 0.1) == pytest.approx(-0.002)
    # robot moved far behind: e_d >= 0.5 -> -100 and the episode ends
    env.reset(seed=0)
    env.data.qpos[0] -= 0.6
    _, r, term, _, _ = env.step(np.zeros(17))
    assert term and r == -100.0
    # robot ahead of and to the left of the reference (e_x < 0 and e_y < 0): passed -> -100
    env.reset(seed=0)
    env.data.qpos[0] += 0.2
    env.data.qpos[1] += 0.05
    obs, r, term, _, _ = env.step(np.zeros(17))
    assert term and r == -100.0 and st.failure_kind(*obs[17:20]) == "passed"


def test_lag_weight_charges_only_the_lag_and_leaves_the_rest_of_eq6():
    plain = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)])
    lag = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], lag_weight=10.0)
    for env in (plain, lag):
        env.reset(seed=0)
    rng = np.random.default_rng(3)
    charged = 0
    for _ in range(40):
        a = rng.uniform(-1, 1, 17)
        o0, r0, t0, _, info = plain.step(a)
        o1, r1, t1, _, _ = lag.step(a)
        assert np.array_equal(o0, o1) and t0 == t1         # the same physics and state, only the reward differs
        ex = info["e_x_m"]
        assert r1 - r0 == pytest.approx(-10.0 * (max(ex, 0.0) * 1e3) ** 2 / 1e6, abs=1e-9)
        charged += ex > 0
    assert charged > 20                                      # the reference starts ahead: e_x > 0 most steps
    assert st.lag_reward(0.1, 10.0) == pytest.approx(-0.1) and st.lag_reward(-0.1, 10.0) == 0.0
    assert st.lag_reward(0.1, 0.0) == 0.0
    # lead_weight charges being ahead (e_x < 0), and only that
    assert st.lag_reward(-0.1, 0.0, 5.0) == pytest.approx(-0.05) and st.lag_reward(0.1, 0.0, 5.0) == 0.0
    both = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], lag_weight=10.0, lead_weight=5.0)
    both.reset(seed=0)
    both.data.qpos[0] += 0.2                                 # ahead, on the left: e_x < 0 < e_y, not a pass
    both.data.qpos[1] -= 0.05
    _, r, term, _, info = both.step(np.zeros(17))
    assert not term and info["e_x_m"] < 0 < info["e_y_m"]
    err = both.errors()
    assert r == pytest.approx(st.tracking_reward(err[0], err[3]) - 5.0 * (err[1] * 1e3) ** 2 / 1e6, abs=1e-12)
    # cross_weight charges the error across the path, on either side; w = v = u makes eq. 6's e_d term 1 + w as heavy
    assert st.cross_reward(0.1, 10.0) == pytest.approx(-0.1) == st.cross_reward(-0.1, 10.0)
    assert st.cross_reward(0.1, 0.0) == 0.0
    heavy = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], lag_weight=10.0, lead_weight=10.0, cross_weight=10.0)
    heavy.reset(seed=0)
    for _ in range(5):
        _, r, _, _, _ = heavy.step(np.zeros(17))
        e = heavy.errors()
        assert r == pytest.approx(-(11.0 * (e[0] * 1e3) ** 2 / 1e6 + 0.2 * (e[3] * 1e3) ** 2 / 1e6), rel=1e-9)
    # a pass still costs -100 and nothing more
    lag.reset(seed=0)
    lag.data.qpos[0] += 0.2
    lag.data.qpos[1] += 0.05
    _, r, term, _, _ = lag.step(np.zeros(17))
    assert term and r == -100.0
    for bad in (-1.0, float("nan"), "ten", True):
        with pytest.raises(UsageError, match="lag_weight"):
            st.SnakeTrackingEnv(lag_weight=bad)
        with pytest.raises(UsageError, match="lead_weight"):
            st.SnakeTrackingEnv(lead_weight=bad)
        with pytest.raises(UsageError, match="cross_weight"):
            st.SnakeTrackingEnv(cross_weight=bad)


def test_end_on_pass_off_goes_on_past_the_reference_but_not_when_lost():
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], end_on_pass=False)
    env.reset(seed=0)
    env.data.qpos[0] += 0.2
    env.data.qpos[1] += 0.05
    obs, r, term, _, _ = env.step(np.zeros(17))
    ed, eth = obs[17], obs[20]
    assert st.failure_kind(*obs[17:20]) == "passed" and not term
    assert r == pytest.approx(-((ed * 1e3) ** 2 / 1e6 + 0.2 * (eth * 1e3) ** 2 / 1e6), rel=1e-5)
    env.reset(seed=0)
    env.data.qpos[0] -= 0.6
    _, r, term, _, _ = env.step(np.zeros(17))
    assert term and r == -100.0


def test_failure_kind_names_each_rule():
    assert st.failure_kind(0.5, 0.3, 0.4) == "lost"           # e_d reaches 0.5 m, wherever the robot is
    assert st.failure_kind(0.6, -0.3, -0.4) == "lost"
    assert st.failure_kind(0.1, -0.01, -0.01) == "passed"     # ahead of and left of the reference
    assert st.failure_kind(0.1, -0.01, 0.01) is None          # ahead only: goes on
    assert st.failure_kind(0.1, 0.01, -0.01) is None          # left only: goes on
    assert st.failure_kind(0.499, 0.0, 0.0) is None
    # pass_rule "along" (beyond the paper): ahead of the reference on either side is a pass; eq. 6's cases stand
    assert st.failure_kind(0.1, -0.01, 0.01, "along") == "passed"
    assert st.failure_kind(0.1, -0.01, -0.01, "along") == "passed"
    assert st.failure_kind(0.1, 0.01, -0.01, "along") is None
    assert st.failure_kind(0.5, 0.3, 0.4, "along") == "lost"
    # pass_rule "none": only losing the reference ends an episode
    assert st.failure_kind(0.1, -0.01, -0.01, "none") is None and st.failure_kind(0.1, -0.01, 0.01, "none") is None
    assert st.failure_kind(0.5, -0.3, -0.4, "none") == "lost"
    with pytest.raises(UsageError, match="pass_rule"):
        st.failure_kind(0.1, -0.01, 0.01, "either")


def test_omega_sets_the_waves_frequency_and_the_default_is_ours():
    """omega (rad per control step) is eq. 5's wave frequency: the joints get sp.joint_angles(params, k, omega);
    omega = 0.1 is the default environment to the bit."""
    from locolab import serpenoid as sp
    runs = {}
    for omega in (None, sp.OMEGA_RAD_PER_STEP, 0.2):
        env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], **({} if omega is None else {"omega": omega}))
        env.reset(seed=0)
        qs = []
        for k in range(1, 6):
            env.step(np.zeros(17))
            assert np.array_equal(env.data.ctrl, sp.joint_angles(env.params, k - 1, omega or 0.1)[::-1])   # set before the step
            qs.append(env.data.qpos.copy())
        runs[omega] = np.array(qs)
    assert np.array_equal(runs[None], runs[sp.OMEGA_RAD_PER_STEP]) and not np.allclose(runs[None], runs[0.2])


@pytest.mark.parametrize("bad,kw", [(0.0, {}), (-0.1, {}), (1.0, {}), (float("nan"), {}), ("fast", {}), (None, {}),
                                    (0.2, {"drive": "cpg"})])
def test_bad_omega_is_a_clear_error(bad, kw):
    with pytest.raises(UsageError, match="omega"):
        st.SnakeTrackingEnv(omega=bad, **kw)


def test_pass_rule_along_ends_an_episode_ahead_on_the_side_eq6_lets_go_on():
    """Robot 0.2 m ahead and to the right of the reference (e_x < 0, e_y > 0): eq. 6 goes on, "along" ends it."""
    out = {}
    for rule in ("eq6", "along"):
        env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], pass_rule=rule)
        env.reset(seed=0)
        env.data.qpos[0] += 0.2
        env.data.qpos[1] -= 0.05
        obs, r, term, _, _ = env.step(np.zeros(17))
        assert obs[18] < 0.0 < obs[19]
        out[rule] = (term, r)
    assert out["eq6"][0] is False and out["eq6"][1] > -100.0
    assert out["along"] == (True, -100.0)
    with pytest.raises(UsageError, match="pass_rule"):
        st.SnakeTrackingEnv(pass_rule="either")


def test_errors_in_the_trajectory_frame():
    env = st.SnakeTrackingEnv(trajectory=[(30.0, 2.0)])
    env.reset(seed=0)
    ed, ex, ey, eth, th, vth, s, ref = env.errors()
    assert vth == pytest.approx(math.radians(30))
    assert ex == pytest.approx(st.LEAD_M, abs=1e-9) and ey == pytest.approx(0.0, abs=1e-9)
    # LOS: robot facing 0 deg, path at +30 deg -> turn left
    assert eth > 0.3


def test_state_round_trip_is_exact():
    rng = np.random.default_rng(1)
    acts = rng.uniform(-1, 1, (80, 17))
    a = st.SnakeTrackingEnv()
    a.reset(seed=5)
    for x in acts[:30]:
        a.step(x)
    state = a.get_state()
    ya = [a.step(x)[0] for x in acts[30:]]
    b = st.SnakeTrackingEnv()
    b.set_state(state)
    yb = [b.step(x)[0] for x in acts[30:]]
    assert np.array_equal(np.array(ya), np.array(yb))


def test_friction_range_draws_a_ground_per_episode_and_none_draws_nothing():
    plain, rand = st.SnakeTrackingEnv(), st.SnakeTrackingEnv(friction_range=(0.5, 2.0))
    mu0 = plain.model.pair_friction.copy()
    seen = []
    for seed in range(6):
        plain.reset(seed=seed)
        rand.reset(seed=seed)
        along, across = rand.friction_scale
        seen.append((along, across))
        assert 0.5 <= along <= 2.0 and 0.5 <= across <= 2.0
        np.testing.assert_allclose(rand.model.pair_friction[:, :2], mu0[:, :2] * [along, across])
        assert plain.friction_scale == (1.0, 1.0)
        np.testing.assert_array_equal(plain.model.pair_friction, mu0)
        assert rand.path.pieces == plain.path.pieces        # the trajectory is drawn before the ground
    assert len(set(seen)) == 6
    again = st.SnakeTrackingEnv(friction_range=(0.5, 2.0))
    again.reset(seed=4)
    assert again.friction_scale == seen[4]
    # without a range the environment draws exactly what it drew before the option existed
    a, b = st.SnakeTrackingEnv(), st.SnakeTrackingEnv(friction_range=None)
    a.reset(seed=9)
    b.reset(seed=9)
    assert a.np_random.bit_generator.state == b.np_random.bit_generator.state


def test_state_round_trip_carries_the_ground():
    a = st.SnakeTrackingEnv(friction_range=(0.5, 2.0))
    a.reset(seed=2)
    state = a.get_state()
    b = st.SnakeTrackingEnv()
    b.set_state(state)
    assert b.friction_scale == a.friction_scale
    np.testing.assert_array_equal(b.model.pair_friction, a.model.pair_friction)
    x = np.full(17, 0.3)
    assert np.array_equal(a.step(x)[0], b.step(x)[0])


@pytest.mark.parametrize("rng, match", [((0.0, 2.0), "range low"), ((0.5, 40.0), "range high"),
                                        ((2.0, 0.5), "low above high")])
def test_bad_friction_range_is_a_clear_error(rng, match):
    with pytest.raises(UsageError, match=match):
        st.SnakeTrackingEnv(friction_range=rng)


@pytest.mark.parametrize("spec, field", [([(50.0, 1.0)], "angle_deg"), ([(0.0, 0.0)], "length_m"),
                                         ([(0.0, 9.0)], "length_m"), ([(float("nan"), 1.0)], "angle_deg"),
                                         ([], "pieces"), ("0:1", "pairs")])
def test_bad_trajectory_spec_is_a_clear_error(spec, field):
    with pytest.raises(st.TrajectoryError, match=field):
        st.SnakeTrackingEnv(trajectory=spec)
    env = st.SnakeTrackingEnv()
    with pytest.raises(st.TrajectoryError):
        env.reset(options={"trajectory": spec})


def test_combined_trajectory_switches_pieces():
    env = st.SnakeTrackingEnv(trajectory=st.TEST_TRAJECTORIES["combined"])
    env.reset(seed=0)
    seen = set()
    for _ in range(400):
        obs, r, term, trunc, _ = env.step(np.zeros(17))
        seen.add(round(float(obs[22]), 4))
        if term or trunc:
            break
    assert round(math.radians(0.0), 4) in seen and len(seen) >= 1


# -- speed_obs (beyond the paper) ---------------------------------------------------------------------------

def test_speed_obs_adds_the_mean_velocity_over_one_wave_period():
    from gymnasium.utils.env_checker import check_env
    from locolab import los_guidance
    env = st.SnakeTrackingEnv(trajectory=[(30.0, 2.0)], speed_obs=True)
    check_env(env, skip_render_check=True)
    paper = st.SnakeTrackingEnv(trajectory=[(30.0, 2.0)])
    o, _ = env.reset(seed=0)
    p, _ = paper.reset(seed=0)
    assert o.shape == (st.SPEED_OBS_DIM,) == env.observation_space.shape and tuple(o[23:]) == (0.0, 0.0)
    assert st.SPEED_WINDOW_STEPS == 63                  # 2 pi / omega: one wave period
    com = [env.com_xy()]
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    for k in range(1, 101):
        a = los_guidance.action(p)
        o = env.step(a)[0]
        p = paper.step(a)[0]
        com.append(env.com_xy())
        assert np.array_equal(o[:23], p)                 # the paper's 23 values are untouched
        k0 = max(0, k - st.SPEED_WINDOW_STEPS)
        d = (np.array(com[k]) - np.array(com[k0])) / ((k - k0) * env.dt)
        np.testing.assert_allclose(o[23:], [c * d[0] + s * d[1], -s * d[0] + c * d[1]], atol=1e-6)
    assert 0.05 < o[23] < 0.15 and abs(o[24]) < 0.03      # LOS moves along the piece at about 0.1 m/s


def test_speed_obs_window_is_one_period_of_the_envs_own_wave():
    """With omega = 0.2 (a 2 s period) speed_obs averages over 31 control steps, not our wave's 63: at step 45
    its v_x is the centre of mass's displacement over the last 31 steps."""
    assert st.speed_window_steps(sp.OMEGA_RAD_PER_STEP) == st.SPEED_WINDOW_STEPS == 63
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], speed_obs=True, omega=0.2)
    assert env.speed_window == st.speed_window_steps(0.2) == 31
    env.reset(seed=0)
    com = [env.com_xy()]
    for _ in range(45):
        o = env.step(np.ones(17))[0]
        com.append(env.com_xy())
    v31 = (com[45][0] - com[14][0]) / (31 * env.dt)
    v45 = (com[45][0] - com[0][0]) / (45 * env.dt)
    assert o[23] == pytest.approx(v31, abs=1e-6) and abs(v31 - v45) > 1e-4


def test_speed_obs_state_round_trip_is_exact():
    acts = np.random.default_rng(4).uniform(-1, 1, (90, 17))
    a = st.SnakeTrackingEnv(speed_obs=True)
    a.reset(seed=3)
    for x in acts[:40]:
        a.step(x)
    state = a.get_state()
    ya = [a.step(x)[0] for x in acts[40:]]
    b = st.SnakeTrackingEnv(speed_obs=True)
    b.set_state(state)
    yb = [b.step(x)[0] for x in acts[40:]]
    assert np.array_equal(np.array(ya), np.array(yb)) and np.abs(np.array(ya)[:, 23:]).max() > 0


# -- phase_obs (beyond the paper) ---------------------------------------------------------------------------

def test_phase_obs_adds_the_phase_of_the_next_command():
    """phase_obs: the paper's 23 values untouched, then sin and cos of the phase that the next step's command
    carries: with a zero action, that command is eq. 5 at the phase read from the state (to float32 rounding)."""
    from gymnasium.utils.env_checker import check_env
    env = st.SnakeTrackingEnv(trajectory=[(-22.5, 2.0)], phase_obs=True, omega=0.2)
    check_env(env, skip_render_check=True)
    paper = st.SnakeTrackingEnv(trajectory=[(-22.5, 2.0)], omega=0.2)
    o, p = env.reset(seed=0)[0], paper.reset(seed=0)[0]
    assert o.shape == (st.dims(phase_obs=True)[0],) == env.observation_space.shape and tuple(o[23:]) == (0.0, 1.0)
    acts = np.random.default_rng(2).uniform(-1, 1, (40, 17))
    for k, a in enumerate(acts, start=1):
        o, p = env.step(a)[0], paper.step(a)[0]
        assert np.array_equal(o[:23], p)
        np.testing.assert_allclose(o[23:], [math.sin(0.2 * k), math.cos(0.2 * k)], atol=1e-6)
    phi = math.atan2(float(o[23]), float(o[24]))
    params = env.params.copy()
    env.step(np.zeros(17))
    n = sp.N_JOINTS
    want = params[:n] * np.sin(phi + np.cumsum(params[n:2 * n])) + params[2 * n]
    np.testing.assert_allclose(env.data.ctrl[::-1], want, atol=1e-5)


def test_phase_obs_follows_speed_obs_and_needs_eq5():
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], speed_obs=True, phase_obs=True)
    assert st.dims(8, True, True)[0] == 27 == env.observation_space.shape[0]
    o = env.reset(seed=0)[0]
    for _ in range(20):
        o = env.step(np.ones(17))[0]
    assert np.allclose(o[23:25], env.velocity(), atol=1e-6) and np.allclose(o[25:], env.phase(), atol=1e-6)
    with pytest.raises(UsageError, match="phase_obs"):
        st.SnakeTrackingEnv(phase_obs=True, drive="cpg")


# -- corner_obs (beyond the paper) --------------------------------------------------------------------------

def test_corner_obs_counts_down_to_each_corner_and_names_its_turn():
    """corner_obs on the combined path: the paper's 23 values and the phase untouched, then the turn at the end
    of the reference point's piece (+22.5, -45, +22.5 deg, then 0 on the last piece) and the point's distance to
    that end, capped at CORNER_VIEW_M, falling by V_REF * dt per step until the point turns the corner."""
    from gymnasium.utils.env_checker import check_env
    spec = st.TEST_TRAJECTORIES["combined"]
    env = st.SnakeTrackingEnv(trajectory=spec, phase_obs=True, corner_obs=True, omega=0.2)
    check_env(env, skip_render_check=True)
    phase = st.SnakeTrackingEnv(trajectory=spec, phase_obs=True, omega=0.2)
    o, p = env.reset(seed=0)[0], phase.reset(seed=0)[0]
    assert o.shape == (st.dims(phase_obs=True, corner_obs=True)[0],) == (27,) == env.observation_space.shape
    assert np.array_equal(o[:25], p)
    np.testing.assert_allclose(o[25:], [math.radians(22.5), st.CORNER_VIEW_M], atol=1e-6)
    step = st.V_REF_M_S * env.dt
    seen, prev = [], None
    for _ in range(400):
        o, p = env.step(np.full(17, 0.1))[0], phase.step(np.full(17, 0.1))[0]
        assert np.array_equal(o[:25], p)
        turn, d = float(o[25]), float(o[26])
        if not seen or abs(turn - seen[-1]) > 1e-6:
            seen.append(turn)
        elif prev is not None and prev < st.CORNER_VIEW_M - step:
            assert d == pytest.approx(max(prev - step, 0.0), abs=1e-5)
        assert 0.0 <= d <= st.CORNER_VIEW_M
        prev = d
    np.testing.assert_allclose(seen, np.radians([22.5, -45.0, 22.5, 0.0]), atol=1e-6)
    assert prev == pytest.approx(0.0, abs=1e-6)      # the point stops at the path's end


@pytest.mark.parametrize("n", [4, 12])
def test_other_numbers_of_joints_pass_check_env_with_their_sizes(n):
    from gymnasium.utils.env_checker import check_env
    env = st.SnakeTrackingEnv(n_joints=n)
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (2 * n + 7,) and env.action_space.shape == (2 * n + 1,)
    assert st.dims(n, True) == (2 * n + 9, 2 * n + 1) and st.n_joints_of(2 * n + 1) == n
    obs, _ = env.reset(seed=0)
    low, high, delta, p0 = sp.vectors(n)
    assert np.array_equal(obs[:2 * n + 1], p0.astype(np.float32)) and len(p0) == 2 * n + 1
    assert np.array_equal(delta[:n], sp.DELTA_MAX[:n]) and delta[-1] == sp.DELTA_MAX[-1]


@pytest.mark.parametrize("n", [4, 12])
def test_com_and_heading_of_other_snakes_are_mujocos(n):
    """The tracked point and heading, computed from qpos, agree with MuJoCo's own body frames."""
    # (to 10 um and 1e-5 rad: com_xy reads the yaw of the root off its quaternion, ignoring the tiny tilt)
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], n_joints=n)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        env.step(rng.uniform(-1, 1, env.act_dim))
    mujoco.mj_forward(env.model, env.data)
    ids = [env.model.body(f"seg{i}").id for i in range(n + 1)]
    w = env.model.body_mass[ids]
    assert np.array(env.com_xy()) == pytest.approx((w @ env.data.xipos[ids, :2]) / w.sum(), abs=1e-5)
    yaws = [math.atan2(env.data.xmat[b][3], env.data.xmat[b][0]) for b in ids]
    assert env.heading() == pytest.approx(st.wrap(float(np.mean(np.unwrap(yaws)))), abs=1e-5)
    # the servos follow eq. 5 for all n joints: ctrl[0] is the joint behind the head (i = n)
    assert np.array_equal(env.data.ctrl, sp.joint_angles(env.params, env.k - 1)[::-1])


def test_eight_joints_asked_for_is_the_papers_environment():
    a, b = st.SnakeTrackingEnv(trajectory=[(15.0, 1.0)]), st.SnakeTrackingEnv(trajectory=[(15.0, 1.0)], n_joints=8)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    rng = np.random.default_rng(1)
    for _ in range(40):
        act = rng.uniform(-1, 1, 17)
        assert np.array_equal(oa, ob)
        oa, ra_, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
        assert ra_ == rb


@pytest.mark.parametrize("bad", [1, 17, 8.5])
def test_bad_number_of_joints_is_a_clear_error(bad):
    with pytest.raises(UsageError, match="n_joints"):
        st.SnakeTrackingEnv(n_joints=bad)


def test_train_paths_straight_is_the_papers_draw_and_turns_are_polylines_of_its_angles():
    """sample_path: "straight" draws one piece (angle, then length) from the paper's sets; "turns" 1-3 equal
    pieces, each at a training angle, adding up to a training length; the environment's reset uses them."""
    rng = np.random.default_rng(7)
    a = st.TRAIN_ANGLES_DEG[int(rng.integers(len(st.TRAIN_ANGLES_DEG)))]
    l = st.TRAIN_LENGTHS_M[int(rng.integers(len(st.TRAIN_LENGTHS_M)))]
    assert st.sample_path(np.random.default_rng(7)) == [(a, l)]
    rng = np.random.default_rng(1)
    paths = [st.sample_path(rng, "turns") for _ in range(300)]
    assert {len(p) for p in paths} == set(st.TURN_PIECES)
    for p in paths:
        assert all(ang in st.TRAIN_ANGLES_DEG for ang, _ in p) and len({ln for _, ln in p}) == 1
        assert min(abs(sum(ln for _, ln in p) - L) for L in st.TRAIN_LENGTHS_M) < 1e-12
    assert any(len({ang for ang, _ in p}) > 1 for p in paths)      # some turn
    for kind in st.TRAIN_PATHS:
        env = st.SnakeTrackingEnv(train_paths=kind)
        env.reset(seed=3)
        assert env.path.pieces == st.sample_path(np.random.default_rng(env.np_random_seed), kind)
    with pytest.raises(UsageError, match="train_paths"):
        st.SnakeTrackingEnv(train_paths="curvy")
    with pytest.raises(UsageError, match="kind"):
        st.sample_path(rng, "curvy")


def test_trail_moves_the_point_the_controller_sees_and_keeps_the_end_and_errors_of_the_reference():
    """trail_m = 0.03: the same actions give the same physics and info; the state's e_x is 3 cm less and its e_d
    recomputed (trail_obs), the reward is eq. 6's of that point, and a pass of the reference itself still ends an
    episode under eq. 6's rule."""
    a, b = (st.SnakeTrackingEnv(trajectory=[(0.0, 1.0)], trail_m=t) for t in (0.03, 0.0))
    oa, _ = a.reset(seed=0)
    ob, _ = b.reset(seed=0)
    assert oa[18] == pytest.approx(ob[18] - 0.03, abs=1e-6) and oa[17] == pytest.approx(math.hypot(oa[18], oa[19]))
    assert np.array_equal(oa, st.trail_obs(ob, 0.03, 17)) and st.trail_obs(ob, 0.0, 17) is ob
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.uniform(-1, 1, 17)
        oa, ra, ta, _, ia = a.step(x)
        ob, rb, tb, _, ib = b.step(x)
        assert ia == ib and ta == tb and np.array_equal(a.data.qpos, b.data.qpos)
        assert np.array_equal(oa, st.trail_obs(ob, 0.03, 17)) and oa[17] < ob[17]     # the robot lags: nearer the aim
        assert ra == pytest.approx(st.tracking_reward(math.hypot(ib["e_x_m"] - 0.03, ib["e_y_m"]), ib["e_theta_rad"]))
        assert ra > rb
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], trail_m=0.03)
    env.reset(seed=0)
    env.data.qpos[0] += 0.07                 # past the reference and to its left: passed, though short of the aim
    env.data.qpos[1] += 0.02
    obs, r, term, _, info = env.step(np.zeros(17))
    assert info["e_x_m"] < 0.0 and info["e_y_m"] < 0.0 and obs[18] < -0.03 and (term, r) == (True, -100.0)


@pytest.mark.parametrize("bad", [-0.01, 0.5, float("nan"), "far", None, True])
def test_bad_trail_is_a_clear_error(bad):
    with pytest.raises(UsageError, match="trail_m"):
        st.SnakeTrackingEnv(trail_m=bad)


def test_start_along_the_path_turns_the_robot_at_rest_about_its_centre_of_mass():
    """start="path": the same body, turned to the first piece's heading about its centre of mass; the path starts
    where it did, so e_x is the lead and e_y zero either way; a first piece along +x changes nothing."""
    x, p = (st.SnakeTrackingEnv(trajectory=[(22.5, 2.0)], start=s) for s in ("x", "path"))
    ox, _ = x.reset(seed=0)
    op, _ = p.reset(seed=0)
    assert p.com_xy() == pytest.approx(x.com_xy(), abs=1e-12)
    assert ox[21] == pytest.approx(0.0, abs=1e-12) and op[21] == pytest.approx(math.radians(22.5), abs=1e-12)
    assert op[18] == pytest.approx(st.LEAD_M) and ox[18] == pytest.approx(st.LEAD_M)
    assert op[19] == pytest.approx(0.0, abs=1e-12) and ox[19] == pytest.approx(0.0, abs=1e-12)
    assert abs(op[20]) < 1e-9 < abs(ox[20])                 # already on the line of sight, or turned off it
    assert np.array_equal(op[:17], ox[:17]) and np.array_equal(p.data.qpos[7:], x.data.qpos[7:])
    zero = [st.SnakeTrackingEnv(trajectory=[(0.0, 2.0), (22.5, 1.0)], start=s) for s in ("x", "path")]
    for e in zero:
        e.reset(seed=0)
    assert np.array_equal(zero[0].data.qpos, zero[1].data.qpos)


def test_start_along_the_path_makes_a_turned_path_the_straight_one_turned_for_los():
    """LOS guidance reads no absolute heading: started along it, +22.5 deg is the 0 deg trajectory turned, to
    rounding — so the turned start is a rigid rotation of the whole run."""
    from locolab import rl_analysis
    los = rl_analysis.controller("los")
    a = rl_analysis.rollout(los, [(22.5, 2.0)], max_steps=120, start="path")
    b = rl_analysis.rollout(los, [(0.0, 2.0)], max_steps=120)
    assert len(a) == len(b) == 121
    for c in ("e_x_m", "e_y_m", "e_theta_rad"):
        assert np.abs(a[c].to_numpy() - b[c].to_numpy()).max() < 1e-9
    assert np.abs(a["theta_rad"].to_numpy() - b["theta_rad"].to_numpy() - math.radians(22.5)).max() < 1e-9
    c = rl_analysis.rollout(los, [(22.5, 2.0)], max_steps=120)
    assert np.abs(c["e_y_m"].to_numpy() - b["e_y_m"].to_numpy()).max() > 0.01     # facing +x it must turn first


@pytest.mark.parametrize("bad", ["y", "", None, 0])
def test_bad_start_is_a_clear_error(bad):
    with pytest.raises(UsageError, match="start"):
        st.SnakeTrackingEnv(start=bad)


def test_start_turn_draws_the_start_heading_from_its_range_about_the_centre_of_mass():
    """start_turn_deg = 45: each reset turns the robot at rest by one draw of U(-45, 45) deg about its centre of
    mass (the heading theta at reset is the draw); 0 is the default environment to the bit."""
    plain, zero = st.SnakeTrackingEnv(), st.SnakeTrackingEnv(start_turn_deg=0.0)
    assert np.array_equal(plain.reset(seed=5)[0], zero.reset(seed=5)[0])
    turned = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], start_turn_deg=45.0)
    headings = []
    for seed in range(40):
        o, _ = turned.reset(seed=seed)
        plain.reset(seed=seed, options={"trajectory": [(0.0, 2.0)]})
        assert turned.com_xy() == pytest.approx(plain.com_xy(), abs=1e-12)
        rng = np.random.default_rng(seed)     # the draw: gymnasium seeds np_random as default_rng(seed)
        assert o[21] == pytest.approx(math.radians(rng.uniform(-45.0, 45.0)), abs=1e-9)
        headings.append(math.degrees(o[21]))
    assert max(headings) > 30.0 and min(headings) < -30.0 and max(map(abs, headings)) <= 45.0


@pytest.mark.parametrize("bad", [-1.0, 91.0, float("nan"), "wide", True])
def test_bad_start_turn_is_a_clear_error(bad):
    with pytest.raises(UsageError, match="start_turn_deg"):
        st.SnakeTrackingEnv(start_turn_deg=bad)
