"""Beyond the paper: how far from the common start pose does each recording still climb?

The kinesthetic paper's future work (Sec. VI) is to "optimize over this parameter space to improve
robustness of the trajectories (especially with respect to initial position relative to the
obstacle)". Before optimising one needs to know how robust the recordings are. Here every reference
recording (variant "original", the stream as recorded) and its refined keyframe reduction (variant
"refined", Table II's) is replayed from start poses moved away from the common one:

- gap: the body's nearest point GAPS_CM from the obstacle's near face (the common pose: 3 cm);
- heading: the body turned by YAWS_DEG about its middle, at the common 3 cm gap of its nearest
  point (positive: the head end nearer the face).

Each condition is replayed with Table I's five trial seeds, whose own variation (gap ±1 cm, heading
±3°, friction, servo) comes on top, so the common pose (gap 3 cm, heading 0) is Table I (original) and
Table II (refined) again, trial for trial (a test checks it). Success as in Table I.

One task per (obstacle, approach) runs both variants and every condition; it writes
data/start-offsets/<obstacle>-<approach>.parquet, one row per variant, condition and trial.
"""
from __future__ import annotations

import pandas as pd

from . import exp_ledge_heights, exp_recording, exp_reduction, kinesthetic_log as kl, logs, registry, replay
from . import snake_worlds as sw
from .registry import Experiment

NAME = "start-offsets"
NOMINAL_GAP_CM = round(sw.START_GAP_M * 100, 6)          # 3 cm
GAPS_CM = (1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 9.0, 12.0)      # nearest point to the near face
YAWS_DEG = (-20.0, -10.0, -5.0, 5.0, 10.0, 20.0)          # at the nominal gap; 0 is the gap sweep's 3 cm
VARIANTS = ("original", "refined")
TRIALS = exp_recording.N_TRIALS


def conditions() -> list[tuple[float, float]]:
    """(gap_cm, yaw_deg) of every start pose tried: the gap sweep at heading 0, then the headings."""
    return [(g, 0.0) for g in GAPS_CM] + [(NOMINAL_GAP_CM, y) for y in YAWS_DEG]


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "beam-flop", "seed": exp_recording.trial_seed("beam", "flop", 1), "obstacle": "beam",
                 "approach": "flop", "conditions": [[1.0, 0.0], [3.0, 10.0]], "variants": ["original"],
                 "trials": 1}]
    return [{"id": f"{o}-{a}", "seed": exp_recording.trial_seed(o, a, 1), "obstacle": o, "approach": a,
             "conditions": [list(c) for c in conditions()], "variants": list(VARIANTS), "trials": TRIALS}
            for o in kl.OBSTACLES for a in kl.APPROACHES]


def command(obstacle: str, approach: str, variant: str, reference):
    """The command source of a variant: reference (t_s, theta_rad, the stream as recorded) itself, or the
    refined keyframes."""
    if variant == "original":
        return replay.from_samples(*reference)
    if variant == "refined":
        return exp_reduction.load_keyframes(obstacle, approach, "refined")
    raise ValueError(f"start-offsets: variant must be one of {VARIANTS}, got {variant!r}")


def offset_variation(seed: int, gap_cm: float, yaw_deg: float) -> dict:
    """Trial `seed`'s variation (replay.variation) with the start pose moved: nearest point
    gap_cm (+ the trial's own ±1 cm) from the face, heading yaw_deg (+ the trial's ±3°)."""
    v = replay.variation(seed)
    v["dx_m"] += sw.START_GAP_M - gap_cm / 100.0
    v["yaw_deg"] += yaw_deg
    return v


def trial(obstacle: str, approach: str, variant: str, fn, duration_s: float, gap_cm: float, yaw_deg: float,
          k: int) -> dict:
    """Trial k (1..5, Table I's seed) of one variant from start pose (gap_cm, yaw_deg); its row."""
    seed = exp_recording.trial_seed(obstacle, approach, k)
    _, ok, info = replay.replay_trial(obstacle, fn, duration_s, seed, var=offset_variation(seed, gap_cm, yaw_deg),
                                      log=False, keep_states=1)
    row = {"obstacle": obstacle, "approach": approach, "variant": variant, "gap_cm": float(gap_cm),
           "yaw_deg": float(yaw_deg), "trial": k, "seed": seed, "success": bool(ok),
           "touch_floor": bool(info["touch_floor"]), "min_x_m": info["min_x_m"], "max_x_m": info["max_x_m"]}
    row.update({f"qpos_{i:02d}": float(x) for i, x in enumerate(info["states"][-1][1])})
    return row


def run(task: dict, out) -> dict:
    o, a = task["obstacle"], task["approach"]
    ref = exp_ledge_heights.as_recorded(*kl.load_reference(o, a))
    duration = replay.duration_s(ref[0])                   # as the recording experiment replays it
    rows = []
    for v in task["variants"]:
        fn = command(o, a, v, ref)
        rows += [trial(o, a, v, fn, duration, g, y, k) for g, y in task["conditions"]
                 for k in range(1, task["trials"] + 1)]
    path = out.data / f"{o}-{a}.parquet"
    meta = {"duration_s": duration, "units": {"gap": "cm, nearest point to the near face", "yaw": "deg",
                                              "qpos": "final state, MuJoCo qpos"}}
    logs.write_table(pd.DataFrame(rows), path, metadata=meta)
    return {"files": [path], "successes": sum(r["success"] for r in rows)}


