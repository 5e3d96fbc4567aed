"""Plugin: beyond the ELM gait paper -> experiment "elm-ridge", table "elm-ridge". Notebook 06.

The paper starts RLS's precision matrix at the identity, P = I (Sec. III.B). RLS from P = p0 I and W = 0 is
ridge regression on every sample seen so far with the penalty 1/p0 on W (tests/test_elm.py), so the
paper's start is a ridge of 1. On our simulated body the gait cycle repeats almost exactly, and many
directions of x_rls are barely excited: over the first 10 s stage of trot seed 0, half of the eigenvalues
of sum x x' lie below 1, with or without the 0.01 input noise (`ridge_spectrum`). A ridge of 1 holds the
readout's weights along them near zero. Here the paper's trot controller (H = 50, B = 5, 10 s stages) is
trained from P = p0 I with weaker ridges.

p0 was explored on seeds 1000-1089 (not committed). Stable seeds: 14, 18 and 22 of 30 at p0 = 0.001, 0.01
and 0.1 (stronger ridges); 69 of 90 at p0 = 1; 48 of 60 at 3; 84, 85 and 81 of 90 at 10, 30 and 100; 28
and 27 of 30 at 1000 and 10^4. p0 = 10, the smallest value on that plateau, was chosen there. This
experiment runs, on seeds used for nothing else:
- p0 = 1 (the paper), 10 (chosen) and 1000 (ridge 10^-3: almost none) on SEEDS;
- p0 = 1 and 10 on the paper experiment's reported trot seeds 0-9, both on this experiment's machine
  (data/elm's own runs were written on another machine, whose arithmetic differs; notebook 06's last
  section); and p0 = 1000, which did best on SEEDS, added on seeds 0-9 after SEEDS had been run;
- the paper's three minimal-value sweeps (exp_elm's minB, minH and minT grids and seeds 0-4) with p0 = 10
  and with p0 = 1000 (added with it), beside data/elm's with the paper's P = I;
- p0 = 1 and 1000 on CONFIRM_SEEDS, run after all of the above and decided before any of them were run: the
  test of p0 = 1000 on seeds that took no part in choosing it;
- the second part of elm-cut with p0 = 1000: the evaluation's cut later by 0 ... 4/5 of a gait period
  (exp_elm_cut.LATE_S) on the held-out seeds 300-329 and the reported 0-9 (exp_elm_cut.LATE_SEEDS): does a
  controller come back from a cut at any moment of its cycle?

Tasks: p<p0>-s<seed>, <sweep>-H<H>-B<B>-T<s>-p<p0>-s<seed> and late<ms>ms-p<p0>-s<seed>;
data/elm-ridge/runs/<task id>.parquet (exp_elm's compact log, every COMPACT_EVERY-th step) and summary.parquet.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import exp_elm, exp_elm_cut, paths, registry
from .registry import Experiment

NAME = "elm-ridge"
DATA = paths.DATA / NAME
H, B = 50, 5                     # the paper's trot controller
TRAIN_S = 10.0                   # s per stage (the paper's trot)
SEEDS = range(1100, 1150)
REPORTED_SEEDS = range(10)       # exp_elm's trot seeds
PAPER_P0 = 1.0                   # Sec. III.B: P starts as the identity
CHOSEN_P0 = 10.0                 # chosen on the exploration seeds 1000-1089
WEAKEST_P0 = 1000.0              # ridge 10^-3: almost none
P0S = (PAPER_P0, CHOSEN_P0, WEAKEST_P0)
# on the reported seeds: the paper's, the chosen, and the weakest ridge, which did best on SEEDS (run after them)
REPORTED_P0S = (PAPER_P0, CHOSEN_P0, WEAKEST_P0)
MIN_SWEEPS = ("minB", "minH", "minT")   # exp_elm.SWEEPS' grids and seeds, run with each of MIN_P0S
MIN_P0S = (CHOSEN_P0, WEAKEST_P0)
LATE_P0 = WEAKEST_P0             # the late cuts (exp_elm_cut.LATE_S, LATE_SEEDS) with this start
CONFIRM_SEEDS = range(1200, 1250)   # p0 = 1000 chosen on SEEDS, then tested here against the paper's p0 = 1
CONFIRM_P0S = (PAPER_P0, WEAKEST_P0)
COMPACT_EVERY = 288              # the logs keep every 288th controller step (one per 4 gait periods; the data budget)
SUMMARY_COLS = ["id", "part", "sweep", "p0", "H", "B", "train_s", "late_s", "seed", "kind", "stable",
                "rec_upright", "train_mse_last_period", "run_shape_corr", "rec_shape_corr", "run_speed_m_s"]


def p0_tag(p0: float) -> str:
    return f"p{p0:g}"


def task_id(p0: float, seed: int) -> str:
    return f"{p0_tag(p0)}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    base = dict(experiment="ridge", gait="trot", full=False, compact_every=COMPACT_EVERY)
    out = []
    for p0 in P0S:
        for seed in SEEDS:
            out.append(dict(base, id=task_id(p0, seed), part="fresh", sweep="trot", seed=int(seed), H=H, B=B,
                            train_s=TRAIN_S, p0=p0))
    for p0 in REPORTED_P0S:
        for seed in REPORTED_SEEDS:
            out.append(dict(base, id=task_id(p0, seed), part="reported", sweep="trot", seed=int(seed), H=H, B=B,
                            train_s=TRAIN_S, p0=p0))
    for p0 in MIN_P0S:
        for sweep in MIN_SWEEPS:
            sw = exp_elm.SWEEPS[sweep]
            for h, b, t in sw["grid"]:
                for seed in sw["seeds"]:
                    out.append(dict(base, id=f"{exp_elm._task_id(sweep, h, b, t, seed)}-{p0_tag(p0)}",
                                    part="minimal", sweep=sweep, seed=int(seed), H=h, B=b, train_s=t, p0=p0))
    for p0 in CONFIRM_P0S:
        for seed in CONFIRM_SEEDS:
            out.append(dict(base, id=task_id(p0, seed), part="confirm", sweep="trot", seed=int(seed), H=H, B=B,
                            train_s=TRAIN_S, p0=p0))
    for late in exp_elm_cut.LATE_S:
        for seed in exp_elm_cut.LATE_SEEDS:
            out.append(dict(base, id=f"late{round(late * 1000)}ms-{p0_tag(LATE_P0)}-s{seed}", part="late", sweep="trot",
                            seed=int(seed), H=H, B=B, train_s=TRAIN_S, p0=LATE_P0, run_s=30.0 + late, late_s=late))
    if quick:        # the paper's and the chosen start on one fresh seed, shortened
        out = [dict(t, run_s=6.0, recover_s=6.0) for t in out
               if t["part"] == "fresh" and t["seed"] == SEEDS[0] and t["p0"] in (PAPER_P0, CHOSEN_P0)]
    return out


def run(task: dict, out) -> dict:
    return exp_elm.run(task, out, body={"p0": float(task["p0"])})


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        return {"part": t["part"], "sweep": t["sweep"], "p0": float(t["p0"]), "H": t["H"], "B": t["B"],
                "train_s": float(t["train_s"]), "late_s": float(t.get("late_s", 0.0)),
                "rec_upright": bool(meta["eval"]["rec_upright"])}
    return exp_elm.runs_frame(data_dir, SUMMARY_COLS, exp_elm_cut.EVALS, row)


def finalize(summaries, out) -> list:
    return exp_elm.finalize(summaries, out, frame=summary_frame)


registry.experiment(Experiment(
    NAME, "ELM trot trained from P = p0 I: the paper's P = I is a ridge penalty of 1 on the readout",
    tasks, run, finalize,
    config={"controller_H_B": [H, B], "train_s_per_stage": TRAIN_S, "seeds": f"{SEEDS[0]}-{SEEDS[-1]}",
            "p0": list(P0S), "paper_p0": PAPER_P0, "chosen_p0": CHOSEN_P0,
            "chosen_on": "exploration seeds 1000-1089, not committed",
            "reported_seeds": f"{REPORTED_SEEDS[0]}-{REPORTED_SEEDS[-1]}", "reported_p0": list(REPORTED_P0S),
            "minimal_sweeps": {s: exp_elm._sweep_text(exp_elm.SWEEPS[s]) for s in MIN_SWEEPS},
            "minimal_p0": list(MIN_P0S), "late_p0": LATE_P0, "late_s": list(exp_elm_cut.LATE_S),
            "late_seeds": "300-329 and 0-9",
            "confirm_seeds": f"{CONFIRM_SEEDS[0]}-{CONFIRM_SEEDS[-1]}", "confirm_p0": list(CONFIRM_P0S),
            "cut_s": exp_elm.CUT_S, "freq_hz": exp_elm.FREQ_HZ},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    return exp_elm.read_summary(data_dir or DATA, SUMMARY_COLS, NAME)


def rates(summary: pd.DataFrame | None = None, part: str = "fresh") -> pd.DataFrame:
    """Per p0 on the fresh seeds (part "fresh", P0S) or the confirmation seeds ("confirm", CONFIRM_P0S): the
    ridge 1/p0, stable / seeds with a 95 % Wilson interval, the failures by kind; against the paper's p0 = 1
    on the same seeds, the seeds stable with this p0 only and with the paper's only, and McNemar's exact
    two-sided p on those."""
    from .elm_figures import paired_rates
    p0s = {"fresh": P0S, "confirm": CONFIRM_P0S}[part]
    s = load_summary() if summary is None else summary
    return paired_rates(s[s["part"] == part], "p0", p0s, PAPER_P0, lambda p0: {"p0": f"{p0:g}", "ridge": f"{1 / p0:g}"})


def reported(summary: pd.DataFrame | None = None, elm_summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The reported trot seeds 0-9, seed by seed: the outcome as committed in data/elm (P = I, another
    machine), and on this experiment's machine with each of REPORTED_P0S (P = I first)."""
    s = load_summary() if summary is None else summary
    e = exp_elm.load_summary() if elm_summary is None else elm_summary
    rep = s[s["part"] == "reported"]
    out = pd.DataFrame({"seed": list(REPORTED_SEEDS)})
    out["p0_1_data_elm"] = e[e["experiment"] == "trot"].set_index("seed")["kind"].reindex(out["seed"]).to_numpy()
    for p0 in REPORTED_P0S:
        out[f"p0_{p0:g}"] = rep[rep["p0"] == p0].set_index("seed")["kind"].reindex(out["seed"]).to_numpy()
    return out


