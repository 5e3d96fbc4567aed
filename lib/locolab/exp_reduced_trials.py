"""Reduced trials (kinesthetic paper, Section IV: Table II, Fig 5).

The keyframe trajectories written by the `reduction` experiment (plain reduction and refined, 0.004
rad^2 per joint) are replayed on the slave snake in the obstacle world exactly as the recording
experiment replays the originals: same duration, same five trial seeds and hence the same start-pose,
friction and servo variation. The paper tested three obstacle/approach pairs; we replay all ten.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import exp_recording, exp_reduction, kinesthetic_log as kl, logs, paper, registry, replay
from . import snake_worlds as sw
from .registry import Experiment

NAME = "reduced-trials"
VARIANTS = ("reduced", "refined")
# the paper's remark (Sec. III): replays "a speedup factor of 10x was attempted a number of times and
# presented no issues"; here the original references replayed 2, 5 and 10 times faster, same trial seeds
SPEEDUPS = (2.0, 5.0, float(paper.KINESTHETIC["replay_speedup_tried"]))
FAST = {f"original-{x:g}x": x for x in SPEEDUPS}
TRIALS = 5
PAPER_PAIRS = tuple(paper.KINESTHETIC["table2"])   # (beam, flop), (ledge, roll), (ledge, head_to_tail)


def tasks(quick: bool) -> list[dict]:
    pairs = PAPER_PAIRS[:1] if quick else [(o, a) for o in kl.OBSTACLES for a in kl.APPROACHES]
    return [{"id": f"{o}-{a}-{v}", "seed": exp_recording.trial_seed(o, a, 1), "obstacle": o, "approach": a,
             "variant": v, "trials": 1 if quick else TRIALS} for o, a in pairs for v in VARIANTS + tuple(FAST)]


def _overhang(obstacle: str, qpos) -> int:
    """Links (the N_MODULES + 1 rigid bodies between and beyond the joints) whose centre lies off the
    obstacle's top on the near side (x < near face), final pose."""
    import mujoco
    m = sw.load_model(obstacle)
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    ids = sw.Ids(m)
    return int((d.xpos[ids.bodies][:, 0] < sw.NEAR_FACE_X_M).sum())


def run(task: dict, out) -> dict:
    o, a, v = task["obstacle"], task["approach"], task["variant"]
    t_ref, th_ref = kl.load_reference(o, a)
    duration = replay.duration_s(t_ref)                  # as the recording experiment replays the original
    if v in FAST:
        command, speedup = replay.from_samples(t_ref, th_ref), FAST[v]
    else:
        command, speedup = exp_reduction.load_keyframes(o, a, v), 1.0
    rows = []
    for k in range(1, task["trials"] + 1):
        seed = exp_recording.trial_seed(o, a, k)
        _, ok, info = replay.replay_trial(o, command, duration, seed, speedup=speedup, log=False, keep_states=1)
        q = info["states"][-1][1]
        row = {"obstacle": o, "approach": a, "variant": v, "trial": k, "seed": seed, "success": bool(ok),
               "min_x_m": info["min_x_m"], "max_x_m": info["max_x_m"], "touch_floor": bool(info["touch_floor"]),
               "overhang_modules": _overhang(o, q)}
        row.update({f"qpos_{i:02d}": float(x) for i, x in enumerate(q)})
        rows.append(row)
    path = out.data / f"{o}-{a}-{v}.parquet"
    meta = ({"reference": "original", "speedup": speedup} if v in FAST else {"keyframes": v}) | {"duration_s": duration}
    logs.write_table(pd.DataFrame(rows), path, metadata=meta)
    return {"files": [path], "successes": sum(r["success"] for r in rows)}


registry.experiment(Experiment(
    NAME, "kinesthetic Sec. IV: reduced and refined keyframe trajectories replayed (Table II, Fig 5)",
    tasks, run, config={"variants": list(VARIANTS) + list(FAST), "speedups": list(SPEEDUPS), "trials": TRIALS},
    notebook="03-reduced-trials"))


def load(root=None) -> pd.DataFrame:
    """Every reduced-trial replay, with the original replays (from the recording experiment) as variant
    'original'; one row per (obstacle, approach, variant, trial)."""
    files = logs.experiment_files(NAME, root)
    reduced = pd.concat([logs.read_table(f, ["obstacle", "approach", "variant", "trial", "success"]) for f in files])
    orig = kl.load_summary(root)[["obstacle", "approach", "trial", "seed", "success"]].assign(variant="original")
    out = pd.concat([orig, reduced[orig.columns.tolist() + [c for c in reduced.columns if c not in orig.columns]]],
                    ignore_index=True)
    return out


