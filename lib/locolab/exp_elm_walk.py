"""Plugin: beyond the ELM gait paper -> experiment "elm-walk", table "elm-walk". Notebook 06.

The paper learns a walk as well as the trot: H = 50, B = 12 (N = 651, its real-time ceiling), with 30 s
training stages. Experiment elm runs it on 5 seeds (0-4), all stable; the trot's 10 seeds were not all
stable, and on held-out seeds about one trot controller in six fails. Is the walk more reliable, or were
5 seeds too few to see its failures? Fixed before it was run: the paper's walk controller and training on
FRESH_SEEDS (used for nothing else), evaluated as every run (30 s, the 1 s power cut, 10 s with power
back). The question: is it stable on all of them? Descriptive, on the same seeds: the walk with the
trot's 10 s stages, to show what the paper's longer stages buy. Added after the walk's first result (all
stable), to tell the gait from the controller's size: the trot on the same seeds with the walk's
controller (H = 50, B = 12, the same N = 651) and with the paper's trot controller (H = 50, B = 5), both
with the trot's 10 s stages.

Tasks: <gait>-B<B>-T<stage s>-s<seed>; data/elm-walk/runs/<task id>.parquet (exp_elm's compact log, every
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
TROT_STAGE_S = 10.0
# (gait, B, stage length s): the paper's walk, the walk with the trot's stages, the trot with the walk's
# controller, the paper's trot controller; H = 50 throughout
CONDITIONS = (("walk", B, PAPER_STAGE_S), ("walk", B, TROT_STAGE_S), ("trot", B, TROT_STAGE_S),
              ("trot", paper.ELM["trot_B"], TROT_STAGE_S))
FRESH_SEEDS = range(1600, 1650)
COMPACT_EVERY = 288              # the logs keep every 288th controller step (one per 4 gait periods; the data budget)
SUMMARY_COLS = ["id", "condition", "gait", "B", "N", "train_s", "seed", "kind", "stable", "rec_upright",
                "teacher_speed_m_s", *exp_elm_cut.EVALS]


def condition(gait: str, b: int, train_s: float) -> str:
    return f"{gait}-B{b}-T{train_s:g}"


PAPER_WALK = condition(*CONDITIONS[0])


def task_id(gait: str, b: int, train_s: float, seed: int) -> str:
    return f"{condition(gait, b, train_s)}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    out = [dict(id=task_id(g, b, T, seed), seed=int(seed), experiment="walk-fresh", gait=g, H=H, B=b,
                train_s=float(T), full=False, compact_every=COMPACT_EVERY)
           for g, b, T in CONDITIONS for seed in FRESH_SEEDS]
    if quick:        # the paper's walk and the trot with its controller on one seed, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out if t["seed"] == FRESH_SEEDS[0]
               and (t["gait"], t["B"], t["train_s"]) in (CONDITIONS[0], CONDITIONS[2])]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out)


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        return {"condition": condition(t["gait"], t["B"], t["train_s"]), "gait": t["gait"], "B": int(t["B"]),
                "N": int(meta["N"]), "train_s": float(t["train_s"]), "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, ("teacher_speed_m_s", *exp_elm_cut.EVALS), row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM walk (H = 50, B = 12) on 50 fresh seeds: 30 s and 10 s stages; the trot on the same seeds, B = 12 and 5",
    tasks, run, finalize,
    config={"H": H, "conditions_gait_B_stage_s": [list(c) for c in CONDITIONS],
            "seeds": f"{FRESH_SEEDS[0]}-{FRESH_SEEDS[-1]}", "cut_s": exp_elm.CUT_S, "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per condition (CONDITIONS order): gait, B, N, stage length (s), the learned gait's speed (m/s,
    median over the stable runs), stable / seeds with a 95 % Wilson interval and the failures by kind;
    against the paper's walk on the same seeds, the seeds stable in this condition only and in the paper's
    walk only, with McNemar's exact two-sided p."""
    from .elm_figures import paired_rates
    s = load_summary() if summary is None else summary
    def row(c):
        g = s[s["condition"] == c]
        ok = g[g["stable"]]
        return {"gait": g["gait"].iloc[0], "B": int(g["B"].iloc[0]), "N": int(g["N"].iloc[0]),
                "train_s_per_stage": float(g["train_s"].iloc[0]),
                "run_speed_m_s": round(float(ok["run_speed_m_s"].median()), 3) if len(ok) else float("nan")}
    return paired_rates(s, "condition", [condition(*c) for c in CONDITIONS], PAPER_WALK, row,
                        names=("only_this", "only_paper_walk"))


TABLE_COLS = ["gait", "H", "B", "train_s_per_stage", "seeds", "stable_seeds", "paper_value"]


def _paper_value(gait: str, b: int, train_s: float) -> str:
    if (gait, b, train_s) == CONDITIONS[0]:
        return f"{paper.ELM['walk_result']} ({PAPER_STAGE_S:g} s stages)"
    if gait == "trot" and (H, b) == (paper.ELM["trot_H"], paper.ELM["trot_B"]) and train_s == TROT_STAGE_S:
        return f"{paper.ELM['trot_result']} (its trot controller)"
    return "not tried"


@registry.table(NAME, "ELM walk and trot on the same 50 fresh seeds: stable seeds per gait, B and stage length",
                experiment=NAME)
def elm_walk_table() -> pd.DataFrame:
    r = rates()
    pv = [_paper_value(g, b, T) for g, b, T in zip(r["gait"], r["B"], r["train_s_per_stage"])]
    return pd.DataFrame({"gait": r["gait"], "H": H, "B": r["B"], "train_s_per_stage": r["train_s_per_stage"],
                         "seeds": r["seeds"], "stable_seeds": r["stable"], "paper_value": pv})[TABLE_COLS]
