"""The RL tracking paper's planar snake with another number of joints (beyond the paper: its closing
section asks how the method does "on robots with different numbers of joints").

A modular snake: every module the committed model's (models/mjcf/planar_snake.xml, 8 joints) last one
(0.1 m capsule, 0.1 kg, the same yaw joint, servo and ground pair) behind the same 0.5 kg head, so a
robot of n joints is n + 1 segments, (n + 1) x 0.1 m long. Fewer joints: the committed model with its
tail modules removed; more: with copies of its last module appended. 8 joints is the committed file itself.
"""
from __future__ import annotations

import locolab  # noqa: F401  (selects the GL backend before mujoco)
import mujoco
import numpy as np

from . import paths
from .errors import UsageError

XML = paths.MJCF / "planar_snake.xml"
N_JOINTS = 8                     # the committed model's
N_JOINTS_RANGE = (2, 16)         # supported numbers of joints


def check_n_joints(n) -> int:
    """n as an int within N_JOINTS_RANGE, else a UsageError naming the field."""
    lo, hi = N_JOINTS_RANGE
    if isinstance(n, bool) or not isinstance(n, int) or not lo <= n <= hi:
        raise UsageError(f"n_joints={n!r}: expected an integer number of joints in [{lo}, {hi}]")
    return n


def spec(n_joints: int = N_JOINTS) -> mujoco.MjSpec:
    """The planar snake with `n_joints` yaw joints, as an MjSpec built from the committed model."""
    n = check_n_joints(n_joints)
    s = mujoco.MjSpec.from_file(str(XML))
    if n < N_JOINTS:
        for a in list(s.actuators):
            if int(a.name[1:]) > n:
                s.delete(a)
        for p in list(s.pairs):
            if int(p.geomname1[3:]) > n:
                s.delete(p)
        s.delete(s.body(f"seg{n + 1}"))
        return s
    last = s.body(f"seg{N_JOINTS}")
    joint, geom = s.joint(f"j{N_JOINTS}"), s.geom(f"seg{N_JOINTS}")
    pair = [p for p in s.pairs if p.geomname1 == f"seg{N_JOINTS}"][0]
    act = s.actuator(f"a{N_JOINTS}")
    for i in range(N_JOINTS + 1, n + 1):
        b = last.add_body(name=f"seg{i}", pos=list(last.pos))
        b.add_joint(name=f"j{i}", type=joint.type, pos=list(joint.pos), axis=list(joint.axis),
                    range=list(joint.range), damping=list(joint.damping), armature=joint.armature)
        b.add_geom(name=f"seg{i}", type=geom.type, size=list(geom.size), fromto=list(geom.fromto),
                   mass=geom.mass, rgba=list(geom.rgba), contype=geom.contype, conaffinity=geom.conaffinity)
        s.add_pair(name=f"pair{i}", geomname1=f"seg{i}", geomname2=pair.geomname2, condim=pair.condim,
                   friction=list(pair.friction))
        s.add_actuator(name=f"a{i}", target=f"j{i}", trntype=act.trntype, gaintype=act.gaintype,
                       gainprm=list(act.gainprm), biastype=act.biastype, biasprm=list(act.biasprm),
                       ctrlrange=list(act.ctrlrange), forcerange=list(act.forcerange))
        last = b
    return s


def model(n_joints: int = N_JOINTS) -> mujoco.MjModel:
    """The compiled planar snake with `n_joints` joints (8: the committed file, loaded as it is)."""
    if check_n_joints(n_joints) == N_JOINTS:
        return mujoco.MjModel.from_xml_path(str(XML))
    return spec(n_joints).compile()


# Beyond the paper: posts on the ground (its closing section: "scenarios involving obstacles").
POST_RADIUS_M = 0.03           # a vertical cylinder, our choice: a peg a little thicker than the body (r 0.02 m)
POST_HEIGHT_M = 0.10
POST_FRICTION = 0.3            # body on post, both directions (our choice: a smooth post)
MAX_POSTS = 64


