"""Plugin: beyond the ELM gait paper -> experiment "elm-cutlen", table "elm-cutlen". Notebook 06.

The paper powers the motors off and on again without saying for how long; our evaluation cuts them for
exp_elm.CUT_S = 1 s, long enough for the limp robot to come to rest. Most trot controllers that fail do not
come back after that cut (*no return*). Is that a property of the controllers or of the cut's length? The
paper's trot controller (H = 50, B = 5, 10 s stages, P = I) is trained the paper's way and the evaluation's cut
lasts CUT_LENGTHS_S, on the seeds of elm-cut's late cuts (the held-out 300-329 and the reported 0-9). Up to the
cut the runs of a seed are one and the same run; the 1 s run has the configuration of exp_elm's own
(heldout-H50-B5-T10-s<seed>, trot-H50-B5-T10-s<seed>) and of elm-cut's late0ms-s<seed>.

Second part, decided before it was run: the two findings together. elm-ridge's weak ridge (P = 1000 I) took away
most erratic and fixed-point failures, and a short cut most no-return ones. On COMBINED_SEEDS, used for nothing
else, the controller is trained from P = I and from P = 1000 I and cut for SHORT_CUT_S.

Tasks: cut<ms>ms-s<seed> and short-p<p0>-s<seed>; data/elm-cutlen/runs/<task id>.parquet (exp_elm's compact
log, every COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import pandas as pd

from . import exp_elm, exp_elm_cut, exp_elm_ridge, paths, registry
from .registry import Experiment

NAME = "elm-cutlen"
DATA = paths.DATA / NAME
H, B = 50, 5                     # the paper's trot controller
TRAIN_S = 10.0                   # s per stage (the paper's trot)
CUT_LENGTHS_S = (0.25, 0.5, 1.0, 2.0)    # how long the motors are off (s); exp_elm.CUT_S = 1 s is ours
SEEDS = exp_elm_cut.LATE_SEEDS   # held-out 300-329 and reported 0-9
SHORT_CUT_S = 0.25
COMBINED_SEEDS = range(1400, 1450)
COMBINED_P0S = (exp_elm_ridge.PAPER_P0, exp_elm_ridge.WEAKEST_P0)
COMPACT_EVERY = 288              # the logs keep every 288th controller step (one per 4 gait periods; the data budget)
SUMMARY_COLS = ["id", "part", "cut_s", "p0", "seed", "kind", "stable", "rec_upright", *exp_elm_cut.EVALS]


def task_id(cut_s: float, seed: int) -> str:
    return f"cut{round(cut_s * 1000)}ms-s{seed}"


def tasks(quick: bool) -> list[dict]:
    base = dict(experiment="cutlen", gait="trot", H=H, B=B, train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY)
    out = [dict(base, id=task_id(c, seed), part="lengths", seed=int(seed), cut_s=c, p0=1.0)
           for c in CUT_LENGTHS_S for seed in SEEDS]
    out += [dict(base, id=f"short-{exp_elm_ridge.p0_tag(p0)}-s{seed}", part="combined", seed=int(seed),
                 cut_s=SHORT_CUT_S, p0=p0) for p0 in COMBINED_P0S for seed in COMBINED_SEEDS]
    if quick:        # the shortest and ours on one seed, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["part"] == "lengths" and t["seed"] == SEEDS[0] and t["cut_s"] in (CUT_LENGTHS_S[0], exp_elm.CUT_S)]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out, body={"p0": float(task["p0"])})


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        return {"part": t["part"], "cut_s": float(t["cut_s"]), "p0": float(t["p0"]),
                "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, exp_elm_cut.EVALS, row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot: the evaluation's power cut 0.25 to 2 s long: does the controller's return depend on it?",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "train_s_per_stage": TRAIN_S, "cut_lengths_s": list(CUT_LENGTHS_S),
            "seeds": "300-329 and 0-9", "freq_hz": exp_elm.FREQ_HZ, "short_cut_s": SHORT_CUT_S,
            "combined_seeds": f"{COMBINED_SEEDS[0]}-{COMBINED_SEEDS[-1]}", "combined_p0": list(COMBINED_P0S)},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def by_seed(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per seed (exp_elm_cut.seed_classes): the outcome at each cut length (columns cut_<ms>ms), how
    many are stable, and the seed's class ("always": back after every length, "sometimes", "never", "no 30 s
    gait")."""
    s = load_summary() if summary is None else summary
    return exp_elm_cut.seed_classes(s[s["part"] == "lengths"], "cut_s", CUT_LENGTHS_S, SEEDS, "cut")


def per_length(table: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per cut length, of the seeds whose controller trots through the 30 s: how many come back; of those,
    how many did not come back after our 1 s cut; and how many came back after 1 s but not after this length."""
    t = by_seed() if table is None else table
    ran = t[t["returns"] != "no 30 s gait"]
    ours = ran[f"cut_{round(exp_elm.CUT_S * 1000)}ms"] == "stable"
    rows = []
    for c in CUT_LENGTHS_S:
        back = ran[f"cut_{round(c * 1000)}ms"] == "stable"
        rows.append({"cut_s": c, "seeds": len(ran), "returned": int(back.sum()),
                     "returned_not_after_1s": int((back & ~ours).sum()),
                     "not_returned_after_1s_only": int((~back & ours).sum())})
    return pd.DataFrame(rows)


def combined(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The second part: per start (P = I, P = 1000 I) with the SHORT_CUT_S cut on COMBINED_SEEDS, stable /
    seeds with a 95 % Wilson interval and the failures by kind; against P = I on the same seeds, the seeds
    stable with one start only and McNemar's exact p."""
    from .elm_figures import paired_rates
    s = load_summary() if summary is None else summary
    return paired_rates(s[s["part"] == "combined"], "p0", COMBINED_P0S, exp_elm_ridge.PAPER_P0,
                        lambda p0: {"p0": f"{p0:g}", "cut_s": SHORT_CUT_S})


TABLE_COLS = ["cut_s", "seeds", "n", "returned", "paper_value"]


@registry.table(NAME, "ELM trot: seeds whose gait returns after a power cut of each length", experiment=NAME)
def elm_cutlen_table() -> pd.DataFrame:
    p = per_length()
    return pd.DataFrame({"cut_s": p["cut_s"], "seeds": "300-329 and 0-9 that trot the 30 s", "n": p["seeds"],
                         "returned": p["returned"],
                         "paper_value": "not stated (the paper's controllers return after its cut)"})[TABLE_COLS]