def original_overhang(obstacle: str, approach: str, trial: int = 1, root=None) -> tuple[int, list]:
    """(overhanging modules, final qpos) of an original replay trial, from its stored final state."""
    from .recording_figures import trial_meta
    q = trial_meta(obstacle, approach, trial, root)["snapshots"][-1]["qpos"]
    return _overhang(obstacle, q), q


def _counts(g: pd.DataFrame, variant: str) -> tuple[int, int]:
    """(successes, trials) of one variant in one obstacle/approach group of `load()`."""
    sel = g[g.variant == variant]
    return int(sel.success.sum()), int(len(sel))


@registry.table("table2", "kinesthetic Table II: successes/trials of original, reduced and refined replays",
                experiment=NAME)
def table2(root=None) -> pd.DataFrame:
    df = load(root)
    rows = []
    for (o, a), g in df.groupby(["obstacle", "approach"], sort=False):
        row = {"obstacle": o, "approach": a}
        for v in ("original", "reduced", "refined"):
            row[f"{v}_successes"], row[f"{v}_trials"] = _counts(g, v)
        p = paper.KINESTHETIC["table2"].get((o, a))
        for v, pv in (("original", "original"), ("reduced", "reduced"), ("refined", "optimized")):
            row[f"paper_{v}"] = f"{p[pv][0]}/{p[pv][1]}" if p else ""
        rows.append(row)
    return pd.DataFrame(rows)


@registry.table("replay-speedup", "kinesthetic Sec. III: the original references replayed 1, 2, 5 and 10x faster",
                experiment=NAME)
def speedup_table(root=None) -> pd.DataFrame:
    """Per obstacle and approach: successes/trials of the original reference replayed in real time (the
    recording experiment's trials) and 2, 5, 10 times faster (same seeds)."""
    df = load(root)
    rows = []
    for (o, a), g in df.groupby(["obstacle", "approach"], sort=False):
        row = {"obstacle": o, "approach": a}
        for x, v in [(1.0, "original")] + [(x, v) for v, x in FAST.items()]:
            row[f"successes_{x:g}x"], row[f"trials_{x:g}x"] = _counts(g, v)
        rows.append(row)
    return pd.DataFrame(rows)


def reference_speed_frame(root=None) -> pd.DataFrame:
    """Per reference recording: the joint speed (rad/s, from consecutive 20 Hz samples) that the fastest
    joint exceeds in 1 % of the samples, and the speed-up at which that reaches the servo speed limit."""
    from .snake_robot import SPEED_LIMIT_RAD_S
    rows = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            t, th = kl.load_reference(o, a, root)
            v = (np.abs(np.diff(th, axis=0)) / np.diff(t)[:, None]).max(axis=1)
            p99 = float(np.percentile(v, 99))
            rows.append({"obstacle": o, "approach": a, "p99_joint_speed_rad_s": p99,
                         "speedup_at_limit": SPEED_LIMIT_RAD_S / p99})
    return pd.DataFrame(rows)


def fig5(obstacle: str = "ledge", approach: str = "head_to_tail", trial: int = 1, root=None):
    """Fig 5: final poses of the original, reduced and refined replays of one trial, with overhang counts."""
    from .recording_figures import CAM, _grid, _render_many
    df = load(root)
    n0, q0 = original_overhang(obstacle, approach, trial, root)
    qs, titles = [q0], [f"(a) original: {n0} links off the top"]
    for tag, v in (("(b)", "reduced"), ("(c)", "refined")):
        r = df[(df.obstacle == obstacle) & (df.approach == approach) & (df.variant == v) & (df.trial == trial)].iloc[0]
        qs.append([r[f"qpos_{i:02d}"] for i in range(len(q0))])
        titles.append(f"{tag} {v}: {int(r.overhang_modules)} links off the top, "
                      f"{'success' if r.success else 'failure'}")
    ims = _render_many(obstacle, qs, CAM[obstacle], 400, 300)
    if all(i is None for i in ims):
        return None
    return _grid(ims, titles, 3, (14, 4))
