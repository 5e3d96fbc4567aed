"""Beyond the paper: optimise one parameter of a recording for robustness to the start pose.

The kinesthetic paper's future work (Sec. VI) is to "optimize over this parameter space to improve
robustness of the trajectories (especially with respect to initial position relative to the
obstacle)". The start-offsets experiment shows that the ledge throws (flop, head to tail, tail to head)
are the fragile ones. Here each of them gets the smallest optimisation there is: a grid search over one
number, the lift scale (every pitch joint's recorded angle times s, as in ledge-heights), scored by the
successes over all start poses of start-offsets (8 gaps, 6 headings) on TUNING_TRIALS tuning seeds that
the committed trials never use. The best scale (ties: the one nearest 1) is then replayed from the same
start poses with Table I's five trial seeds, so it stands beside the unscaled recording's start-offsets
row on the same perturbations.

One task per approach; it writes data/robust-lift/<approach>.parquet, one row per phase ("tuning" or
"chosen"), scale, start pose and trial.
"""
from __future__ import annotations

import pandas as pd

from . import exp_ledge_heights as lh, exp_recording, exp_start_offsets as so, kinesthetic_log as kl, logs
from . import registry, replay
from .registry import Experiment

NAME = "robust-lift"
OBSTACLE = "ledge"
APPROACHES = ("flop", "head_to_tail", "tail_to_head")      # the ledge throws; pinch climbs 70/70 already
SCALES = (0.9, 1.0, 1.1, 1.2, 1.3)
TUNING_TRIALS = 3
TRIALS = exp_recording.N_TRIALS


def tuning_seed(approach: str, k: int) -> int:
    return exp_recording.tuning_seed(OBSTACLE, approach, k)


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "flop", "seed": tuning_seed("flop", 1), "approach": "flop", "scales": [1.0, 1.1],
                 "conditions": [[3.0, 0.0]], "tuning_trials": 1, "trials": 1}]
    return [{"id": a, "seed": tuning_seed(a, 1), "approach": a, "scales": list(SCALES),
             "conditions": [list(c) for c in so.conditions()], "tuning_trials": TUNING_TRIALS, "trials": TRIALS}
            for a in APPROACHES]


def choose(scores: dict) -> float:
    """The scale with the most tuning successes; ties go to the scale nearest 1 (the recording)."""
    best = max(scores.values())
    return min((s for s, v in scores.items() if v == best), key=lambda s: (abs(s - 1.0), s))


def _replay(approach, fn, duration, scale, gap, yaw, phase, k, seed) -> dict:
    """One ledge replay of fn from start pose (gap cm, yaw deg) with trial seed `seed`; its row."""
    _, ok, info = replay.replay_trial(OBSTACLE, fn, duration, seed, var=so.offset_variation(seed, gap, yaw), log=False)
    return {"approach": approach, "phase": phase, "pitch_scale": float(scale), "gap_cm": float(gap),
            "yaw_deg": float(yaw), "trial": k, "seed": seed, "success": bool(ok), "max_x_m": info["max_x_m"]}


def run(task: dict, out) -> dict:
    a = task["approach"]
    ref = lh.as_recorded(*kl.load_reference(OBSTACLE, a))     # read once, scaled per candidate
    duration = replay.duration_s(ref[0])                      # as the recording experiment replays it
    rows, scores = [], {}
    for s in task["scales"]:
        fn = replay.from_samples(*lh.scale_pitch(*ref, s))
        r = [_replay(a, fn, duration, s, g, y, "tuning", k, tuning_seed(a, k)) for g, y in task["conditions"]
             for k in range(1, task["tuning_trials"] + 1)]
        scores[float(s)] = sum(x["success"] for x in r)
        rows += r
    best = choose(scores)
    fn = replay.from_samples(*lh.scale_pitch(*ref, best))
    rows += [_replay(a, fn, duration, best, g, y, "chosen", k, exp_recording.trial_seed(OBSTACLE, a, k))
             for g, y in task["conditions"] for k in range(1, task["trials"] + 1)]
    path = out.data / f"{a}.parquet"
    logs.write_table(pd.DataFrame(rows), path, metadata={"chosen_pitch_scale": best,
                                                           "tuning_successes": {f"{s:g}": v for s, v in scores.items()},
                                                           "units": {"gap": "cm", "yaw": "deg"}})
    return {"files": [path], "chosen": best}


registry.experiment(Experiment(
    NAME, "beyond the kinesthetic paper: the ledge throws' lift scale searched for robustness to the start pose",
    tasks, run, config={"scales": list(SCALES), "tuning_trials": TUNING_TRIALS, "trials": TRIALS},
    notebook="03-reduced-trials"))


