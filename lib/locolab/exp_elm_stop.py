"""Plugin: beyond the ELM gait paper -> experiment "elm-stop", table "elm-stop". Notebook 06.

The paper's Sec. VI: "when the MSE is too high during training, the system fails to find a stable
attractor. This implies that we can use the MSE as a dynamic stopping criterion for training." Here the
trot controller is trained with that rule (locolab.elm, EpisodeConfig.stop_mse): training stage 1 ends at
the first controller step, at least one gait period (0.59 s) into it, at which the mean squared RLS error
of its last gait period of updates is below a threshold tau (rad^2), and after the paper's 10 s at the
latest; stage 2 lasts as long as stage 1 did. Against it, the same seeds trained for fixed stage lengths
(1.18 s, the paper's minimum, to 10 s, its trot's). Two controllers: the paper's trot (H = 50, B = 5,
N = 301) and its minimal-training-time one (H = 250, B = 0, N = 251). Seeds 600-639, used for nothing else.
Every run is judged by exp_elm's evaluation (30 s run, 1 s power cut, 10 s of recovery; gait_eval).

Tasks: H<H>-B<B>-T<s>-s<seed> (fixed stages) and H<H>-B<B>-mse<tau>-s<seed> (the rule);
data/elm-stop/runs/<task id>.parquet (exp_elm's compact log, every COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import exp_elm, paper, paths, registry
from .registry import Experiment

NAME = "elm-stop"
DATA = paths.DATA / NAME
CONTROLLERS = ((50, 5), (250, 0))              # (H, B): the paper's trot; its minimal-training-time controller
SEEDS = range(600, 640)
FIXED_S = (1.18, 2.36, 4.72, 10.0)              # fixed stage lengths (s): two gait periods ... the paper's 10 s
TAUS = (1e-4, 5e-5, 2.5e-5, 1.25e-5)           # thresholds (rad^2) of the stopping rule
CAP_S = 10.0                                    # the rule's longest stage 1 (s): the paper's
COMPACT_EVERY = 72                              # the logs keep one controller step per gait period (the data budget)
SUMMARY_COLS = ["id", "H", "B", "N", "rule", "stop_mse", "stage_s", "seed", "kind", "stable",
                "train_mse_last_period", "run_shape_corr", "run_speed_m_s"]


def task_id(H: int, B: int, seed: int, train_s: float | None = None, tau: float | None = None) -> str:
    rule = f"mse{tau:g}" if tau is not None else f"T{train_s:g}"
    return f"H{H}-B{B}-{rule}-s{seed}"


def rule_name(tau: float | None, train_s: float) -> str:
    """How a run's stage length was set: "mse<tau>" (the stopping rule) or "fixed <s> s"."""
    return f"mse<{tau:g}" if tau is not None else f"fixed {train_s:g} s"


def tasks(quick: bool) -> list[dict]:
    out = []
    for H, B in CONTROLLERS:
        for seed in SEEDS:
            base = dict(seed=int(seed), experiment="stop", gait="trot", H=H, B=B, full=False,
                        compact_every=COMPACT_EVERY)
            for T in FIXED_S:
                out.append(dict(base, id=task_id(H, B, seed, train_s=T), train_s=T))
            for tau in TAUS:
                out.append(dict(base, id=task_id(H, B, seed, tau=tau), train_s=CAP_S, stop_mse=tau))
    if quick:        # one rule task per controller, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["seed"] == SEEDS[0] and t.get("stop_mse") == TAUS[0]]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out)


