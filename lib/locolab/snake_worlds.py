"""Obstacle worlds for the slave snake: flat floor plus a 4x4 beam or a 6 inch ledge (paper Fig. 2).

Both obstacles lie across the +x direction; the snake starts on the floor along the x axis, head
toward the obstacle, its head tip START_GAP_M short of the near face (one common start pose per
obstacle, as in the paper). Success is defined on the physics state here too:
- beam: every module (its whole capsule) beyond the beam's far face;
- ledge: the snake touches the ledge and not the floor (over the last second of the trial).
A third world, a gap (`gap_model`, beyond the paper), is judged as the beam is, at the gap's far edge.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import paths
from .snake_robot import N_MODULES, RADIUS_M, actuators_sensors, header, snake_body

OBSTACLES = ("beam", "ledge")
INCH_M = 0.0254
BEAM_SIDE_M = 3.5 * INCH_M          # a US 4x4 is 3.5 x 3.5 in (paper footnote 1)
BEAM_LENGTH_M = 20.0                 # the snake cannot go round it: a roll covers at most ~3.5 m in 180 s
# (a first 3 m beam let the rolling and pinching snakes travel along it and go round its end)
LEDGE_HEIGHT_M = 6.0 * INCH_M        # 15.24 cm (paper Sec. II)
LEDGE_DEPTH_M = 1.6                  # the whole 1.07 m snake fits on it
LEDGE_WIDTH_M = 2.0
START_GAP_M = 0.03
NEAR_FACE_X_M = 0.0


def obstacle_geom(obstacle: str, ledge_height_m: float = LEDGE_HEIGHT_M) -> str:
    if obstacle == "beam":
        h = BEAM_SIDE_M / 2
        return (f'<geom name="obstacle" type="box" material="wood" pos="{h:.5f} 0 {h:.5f}" '
                f'size="{h:.5f} {BEAM_LENGTH_M / 2} {h:.5f}" friction="0.6 0.005 0.0001"/>')
    if obstacle == "ledge":
        h = ledge_height_m / 2
        return (f'<geom name="obstacle" type="box" material="wood" pos="{LEDGE_DEPTH_M / 2} 0 {h:.5f}" '
                f'size="{LEDGE_DEPTH_M / 2} {LEDGE_WIDTH_M / 2} {h:.5f}" friction="0.6 0.005 0.0001"/>')
    raise ValueError(f"unknown obstacle {obstacle!r} (known: {', '.join(OBSTACLES)})")


START_YAW_RAD = -np.pi / 2            # the snake lies parallel to the obstacle's near face, head at -y


def start_head_pos(obstacle: str):
    """Head position of the common start pose: the snake lies along y, parallel to the near face,
    START_GAP_M from it, centred on the obstacle."""
    half = (N_MODULES * 0.064) / 2
    return (NEAR_FACE_X_M - START_GAP_M - RADIUS_M, -half, RADIUS_M + 0.001)


def world_xml(obstacle: str, ledge_height_m: float = LEDGE_HEIGHT_M) -> str:
    return (header(f"snake_{obstacle}") + "\n<worldbody>\n"
            '<light pos="0 -1 3" dir="0 0.3 -1" directional="true"/>\n'
            '<geom name="floor" type="plane" size="4 4 0.1" material="grid" friction="0.6 0.005 0.0001"/>\n'
            + obstacle_geom(obstacle, ledge_height_m) + "\n"
            '<camera name="side" pos="-0.35 -1.9 0.55" xyaxes="1 0 0 0 0.26 0.97"/>\n'
            '<camera name="oblique" pos="-1.5 -1.4 1.1" xyaxes="0.7 -0.71 0 0.35 0.35 0.87"/>\n'
            '<camera name="top" pos="-0.3 0 2.4" xyaxes="1 0 0 0 1 0"/>\n'
            + snake_body("", pos=start_head_pos(obstacle), yaw_rad=START_YAW_RAD) + "\n</worldbody>\n"
            + actuators_sensors("") + "\n</mujoco>\n")


@lru_cache(maxsize=None)
def _xml_path(name: str) -> str:
    p = paths.MJCF / f"{name}.xml"
    if not p.exists():
        from .snake_robot import write_all
        write_all()
    return str(p)


def load_model(obstacle: str):
    """The MjModel of the obstacle world ('beam' or 'ledge'), or of the master ('master')."""
    import mujoco
    if obstacle not in OBSTACLES + ("master",):
        raise ValueError(f"unknown world {obstacle!r} (known: beam, ledge, master)")
    return mujoco.MjModel.from_xml_path(_xml_path(f"snake_{obstacle}"))


class Ids:
    """Cached ids of the snake's bodies, geoms, joints, sensors in a model."""

    def __init__(self, model):
        import mujoco
        self.bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"link_{i:02d}") for i in range(N_MODULES + 1)]
        self.geoms = np.array([model.body_geomadr[b] for b in self.bodies])
        self.sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"imu_{k:02d}") for k in range(N_MODULES)]
        self.qadr = np.array([model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"joint_{k:02d}")]
                              for k in range(N_MODULES)])
        self.vadr = np.array([model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"joint_{k:02d}")]
                              for k in range(N_MODULES)])
        self.floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.obstacle = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle")
        acc = [model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"acc_{k:02d}")] for k in range(N_MODULES)]
        gyr = [model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"gyro_{k:02d}")] for k in range(N_MODULES)]
        self.acc = np.array([[a, a + 1, a + 2] for a in acc]).ravel()
        self.gyro = np.array([[a, a + 1, a + 2] for a in gyr]).ravel()
        self.snake_geoms = set(int(g) for g in self.geoms)


