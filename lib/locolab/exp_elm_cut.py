"""Plugin: beyond the ELM gait paper -> experiment "elm-cut", table "elm-cut". Notebook 06.

Most trot controllers that fail (exp_elm) run their 30 s and then do not come back after the power cut:
the learned cycle does not restart from rest, and nothing in the paper's training shows the readout a
restart. Here the paper's trot controller (H = 50, B = 5, 10 s stages) is trained with one power cut of
the evaluation's length (1 s) during training (elm.EpisodeConfig.train_cuts): the servos go limp, RLS
pauses, and training goes on from the rest pose with the teacher's share its schedule has reached. The
cut is placed once in phase 1 (2 s in: the teacher restarts the cycle alone) or 1, 2, 3, 5 or 7 s into
phase 2 (teacher's share 0.9 ... 0.3 when it starts). Against it, the same seeds trained the paper's way.
Every run is judged by exp_elm's evaluation (30 s run, 1 s power cut, 10 s of recovery; gait_eval).
Seeds 920-979, used for nothing else (the placements were first tried on seeds 800-919, not committed).
The placement that did best there, p2+2s, chosen before seeds 920-979 were run, is also run on the paper
experiment's reported trot seeds 0-9, beside the same seeds trained the paper's way on the same machine (the
late0ms runs below; data/elm's own were written on another machine, whose arithmetic differs: `reported`).

Second part, on the evaluation's cut (every controller trained the paper's way): does a controller come
back or not, whatever the moment of the cut? The 30 s run is lengthened by LATE_S (0 to 4/5 of a gait
period, so the power goes at five phases of the cycle), on the held-out trot seeds 300-329 and the
reported 0-9; lengthened by 0 the run has the configuration of exp_elm's own (heldout-H50-B5-T10-s<seed>,
trot-H50-B5-T10-s<seed>).

Tasks: <cut>-s<seed> and late<ms>ms-s<seed>; data/elm-cut/runs/<task id>.parquet (exp_elm's compact log,
every COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import elm, exp_elm, paths, registry
from .registry import Experiment

NAME = "elm-cut"
DATA = paths.DATA / NAME
H, B = 50, 5                     # the paper's trot controller
TRAIN_S = 10.0                   # s per stage (the paper's trot)
SEEDS = range(920, 980)
REPORTED_SEEDS = range(10)       # exp_elm's trot seeds
CHOSEN = "p2+2s"                 # chosen on the exploration seeds 800-919, run on REPORTED_SEEDS too
COMPACT_EVERY = 18               # the runs' logs keep every 18th controller step (4 per gait period; the data budget)
# name -> start of the training cut, s after the start of phase 1 (None: the paper's training, no cut)
CUTS = {"none": None, "p1+2s": 2.0, "p2+1s": 11.0, "p2+2s": 12.0, "p2+3s": 13.0, "p2+5s": 15.0, "p2+7s": 17.0}
# the second part: the evaluation's cut later by these times (s): 0, 1/5 ... 4/5 of the 1.7 Hz gait period
LATE_S = tuple(round(k / 5 / exp_elm.FREQ_HZ, 3) for k in range(5))
LATE_SEEDS = tuple(range(300, 330)) + tuple(REPORTED_SEEDS)
SUMMARY_COLS = ["id", "cut", "cut_at_s", "teacher_share_at_cut", "late_s", "seed", "kind", "stable", "rec_upright",
                "train_mse_last_period", "run_shape_corr", "rec_shape_corr", "run_speed_m_s"]
EVALS = ("train_mse_last_period", "run_shape_corr", "rec_shape_corr", "run_speed_m_s")   # gait_eval's, per run


def teacher_share_at(cut_at_s: float | None) -> float:
    """The teacher's share of the motor command when the cut starts (1 in phase 1; nan without a cut)."""
    if cut_at_s is None:
        return float("nan")
    if cut_at_s < TRAIN_S:
        return 1.0
    return elm.teacher_share((cut_at_s - TRAIN_S) / TRAIN_S)


def task_id(cut: str, seed: int) -> str:
    return f"{cut}-s{seed}"


def late_id(late_s: float, seed: int) -> str:
    return f"late{round(late_s * 1000)}ms-s{seed}"


