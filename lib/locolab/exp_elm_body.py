"""Plugin: beyond the ELM gait paper -> experiment "elm-body", table "elm-body". Notebook 06.

The paper's Sec. VI: "although the controller might seem complex, it does not eliminate the existence of
morphological computation in our setup ... We have undergoing research to show more clearly that
morphological computing plays an essential role." Here the body is changed and the controller is not: the
same trot teacher, the same ELM seeds, trained and judged as in exp_elm (10 s stages, 30 s run, 1 s power
cut, 10 s recovery), on five bodies that differ in one compliance each (BODY_PARAMS): the MJCF's, knee springs
half and twice as stiff (25 N m/rad in the MJCF), hip flexion servos half and twice as stiff (kp 40 N m/rad).
If the body does part of the computation, how much the controller needs (N = (B+1)H + 1 at B = 0: the
paper's minimal-H experiment) should depend on it. Controllers: B = 0 with H = 100 ... 300, and the
paper's trot controller H = 50, B = 5. Seeds 700-719, used for nothing else.

Tasks: <body>-H<H>-B<B>-s<seed>; data/elm-body/runs/<task id>.parquet (exp_elm's compact log, every
COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import exp_elm, paper, paths, registry
from .registry import Experiment

NAME = "elm-body"
DATA = paths.DATA / NAME
KNEE_SPRING_NM_RAD = 25.0        # the MJCF's knee spring (rest angle -0.25 rad)
KNEE_REST_RAD = -0.25
HIP_KP_NM_RAD = 40.0             # the MJCF's hip flexion servo stiffness
# body -> (knee spring N m/rad, hip servo kp N m/rad); one compliance changed at a time
BODY_PARAMS = {"mjcf": (KNEE_SPRING_NM_RAD, HIP_KP_NM_RAD),
               "knee-soft": (KNEE_SPRING_NM_RAD / 2, HIP_KP_NM_RAD),
               "knee-stiff": (KNEE_SPRING_NM_RAD * 2, HIP_KP_NM_RAD),
               "hip-soft": (KNEE_SPRING_NM_RAD, HIP_KP_NM_RAD / 2),
               "hip-stiff": (KNEE_SPRING_NM_RAD, HIP_KP_NM_RAD * 2)}
CONTROLLERS = ((100, 0), (150, 0), (200, 0), (250, 0), (300, 0), (50, 5))
SEEDS = range(700, 720)
TRAIN_S = 10.0
COMPACT_EVERY = 18               # the runs' logs keep every 18th controller step (4 per gait period; the data budget)
SUMMARY_COLS = ["id", "body", "knee_spring_nm_rad", "hip_kp_nm_rad", "H", "B", "N", "seed", "kind", "stable",
                "train_mse_last_period", "run_shape_corr", "run_speed_m_s", "teacher_speed_m_s"]


def body_config(body: str) -> dict:
    """EpisodeConfig fields of a body of BODY_PARAMS; the MJCF's body changes none (its runs hash as exp_elm's)."""
    if body not in BODY_PARAMS:
        raise KeyError(f"elm-body: unknown body {body!r} (known: {', '.join(BODY_PARAMS)})")
    knee, hip = BODY_PARAMS[body]
    cfg = {}
    if knee != KNEE_SPRING_NM_RAD:
        cfg["knee_spring"] = (KNEE_REST_RAD, knee)
    if hip != HIP_KP_NM_RAD:
        cfg["hip_kp_nm_rad"] = hip
    return cfg


def task_id(body: str, H: int, B: int, seed: int) -> str:
    return f"{body}-H{H}-B{B}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    out = [dict(id=task_id(body, H, B, seed), seed=int(seed), experiment="body", body=body, gait="trot",
                H=H, B=B, train_s=TRAIN_S, full=False, compact_every=COMPACT_EVERY)
           for body in BODY_PARAMS for H, B in CONTROLLERS for seed in SEEDS]
    if quick:        # the two stiff bodies, one controller, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["seed"] == SEEDS[0] and (t["H"], t["B"]) == (200, 0) and t["body"].endswith("stiff")]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out, body=body_config(task["body"]))


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        knee, hip = BODY_PARAMS[t["body"]]
        return {"body": t["body"], "knee_spring_nm_rad": knee, "hip_kp_nm_rad": hip, "H": t["H"], "B": t["B"],
                "N": meta["N"]}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, ("train_mse_last_period", "run_shape_corr", "run_speed_m_s",
                                                        "teacher_speed_m_s"), row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot on five bodies of different compliance: does the body decide how much the controller needs?",
    tasks, run, finalize,
    config={"bodies_knee_spring_hip_kp_nm_rad": {k: list(v) for k, v in BODY_PARAMS.items()},
            "knee_rest_rad": KNEE_REST_RAD, "controllers_H_B": [list(c) for c in CONTROLLERS],
            "seeds": f"{SEEDS[0]}-{SEEDS[-1]}", "train_s_per_stage": TRAIN_S, "cut_s": exp_elm.CUT_S,
            "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per body and controller: stable / seeds with a 95 % Wilson interval, the failure kinds, the teacher's
    speed (m/s, mean over the seeds) and the median training MSE of the last gait period (rad^2)."""
    from .elm_figures import stable_counts
    s = load_summary() if summary is None else summary
    rows = []
    for body in BODY_PARAMS:
        for H, B in CONTROLLERS:
            r = s[(s["body"] == body) & (s["H"] == H) & (s["B"] == B)]
            if r.empty:
                continue
            knee, hip = BODY_PARAMS[body]
            rows.append({"body": body, "knee_spring_nm_rad": knee, "hip_kp_nm_rad": hip, "H": H, "B": B,
                         "N": int(r["N"].iloc[0]),
                         **stable_counts(r, teacher_speed_m_s=round(float(r["teacher_speed_m_s"].mean()), 3),
                                         train_mse_median=float(r["train_mse_last_period"].median()))})
    return pd.DataFrame(rows)