def snake_extent_x(model, data, ids: Ids) -> tuple[float, float]:
    """(min, max) x over the snake's capsule surfaces, m."""
    xs = []
    for g in ids.geoms:
        c = data.geom_xpos[g]
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        half = model.geom_size[g][1]
        for s in (-1, 1):
            xs.append(c[0] + s * half * axis[0])
    xs = np.array(xs)
    return float(xs.min() - RADIUS_M), float(xs.max() + RADIUS_M)


def obstacle_gap_m(model, data, distmax_m: float = 0.5) -> float:
    """Distance (m) from the snake's nearest surface to the obstacle, from MuJoCo's geometry
    (mj_geomDistance; distmax_m when farther)."""
    import mujoco
    ob = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle")
    mods = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    return min(mujoco.mj_geomDistance(model, data, g, ob, distmax_m, None) for g in mods)


def contacts(model, data, ids: Ids) -> tuple[bool, bool]:
    """(snake touches floor, snake touches obstacle) in the current state."""
    floor = obst = False
    for i in range(data.ncon):
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if g1 in ids.snake_geoms or g2 in ids.snake_geoms:
            other = g2 if g1 in ids.snake_geoms else g1
            if other == ids.floor:
                floor = True
            elif other == ids.obstacle:
                obst = True
    return floor, obst


MAX_LEDGE_HEIGHT_M = 0.5


def ledge_model(height_m: float):
    """The ledge world compiled with a platform height_m (m) high (the stock one: LEDGE_HEIGHT_M).
    Compiled afresh, not resized in place: MuJoCo's collision broad phase keeps the bounding volumes
    compiled from the old size, and a raised top would miss its contacts."""
    import mujoco
    if not (np.isfinite(height_m) and 0.0 < height_m <= MAX_LEDGE_HEIGHT_M):
        raise ValueError(f"ledge height {height_m!r} m: must lie in (0, {MAX_LEDGE_HEIGHT_M}] m")
    return mujoco.MjModel.from_xml_string(world_xml("ledge", ledge_height_m=height_m))


def beam_far_face_x() -> float:
    return NEAR_FACE_X_M + BEAM_SIDE_M


