"""The snake model: published figures in the MJCF, committed files in sync with the generator,
zero current limit makes the joints backdrivable while the encoders read."""
import locolab  # noqa: F401
from pathlib import Path

import mujoco
import numpy as np
import pytest

from locolab import paths, replay, snake_robot as sr, snake_worlds as sw


def test_committed_mjcf_matches_generator(tmp_path):
    written = sr.write_all(tmp_path)
    for p in written:
        assert (paths.MJCF / p.name).read_text() == p.read_text(), f"{p.name}: run python -m locolab.snake_robot"


def test_dimensions_and_limits_from_the_model():
    m = sw.load_model("beam")
    ids = sw.Ids(m)
    assert m.nu == 16 and len(ids.qadr) == 16
    radii = m.geom_size[ids.geoms, 0]
    assert np.allclose(radii, 0.0255)
    mass = m.body_subtreemass[ids.bodies[0]]
    assert abs(mass - 16 * sr.MODULE_MASS_KG) < 1e-6
    assert np.allclose(m.jnt_range[1:17], [[-np.pi / 2, np.pi / 2]] * 16)
    assert np.allclose(m.actuator_forcerange, [[-2.9, 2.9]] * 16)
    # pitch joints (even) about body y, yaw joints (odd) about body z
    assert np.allclose(m.jnt_axis[1:17:2], [0, 1, 0]) and np.allclose(m.jnt_axis[2:17:2], [0, 0, 1])
    # every module has an accelerometer and a gyro
    types = [m.sensor_type[i] for i in range(m.nsensor)]
    assert types.count(mujoco.mjtSensor.mjSENS_ACCELEROMETER) == 16
    assert types.count(mujoco.mjtSensor.mjSENS_GYRO) == 16
    xml = (paths.MJCF / "snake_beam.xml").read_text()
    for word in ("diameter", "module length", "module mass", "joint range", "torque limit", "speed limit"):
        assert word in xml


def test_servo_holds_and_zero_current_backdrives():
    s = replay.Slave("beam")
    cmd = np.zeros(16)
    cmd[4] = 0.8                         # raise the front
    for _ in range(40):
        s.step_tick(cmd, log=False)
    assert abs(s.encoders()[4] - 0.8) < 0.1
    z_up = s.data.xpos[s.ids.bodies[0], 2]
    assert z_up > 0.15
    s.set_current_limit(0.0)            # zero current: the raised front falls, the encoder still reads it
    for _ in range(40):
        s.step_tick(cmd, log=False)
    assert s.data.xpos[s.ids.bodies[0], 2] < z_up - 0.08
    assert abs(s.encoders()[4] - s.data.qpos[s.ids.qadr[4]]) < 1e-3


def _rest_on_ledge(model, height_m):
    """Drop the snake onto the ledge's top (clear of its edge) and let it settle for 2 s."""
    import mujoco
    d = mujoco.MjData(model)
    ids = sw.Ids(model)
    d.qpos[0:3] = [0.3, -0.5, height_m + 0.04]
    d.qpos[3:7] = [np.cos(-np.pi / 4), 0, 0, np.sin(-np.pi / 4)]
    for _ in range(400):
        mujoco.mj_step(model, d)
    return min(d.geom_xpos[g][2] for g in ids.geoms), sw.contacts(model, d, ids)


@pytest.mark.parametrize("height_in", [3.0, 6.0, 9.0])
def test_ledge_model_of_another_height_carries_the_snake_on_its_top(height_in):
    """The recompiled world's top stops the snake at the new height; a box resized in place would not
    (its compiled bounding volumes miss the raised top, and the snake sinks in with no contact)."""
    h = height_in * sw.INCH_M
    z, (floor, ledge) = _rest_on_ledge(sw.ledge_model(h), h)
    assert ledge and not floor
    assert abs(z - (h + sr.RADIUS_M)) < 2e-3


def test_ledge_model_at_the_stock_height_is_the_committed_world():
    assert sw.world_xml("ledge", sw.LEDGE_HEIGHT_M) == Path(sw._xml_path("snake_ledge")).read_text()


@pytest.mark.parametrize("bad", [0.0, -0.1, float("nan"), 0.6])
def test_ledge_model_refuses_heights_out_of_range(bad):
    with pytest.raises(ValueError, match="ledge height"):
        sw.ledge_model(bad)


def _rest_over_gap(model, x_m):
    """Set the straight snake down 1 cm above the platforms at x = x_m (m), along the trench, and let it
    settle for 2 s; returns the lowest module centre (m)."""
    d = mujoco.MjData(model)
    d.qpos[0:3] = [x_m, -0.5, sr.RADIUS_M + 0.01]
    d.qpos[3:7] = [np.cos(-np.pi / 4), 0, 0, np.sin(-np.pi / 4)]
    for _ in range(400):
        mujoco.mj_step(model, d)
    return float(d.xpos[sw.Ids(model).bodies, 2].min())


@pytest.mark.parametrize("width_m,falls", [(0.04, False), (0.10, True)])
def test_a_straight_snake_bridges_a_narrow_gap_and_falls_into_a_wide_one(width_m, falls):
    """The body is 5.1 cm across: along the trench it rests on both edges of a 4 cm gap, sinking a little
    between them, and drops to the bottom of a 10 cm one."""
    z = _rest_over_gap(sw.gap_model(width_m), width_m / 2)
    if falls:
        assert z == pytest.approx(-sw.GAP_DEPTH_M + sr.RADIUS_M, abs=2e-3)
    else:
        assert 0.0 < z < sr.RADIUS_M


def test_a_snake_on_a_gap_world_platform_rests_at_floor_height():
    z = _rest_over_gap(sw.gap_model(0.1), -0.2)
    assert z == pytest.approx(sr.RADIUS_M, abs=2e-3)


def test_far_face_is_the_beams_or_the_gaps_far_edge():
    assert sw.far_face_x(sw.load_model("beam")) == sw.beam_far_face_x()
    assert sw.far_face_x(sw.gap_model(0.12)) == pytest.approx(0.12, abs=1e-12)
    assert sw.gap_width_m(sw.load_model("ledge")) is None


@pytest.mark.parametrize("bad", [0.0, -0.05, float("nan"), 0.6])
def test_gap_model_refuses_widths_out_of_range(bad):
    with pytest.raises(ValueError, match="gap width"):
        sw.gap_model(bad)
