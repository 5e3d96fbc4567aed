"""Beyond the paper: the beam approaches over a gap.

The kinesthetic paper's closing section: "Other obstacles we will investigate include those commonly
found in USAR scenarios, such as gaps, narrow conduits, pipe junctions, etc." Here the obstacle is a
trench (`snake_worlds.gap_model`): two platforms, tops at floor level, WIDTHS_CM apart, GAP_DEPTH_M
deep, lying where the beam lay, across the snake's way; the snake starts as before the beam. A run
succeeds as a beam run does, once every module is beyond the far edge, with none down in the trench; a
module that falls in stays in (the trench is six body diameters deep).

Three variants; the first two as in ledge-heights:
- replayed: each beam recording of notebook 01, unchanged, over every width, with Table I's five beam
  trial seeds (the same start-pose, friction and servo variation);
- re-recorded: on every width the scripted operator records the approach anew (the beam's intent
  numbers and recording seeds and retries; the person now waits for the tail past *this* gap's far
  edge), and that recording is replayed five times there;
- tuned: the intent searched anew over TUNE_WIDTHS_CM gaps (`tune`: the beam's intent family with higher
  lifts and wider swings, each candidate recorded through the master and replayed on tuning seeds that
  no trial uses), then recorded and replayed on every width as re-recorded is. Roll is not tuned: a
  rolling body is a wheel of the body's radius and drops into any gap wider than its 5.1 cm diameter.

One task per approach and variant runs every width; it writes data/gaps/<approach>-<variant>.parquet,
one row per width and trial (for re-recordings each width's recording attempts are in the metadata).
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from . import exp_ledge_heights as lh, exp_recording, kinesthetic, kinesthetic_log as kl, logs, paths, registry, replay
from . import operator as op
from . import snake_worlds as sw
from .registry import Experiment

NAME = "gaps"
OBSTACLE = "beam"                    # the beam's approaches, intents, seeds and start pose
WIDTHS_CM = tuple(range(2, 21, 2))   # 2 to 20 cm; a module is 5.1 cm across, 6.4 cm long
TRIALS = exp_recording.N_TRIALS
REPLAYED, RERECORDED, TUNED = "replayed", "re-recorded", "tuned"
VARIANTS = (REPLAYED, RERECORDED, TUNED)


# the tuned variant: an intent searched over a range of gaps
TUNE_WIDTHS_CM = (6, 10, 14)         # from where the beam intents cross to beyond where any does
TUNE_BUDGET = 20
TUNE_REPLAYS = 2                     # replays per width of each candidate's recording
# the beam's search space (operator_tuning.GRID) with higher lifts and wider swings
TUNE_GRID = {"f_hz": (0.15, 0.2, 0.3), "amp_pitch": (0.5, 0.7, 0.9), "amp_yaw": (0.7, 1.0, 1.2),
             "k": (0.6, 0.8, 1.0), "phi": (math.pi / 2, -math.pi / 2)}
TUNE_FLOP_GRID = {"lift": (0.8, 1.1, 1.4), "swing": (0.6, -0.6)}
# (a first search, scored on one 14 cm gap alone with a recording and 3 replays, scored 0 of 4 on all
# 30 candidates of every approach: no signal to search on; a second, which scored one recording's live
# outcome and one replay per width without the person's retries, scored the beam's flop numbers 0 of 6
# though they cross 10 cm in 5 of 5 trials: the score now follows the trials' own path)


def tune_candidates(approach: str, n: int) -> list[dict]:
    """The first n of the approach's seeded order over TUNE_GRID; the beam's own numbers go first."""
    grid = dict(TUNE_GRID, **(TUNE_FLOP_GRID if approach == "flop" else {}))
    keys = sorted(grid)
    allc = [dict(zip(keys, v)) for v in itertools.product(*(grid[k] for k in keys))]
    beam = op.approach_params(OBSTACLE, approach)
    first = {k: beam[k] for k in keys}
    rng = np.random.default_rng(7000 + kl.APPROACHES.index(approach))
    rest = [allc[i] for i in rng.permutation(len(allc)) if allc[i] != first]
    return ([first] + rest)[:n]


def tune_score(approach: str, params: dict, widths_cm=TUNE_WIDTHS_CM) -> tuple[int, list]:
    """A candidate's score, as the variant will use it: on each width, the operator records as for a
    trial (`record_until_up`, again while the slave did not get over live) from tuning seed 0, and that
    recording is replayed under tuning seeds 1 and TUNE_REPLAYS; the score counts the replays that
    succeed (of TUNE_REPLAYS per width). Tuning seeds are disjoint from the trials'. Returns (score, one
    dict per width)."""
    n, per_width = 0, []
    for w in widths_cm:
        ref, _, attempts = exp_recording.record_until_up(
            OBSTACLE, approach, seed=exp_recording.tuning_seed(OBSTACLE, approach, 0), params=params,
            gap_m=w / 100.0)
        t, th = ref["time_s"].to_numpy(), ref[kl.JOINT_COLS].to_numpy()
        fn, dur = replay.from_samples(t, th), replay.duration_s(t)
        oks = [bool(replay.replay_trial(OBSTACLE, fn, dur, exp_recording.tuning_seed(OBSTACLE, approach, k),
                                        log=False, model=sw.gap_model(w / 100.0))[1])
               for k in range(1, TUNE_REPLAYS + 1)]
        n += sum(oks)
        per_width.append({"width_cm": w, "recordings": len(attempts),
                          "live_success": attempts[-1]["live_success"], "replays_ok": sum(oks)})
    return n, per_width


def tune(approach: str, budget: int = TUNE_BUDGET) -> tuple[dict, list]:
    """Search the intent over TUNE_WIDTHS_CM (`tune_score`): the first candidate with a full score wins,
    else the best (the first of equals). Returns (chosen params, the search log)."""
    log, best = [], (-1, None)
    for i, c in enumerate(tune_candidates(approach, budget)):
        n, per_width = tune_score(approach, c)
        log.append({"i": i, "params": c, "score": n, "widths": per_width})
        if n > best[0]:
            best = (n, c)
        if n == TUNE_REPLAYS * len(TUNE_WIDTHS_CM):
            break
    return best[1], log


def task_id(approach: str, variant: str) -> str:
    return f"{approach}-{variant}"


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": task_id("pinch", REPLAYED), "seed": exp_recording.trial_seed(OBSTACLE, "pinch", 1),
                 "approach": "pinch", "variant": REPLAYED, "widths_cm": [8], "trials": 1}]
    # the tuned tasks, the longest, first
    return [{"id": task_id(a, v), "seed": exp_recording._seed(OBSTACLE, a), "approach": a, "variant": v,
             "widths_cm": list(WIDTHS_CM), "trials": TRIALS}
            for v in (TUNED, REPLAYED, RERECORDED) for a in kl.APPROACHES if not (v == TUNED and a == "roll")]


def trial(approach: str, variant: str, width_cm: float, k: int, reference) -> dict:
    """Trial k (1..5) of one approach over a gap width_cm (cm) wide, replaying reference (t_s,
    theta_rad); returns its row (the final state included, for rendering)."""
    t, th = reference
    w = width_cm / 100.0
    seed = exp_recording.trial_seed(OBSTACLE, approach, k)
    model = sw.gap_model(w)               # afresh: a trial scales its model's friction and gains
    _, ok, info = replay.replay_trial(OBSTACLE, replay.from_samples(t, th), replay.duration_s(t), seed,
                                      log=False, model=model, keep_states=1)
    q = info["states"][-1][1]
    row = {"approach": approach, "variant": variant, "width_cm": float(width_cm), "width_m": w, "trial": k,
           "seed": seed, "success": bool(ok), "fell_in": bool(info["fell_in"]), "min_x_m": info["min_x_m"],
           "max_x_m": info["max_x_m"], "duration_s": float(t[-1])}
    row.update({f"qpos_{i:02d}": float(x) for i, x in enumerate(q)})
    return row


def run(task: dict, out) -> dict:
    a, v = task["approach"], task["variant"]
    units = {"width": "m (width_cm: cm)", "x": "m, from the near edge", "duration_s": "s, of the replayed recording",
             "qpos": "final state, MuJoCo qpos"}
    rows, meta = [], {"variant": v, "units": units}
    if v in (RERECORDED, TUNED):
        params = None
        if v == TUNED:
            params, search = tune(a)
            meta.update({"params": params, "search": search, "tune_widths_cm": list(TUNE_WIDTHS_CM)})
        recordings = {}
        for w in task["widths_cm"]:
            ref, info, attempts = exp_recording.record_until_up(OBSTACLE, a, gap_m=w / 100.0, params=params)
            t, th = ref["time_s"].to_numpy(), ref[kl.JOINT_COLS].to_numpy()
            recordings[f"{w:g}"] = {"attempts": attempts, "duration_s": float(t[-1])}
            rows += [trial(a, v, w, k, (t, th)) for k in range(1, task["trials"] + 1)]
        meta["recordings"] = recordings
    elif v == REPLAYED:
        ref = lh.as_recorded(*kl.load_reference(OBSTACLE, a))
        rows = [trial(a, v, w, k, ref) for w in task["widths_cm"] for k in range(1, task["trials"] + 1)]
        meta["reference"] = f"data/recording/reference/{OBSTACLE}-{a}.parquet"
    else:
        raise ValueError(f"task {task['id']}: unknown variant {v!r} (known: {', '.join(VARIANTS)})")
    path = out.data / f"{task['id']}.parquet"
    logs.write_table(pd.DataFrame(rows), path, metadata=meta)
    return {"files": [path], "successes": sum(r["success"] for r in rows)}


registry.experiment(Experiment(
    NAME, "beyond the kinesthetic paper: the beam approaches over gaps 2-20 cm wide",
    tasks, run, config={"widths_cm": list(WIDTHS_CM), "trials": TRIALS, "depth_m": sw.GAP_DEPTH_M},
    notebook="03-reduced-trials"))


def _folder(root=None):
    return (paths.REPO if root is None else root) / "data" / NAME


def _in_order(df: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """df sorted by the columns by, approaches and variants in the paper's (and VARIANTS') order."""
    key = {"approach": {a: i for i, a in enumerate(kl.APPROACHES)}, "variant": {v: i for i, v in enumerate(VARIANTS)}}
    return df.sort_values(by, key=lambda c: c.map(key[c.name]) if c.name in key else c, ignore_index=True)


def off_platforms(df: pd.DataFrame) -> pd.Series:
    """Whether each trial's head ended beyond the platforms' extent: round the trench's end (|y| beyond
    its half length) or off a platform's outer end (m, from the final qpos). The world is made larger
    than any motion travels (sw.GAP_LENGTH_M, sw.PLATFORM_DEPTH_M): the table reports this as a check."""
    x, y = df["qpos_00"], df["qpos_01"]
    return ((y.abs() > sw.GAP_LENGTH_M / 2) | (x > df["width_cm"] / 100 + sw.PLATFORM_DEPTH_M)
            | (x < sw.NEAR_FACE_X_M - sw.PLATFORM_DEPTH_M))


def load(root=None) -> pd.DataFrame:
    """Every trial, one row per (approach, variant, width, trial). success is the judge's: every module
    beyond the far edge, as on the beam, and none down in the trench; off_platforms: the head ended
    beyond the platforms' extent."""
    cols = ["approach", "variant", "width_cm", "trial", "seed", "success", "fell_in", "min_x_m", "max_x_m",
            "duration_s", "qpos_00", "qpos_01"]
    df = pd.concat([logs.read_table(f, cols) for f in logs.experiment_files(NAME, root)], ignore_index=True)
    df["off_platforms"] = off_platforms(df)
    return df