def summary_frame(data_dir) -> pd.DataFrame:
    """One row per run: its rule, the stage length it trained for (s; the rule's is measured), outcome."""
    def row(t, meta):
        tau = t.get("stop_mse")
        stage = float(meta["t_phases"][1] - meta["t_phases"][0])     # stage 1 (stage 2 is as long)
        return {"H": t["H"], "B": t["B"], "N": meta["N"], "rule": rule_name(tau, stage),
                "stop_mse": np.nan if tau is None else float(tau), "stage_s": stage}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, ("train_mse_last_period", "run_shape_corr", "run_speed_m_s"), row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot trained with the paper's suggested MSE stopping rule against fixed stage lengths",
    tasks, run, finalize,
    config={"controllers_H_B": [list(c) for c in CONTROLLERS], "seeds": f"{SEEDS[0]}-{SEEDS[-1]}",
            "fixed_s": list(FIXED_S), "taus_rad2": list(TAUS), "cap_s": CAP_S, "cut_s": exp_elm.CUT_S,
            "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per controller and rule: the stage length trained (s, mean and range over the seeds), stable / seeds
    with a 95 % Wilson interval, and the failure kinds."""
    from .elm_figures import stable_counts
    s = load_summary() if summary is None else summary
    rows = []
    for (H, B), g in s.groupby(["H", "B"], sort=False):
        order = [rule_name(None, T) for T in FIXED_S] + [rule_name(t, 0) for t in TAUS]
        for rule in order:
            r = g[g["rule"] == rule]
            if r.empty:
                continue
            rows.append({"H": int(H), "B": int(B), "N": int(r["N"].iloc[0]), "rule": rule,
                         "stage_s_mean": round(float(r["stage_s"].mean()), 2),
                         "stage_s_range": f"{r['stage_s'].min():.2f}-{r['stage_s'].max():.2f}",
                         "capped": int((r["stage_s"] >= CAP_S - 1e-6).sum()) if rule.startswith("mse") else 0,
                         **stable_counts(r)})
    return pd.DataFrame(rows)


TABLE_COLS = ["H", "B", "N", "rule", "stage_s_mean", "seeds", "stable_seeds", "paper_value"]


@registry.table(NAME, "ELM trot with the MSE stopping rule and with fixed stage lengths: stage length trained, "
                "stable seeds", experiment=NAME)
def elm_stop_table() -> pd.DataFrame:
    r = rates()
    pv = (f"Sec. VI: the MSE could serve as a dynamic stopping criterion; "
          f"{paper.ELM['min_train_s_per_stage_at_H250_B0']} s per stage suffice at H = 250, B = 0")
    return pd.DataFrame({"H": r["H"], "B": r["B"], "N": r["N"], "rule": r["rule"], "stage_s_mean": r["stage_s_mean"],
                         "seeds": r["seeds"], "stable_seeds": r["stable"], "paper_value": pv})[TABLE_COLS]


def paired(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Each threshold of the rule against the fixed stage length nearest its mean stage length (in ratio), seed
    by seed: stable under each, stable under only one of them, and McNemar's exact two-sided p on those
    discordant seeds (a binomial test; a large p: no detectable difference)."""
    from .elm_figures import mcnemar_p
    s = load_summary() if summary is None else summary
    rows = []
    for (H, B), g in s.groupby(["H", "B"], sort=False):
        fixed = g[g["stop_mse"].isna()]
        for tau in TAUS:
            r = g[g["rule"] == rule_name(tau, 0)].set_index("seed")["stable"]
            if r.empty:
                continue
            mean = float(g.loc[g["rule"] == rule_name(tau, 0), "stage_s"].mean())
            T = min(FIXED_S, key=lambda T: abs(np.log(T / mean)))
            f = fixed[fixed["rule"] == rule_name(None, T)].set_index("seed")["stable"].reindex(r.index)
            only_rule, only_fixed = int((r & ~f).sum()), int((~r & f).sum())
            p = mcnemar_p(only_rule, only_fixed)
            rows.append({"H": int(H), "B": int(B), "rule": rule_name(tau, 0), "stage_s_mean": round(mean, 2),
                         "fixed": rule_name(None, T), "seeds": len(r), "stable_rule": int(r.sum()),
                         "stable_fixed": int(f.sum()), "only_rule": only_rule, "only_fixed": only_fixed,
                         "p_mcnemar": round(float(p), 3)})
    return pd.DataFrame(rows)


def plot(summary: pd.DataFrame | None = None):
    """Per controller: the stable fraction (95 % Wilson interval) against the stage length trained (s), fixed
    stage lengths as a line, the stopping rule's thresholds as points at their mean stage length (the bar:
    the range over the seeds)."""
    import matplotlib.pyplot as plt
    from .elm_figures import wilson_interval
    r = rates(summary)
    fig, axes = plt.subplots(1, len(CONTROLLERS), figsize=(11, 3.8), sharey=True)
    for ax, (H, B) in zip(np.atleast_1d(axes), CONTROLLERS):
        g = r[(r["H"] == H) & (r["B"] == B)]
        for is_rule, style in ((False, dict(color="0.3", marker="s", ls="-")), (True, dict(color="tab:blue", marker="o", ls=""))):
            sel = g[g["rule"].str.startswith("mse") == is_rule]
            frac = sel["stable"] / sel["seeds"]
            ci = np.array([wilson_interval(int(k), int(n)) for k, n in zip(sel["stable"], sel["seeds"])])
            lo_s = sel["stage_s_range"].str.split("-").str[0].astype(float)
            hi_s = sel["stage_s_range"].str.split("-").str[1].astype(float)
            xerr = np.vstack([sel["stage_s_mean"] - lo_s, hi_s - sel["stage_s_mean"]]) if is_rule else None
            ax.errorbar(sel["stage_s_mean"], frac, yerr=np.vstack([frac - ci[:, 0], ci[:, 1] - frac]), xerr=xerr,
                        capsize=2, lw=1, label="MSE stopping rule" if is_rule else "fixed stage length", **style)
            if is_rule:
                for x, y, name in zip(sel["stage_s_mean"], frac, sel["rule"]):
                    ax.annotate(name.replace("mse<", "τ="), (x, y), xytext=(4, -10), textcoords="offset points",
                                fontsize=7, color="tab:blue")
        ax.axvline(paper.ELM["min_train_s_per_stage_at_H250_B0"], color="tab:red", lw=0.8, ls=":",
                   label="paper: 1.18 s suffice (H=250, B=0)")
        ax.set_xscale("log")
        ax.set_xticks([1, 2, 5, 10], ["1", "2", "5", "10"])
        ax.set_xticks([], minor=True)
        ax.set_xlim(0.85, 13)
        ax.set_xlabel("training stage length, s (each of the two stages)")
        ax.set_title(f"H = {H}, B = {B} (N = {int(g['N'].iloc[0])}), seeds {SEEDS[0]}-{SEEDS[-1]}", fontsize=9)
        ax.set_ylim(0, 1.05)
    np.atleast_1d(axes)[0].set_ylabel("stable fraction of seeds")
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig
