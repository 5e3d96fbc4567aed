"""Plugin: beyond the ELM gait paper -> experiment "elm-walk", table "elm-walk". Notebook 06.

The paper learns a walk as well as the trot: H = 50, B = 12 (N = 651, its real-time ceiling), with 30 s
training stages. Experiment elm runs it on 5 seeds (0-4), all stable; the trot's 10 seeds were not all
stable, and on held-out seeds about one trot controller in six fails. Is the walk more reliable, or were
5 seeds too few to see its failures? Fixed before it was run: the paper's walk controller and training on
FRESH_SEEDS (used for nothing else), evaluated as every run (30 s, the 1 s power cut, 10 s with power
back). The question: is it stable on all of them? Descriptive, on the same seeds: the walk with the
trot's 10 s stages, to show what the paper's longer stages buy.

Tasks: walk-T<stage s>-s<seed>; data/elm-walk/runs/<task id>.parquet (exp_elm's compact log, every
COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import pandas as pd

from . import exp_elm, exp_elm_cut, paper, paths, registry
from .registry import Experiment

NAME = "elm-walk"
DATA = paths.DATA / NAME
H, B = paper.ELM["walk_H"], paper.ELM["walk_B"]                   # 50, 12
PAPER_STAGE_S = float(paper.ELM["walk_train_s_per_stage"])          # 30 s
STAGES_S = (PAPER_STAGE_S, 10.0)                                     # the paper's, the trot's
FRESH_SEEDS = range(1600, 1650)
COMPACT_EVERY = 288              # the logs keep every 288th controller step (one per 4 gait periods; the data budget)
SUMMARY_COLS = ["id", "train_s", "seed", "kind", "stable", "rec_upright", "teacher_speed_m_s", *exp_elm_cut.EVALS]


def task_id(train_s: float, seed: int) -> str:
    return f"walk-T{train_s:g}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    base = dict(experiment="walk-fresh", gait="walk", H=H, B=B, full=False, compact_every=COMPACT_EVERY)
    out = [dict(base, id=task_id(T, seed), seed=int(seed), train_s=float(T)) for T in STAGES_S for seed in FRESH_SEEDS]
    if quick:        # both stage lengths on one seed, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out if t["seed"] == FRESH_SEEDS[0]]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out)


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        return {"train_s": float(t["train_s"]), "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, ("teacher_speed_m_s", *exp_elm_cut.EVALS), row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM walk (H = 50, B = 12) on 50 fresh seeds, fixed before the run: the paper's 30 s stages and 10 s ones",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "stages_s": list(STAGES_S), "seeds": f"{FRESH_SEEDS[0]}-{FRESH_SEEDS[-1]}",
            "cut_s": exp_elm.CUT_S, "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per training stage length: stable / seeds with a 95 % Wilson interval and the failures by kind, the
    learned walk's speed (m/s, median over the stable runs); against the paper's 30 s stages on the same
    seeds, the seeds stable with this length only and with 30 s only, with McNemar's exact two-sided p."""
    from .elm_figures import paired_rates
    s = load_summary() if summary is None else summary
    present = [T for T in STAGES_S if (s["train_s"] == T).any()]

    def row(T):
        g = s[(s["train_s"] == T) & s["stable"]]
        return {"train_s_per_stage": T, "run_speed_m_s": round(float(g["run_speed_m_s"].median()), 3)
                if len(g) else float("nan")}
    return paired_rates(s, "train_s", present, PAPER_STAGE_S, row, names=("only_this", "only_30s"))


TABLE_COLS = ["gait", "H", "B", "train_s_per_stage", "seeds", "stable_seeds", "paper_value"]


@registry.table(NAME, "ELM walk on 50 fresh seeds: stable seeds per training stage length", experiment=NAME)
def elm_walk_table() -> pd.DataFrame:
    r = rates()
    pv = [paper.ELM["walk_result"] + (f" ({PAPER_STAGE_S:g} s stages)" if T == PAPER_STAGE_S else " (not tried)")
          for T in r["train_s_per_stage"]]
    return pd.DataFrame({"gait": "walk", "H": H, "B": B, "train_s_per_stage": r["train_s_per_stage"],
                         "seeds": r["seeds"], "stable_seeds": r["stable"], "paper_value": pv})[TABLE_COLS]