def minimal_values(summary: pd.DataFrame | None = None, elm_summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The paper's three minimal values (exp_elm.minimal_per_seed: per seed, the descending search of the
    grid), mean +- SD over the seeds that found one, with P = I (data/elm) and with each of MIN_P0S, beside
    the paper's figure."""
    from . import paper
    s = load_summary() if summary is None else summary
    e = exp_elm.load_summary() if elm_summary is None else elm_summary
    P = paper.ELM
    mean, spread = P["min_H_at_B0"]
    rows = []
    for sweep, param, pv in (("minB", "B", f"{P['min_B_at_H12']}"), ("minH", "H", f"{mean} +- {spread}"),
                             ("minT", "train_s", f"{P['min_train_s_per_stage_at_H250_B0']}")):
        row = {"sweep": sweep, "parameter": param}
        mine = s[(s["part"] == "minimal") & (s["sweep"] == sweep)]
        for col, runs in (("p0_1_data_elm", e[e["experiment"] == sweep]),
                          *((f"p0_{p0:g}", mine[mine["p0"] == p0]) for p0 in MIN_P0S)):
            per = exp_elm.minimal_per_seed(runs, param).dropna()
            row[col] = f"{per.mean():.3g} +- {per.std(ddof=0):.2g} ({len(per)} seeds)" if len(per) else "none"
            row[f"{col}_per_seed"] = " ".join(f"{v:g}" for v in per)
        row["paper"] = pv
        rows.append(row)
    return pd.DataFrame(rows)