def _logistic_n50(logn: np.ndarray, y: np.ndarray) -> float:
    """N (not log) at which a logistic fit of stable on log N crosses 1/2, wherever that is; nan if the fit
    does not rise (all stable, none stable, or fewer stable at larger N)."""
    from scipy.optimize import minimize
    x0 = float(logn.mean())

    def nll(p):
        z = p[0] + p[1] * (logn - x0)
        return float(np.sum(np.logaddexp(0.0, z) - y * z)) + 1e-6 * float(p @ p)

    a, b = minimize(nll, np.zeros(2), method="BFGS").x
    if not b > 1e-3:
        return float("nan")
    return float(np.exp(x0 - a / b))


def n50(summary: pd.DataFrame | None = None, n_boot: int = 400, seed: int = 0) -> pd.DataFrame:
    """Per body, from its B = 0 runs: the N at which half the seeds trot stably (logistic fit of stable on
    log N) where it lies inside the N tried (else `where` says on which side), with a 95 % bootstrap interval
    over the seeds (each resampled seed keeps all its H; given only if 95 % of the resamples cross inside)."""
    s = load_summary() if summary is None else summary
    rng = np.random.default_rng(seed)
    rows = []
    for body in BODY_PARAMS:
        g = s[(s["body"] == body) & (s["B"] == 0)]
        if g.empty:
            continue
        lo_n, hi_n = float(g["N"].min()), float(g["N"].max())
        by_seed = {sd: (np.log(r["N"].to_numpy(float)), r["stable"].to_numpy(float)) for sd, r in g.groupby("seed")}
        keys = sorted(by_seed)

        def fit(pick):
            return _logistic_n50(np.concatenate([by_seed[keys[i]][0] for i in pick]),
                                 np.concatenate([by_seed[keys[i]][1] for i in pick]))

        est = fit(range(len(keys)))
        boot = np.array([fit(rng.choice(len(keys), len(keys))) for _ in range(n_boot)])
        inside = np.isfinite(boot) & (boot >= lo_n) & (boot <= hi_n)
        ci = np.percentile(boot[inside], [2.5, 97.5]) if inside.mean() >= 0.95 else (np.nan, np.nan)
        where = ("inside" if lo_n <= est <= hi_n else f"below N = {lo_n:g}" if est < lo_n
                 else f"above N = {hi_n:g}" if est > hi_n else "no rising fit")
        rows.append({"body": body, "knee_spring_nm_rad": BODY_PARAMS[body][0], "hip_kp_nm_rad": BODY_PARAMS[body][1],
                     "seeds": len(keys), "stable_B0": int(g["stable"].sum()), "runs_B0": len(g),
                     "N50": round(est, 1) if where == "inside" else np.nan, "where": where,
                     "N50_lo": round(float(ci[0]), 1), "N50_hi": round(float(ci[1]), 1)})
    return pd.DataFrame(rows)


