"""Figures of notebook 01-recording, from committed data only (renders of stored states, plots of logs)."""
from __future__ import annotations

import numpy as np

from . import kinesthetic_log as kl, logs, render, snake_worlds as sw

CAM = {"beam": "track", "ledge": "track"}


def _render_many(world: str, qposes, camera="oblique", width=480, height=360, model=None):
    """One image per qpos (None entries: the model's default state), with one renderer; None if no GL.
    model: an MjModel of `world` to draw instead of the stock one (e.g. a ledge of another height)."""
    import mujoco
    m = model if model is not None else sw.load_model(world)
    d = mujoco.MjData(m)
    cam = camera
    track = world == "master" or camera == "track"
    if track:
        # a camera that follows the snake (its mean link position), looking across the obstacle
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.distance, cam.azimuth, cam.elevation = (1.4, 120.0, -30.0) if world == "master" else (1.5, 35.0, -28.0)

    def set_state(data, q):
        if q is not None:
            data.qpos[:] = q
        if track:
            mujoco.mj_kinematics(m, data)
            cam.lookat[:] = data.xpos[1:].mean(axis=0)
    ims = render.frames(m, d, list(qposes), set_state, camera=cam, width=width, height=height)
    return ims if ims is not None else [None] * len(qposes)


def final_pose_grid(obstacle: str, rows, titles):
    """One panel per row of a replay table (its stored final state, columns qpos_00..), titled; None
    without GL."""
    qs = [[r[c] for c in r.index if c.startswith("qpos_")] for r in rows]
    ims = _render_many(obstacle, qs, CAM[obstacle], 360, 270)
    if all(i is None for i in ims):
        return None
    return _grid(ims, titles, len(ims), (3.6 * len(ims), 3.2))


def _render_qpos(world: str, qpos, camera="oblique", width=480, height=360):
    return _render_many(world, [qpos], camera, width, height)[0]


def _grid(images, titles, ncols, figsize):
    import matplotlib.pyplot as plt
    n = len(images)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=figsize, squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, im, t in zip(axes.ravel(), images, titles):
        if im is not None:
            ax.imshow(im)
        ax.set_title(t, fontsize=8)
    fig.tight_layout()
    return fig


def fig_worlds():
    """Fig. 2: both worlds with the common start pose (the model's default state)."""
    ims = [_render_qpos(o, None, "oblique") for o in sw.OBSTACLES]
    if all(i is None for i in ims):
        return None
    return _grid(ims, ["(a) 4x4 beam, 8.89 cm square, start pose", "(b) 15.24 cm ledge, start pose"], 2, (10, 4))


def fig_master_slave(obstacle: str, approach: str, snapshot: int = 2, root=None):
    """Fig. 1: the master (held by the operator, blue) and the slave at the same moment of a recording."""
    meta = logs.read_metadata(kl.reference_path(obstacle, approach, root))
    s = meta["snapshots"][min(snapshot, len(meta["snapshots"]) - 1)]
    ims = [_render_qpos("master", s["master_qpos"]), _render_qpos(obstacle, s["slave_qpos"], CAM[obstacle])]
    if all(i is None for i in ims):
        return None
    return _grid(ims, [f"master at t = {s['t_s']:.1f} s (zero current, moved by the operator)",
                       f"slave on the {obstacle} at t = {s['t_s']:.1f} s ({approach})"], 2, (10, 4))


def fig_reference_feedback(obstacle: str, approach: str, joint: int, root=None):
    """Fig. 3: reference (black) and the feedback of the 5 trials (dotted red) for one module."""
    import matplotlib.pyplot as plt
    t, th = kl.load_reference(obstacle, approach, root)
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.plot(t, th[:, joint], "k-", lw=1.5, label="reference (master encoders)")
    for k in range(1, 6):
        try:
            df = kl.load_trial(obstacle, approach, k, root)
        except Exception:
            continue
        ax.plot(df.time_s, df[f"fb_{joint:02d}"], "r:", lw=1, label="feedback, trials 1-5" if k == 1 else None)
    ax.set_xlabel("time, s")
    ax.set_ylabel(f"joint {joint:02d} angle, rad")
    ax.set_title(f"{obstacle}, {approach}: module {joint}")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def trial_meta(obstacle, approach, trial=1, root=None):
    return logs.read_metadata(kl.trial_path(obstacle, approach, trial, root))


