"""Beyond the paper: do the ledge recordings generalise to ledges of other heights?

The kinesthetic paper (Sec. III) hopes "to generalize these joint angle trajectories so that they can
adapt to a wider range of obstacles - ledges at different heights, for example", and leaves it there.
Here each of the five ledge reference recordings (recorded on the 6 in = 15.24 cm ledge) is replayed,
unchanged and with its pitch joints (the lifting ones) scaled (a one-number adaptation), on ledges
from HEIGHTS_IN[0] to HEIGHTS_IN[-1] inches, with the recording experiment's five trial seeds (so the same start-pose, friction
and servo variation as Table I). At 6 in and a scale of 1 the replays are Table I's ledge trials again,
outcome for outcome (a test checks it). Success as in Table I: the snake touches the ledge and not the
floor over the last second.

The second variant, "re-recorded", asks whether the operator's intent generalises where the recording
does not: on each height the scripted operator records the approach again (the same intent numbers,
tuned on 6 in, and the recording experiment's recording seeds and retries; the person now watches for
every module above *this* ledge), and that new reference is replayed five times on that height. At 6 in
the new recording is the committed one, sample for sample (a test checks it).

One task per (approach, pitch scale), and one per approach re-recorded, runs every height; it writes
data/ledge-heights/<approach>-pitch<scale>.parquet or <approach>-rerecorded.parquet, one row per height
and trial (the variant and, for re-recordings, each height's recording attempts are in the file's
metadata).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import exp_recording, kinesthetic_log as kl, logs, paths, registry, replay
from . import snake_worlds as sw
from .registry import Experiment

NAME = "ledge-heights"
OBSTACLE = "ledge"
HEIGHTS_IN = tuple(float(h) for h in np.round(np.arange(3.0, 9.01, 0.5), 1))   # 7.6 to 22.9 cm; recorded: 6 in
PITCH_SCALES = (0.8, 0.9, 1.0, 1.1, 1.25)   # every pitch (lifting) joint's recorded angle times this
# roll fails on every height (a rolling body is a wheel of the body's radius, 2.5 cm, and the lowest
# ledge is 7.6 cm; notebook 01): it is replayed unscaled only
TRIALS = exp_recording.N_TRIALS
REPLAYED, RERECORDED = "replayed", "re-recorded"
RECORDED_IN = round(sw.LEDGE_HEIGHT_M / sw.INCH_M, 6)     # 6.0 in


def task_id(approach: str, scale: float) -> str:
    return f"{approach}-pitch{scale:g}"


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": task_id("pinch", 1.0), "seed": exp_recording.trial_seed(OBSTACLE, "pinch", 1),
                 "approach": "pinch", "pitch_scale": 1.0, "heights_in": [4.0, 7.5], "trials": 1}]
    return [{"id": task_id(a, s), "seed": exp_recording.trial_seed(OBSTACLE, a, 1), "approach": a,
             "pitch_scale": s, "heights_in": list(HEIGHTS_IN), "trials": TRIALS}
            for a in kl.APPROACHES for s in PITCH_SCALES if a != "roll" or s == 1.0] + \
        [{"id": f"{a}-rerecorded", "seed": exp_recording._seed(OBSTACLE, a), "approach": a, "variant": RERECORDED,
          "pitch_scale": 1.0, "heights_in": list(HEIGHTS_IN), "trials": TRIALS} for a in kl.APPROACHES if a != "roll"]


def as_recorded(t_s: np.ndarray, theta_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A reference file's float32 columns restored exactly to the stream the recording sent: times on
    the 0.1 ms grid (kinesthetic.record rounds them so) and angles on the 14-bit encoder grid. The replays
    are chaotic enough that the float32 rounding (~1e-8 rad) alone changes some outcomes."""
    from .snake_robot import ENCODER_BITS
    res = 2 * np.pi / 2 ** ENCODER_BITS
    return np.round(t_s, 4), np.round(theta_rad / res) * res


def scale_pitch(t_s: np.ndarray, theta_rad: np.ndarray, pitch_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, a copy of theta_rad[n, 16] with its pitch joints (even indices) times pitch_scale, clipped to
    the joint range (rad))."""
    from .snake_robot import JOINT_RANGE_RAD
    th = theta_rad.copy()
    th[:, 0::2] *= pitch_scale
    return t_s, np.clip(th, -JOINT_RANGE_RAD, JOINT_RANGE_RAD)


def scaled_reference(approach: str, pitch_scale: float, root=None) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, theta_rad[n, 16]): the ledge reference as recorded (`as_recorded`), `scale_pitch`ed."""
    return scale_pitch(*as_recorded(*kl.load_reference(OBSTACLE, approach, root)), pitch_scale)