def check_posts(posts, where: str = "obstacles") -> tuple[tuple[float, float], ...]:
    """Post centres as ((x, y), ...) in m, finite, at most MAX_POSTS; else a UsageError naming `where`."""
    try:
        a = np.asarray(posts, dtype=np.float64)
    except (TypeError, ValueError):
        raise UsageError(f"{where}: expected a sequence of (x, y) post centres in m, got {posts!r}") from None
    if a.size == 0:
        a = a.reshape(0, 2)
    if a.ndim != 2 or a.shape[1] != 2:
        raise UsageError(f"{where}: expected (x, y) pairs, got an array of shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise UsageError(f"{where}: post centres must be finite (m), got {a.tolist()}")
    if len(a) > MAX_POSTS:
        raise UsageError(f"{where}: {len(a)} posts, at most {MAX_POSTS} supported")
    return tuple((float(x), float(y)) for x, y in a)


def with_posts(posts, n_joints: int = N_JOINTS) -> mujoco.MjModel:
    """The planar snake (`n_joints`) on the same ground with fixed vertical posts (POST_RADIUS_M, POST_HEIGHT_M)
    at `posts` ((x, y) m). Each post touches every segment through its own contact pair (condim 3, friction
    POST_FRICTION); the ground pairs are unchanged. No posts: the same model as `model(n_joints)`."""
    n = check_n_joints(n_joints)
    s = spec(n)
    for j, (x, y) in enumerate(check_posts(posts)):
        s.worldbody.add_geom(name=f"post{j}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                             size=[POST_RADIUS_M, POST_HEIGHT_M / 2, 0.0], pos=[x, y, POST_HEIGHT_M / 2],
                             rgba=[0.45, 0.35, 0.25, 1.0], contype=0, conaffinity=0)
        for i in range(n + 1):
            s.add_pair(name=f"post{j}-seg{i}", geomname1=f"seg{i}", geomname2=f"post{j}", condim=3,
                       friction=[POST_FRICTION, POST_FRICTION, 0.005, 0.0001, 0.0001])
    return s.compile()


# Where posts stand: a corridor either side of a path, clear of the robot's start (exp_rl_obstacles' fields,
# SnakeTrackingEnv(obstacle_density=...)'s per-episode ones).
BODY_RADIUS_M = 0.02           # the committed model's capsules
CORRIDOR_M = 0.4               # half-width of the corridor around the path
START_CLEAR_M = 0.5            # no post closer to the start (arc length along the path, m)
END_M = 0.2                    # the corridor goes this far past the path's end
BODY_CLEAR_M = 0.05            # no post within this gap of the robot's initial body
SPACING_M = 2 * POST_RADIUS_M + 0.02   # least distance between two post centres


def body_xy(qpos: np.ndarray, half_m: float = 0.05) -> np.ndarray:
    """Joint and end points (n + 2 x 2, m) of the n + 1 segments for a planar-snake qpos (7 + n values; the
    paper's 8 joints: 10 points from 15 values), head first."""
    yaw = 2.0 * np.arctan2(qpos[6], qpos[3])
    c = np.array(qpos[:2], dtype=float)
    pts = [c + half_m * np.array([np.cos(yaw), np.sin(yaw)])]
    for j in range(len(qpos) - 6):
        if j > 0:
            yaw += qpos[6 + j]
        u = np.array([np.cos(yaw), np.sin(yaw)])
        pts.append(pts[-1] - 2 * half_m * u)
    return np.array(pts)


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (m) from points p (k, 2) to the segments a[i]-b[i] (n, 2) -> (k, n)."""
    ab = b - a
    t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - closest, axis=-1)


def n_posts(path, density: float) -> int:
    """How many posts `density` (per m^2) puts in the corridor of `path` (snake_tracking.Polyline)."""
    return int(round(density * (path.total + END_M - START_CLEAR_M) * 2 * CORRIDOR_M))


def place_posts(path, body: np.ndarray, density: float, rng: np.random.Generator, where: str = "posts"):
    """Post centres ((x, y), m) uniform in the corridor of `path` (the path's frame: arc length from
    START_CLEAR_M to its end plus END_M, lateral offset within CORRIDOR_M), none within BODY_CLEAR_M of
    `body` (body_xy points) or closer than SPACING_M to another; n_posts(path, density) of them, drawn from
    `rng`. A UsageError naming `where` if they do not fit."""
    s_hi = path.total + END_M
    k = n_posts(path, density)
    posts: list[tuple[float, float]] = []
    for _ in range(1000 * max(k, 1)):
        if len(posts) == k:
            break
        s, d = rng.uniform(START_CLEAR_M, s_hi), rng.uniform(-CORRIDOR_M, CORRIDOR_M)
        i = path.piece(min(s, path.total))
        x0, y0 = path.point(min(s, path.total))
        over = max(0.0, s - path.total)
        c, si = path.cos[i], path.sin[i]
        p = np.array([x0 + c * over - si * d, y0 + si * over + c * d])
        if segment_distance(p[None], body[:-1], body[1:]).min() < POST_RADIUS_M + BODY_RADIUS_M + BODY_CLEAR_M:
            continue
        if posts and np.min(np.linalg.norm(np.array(posts) - p, axis=1)) < SPACING_M:
            continue
        posts.append((float(p[0]), float(p[1])))
    if len(posts) < k:
        raise UsageError(f"{where}: could not place {k} posts at density {density} per m^2")
    return tuple(posts)
