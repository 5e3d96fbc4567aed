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
