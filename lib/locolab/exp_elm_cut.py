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

Tasks: <cut>-s<seed>; data/elm-cut/runs/<task id>.parquet (exp_elm's compact log, every COMPACT_EVERY-th
step) and summary.parquet.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import elm, exp_elm, paper, paths, registry
from .registry import Experiment

NAME = "elm-cut"
DATA = paths.DATA / NAME
H, B = 50, 5                     # the paper's trot controller
TRAIN_S = 10.0                   # s per stage (the paper's trot)
SEEDS = range(920, 980)
COMPACT_EVERY = 18               # the runs' logs keep every 18th controller step (4 per gait period; the data budget)
# name -> start of the training cut, s after the start of phase 1 (None: the paper's training, no cut)
CUTS = {"none": None, "p1+2s": 2.0, "p2+1s": 11.0, "p2+2s": 12.0, "p2+3s": 13.0, "p2+5s": 15.0, "p2+7s": 17.0}
SUMMARY_COLS = ["id", "cut", "cut_at_s", "teacher_share_at_cut", "seed", "kind", "stable", "rec_upright",
                "train_mse_last_period", "run_shape_corr", "rec_shape_corr", "run_speed_m_s"]


def teacher_share_at(cut_at_s: float | None) -> float:
    """The teacher's share of the motor command when the cut starts (1 in phase 1; nan without a cut)."""
    if cut_at_s is None:
        return float("nan")
    if cut_at_s < TRAIN_S:
        return 1.0
    return elm.teacher_share((cut_at_s - TRAIN_S) / TRAIN_S)


def task_id(cut: str, seed: int) -> str:
    return f"{cut}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    out = []
    for cut, at in CUTS.items():
        for seed in SEEDS:
            t = dict(id=task_id(cut, seed), seed=int(seed), experiment="cut", cut=cut, gait="trot", H=H, B=B,
                     train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY)
            if at is not None:
                t["train_cuts"] = [at]
            out.append(t)
    if quick:        # one cut in each phase, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["seed"] == SEEDS[0] and t["cut"] in ("p1+2s", "p2+2s")]
    return out


def run(task: dict, out) -> dict:
    cuts = tuple(float(c) for c in task.get("train_cuts", ()))
    return exp_elm.run(task, out, body={"train_cuts": cuts} if cuts else None)


def summary_frame(data_dir) -> pd.DataFrame:
    rows = []
    for meta in exp_elm.run_metadata(data_dir):
        t, ev = meta["task"], meta["eval"]
        at = CUTS[t["cut"]]
        rows.append({"id": t["id"], "cut": t["cut"], "cut_at_s": np.nan if at is None else at,
                     "teacher_share_at_cut": teacher_share_at(at), "seed": t["seed"], "kind": ev["kind"],
                     "stable": bool(ev["stable"]), "rec_upright": bool(ev["rec_upright"]),
                     **exp_elm.eval_values(ev, ("train_mse_last_period", "run_shape_corr", "rec_shape_corr",
                                                "run_speed_m_s"))})
    return pd.DataFrame(rows, columns=SUMMARY_COLS).sort_values("id").reset_index(drop=True)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot trained with a power cut during training: does it teach the controller to come back?",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "train_s_per_stage": TRAIN_S, "seeds": f"{SEEDS[0]}-{SEEDS[-1]}",
            "cuts_s_after_phase1_start": {k: v for k, v in CUTS.items()}, "cut_s": exp_elm.CUT_S,
            "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per cut placement: when it starts (s into training), the teacher's share then, stable / seeds with a 95 %
    Wilson interval, the failures by kind; and against the paper's training on the same seeds, the seeds
    stable with the cut only and without it only, with McNemar's exact two-sided p on those (a binomial
    test; a large p: no detectable difference)."""
    from scipy.stats import binomtest
    from .elm_figures import stable_counts
    s = load_summary() if summary is None else summary
    base = s[s["cut"] == "none"].set_index("seed")["stable"]
    rows = []
    for cut, at in CUTS.items():
        g = s[s["cut"] == cut]
        if g.empty:
            continue
        r = g.set_index("seed")["stable"]
        b = base.reindex(r.index)
        only_cut, only_none = int((r & (b == False)).sum()), int((~r & (b == True)).sum())   # noqa: E712
        p = binomtest(only_cut, only_cut + only_none).pvalue if only_cut + only_none else 1.0
        rows.append({"cut": cut, "cut_at_s": "-" if at is None else f"{at:g}",
                     "teacher_share": "-" if at is None else f"{teacher_share_at(at):.1f}",
                     **stable_counts(g), "only_cut": only_cut, "only_none": only_none,
                     "p_mcnemar": round(float(p), 3)})
    return pd.DataFrame(rows)


TABLE_COLS = ["cut", "cut_at_s", "teacher_share", "seeds", "stable_seeds", "paper_value"]


@registry.table(NAME, "ELM trot trained with a power cut during training: stable seeds per cut placement",
                experiment=NAME)
def elm_cut_table() -> pd.DataFrame:
    r = rates()
    pv = "not in the paper (its training has no power cut; its controllers return after one)"
    return pd.DataFrame({"cut": r["cut"], "cut_at_s": r["cut_at_s"], "teacher_share": r["teacher_share"],
                         "seeds": r["seeds"], "stable_seeds": r["stable"], "paper_value": pv})[TABLE_COLS]