def rerecord(approach: str, height_in: float) -> tuple[np.ndarray, np.ndarray, list]:
    """The operator records the approach again on a ledge height_in inches high, as the recording
    experiment does (up to MAX_ATTEMPTS recordings, the same seeds). Returns (t_s, theta_rad, attempts)."""
    ref, _, attempts = exp_recording.record_until_up(OBSTACLE, approach, ledge_height_m=height_in * sw.INCH_M)
    return ref["time_s"].to_numpy(), ref[kl.JOINT_COLS].to_numpy(), attempts


def trial(approach: str, pitch_scale: float, height_in: float, k: int, reference) -> dict:
    """Trial k (1..5) of one approach on a ledge height_in inches high, replaying reference (t_s,
    theta_rad); returns its row."""
    t, th = reference
    duration = replay.duration_s(t)
    model = sw.ledge_model(height_in * sw.INCH_M)
    seed = exp_recording.trial_seed(OBSTACLE, approach, k)
    _, ok, info = replay.replay_trial(OBSTACLE, replay.from_samples(t, th), duration, seed, log=False,
                                      model=model, keep_states=1)
    row = {"approach": approach, "pitch_scale": float(pitch_scale), "height_in": float(height_in),
           "height_m": float(height_in * sw.INCH_M), "trial": k, "seed": seed, "success": bool(ok),
           "touch_floor": bool(info["touch_floor"]), "touch_ledge": bool(info["touch_obstacle"]),
           "max_x_m": info["max_x_m"]}
    row.update({f"qpos_{i:02d}": float(x) for i, x in enumerate(info["states"][-1][1])})
    return row


def run(task: dict, out) -> dict:
    a, s = task["approach"], task["pitch_scale"]
    units = {"height": "m (height_in: inches)", "qpos": "final state, MuJoCo qpos"}
    path = out.data / f"{task['id']}.parquet"
    if task.get("variant") == RERECORDED:
        rows, recordings = [], {}
        for h in task["heights_in"]:
            t, th, attempts = rerecord(a, h)
            recordings[f"{h:g}"] = {"attempts": attempts, "duration_s": float(t[-1])}
            rows += [trial(a, 1.0, h, k, (t, th)) for k in range(1, task["trials"] + 1)]
        meta = {"variant": RERECORDED, "pitch_scale": 1.0, "recordings": recordings, "units": units}
    else:
        ref = scaled_reference(a, s)          # read once per task, not per trial
        rows = [trial(a, s, h, k, ref) for h in task["heights_in"] for k in range(1, task["trials"] + 1)]
        meta = {"reference": f"data/recording/reference/{OBSTACLE}-{a}.parquet", "pitch_scale": s, "units": units}
    logs.write_table(pd.DataFrame(rows), path, metadata=meta)
    return {"files": [path], "successes": sum(r["success"] for r in rows)}


registry.experiment(Experiment(
    NAME, "beyond the kinesthetic paper: the ledge recordings replayed on ledges of other heights",
    tasks, run, config={"heights_in": [float(h) for h in HEIGHTS_IN], "pitch_scales": list(PITCH_SCALES),
                        "trials": TRIALS}, notebook="03-reduced-trials"))


def load(root=None) -> pd.DataFrame:
    """Every replay, one row per (approach, pitch scale, height, trial)."""
    files = logs.experiment_files(NAME, root)
    cols = ["approach", "pitch_scale", "height_in", "trial", "seed", "success"]
    # the variant is in each file's metadata (the replays of the 6 in recording carry none)
    return pd.concat([logs.read_table(f, cols).assign(variant=logs.read_metadata(f).get("variant", REPLAYED))
                      for f in files], ignore_index=True)