def tasks(quick: bool) -> list[dict]:
    out = []
    for cut, at in CUTS.items():
        for seed in SEEDS:
            t = dict(id=task_id(cut, seed), seed=int(seed), experiment="cut", cut=cut, gait="trot", H=H, B=B,
                     train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY)
            if at is not None:
                t["train_cuts"] = [at]
            out.append(t)
    for seed in REPORTED_SEEDS:
        out.append(dict(id=task_id(CHOSEN, seed), seed=int(seed), experiment="cut", cut=CHOSEN, gait="trot", H=H,
                        B=B, train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY, train_cuts=[CUTS[CHOSEN]]))
    for late in LATE_S:
        for seed in LATE_SEEDS:
            out.append(dict(id=late_id(late, seed), seed=int(seed), experiment="cut", cut="none", gait="trot", H=H,
                            B=B, train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY, run_s=30.0 + late,
                            late_s=late))
    if quick:        # one cut in each phase, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["seed"] == SEEDS[0] and t["cut"] in ("p1+2s", "p2+2s")]
    return out


def run(task: dict, out) -> dict:
    cuts = tuple(float(c) for c in task.get("train_cuts", ()))
    return exp_elm.run(task, out, body={"train_cuts": cuts} if cuts else None)


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        at = CUTS[t["cut"]]
        return {"cut": t["cut"], "cut_at_s": np.nan if at is None else at, "teacher_share_at_cut": teacher_share_at(at),
                "late_s": float(t.get("late_s", 0.0)), "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, EVALS, row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot trained with a power cut during training: does it teach the controller to come back?",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "train_s_per_stage": TRAIN_S, "seeds": f"{SEEDS[0]}-{SEEDS[-1]}",
            "cuts_s_after_phase1_start": {k: v for k, v in CUTS.items()}, "cut_s": exp_elm.CUT_S,
            "reported_seeds": f"{REPORTED_SEEDS[0]}-{REPORTED_SEEDS[-1]} with {CHOSEN} only",
            "late_s": list(LATE_S), "late_seeds": "300-329 and 0-9",
            "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def training_runs(summary: pd.DataFrame) -> pd.DataFrame:
    """The first part's runs (training cuts and their baseline), without the late-cut runs."""
    return summary[~summary["id"].str.startswith("late")]


def seed_classes(runs: pd.DataFrame, by: str, values, seeds, prefix: str) -> pd.DataFrame:
    """One row per seed of `seeds`: the outcome (gait_eval's kind) of its run at each of `values` of column
    `by` (s; columns <prefix>_<ms>ms), the number of those stable, and the seed's class: "always" (stable at
    every value), "never", "sometimes"; "no 30 s gait" where no run keeps the gait through the 30 s (fixed
    point or erratic before any cut)."""
    runs = runs.assign(**{by: runs[by].astype(np.float64).round(3)})      # stored as float32
    piv = runs.pivot_table(index="seed", columns=by, values="kind", aggfunc="first")
    piv = piv.reindex(index=list(seeds), columns=list(values))
    out = pd.DataFrame({"seed": piv.index})
    for v in values:
        out[f"{prefix}_{round(v * 1000)}ms"] = piv[v].to_numpy()
    kinds = piv.to_numpy()
    out["stable"] = (kinds == "stable").sum(axis=1)
    ran = ((kinds == "stable") | (kinds == "no_return")).all(axis=1)
    out["returns"] = np.where(~ran, "no 30 s gait", np.where(out["stable"] == len(values), "always",
                                                              np.where(out["stable"] == 0, "never", "sometimes")))
    return out


def late_runs(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The second part's runs by seed_classes: the evaluation's cut LATE_S later (columns late_<ms>ms)."""
    s = load_summary() if summary is None else summary
    return seed_classes(s[s["id"].str.startswith("late")], "late_s", LATE_S, LATE_SEEDS, "late")


def late_summary(late: pd.DataFrame | None = None) -> tuple[pd.DataFrame, pd.Series]:
    """Of the seeds whose controller keeps the gait through the 30 s run: per moment of the evaluation's cut
    (s later than exp_elm's), how many come back; and the seeds per class of late_runs ("always" ...)."""
    late = late_runs() if late is None else late
    ran = late[late["returns"] != "no 30 s gait"]
    rows = [{"late_s": x, "late_period": round(x * exp_elm.FREQ_HZ, 2), "seeds": len(ran),
             "returned": int((ran[f"late_{round(x * 1000)}ms"] == "stable").sum())} for x in LATE_S]
    classes = late["returns"].value_counts().reindex(["always", "sometimes", "never", "no 30 s gait"], fill_value=0)
    return pd.DataFrame(rows), classes


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per cut placement: when it starts (s into training), the teacher's share then, stable / seeds with a 95 %
    Wilson interval, the failures by kind; and against the paper's training on the same seeds, the seeds
    stable with the cut only and without it only, with McNemar's exact two-sided p on those (a binomial
    test; a large p: no detectable difference)."""
    from .elm_figures import paired_rates
    s = training_runs(load_summary() if summary is None else summary)
    s = s[s["seed"].isin(SEEDS)]

    def row(cut):
        at = CUTS[cut]
        return {"cut": cut, "cut_at_s": "-" if at is None else f"{at:g}",
                "teacher_share": "-" if at is None else f"{teacher_share_at(at):.1f}"}
    return paired_rates(s, "cut", CUTS, "none", row, names=("only_cut", "only_none"), digits=3)


def reported(summary: pd.DataFrame | None = None, elm_summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The reported trot seeds 0-9, seed by seed: the outcome trained the paper's way as committed in
    data/elm (exp_elm's trot runs, written on another machine), the same runs as this experiment's machine
    computed them (its late0ms runs: the same configuration), and with the CHOSEN training cut."""
    s = load_summary() if summary is None else summary
    e = exp_elm.load_summary() if elm_summary is None else elm_summary
    rep = s["seed"].isin(REPORTED_SEEDS)
    out = pd.DataFrame({"seed": list(REPORTED_SEEDS)})
    for col, runs in (("paper_training_data_elm", e[e["experiment"] == "trot"]),
                      ("paper_training", s[rep & (s["id"].str.startswith(f"late{round(LATE_S[0] * 1000)}ms-"))]),
                      (f"with_cut_{CHOSEN}", s[rep & (s["cut"] == CHOSEN)])):
        out[col] = runs.set_index("seed")["kind"].reindex(out["seed"]).to_numpy()
    return out


TABLE_COLS = ["cut", "cut_at_s", "teacher_share", "seeds", "n", "stable_seeds", "paper_value"]


@registry.table(NAME, "ELM trot trained with a power cut during training: stable seeds per cut placement",
                experiment=NAME)
def elm_cut_table() -> pd.DataFrame:
    r = rates()
    pv = "not in the paper (its training has no power cut; its controllers return after one)"
    t = pd.DataFrame({"cut": r["cut"], "cut_at_s": r["cut_at_s"], "teacher_share": r["teacher_share"],
                      "seeds": [f"{SEEDS[0]}-{SEEDS[-1]}"] * len(r), "n": r["seeds"], "stable_seeds": r["stable"],
                      "paper_value": pv})
    rep = reported()
    for col, cut in (("paper_training", "none"), (f"with_cut_{CHOSEN}", CHOSEN)):     # both on this machine
        t.loc[len(t)] = {"cut": cut, "cut_at_s": "-" if CUTS[cut] is None else f"{CUTS[cut]:g}",
                         "teacher_share": "-" if CUTS[cut] is None else f"{teacher_share_at(CUTS[cut]):.1f}",
                         "seeds": f"{REPORTED_SEEDS[0]}-{REPORTED_SEEDS[-1]}", "n": len(rep),
                         "stable_seeds": int((rep[col] == "stable").sum()),
                         "paper_value": "the issue's target: every seed stable"}
    return t[TABLE_COLS]


def plot(summary: pd.DataFrame | None = None):
    """Per cut placement, the 60 seeds by outcome (gait_eval's kinds), stacked; the paper's training first."""
    import matplotlib.pyplot as plt
    from .gait_eval import KIND_COLORS, KINDS
    s = training_runs(load_summary() if summary is None else summary)
    s = s[s["seed"].isin(SEEDS)]
    names = [c for c in CUTS if (s["cut"] == c).any()]
    labels = ["paper: no cut" if c == "none" else
              f"{c}\n(share {teacher_share_at(CUTS[c]):.1f})" for c in names]
    fig, ax = plt.subplots(figsize=(9, 3.6))
    bottom = np.zeros(len(names))
    for kind in KINDS:
        n = np.array([int(((s["cut"] == c) & (s["kind"] == kind)).sum()) for c in names])
        ax.bar(range(len(names)), n, bottom=bottom, color=KIND_COLORS[kind], label=kind.replace("_", " "))
        bottom += n
    ax.set_xticks(range(len(names)), labels, fontsize=8)
    ax.set_ylabel(f"seeds (of {len(SEEDS)})")
    ax.set_xlabel("where the 1 s training cut starts: p1/p2 = training phase 1/2, s into it "
                  "(the teacher's share of the command then)", fontsize=8)
    ax.set_title(f"ELM trot H = {H}, B = {B}, {TRAIN_S:g} s stages, seeds {SEEDS[0]}-{SEEDS[-1]}: "
                 "outcome after the 30 s run and the evaluation's power cut", fontsize=9)
    ax.legend(fontsize=7, loc="lower right", ncol=4)
    fig.tight_layout()
    return fig