def recordings(root=None) -> pd.DataFrame:
    """The recordings made over the gaps (re-recorded and tuned): one row per approach, variant and width, with the number of recordings the operator
    needed, whether the last one got the slave over live, and its duration (s)."""
    rows = []
    for f in logs.experiment_files(NAME, root):
        meta = logs.read_metadata(f)
        if "recordings" not in meta:
            continue
        a = f.name[: -len(f"-{meta['variant']}.parquet")]
        for w, r in meta["recordings"].items():
            rows.append({"approach": a, "variant": meta["variant"], "width_cm": float(w), "recordings": len(r["attempts"]),
                         "live_success": bool(r["attempts"][-1]["live_success"]), "duration_s": r["duration_s"]})
    return _in_order(pd.DataFrame(rows), ["approach", "variant", "width_cm"])


def search(approach: str, root=None) -> pd.DataFrame:
    """The tuned variant's search: one row per candidate tried, its numbers and score (`tune_score`, of
    TUNE_REPLAYS per width of TUNE_WIDTHS_CM)."""
    folder = _folder(root)
    meta = logs.read_metadata(folder / f"{task_id(approach, TUNED)}.parquet")
    return pd.DataFrame([{"i": r["i"], **r["params"], "score": r["score"]} for r in meta["search"]])


