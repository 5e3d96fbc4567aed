"""Inclined ground (SnakeTrackingEnv.set_slope) and experiment rl-slopes."""
import math

import mujoco
import numpy as np
import pytest

from locolab import exp_rl_slopes as rs, rl_analysis, snake_tracking as st
from locolab.errors import UsageError
from _close import check_regenerated_rollouts, need, quick_regenerate


def _slide(rise_x: float, rise_y: float, bent: bool = False, seconds: float = 0.5) -> np.ndarray:
    """Displacement (m, x y) of the powered snake left at rest on a ground of that slope: straight along x,
    or bent in the reset's serpenoid shape."""
    from locolab import serpenoid as sp
    env = st.SnakeTrackingEnv()
    env.reset(seed=0)
    env.set_slope(rise_x, rise_y)
    mujoco.mj_resetData(env.model, env.data)      # straight, at rest
    q = sp.joint_angles(sp.PARAMS0, 0)[::-1] if bent else np.zeros(8)
    env.data.qpos[7:15] = q
    env.data.ctrl[:] = q
    mujoco.mj_forward(env.model, env.data)
    x0 = env.data.qpos[:2].copy()
    mujoco.mj_step(env.model, env.data, int(round(seconds / env.model.opt.timestep)))
    return env.data.qpos[:2] - x0


def test_a_slope_along_the_body_slides_it_at_coulombs_rate_and_one_across_does_not():
    mu_along, mu_across = st.SnakeTrackingEnv().model.pair_friction[0, :2]
    a = math.radians(20.0)
    assert mu_along < math.tan(a) < mu_across          # slides along the body, holds across it
    d = _slide(20.0, 0.0)
    expected = 0.5 * 9.81 * (math.sin(a) - mu_along * math.cos(a)) * 0.5 ** 2
    assert -d[0] == pytest.approx(expected, rel=0.1) and abs(d[1]) < 0.01 * expected
    # across a bent body the scales hold it (a straight one rolls down like a log: 2/3 g sin a, no sliding)
    assert np.abs(_slide(0.0, 20.0, bent=True)).max() < 0.001 * expected
    rolled = _slide(0.0, 20.0)
    assert -rolled[1] == pytest.approx(0.5 * 2 / 3 * 9.81 * math.sin(a) * 0.5 ** 2, rel=0.1)
    assert np.abs(_slide(0.0, 0.0)).max() < 1e-3        # and the flat ground holds it still