# A gap (beyond the paper, whose future work names gaps among the USAR obstacles to come): a trench
# across +x, from the near face (x = 0) to x = width, between two platforms whose tops are at z = 0.
# The snake starts where it starts before the beam; a run succeeds as on the beam, once every module is
# beyond the far edge (x = width), and none is down in the trench or off the world (`fallen_in`). The
# trench is GAP_DEPTH_M deep: a module that falls in stays in.
GAP_DEPTH_M = 0.3
MAX_GAP_M = 0.5
# The platforms' extent, m: farther than the fastest motion found (a tuned tail to head that travels
# sideways at ~0.09 m/s went 11 m along the trench in 116 s, and 10 m along +x in 127 s), so that a
# snake can reach the far platform only by crossing the trench, never round its end
PLATFORM_DEPTH_M = 24.0   # each platform, along x
GAP_LENGTH_M = 60.0       # the trench and both platforms, along y


def gap_xml(width_m: float) -> str:
    """The gap world: the snake on the near platform, a trench width_m (m) wide, the far platform
    (geom 'obstacle'), the trench's bottom (geom 'trench'); the width is in the model's custom
    numeric 'gap_width_m'."""
    d, half_len = GAP_DEPTH_M, GAP_LENGTH_M / 2
    fr = 'friction="0.6 0.005 0.0001"'
    return (header("snake_gap") + "\n<worldbody>\n"
            '<light pos="0 -1 3" dir="0 0.3 -1" directional="true"/>\n'
            f'<geom name="trench" type="plane" pos="{width_m / 2} 0 {-d}" size="{width_m / 2} {half_len} 0.1" '
            f'rgba="0.3 0.3 0.33 1" {fr}/>\n'
            f'<geom name="floor" type="box" material="grid" pos="{NEAR_FACE_X_M - PLATFORM_DEPTH_M / 2} 0 {-d / 2}" '
            f'size="{PLATFORM_DEPTH_M / 2} {half_len} {d / 2}" {fr}/>\n'
            f'<geom name="obstacle" type="box" material="wood" pos="{NEAR_FACE_X_M + width_m + PLATFORM_DEPTH_M / 2} 0 {-d / 2}" '
            f'size="{PLATFORM_DEPTH_M / 2} {half_len} {d / 2}" {fr}/>\n'
            '<camera name="side" pos="-0.35 -1.9 0.55" xyaxes="1 0 0 0 0.26 0.97"/>\n'
            '<camera name="oblique" pos="-1.5 -1.4 1.1" xyaxes="0.7 -0.71 0 0.35 0.35 0.87"/>\n'
            '<camera name="top" pos="-0.3 0 2.4" xyaxes="1 0 0 0 1 0"/>\n'
            + snake_body("", pos=start_head_pos("beam"), yaw_rad=START_YAW_RAD) + "\n</worldbody>\n"
            f'<custom><numeric name="gap_width_m" data="{width_m!r}"/></custom>\n'
            + actuators_sensors("") + "\n</mujoco>\n")


def gap_model(width_m: float):
    """The gap world (`gap_xml`) compiled for a trench width_m (m) wide, 0 < width_m <= MAX_GAP_M."""
    import mujoco
    if not (np.isfinite(width_m) and 0.0 < width_m <= MAX_GAP_M):
        raise ValueError(f"gap width {width_m!r} m: must lie in (0, {MAX_GAP_M}] m")
    return mujoco.MjModel.from_xml_string(gap_xml(width_m))


def gap_width_m(model) -> float | None:
    """The trench width (m) of a gap world, None for any other world."""
    import mujoco
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "gap_width_m")
    return None if i < 0 else float(model.numeric_data[model.numeric_adr[i]])


def fallen_in(model, data, ids: Ids) -> bool:
    """Whether, in a gap world, some module's centre is below the platforms' top by more than a body
    radius: down in the trench (or off the world's edge). False in any other world."""
    return gap_width_m(model) is not None and bool(data.xpos[ids.bodies, 2].min() < -RADIUS_M)


def far_face_x(model) -> float:
    """x (m) that every module must pass for a beam-style success: the beam's far face, or a gap
    world's far edge."""
    w = gap_width_m(model)
    return beam_far_face_x() if w is None else NEAR_FACE_X_M + w