def tuned_params(root=None) -> pd.DataFrame:
    """The intent numbers chosen on the gap beside the beam's own, one row per tuned approach."""
    folder = _folder(root)
    rows = []
    for a in kl.APPROACHES:
        f = folder / f"{task_id(a, TUNED)}.parquet"
        if f.exists():
            meta = logs.read_metadata(f)
            beam = op.approach_params(OBSTACLE, a)
            gaps = "+".join(f"{w:g}" for w in meta["tune_widths_cm"]) + " cm gaps"
            for src, p in (("beam", {k: beam[k] for k in meta["params"]}), (gaps, meta["params"])):
                rows.append({"approach": a, "tuned_on": src, **p, "candidates": len(meta["search"]),
                             "best_score": max(r["score"] for r in meta["search"])})
    return pd.DataFrame(rows)


@registry.table("gaps", "beyond the kinesthetic paper: successes/trials of the beam approaches per gap "
                "width", experiment=NAME)
def gaps_table(root=None) -> pd.DataFrame:
    """One row per approach and variant; a column per width (cm) holding successes/trials (`load`); up_to_cm: every
    gap up to this width (cm) crossed in at least 4 of 5 trials; widest_4of5_cm: the widest gap crossed
    in at least 4 of 5 (nan if none); fell_in: the trials that ended in the trench; left_platforms: the
    trials whose head ended off the platforms (`off_platforms`; 0 unless a motion outran the world)."""
    df = load(root)
    rows = []
    for (a, v), g in df.groupby(["approach", "variant"], sort=False):
        row = {"approach": a, "variant": v}
        widest = up_to = np.nan
        unbroken = True
        for w, gw in g.groupby("width_cm"):
            k, n = int(gw.success.sum()), len(gw)
            row[f"{w:g}cm"] = f"{k}/{n}"
            if k >= 0.8 * n:
                widest = w
                up_to = w if unbroken else up_to
            else:
                unbroken = False
        row["up_to_cm"] = up_to
        row["widest_4of5_cm"] = widest
        row["fell_in"] = f"{int(g.fell_in.sum())}/{len(g)}"
        row["left_platforms"] = int(g.off_platforms.sum())
        rows.append(row)
    return _in_order(pd.DataFrame(rows), ["approach", "variant"])


