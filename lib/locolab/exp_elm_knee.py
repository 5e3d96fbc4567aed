"""Plugin: beyond the ELM gait paper -> experiment "elm-knee", table "elm-knee". Notebook 06.

The knee spring of our Oncilla (25 N m/rad in the MJCF) is our choice, not a published figure. In elm-body
the paper's trot controller (H = 50, B = 5) was stable on 19 of 20 seeds with knee springs half as stiff,
against 17 of 20 with the MJCF's: a hint on one small seed set, looked at before this experiment was
planned. Here it is tested, decided before it was run, on FRESH_SEEDS (used for nothing else), paired: the
same seed (W_hidden, w_bias, jitter, noise) on each body. Knee springs of 25 (the MJCF's), 12.5 (elm-body's
knee-soft) and 6.25 N m/rad; the paper's controller and training (P = I, 10 s stages); the evaluation's power
cut 1 s long (ours, exp_elm.CUT_S) and 0.25 s (elm-cutlen's shortest). The question fixed in advance: is
the 12.5 N m/rad body stable on more seeds than the MJCF's at the 1 s cut (McNemar's exact test), and is any
body and cut stable on all 50 seeds (the issue's target)? 6.25 N m/rad and the 0.25 s cut are descriptive.

Tasks: k<spring x 100>-cut<ms>ms-s<seed>; data/elm-knee/runs/<task id>.parquet (exp_elm's compact log,
every COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import pandas as pd

from . import exp_elm, exp_elm_body, exp_elm_cut, paper, paths, registry
from .registry import Experiment

NAME = "elm-knee"
DATA = paths.DATA / NAME
H, B = 50, 5                     # the paper's trot controller
TRAIN_S = 10.0                   # s per stage (the paper's trot)
KNEE_SPRINGS_NM_RAD = (exp_elm_body.KNEE_SPRING_NM_RAD, exp_elm_body.KNEE_SPRING_NM_RAD / 2,
                       exp_elm_body.KNEE_SPRING_NM_RAD / 4)   # 25 (the MJCF's), 12.5, 6.25
CUTS_S = (exp_elm.CUT_S, 0.25)   # how long the motors are off (s): ours, elm-cutlen's shortest
FRESH_SEEDS = range(1500, 1550)
COMPACT_EVERY = 288              # the logs keep every 288th controller step (one per 4 gait periods; the data budget)
SUMMARY_COLS = ["id", "knee_spring_nm_rad", "cut_s", "seed", "kind", "stable", "rec_upright", "teacher_speed_m_s",
                *exp_elm_cut.EVALS]


def task_id(knee: float, cut_s: float, seed: int) -> str:
    return f"k{round(knee * 100)}-cut{round(cut_s * 1000)}ms-s{seed}"


def body_config(knee: float) -> dict:
    """EpisodeConfig fields of a body with this knee spring (N m/rad, the MJCF's rest angle); none for the MJCF's."""
    return {} if knee == exp_elm_body.KNEE_SPRING_NM_RAD else {"knee_spring": (exp_elm_body.KNEE_REST_RAD, knee)}


def tasks(quick: bool) -> list[dict]:
    base = dict(experiment="knee", gait="trot", H=H, B=B, train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY)
    out = [dict(base, id=task_id(k, c, seed), seed=int(seed), knee_spring_nm_rad=float(k), cut_s=float(c))
           for k in KNEE_SPRINGS_NM_RAD for c in CUTS_S for seed in FRESH_SEEDS]
    if quick:        # the two softer bodies, our cut, one seed, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["seed"] == FRESH_SEEDS[0] and t["cut_s"] == exp_elm.CUT_S
               and t["knee_spring_nm_rad"] != exp_elm_body.KNEE_SPRING_NM_RAD]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out, body=body_config(task["knee_spring_nm_rad"]))


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        return {"knee_spring_nm_rad": float(t["knee_spring_nm_rad"]), "cut_s": float(t["cut_s"]),
                "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, ("teacher_speed_m_s", *exp_elm_cut.EVALS), row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot: softer knee springs than the MJCF's, fixed before the run on 50 fresh seeds, 1 s and 0.25 s cuts",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "train_s_per_stage": TRAIN_S, "knee_springs_nm_rad": list(KNEE_SPRINGS_NM_RAD),
            "knee_rest_rad": exp_elm_body.KNEE_REST_RAD, "cuts_s": list(CUTS_S),
            "seeds": f"{FRESH_SEEDS[0]}-{FRESH_SEEDS[-1]}", "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per cut length and knee spring: the teacher's speed (m/s, mean over the seeds), stable / seeds with a 95 %
    Wilson interval and the failures by kind; against the MJCF's knee at the same cut on the same seeds, the
    seeds stable on this body only and on the MJCF's only, with McNemar's exact two-sided p."""
    from .elm_figures import paired_rates
    s = load_summary() if summary is None else summary
    parts = []
    for c in CUTS_S:
        g = s[s["cut_s"] == c]
        if g.empty:
            continue
        speed = g.groupby("knee_spring_nm_rad")["teacher_speed_m_s"].mean()
        parts.append(paired_rates(g, "knee_spring_nm_rad", KNEE_SPRINGS_NM_RAD, exp_elm_body.KNEE_SPRING_NM_RAD,
                                  lambda k: {"cut_s": c, "knee_spring_nm_rad": k,
                                             "teacher_speed_m_s": round(float(speed[k]), 3)},
                                  names=("only_this", "only_mjcf")))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def by_seed(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per seed: its outcome on every body and cut (columns k<spring x 100>-cut<ms>ms), and on how
    many of them it is stable."""
    s = load_summary() if summary is None else summary
    s = s.assign(cond=[f"k{round(k * 100)}-cut{round(c * 1000)}ms"
                       for k, c in zip(s["knee_spring_nm_rad"], s["cut_s"])])
    t = s.pivot(index="seed", columns="cond", values="kind")
    t = t[[f"k{round(k * 100)}-cut{round(c * 1000)}ms" for c in CUTS_S for k in KNEE_SPRINGS_NM_RAD
           if f"k{round(k * 100)}-cut{round(c * 1000)}ms" in t.columns]]
    t["stable_in"] = (t == "stable").sum(axis=1)
    return t.reset_index().rename_axis(columns=None)


TABLE_COLS = ["knee_spring_nm_rad", "cut_s", "seeds", "stable_seeds", "teacher_speed_m_s", "paper_value"]


@registry.table(NAME, "ELM trot on softer knees: stable seeds per knee spring and cut length", experiment=NAME)
def elm_knee_table() -> pd.DataFrame:
    r = rates()
    return pd.DataFrame({"knee_spring_nm_rad": r["knee_spring_nm_rad"], "cut_s": r["cut_s"], "seeds": r["seeds"],
                         "stable_seeds": r["stable"], "teacher_speed_m_s": r["teacher_speed_m_s"],
                         "paper_value": "H = 50, B = 5 trots stably (the real Oncilla, at "
                                        f"{paper.ELM['trot_speed_m_s']:g} m/s; its knee spring not published)"}
                        )[TABLE_COLS]