def late_runs(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The late-cut runs with LATE_P0, one row per seed with its outcome at each moment of the cut:
    exp_elm_cut.late_runs' table (its classes "always", "sometimes", "never", "no 30 s gait")."""
    s = load_summary() if summary is None else summary
    return exp_elm_cut.late_runs(s[s["part"] == "late"])


def late_compared(summary: pd.DataFrame | None = None,
                  cut_summary: pd.DataFrame | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """exp_elm_cut.late_summary with the paper's P = I (data/elm-cut) beside LATE_P0's: per moment of the cut,
    of the controllers that trot through the 30 s, how many come back; and the seeds per class."""
    pm_paper, cl_paper = exp_elm_cut.late_summary(exp_elm_cut.late_runs(cut_summary))
    pm, cl = exp_elm_cut.late_summary(late_runs(summary))
    tag = f"p0_{LATE_P0:g}"
    per_moment = pd.DataFrame({"late_s": pm["late_s"], "late_period": pm["late_period"],
                               "returned_p0_1_data_elm_cut": [f"{r} of {n}" for r, n in
                                                              zip(pm_paper["returned"], pm_paper["seeds"])],
                               f"returned_{tag}": [f"{r} of {n}" for r, n in zip(pm["returned"], pm["seeds"])]})
    classes = pd.DataFrame({"returns": cl.index, "p0_1_data_elm_cut": cl_paper.to_numpy(), tag: cl.to_numpy()})
    return per_moment, classes


def ridge_spectrum(task_id: str = "trot-H50-B5-T10-s0", ridges=(1.0, 0.1)) -> pd.DataFrame:
    """How much of x_rls a ridge hides: the eigenvalues of sum x x' over the first training phase of a
    committed full-log run of data/elm, with the run's own hidden weights, normalisation and logged
    encoders; the largest, the median, and how many lie below each of `ridges` (1/p0; the paper's is 1).
    Once without input noise and once with the training's 0.01 added to the standardised inputs (fresh
    seeded draws: the run's own draws are not logged)."""
    from .elm import ELMController, NOISE_SD, PHASES
    log, meta = exp_elm.load_run(task_id)
    cfg = meta["config"]
    if not meta["task"]["full"]:
        raise ValueError(f"ridge_spectrum: {task_id} has no full log (only seed 0 of trot and walk)")
    enc = log[[c for c in log.columns if c.startswith("enc_")]].to_numpy(np.float64)
    ph = log["phase"].to_numpy()
    rows = []
    for noise_sd in (0.0, NOISE_SD):
        rng = np.random.default_rng(0)
        c = ELMController(cfg["H"], cfg["B"], np.random.default_rng([cfg["seed"], 1]), w_scale=cfg.get("w_scale", 1.0))
        c.set_normalization(enc[ph == PHASES["norm"]], task_id)
        G = np.zeros((c.N, c.N))
        for s in enc[ph == PHASES["train1"]]:
            x = c.features(s, rng.normal(0.0, noise_sd, s.shape) if noise_sd else None)
            G += np.outer(x, x)
        ev = np.linalg.eigvalsh(G)
        rows.append({"input_noise_sd": noise_sd, "N": c.N, "largest": float(ev[-1]), "median": float(np.median(ev)),
                     **{f"below_ridge_{r:g}": int((ev < r).sum()) for r in ridges}})
    return pd.DataFrame(rows)


TABLE_COLS = ["part", "p0", "ridge", "seeds", "n", "stable_seeds", "paper_value"]


@registry.table(NAME, "ELM trot trained from P = p0 I (the paper: P = I): stable seeds per p0", experiment=NAME)
def elm_ridge_table() -> pd.DataFrame:
    t = pd.DataFrame([{"part": part, "p0": row.p0, "ridge": row.ridge, "seeds": f"{seeds[0]}-{seeds[-1]}",
                       "n": row.seeds, "stable_seeds": row.stable,
                       "paper_value": "the paper's start, P = I" if row.p0 == f"{PAPER_P0:g}" else "not in the paper"}
                      for part, seeds in (("fresh", SEEDS), ("confirm", CONFIRM_SEEDS))
                      for row in rates(part=part).itertuples()])
    rep = reported()
    for p0 in REPORTED_P0S:
        t.loc[len(t)] = {"part": "reported", "p0": f"{p0:g}", "ridge": f"{1 / p0:g}",
                         "seeds": f"{REPORTED_SEEDS[0]}-{REPORTED_SEEDS[-1]}", "n": len(rep),
                         "stable_seeds": int((rep[f"p0_{p0:g}"] == "stable").sum()),
                         "paper_value": "the issue's target: every seed stable"}
    return t[TABLE_COLS]


def plot(summary: pd.DataFrame | None = None):
    """Per p0, the seeds by outcome (gait_eval's kinds), stacked: on the fresh seeds, then on the
    confirmation seeds; the paper's start first in each."""
    import matplotlib.pyplot as plt
    from .gait_eval import KIND_COLORS, KINDS
    s = load_summary() if summary is None else summary
    bars = [("fresh", p) for p in P0S] + [("confirm", p) for p in CONFIRM_P0S]
    seeds = {"fresh": SEEDS, "confirm": CONFIRM_SEEDS}
    labels = [("P = I" if p == 1 else f"P = {p:g} I") + f"\nseeds {seeds[part][0]}-{seeds[part][-1]}"
              for part, p in bars]
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    bottom = np.zeros(len(bars))
    for kind in KINDS:
        n = np.array([int(((s["part"] == part) & (s["p0"] == p) & (s["kind"] == kind)).sum()) for part, p in bars])
        ax.bar(range(len(bars)), n, bottom=bottom, color=KIND_COLORS[kind], label=kind.replace("_", " "))
        bottom += n
    ax.axvline(len(P0S) - 0.5, color="k", lw=0.8)
    ax.set_xticks(range(len(bars)), labels, fontsize=8)
    ax.set_ylabel(f"seeds (of {len(SEEDS)})")
    ax.set_title(f"ELM trot H = {H}, B = {B}, {TRAIN_S:g} s stages, RLS from P = p0 I (the paper: P = I, a ridge "
                 "of 1):\nthe fresh seeds (p0 = 1000 chosen on them), then the confirmation seeds", fontsize=9)
    ax.set_ylim(0, len(SEEDS) * 1.25)
    ax.legend(fontsize=7, loc="upper center", ncol=4)
    fig.tight_layout()
    return fig