def paired(summary: pd.DataFrame | None = None, reference: str = "mjcf") -> pd.DataFrame:
    """Each body against the MJCF's, run by run: the same seed (W_hidden, w_bias, jitter, noise) and
    controller on both, B = 0 and the trot controller apart; stable on each, stable on only one, and
    McNemar's exact two-sided p on those discordant runs (a binomial test)."""
    from .elm_figures import mcnemar_p
    s = load_summary() if summary is None else summary
    ref = s[s["body"] == reference].set_index(["H", "B", "seed"])["stable"]
    rows = []
    for body in [b for b in BODY_PARAMS if b != reference]:
        other = s[s["body"] == body].set_index(["H", "B", "seed"])["stable"]
        for label, sel in (("B = 0, H = 100-300", lambda i: i.get_level_values("B") == 0),
                           ("H = 50, B = 5", lambda i: i.get_level_values("B") == 5)):
            o = other[sel(other.index)]
            r = ref.reindex(o.index)
            if o.empty or r.isna().any():
                continue
            r = r.astype(bool)
            only_body, only_ref = int((o & ~r).sum()), int((~o & r).sum())
            p = mcnemar_p(only_body, only_ref)
            rows.append({"body": body, "controllers": label, "runs": len(o), f"stable_{reference}": int(r.sum()),
                         "stable_body": int(o.sum()), "only_body": only_body, f"only_{reference}": only_ref,
                         "p_mcnemar": float(p)})
    return pd.DataFrame(rows)


TABLE_COLS = ["body", "knee_spring_nm_rad", "hip_kp_nm_rad", "H", "B", "N", "seeds", "stable_seeds",
              "teacher_speed_m_s", "paper_value"]


@registry.table(NAME, "ELM trot on bodies of different compliance: stable seeds per body and controller",
                experiment=NAME)
def elm_body_table() -> pd.DataFrame:
    r = rates()
    mean, sd = paper.ELM["min_H_at_B0"]
    pv = np.where(r["B"] == 0, f"minimal H at B = 0: {mean} +- {sd} (the real Oncilla)",
                  "H = 50, B = 5 trots stably (the real Oncilla)")
    return r.rename(columns={"stable": "stable_seeds"}).assign(paper_value=pv)[TABLE_COLS]


STYLE = {"mjcf": dict(color="k", marker="o"), "knee-soft": dict(color="tab:blue", marker="v"),
         "knee-stiff": dict(color="tab:blue", marker="^", ls="--"), "hip-soft": dict(color="tab:orange", marker="<"),
         "hip-stiff": dict(color="tab:orange", marker=">", ls="--")}


def plot(summary: pd.DataFrame | None = None):
    """Stable fraction of seeds against N at B = 0, one line per body; the trot controller (H = 50, B = 5,
    N = 301) as points on the right; the paper's minimal H at B = 0 shaded."""
    import matplotlib.pyplot as plt
    r = rates(summary)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [3, 1]}, sharey=True)
    mean, sd = paper.ELM["min_H_at_B0"]
    lo, hi = mean - sd + 1, mean + sd + 1
    ax.axvspan(lo, hi, color="tab:red", alpha=0.1, label="paper: minimal N at B = 0 (128 +- 32, +1)")
    for i, body in enumerate(BODY_PARAMS):
        g = r[(r["body"] == body) & (r["B"] == 0)].sort_values("N")
        k = r[(r["body"] == body) & (r["B"] > 0)]
        knee, hip = BODY_PARAMS[body]
        label = f"{body} (knee spring {knee:g}, hip kp {hip:g} N m/rad)"
        ax.plot(g["N"], g["stable"] / g["seeds"], label=label, lw=1.2, **STYLE[body])
        if not k.empty:
            st = {c: v for c, v in STYLE[body].items() if c != "ls"}
            ax2.plot([i], k["stable"] / k["seeds"], ls="", **st)
    ax.set_xlabel("N = H + 1 (B = 0)")
    ax.set_ylabel(f"stable fraction of {len(SEEDS)} seeds")
    ax.set_ylim(-0.03, 1.05)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), ncol=2, frameon=False)
    ax.set_title("memoryless controllers (B = 0)", fontsize=9)
    ax2.set_xticks(range(len(BODY_PARAMS)), list(BODY_PARAMS), rotation=40, fontsize=7)
    ax2.set_xlim(-0.6, len(BODY_PARAMS) - 0.4)
    ax2.set_title("the paper's trot controller: H = 50, B = 5", fontsize=9)
    fig.tight_layout()
    return fig