def load(root=None) -> pd.DataFrame:
    """Every replay, one row per (approach, phase, lift scale, start pose, trial)."""
    files = logs.experiment_files(NAME, root)
    df = pd.concat([logs.read_table(f, ["approach", "phase", "pitch_scale", "gap_cm", "yaw_deg", "trial",
                                        "seed", "success"]) for f in files], ignore_index=True)
    df["pitch_scale"] = df.pitch_scale.astype(float).round(6)     # stored as float32: 1.1 -> 1.10000002
    return df


@registry.table("robust-lift", "beyond the kinesthetic paper: tuning successes per lift scale, and the chosen "
                "scale against the recording from every start pose (Table I's seeds)", experiment=NAME)
def lift_table(root=None) -> pd.DataFrame:
    """One row per ledge throw: tuning successes per scale (of 14 start poses x TUNING_TRIALS), the chosen
    scale, and over the 14 start poses with Table I's seeds the successes of the recording (start-offsets)
    and of the chosen scale, at the common pose and in all."""
    df = load(root)
    off = so.load(root)
    off = off[(off.obstacle == OBSTACLE) & (off.variant == "original")]
    rows = []
    for a in APPROACHES:
        g = df[df.approach == a]
        if g.empty:
            continue
        tun = g[g.phase == "tuning"].groupby("pitch_scale").success.agg(["sum", "count"])
        row = {"approach": a}
        for s, r in tun.iterrows():
            row[f"tune_x{s:g}"] = f"{int(r['sum'])}/{int(r['count'])}"
        ch = g[g.phase == "chosen"]
        row["chosen_scale"] = float(ch.pitch_scale.iloc[0])
        rec = off[off.approach == a]
        row["recording_common"], row["chosen_common"] = _count(_common(rec)), _count(_common(ch))
        row["recording_all"], row["chosen_all"] = _count(rec), _count(ch)
        row["chosen_gaps_4of5_cm"] = _range(ch, "gap_cm", "yaw_deg", 0.0, so.NOMINAL_GAP_CM)
        row["chosen_yaws_4of5_deg"] = _range(ch, "yaw_deg", "gap_cm", so.NOMINAL_GAP_CM, 0.0)
        rows.append(row)
    return pd.DataFrame(rows)


def _common(d: pd.DataFrame) -> pd.DataFrame:
    """The rows at the common start pose (3 cm, heading 0)."""
    return d[(d.gap_cm == so.NOMINAL_GAP_CM) & (d.yaw_deg == 0)]


def _count(d: pd.DataFrame) -> str:
    return f"{int(d.success.sum())}/{len(d)}"


def _range(d: pd.DataFrame, col: str, other: str, other_value: float, nominal: float) -> str:
    c = d[d[other] == other_value].groupby(col).success.agg(["sum", "count"])
    return so.tolerated(c.index, c["sum"], c["count"], nominal)


def plot_lift(root=None):
    """Per ledge throw, successes (of 5) against gap and heading: the recording (start-offsets) and its
    chosen lift scale, on Table I's seeds."""
    import matplotlib.pyplot as plt
    df = load(root)
    off = so.load(root)
    off = off[(off.obstacle == OBSTACLE) & (off.variant == "original")]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for i, a in enumerate(APPROACHES):
        ch = df[(df.approach == a) & (df.phase == "chosen")]
        if ch.empty:
            continue
        s = ch.pitch_scale.iloc[0]
        for d, ls, lab in ((off[off.approach == a], ":", f"{a.replace('_', ' ')}, recording"),
                           (ch, "-", f"{a.replace('_', ' ')}, lift x {s:g}")):
            gsum = d[d.yaw_deg == 0].groupby("gap_cm").success.sum()
            ysum = d[d.gap_cm == so.NOMINAL_GAP_CM].groupby("yaw_deg").success.sum()
            axes[0].plot(gsum.index, gsum.values, ls=ls, marker="o", ms=3, color=f"C{i}", label=lab)
            axes[1].plot(ysum.index, ysum.values, ls=ls, marker="o", ms=3, color=f"C{i}")
    axes[0].set_xlabel("gap, nearest point to the face (cm)")
    axes[1].set_xlabel("heading (deg; + head end nearer the face)")
    axes[0].set_ylabel(f"ledge: successes of {TRIALS}")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.legend(loc="upper center", ncol=3, fontsize=7)
    fig.tight_layout(rect=(0, 0, 1, 0.84))
    return fig