def recordings(root=None) -> pd.DataFrame:
    """The re-recordings: one row per approach and height, with the number of recordings the operator
    needed, whether the last one got the slave up live, and its duration (s)."""
    folder = (paths.REPO if root is None else root) / "data" / NAME
    rows = []
    for f in sorted(folder.glob("*-rerecorded.parquet")):
        a = f.name[: -len("-rerecorded.parquet")]
        for h, r in logs.read_metadata(f)["recordings"].items():
            rows.append({"approach": a, "height_in": float(h), "recordings": len(r["attempts"]),
                         "live_success": bool(r["attempts"][-1]["live_success"]), "duration_s": r["duration_s"]})
    return pd.DataFrame(rows)


@registry.table("ledge-heights", "beyond the kinesthetic paper: ledge successes/trials per approach, "
                "pitch scale and ledge height", experiment=NAME)
def heights_table(root=None) -> pd.DataFrame:
    """One row per approach, variant and pitch scale; a column per height (in) holding successes/trials,
    and the highest ledge (in) climbed in at least 4 of 5 trials (nan if none)."""
    df = load(root)
    rows = []
    for (a, v, s), g in df.groupby(["approach", "variant", "pitch_scale"], sort=False):
        row = {"approach": a, "variant": v, "pitch_scale": s}
        best = np.nan
        for h, gh in g.groupby("height_in"):
            k, n = int(gh.success.sum()), len(gh)
            row[f"{h:g}in"] = f"{k}/{n}"
            if k >= 0.8 * n:
                best = h
        row["highest_4of5_in"] = best
        rows.append(row)
    order = {a: i for i, a in enumerate(kl.APPROACHES)}
    out = pd.DataFrame(rows)
    vorder = {REPLAYED: 0, RERECORDED: 1}
    key = {"approach": order, "variant": vorder}
    return out.sort_values(["approach", "variant", "pitch_scale"],
                           key=lambda c: c.map(key[c.name]) if c.name in key else c, ignore_index=True)


def plot_heights(root=None):
    """Successes (of 5) against ledge height, a line per approach: one panel per pitch scale of the 6 in
    recording, and one for the recordings made anew on each height."""
    import matplotlib.pyplot as plt
    df = load(root)
    rep = df[df.variant == REPLAYED]
    panels = [(f"6 in recording, pitch angles x {s:g}", rep[rep.pitch_scale == s]) for s in sorted(rep.pitch_scale.unique())]
    if (df.variant == RERECORDED).any():
        panels.append(("recorded anew on each height", df[df.variant == RERECORDED]))
    ncol = 3
    nrow = int(np.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), sharey=True, sharex=True, squeeze=False)
    for ax in axes.ravel()[len(panels):]:
        ax.set_axis_off()
    for ax, (title, g) in zip(axes.ravel(), panels):
        for i, a in enumerate(kl.APPROACHES):        # one colour per approach in every panel
            ga = g[g.approach == a].groupby("height_in").success.sum()
            ax.plot(ga.index, ga.values, marker="o", ms=3, color=f"C{i}", label=a.replace("_", " "))
        ax.axvline(RECORDED_IN, color="0.5", ls=":", lw=1)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("ledge height (in); 6 in dotted")
        ax.grid(alpha=0.3)
    for r in range(nrow):
        axes[r][0].set_ylabel(f"successes of {TRIALS}")
    handles, labels = [], []
    for ax in axes.ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=8, bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig


def final_poses(approach: str, heights_in, pitch_scale: float = 1.0, trial_k: int = 1, root=None,
                variant: str = REPLAYED):
    """Renders of the final pose of one trial at each of several heights (None without GL)."""
    from .recording_figures import CAM, _grid, _render_many
    folder = (paths.REPO if root is None else root) / "data" / NAME
    name = f"{approach}-rerecorded" if variant == RERECORDED else task_id(approach, pitch_scale)
    full = logs.read_table(folder / f"{name}.parquet")
    ims, titles = [], []
    for h in heights_in:
        r = full[(full.height_in == h) & (full.trial == trial_k)].iloc[0]
        q = [r[c] for c in full.columns if c.startswith("qpos_")]
        m = sw.ledge_model(h * sw.INCH_M)
        ims += _render_many(OBSTACLE, [q], CAM[OBSTACLE], 360, 270, model=m)
        ok = bool(r["success"])
        titles.append(f"{h:g} in ({h * 2.54:.1f} cm): {'success' if ok else 'failure'}")
    if all(i is None for i in ims):
        return None
    return _grid(ims, titles, len(ims), (3.6 * len(ims), 3.2))