def plot_gaps(root=None):
    """Successes (of 5) against gap width, a line per approach, one panel per variant."""
    import matplotlib.pyplot as plt
    df = load(root)
    fig, axes = plt.subplots(1, len(VARIANTS), figsize=(13, 3.4), sharey=True)
    titles = {REPLAYED: "beam recordings, replayed unchanged", RERECORDED: "beam intent, recorded anew on each gap",
              TUNED: "intent searched on " + "/".join(f"{w:g}" for w in TUNE_WIDTHS_CM) + " cm, recorded on each gap"}
    for ax, v in zip(axes, VARIANTS):
        g = df[df.variant == v]
        for i, a in enumerate(kl.APPROACHES):
            ga = g[g.approach == a].groupby("width_cm").success.sum()
            ax.plot(ga.index, ga.values, marker="o", ms=3, color=f"C{i}", label=a.replace("_", " "))
        ax.set_title(titles[v], fontsize=9)
        ax.set_xlabel("gap width (cm)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"crossed, of {TRIALS}")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def final_poses(approach: str, widths_cm, variant: str = REPLAYED, trial_k: int = 1, root=None):
    """Renders of the final pose of one trial over each of several gap widths (None without GL)."""
    from .recording_figures import CAM, _grid, _render_many
    folder = _folder(root)
    full = logs.read_table(folder / f"{task_id(approach, variant)}.parquet")
    ims, titles = [], []
    for w in widths_cm:
        r = full[(full.width_cm == w) & (full.trial == trial_k)].iloc[0]
        q = [r[c] for c in full.columns if c.startswith("qpos_")]
        ims += _render_many(OBSTACLE, [q], CAM[OBSTACLE], 360, 270, model=sw.gap_model(w / 100.0))
        what = "crossed" if r["success"] else ("in the trench" if r["fell_in"] else "short of the far edge")
        titles.append(f"{w:g} cm: {what}")
    if all(i is None for i in ims):
        return None
    return _grid(ims, titles, len(ims), (3.6 * len(ims), 3.2))