def fig_final_poses(trial: int = 1, root=None):
    """A still of every approach at its final pose (trial `trial`)."""
    ims, titles = [], []
    for o in kl.OBSTACLES:
        metas = [trial_meta(o, a, trial, root) for a in kl.APPROACHES]
        ims += _render_many(o, [m["snapshots"][-1]["qpos"] for m in metas], CAM[o], 360, 270)
        titles += [f"{o} / {a}: {'success' if m['success'] else 'failure'}" for a, m in zip(kl.APPROACHES, metas)]
    if all(i is None for i in ims):
        return None
    return _grid(ims, titles, 5, (16, 6.5))


def fig_filmstrip(obstacle: str, approach: str, trial: int = 1, frames: int = 6, root=None):
    """Stored states of one trial, start to end: what the named approach looks like."""
    m = trial_meta(obstacle, approach, trial, root)
    snaps = m["snapshots"][:-1]
    ref = logs.read_metadata(kl.reference_path(obstacle, approach, root))
    t_end = dict((name, t) for t, name in ref["phases"]).get("hold", snaps[-1]["t_s"])   # the motion is over by then
    times = np.array([s["t_s"] for s in snaps])
    idx = [int(np.argmin(np.abs(times - t))) for t in np.linspace(0, t_end, frames)]
    ims = _render_many(obstacle, [snaps[i]["qpos"] for i in idx], CAM[obstacle], 320, 240)
    if all(i is None for i in ims):
        return None
    fig = _grid(ims, [f"{obstacle} / {approach}, t = {snaps[i]['t_s']:.0f} s" for i in idx], frames, (16, 2.4))
    return fig


# ------------------------------------------------------------- why rolling alone does not climb
def climb_friction(radius_m: float, step_m: float) -> float:
    """Friction coefficient a rigid wheel of radius radius_m, driven at its axle, needs to roll up a step
    of height step_m: at lift-off it touches only the edge, the contact force must carry the weight
    (vertical), so mu >= tan(theta) with cos(theta) = (R - h) / R. inf when h >= R."""
    if step_m >= radius_m:
        return float("inf")
    c = (radius_m - step_m) / radius_m
    return float(np.sqrt(1.0 - c * c) / c)


def min_climbing_radius(step_m: float, mu: float) -> float:
    """Smallest rigid-wheel radius (m) that rolls up a step of height step_m with friction mu."""
    return float(step_m / (1.0 - 1.0 / np.sqrt(1.0 + mu * mu)))


def serpenoid_helix_radius(amp_pitch: float, amp_yaw: float, k: float,
                           module_length_m: float | None = None) -> float:
    """Radius (m) of the helix the rolling wave bends the body into (continuum estimate): curvature
    kappa = rms joint amplitude / pair length, torsion tau = phase lag k / pair length (a pitch/yaw pair is
    two modules), R = kappa / (kappa^2 + tau^2)."""
    from . import snake_robot as sr
    pair = 2.0 * (module_length_m or sr.MODULE_LENGTH_M)
    kappa = np.sqrt((amp_pitch ** 2 + amp_yaw ** 2) / 2.0) / pair
    tau = k / pair
    return float(kappa / (kappa ** 2 + tau ** 2))


def rolling_climb_frame():
    """Wheels a rolling snake can be, against the two steps: the friction each needs to roll up them as a
    rigid wheel (our surfaces have mu = snake_robot.SURFACE_FRICTION)."""
    import pandas as pd
    from . import operator as op, snake_robot as sr
    p = op.approach_params("beam", "roll")
    r = sr.RADIUS_M
    helix = serpenoid_helix_radius(p["amp_pitch"], p["amp_yaw"], p["k"]) + r
    hoop = sr.TOTAL_LENGTH_M / (2 * np.pi) + r
    steps = {"beam": sw.BEAM_SIDE_M, "ledge": sw.LEDGE_HEIGHT_M}
    rows = []
    for name, R in (("body as a log (its own radius)", r), ("committed beam roll's helix", helix),
                    ("whole snake closed into a hoop", hoop)):
        rows.append({"wheel": name, "radius_m": round(R, 3),
                     **{f"mu_needed_{o}": round(climb_friction(R, h), 2) for o, h in steps.items()}})
    return pd.DataFrame(rows)