registry.experiment(Experiment(
    NAME, "beyond the kinesthetic paper: the recordings and their refined reductions replayed from other start poses",
    tasks, run, config={"gaps_cm": list(GAPS_CM), "yaws_deg": list(YAWS_DEG), "variants": list(VARIANTS),
                        "trials": TRIALS}, notebook="03-reduced-trials"))


def load(root=None) -> pd.DataFrame:
    """Every replay, one row per (obstacle, approach, variant, gap, heading, trial)."""
    files = logs.experiment_files(NAME, root)
    cols = ["obstacle", "approach", "variant", "gap_cm", "yaw_deg", "trial", "seed", "success"]
    return pd.concat([logs.read_table(f, cols)[cols] for f in files], ignore_index=True)


def tolerated(values, successes, trials, nominal: float) -> str:
    """The contiguous range of `values` around `nominal` in which at least 4 of 5 (80 %) trials climb,
    as 'lo..hi'; '-' if the nominal condition itself falls short."""
    ok = {float(v): s >= 0.8 * n for v, s, n in zip(values, successes, trials)}
    vals = sorted(ok)
    if not ok.get(float(nominal), False):
        return "-"
    i = vals.index(float(nominal))
    lo = hi = i
    while lo > 0 and ok[vals[lo - 1]]:
        lo -= 1
    while hi < len(vals) - 1 and ok[vals[hi + 1]]:
        hi += 1
    return f"{vals[lo]:g}..{vals[hi]:g}"


@registry.table("start-offsets", "beyond the kinesthetic paper: successes/trials per approach from start poses "
                "at other gaps (cm) and headings (deg)", experiment=NAME)
def offsets_table(root=None) -> pd.DataFrame:
    """One row per obstacle, approach and variant: successes/trials per gap (gap_<cm>) and heading
    (yaw_<deg>), and the ranges around the common pose climbed in at least 4 of 5 trials."""
    df = load(root)
    rows = []
    for (o, a, v), g in df.groupby(["obstacle", "approach", "variant"], sort=False):
        row = {"obstacle": o, "approach": a, "variant": v}
        gaps = g[g.yaw_deg == 0].groupby("gap_cm").success.agg(["sum", "count"])
        yaws = g[g.gap_cm == NOMINAL_GAP_CM].groupby("yaw_deg").success.agg(["sum", "count"])
        for c, r in gaps.iterrows():
            row[f"gap_{c:g}"] = f"{int(r['sum'])}/{int(r['count'])}"
        for c, r in yaws.iterrows():
            row[f"yaw_{c:+g}"] = f"{int(r['sum'])}/{int(r['count'])}"
        row["gaps_4of5_cm"] = tolerated(gaps.index, gaps["sum"], gaps["count"], NOMINAL_GAP_CM)
        row["yaws_4of5_deg"] = tolerated(yaws.index, yaws["sum"], yaws["count"], 0.0)
        rows.append(row)
    order = {x: i for i, x in enumerate(kl.OBSTACLES + kl.APPROACHES + VARIANTS)}
    out = pd.DataFrame(rows)
    return out.sort_values(["obstacle", "approach", "variant"], key=lambda c: c.map(order), ignore_index=True)


def plot_offsets(root=None, variant: str = "original"):
    """Successes (of 5) against the start gap and the start heading, one line per approach, a row of
    panels per obstacle; the common pose dotted."""
    import matplotlib.pyplot as plt
    df = load(root)
    df = df[df.variant == variant]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.4), sharey=True)
    for r, o in enumerate(kl.OBSTACLES):
        d = df[df.obstacle == o]
        for i, a in enumerate(kl.APPROACHES):
            da = d[d.approach == a]
            g = da[da.yaw_deg == 0].groupby("gap_cm").success.sum()
            y = da[da.gap_cm == NOMINAL_GAP_CM].groupby("yaw_deg").success.sum()
            kw = dict(marker="o", ms=3, color=f"C{i}", label=a.replace("_", " "))
            axes[r, 0].plot(g.index, g.values, **kw)
            axes[r, 1].plot(y.index, y.values, **kw)
        axes[r, 0].axvline(NOMINAL_GAP_CM, color="0.5", ls=":", lw=1)
        axes[r, 1].axvline(0.0, color="0.5", ls=":", lw=1)
        axes[r, 0].set_ylabel(f"{o}: successes of {TRIALS}")
        for ax in axes[r]:
            ax.grid(alpha=0.3)
    axes[1, 0].set_xlabel("gap, nearest point to the face (cm)")
    axes[1, 1].set_xlabel("heading (deg; + head end nearer the face)")
    axes[0, 0].set_title(f"{variant}: start gap (heading 0)", fontsize=9)
    axes[0, 1].set_title(f"{variant}: start heading (gap {NOMINAL_GAP_CM:g} cm)", fontsize=9)
    h, lab = axes[0, 0].get_legend_handles_labels()
    fig.legend(h, lab, loc="upper center", ncol=len(lab), fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return fig


def final_poses(obstacle: str, approach: str, gaps_cm, variant: str = "original", trial_k: int = 1, root=None):
    """Renders of the final pose of one trial from each of several start gaps (heading 0); None without GL."""
    from .recording_figures import final_pose_grid
    full = logs.read_table(logs.experiment_files(NAME, root)[0].parent / f"{obstacle}-{approach}.parquet")
    rows = [full[(full.variant == variant) & (full.gap_cm == g) & (full.yaw_deg == 0) & (full.trial == trial_k)].iloc[0]
            for g in gaps_cm]
    titles = [f"start {g:g} cm from the face: {'success' if r['success'] else 'failure'}" for g, r in zip(gaps_cm, rows)]
    return final_pose_grid(obstacle, rows, titles)