def _first_tangents(floor: str, asset: str, yaw_deg: float) -> np.ndarray:
    xml = f"""<mujoco>{asset}<worldbody>{floor}
      <body pos="0.3 0.2 0.08" euler="0 0 {yaw_deg}"><freejoint/>
        <geom name="cap" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.03"/></body></worldbody>
      <contact><pair geom1="cap" geom2="floor" condim="3" friction="0.1 1.0 0.005 0.0001 0.0001"/></contact></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, 400)
    assert d.ncon >= 1
    return np.array([d.contact[i].frame[3:6] for i in range(d.ncon)])


def test_only_the_plane_keeps_the_friction_frame_on_the_capsule_axis():
    """Why the uneven ground is an incline: on a heightfield the contact's first tangent, which carries the
    sliding coefficient along the body, stays put while the capsule turns."""
    plane = '<geom name="floor" type="plane" size="5 5 0.1"/>'
    hfield = ('<geom name="floor" type="hfield" hfield="h"/>', '<asset><hfield name="h" nrow="20" ncol="20" size="2 2 0.05 0.1"/></asset>')
    for yaw in (0.0, 30.0, 60.0):
        axis = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw)), 0.0])
        assert np.allclose(np.abs(_first_tangents(plane, "", yaw) @ axis), 1.0, atol=1e-6)
    on_hfield = [_first_tangents(*hfield, yaw)[0] for yaw in (0.0, 30.0, 60.0)]
    assert np.allclose(on_hfield[0], on_hfield[1], atol=1e-4) and np.allclose(on_hfield[0], on_hfield[2], atol=1e-4)


def test_flat_slope_is_the_mjcf_gravity_and_the_state_carries_the_slope():
    env = st.SnakeTrackingEnv()
    g0 = env.model.opt.gravity.copy()
    env.set_slope(5.0, -3.0)
    assert np.linalg.norm(env.model.opt.gravity) == pytest.approx(np.linalg.norm(g0))
    assert env.model.opt.gravity[0] < 0 and env.model.opt.gravity[1] > 0    # downhill toward -x and +y
    state = env.get_state()
    other = st.SnakeTrackingEnv()
    other.set_state(state)
    assert np.array_equal(other.model.opt.gravity, env.model.opt.gravity) and other.slope_deg == (5.0, -3.0)
    env.set_slope(0.0, 0.0)
    assert np.array_equal(env.model.opt.gravity, g0) and "slope" not in env.get_state()


@pytest.mark.parametrize("bad", [31.0, -45.0, float("nan"), "steep", None])
def test_bad_slope_is_a_clear_error(bad):
    with pytest.raises(UsageError, match="ground slope rise_x_deg"):
        st.SnakeTrackingEnv().set_slope(bad, 0.0)


def test_uphill_slows_the_open_loop_snake_and_downhill_speeds_it():
    spec = st.TEST_TRAJECTORIES["0"]
    speed = {}
    for rise in (-10.0, 0.0, 10.0):
        df = rl_analysis.rollout(rl_analysis.zero_controller(), spec, max_steps=120, end_on_pass=False,
                                 slope=(rise, 0.0))
        speed[rise] = (df["x_m"].iloc[-1] - df["x_m"].iloc[0]) / df["t_s"].iloc[-1]
    assert speed[10.0] < speed[0.0] < speed[-10.0]


def test_task_list():
    full = rs.tasks(False)
    evals = [t for t in full if "algo" not in t]
    assert [t["controller"] for t in evals] == list(rs.CONTROLLERS)
    assert all(len(t["grounds"]) == len(rs.RISE_X_DEG) * len(rs.RISE_Y_DEG) == 21 for t in evals)
    assert [0.0, 0.0] in evals[0]["grounds"]
    train = [t for t in full if "algo" in t]
    assert [t["id"] for t in train] == list(rs.TRAINED) and all(t["steps"] == 1_000_000 for t in train)
    assert all(t["hp"]["env_kwargs"]["slope_range"] == list(rs.TRAIN_SLOPE_DEG) for t in train)


def test_regenerated_task_matches_committed(tmp_path):
    check_regenerated_rollouts(tmp_path, rs.NAME, "los", rs.DATA, rs.COLUMNS)


def test_flat_ground_rows_are_the_error_tables():
    need(rs.DATA / "los.parquet")
    df = rs.load()
    flat = df[(df.rise_x_deg == 0) & (df.rise_y_deg == 0) & df.controller.isin(rs.CONTROLLERS)]   # experiment rl's
    assert len(flat) == 4 * len(rs.CONTROLLERS)
    for r in flat.itertuples():
        ex, ey = rl_analysis.max_errors(rl_analysis.load_eval(r.controller, r.trajectory))
        assert r.max_err_x_m == pytest.approx(ex, abs=1e-6) and r.max_err_y_m == pytest.approx(ey, abs=1e-6)
    t = rs.slopes_table()
    assert len(t) == len(set(df.controller)) * 21 and (t["trajectories"] == 4).all()
    s = rs.summary()
    assert (s["reached_end"] == [int((df[df.controller == c]["cause"] == "end").sum()) for c in s["controller"]]).all()


def test_training_slopes_are_drawn_anew_each_episode_within_the_range():
    env = st.SnakeTrackingEnv(slope_range=rs.TRAIN_SLOPE_DEG)
    env.reset(seed=5)
    seen = []
    for _ in range(4):
        x, y = env.slope_deg
        assert abs(x) <= rs.TRAIN_SLOPE_DEG[0] and abs(y) <= rs.TRAIN_SLOPE_DEG[1]
        g = env.model.opt.gravity
        assert g[0] == pytest.approx(-9.81 * math.sin(math.radians(x)))    # the drawn slope is the one simulated
        seen.append(env.slope_deg)
        env.reset()
    assert len(set(seen)) == 4
    again = st.SnakeTrackingEnv(slope_range=rs.TRAIN_SLOPE_DEG)
    again.reset(seed=5)
    assert again.slope_deg == seen[0]                                     # seeded by the environment's np_random
    plain = st.SnakeTrackingEnv()
    plain.reset(seed=5)
    assert plain.slope_deg == (0.0, 0.0)                                  # no range: the flat ground, no draw


def test_training_slope_state_round_trip_is_exact():
    acts = np.random.default_rng(3).uniform(-1, 1, (60, 17))
    a = st.SnakeTrackingEnv(slope_range=rs.TRAIN_SLOPE_DEG)
    a.reset(seed=8)
    for x in acts[:25]:
        a.step(x)
    state = a.get_state()
    ya = [a.step(x)[0] for x in acts[25:]]
    b = st.SnakeTrackingEnv(slope_range=rs.TRAIN_SLOPE_DEG)
    b.reset(seed=77)                                                     # another slope, until set_state
    b.set_state(state)
    assert b.slope_deg == a.slope_deg
    yb = [b.step(x)[0] for x in acts[25:]]
    assert np.array_equal(np.array(ya), np.array(yb))


@pytest.mark.parametrize("bad", [(5.0,), (-1.0, 5.0), (5.0, 40.0), ("x", 1.0), None])
def test_bad_slope_range_is_a_clear_error(bad):
    if bad is None:
        st.SnakeTrackingEnv(slope_range=None)
        return
    with pytest.raises(UsageError, match="slope_range"):
        st.SnakeTrackingEnv(slope_range=bad)



@pytest.mark.parametrize("task", list(rs.TRAINED))
def test_trained_slice_matches_committed_run(tmp_path, task):
    """The first 4096 steps of a committed run on random inclines, regenerated: the same logged values."""
    from _close import check_trained_slice
    check_trained_slice(tmp_path, task, rs.train_hp(), rs.DATA, seed=int(task.split("-s")[1]))


def test_quick_run_through_the_runner(tmp_path):
    _, out = quick_regenerate(tmp_path, rs.NAME)
    rows = rs.load(out.data.parent.parent)                  # <root>/data/rl-slopes
    assert set(rows.controller) == {"los", "ppos-s0"} and len(rows) == 2
    assert (rows.rise_x_deg == 10.0).all() and (rows.cause != "end").all()   # nobody climbs 10 deg
    assert (out.models / "ppos-s0.zip").exists()
