"""Figures, clip and the interactive map view of notebook 06-elm-gait; all read committed data/elm/."""
from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from . import paper
from .elm import PHASES
from .exp_elm import PERIOD_STEPS, SENSITIVITY, load_poses, load_run, load_summary
from .gait_eval import KINDS, moving_average

TROT_ID = "trot-H50-B5-T10-s0"
WALK_ID = "walk-H50-B12-T30-s0"


def _phase_start(log, phase):
    return float(log.loc[log["phase"] == PHASES[phase], "time_s"].iloc[0])


def rh_cycles(task_id: str):
    """Right hind hip/knee encoder angles (rad): teacher = first 5 s of training phase 1, learned =
    25-30 s into the running phase (the paper's Fig. 4 windows)."""
    log, meta = load_run(task_id)
    t1 = _phase_start(log, "train1")
    t3 = _phase_start(log, "run")
    teach = log[(log["time_s"] >= t1) & (log["time_s"] < t1 + 5)]
    learn = log[(log["time_s"] >= t3 + 25) & (log["time_s"] < t3 + 30)]
    return teach, learn, meta


def fig4(trot_id: str = TROT_ID, walk_id: str = WALK_ID):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(8, 7), sharex=True, sharey=True)
    for row, tid in enumerate((trot_id, walk_id)):
        teach, learn, meta = rh_cycles(tid)
        t = meta["task"]
        for col, (df, title) in enumerate(((teach, "teacher (first 5 s of training stage 1)"),
                                           (learn, f"learned H={t['H']}, B={t['B']} (25-30 s of running)"))):
            ax = axes[row, col]
            ax.plot(df["enc_RH_hip"], df["enc_RH_knee"], lw=0.7, color="C0" if col == 0 else "C3")
            ax.set_title(f"{t['gait']}: {title}", fontsize=9)
            ax.set_xlabel("q_hip (rad)")
            ax.set_ylabel("q_knee (rad)")
    fig.suptitle("Fig. 4: right hind leg in joint space, teacher vs learned controller (seed 0)")
    fig.tight_layout()
    return fig


FIG5_RUNS = [("trot-H50-B5-T10-s0", "trot H=50 B=5"), ("walk-H50-B12-T30-s0", "walk H=50 B=12"),
             ("minT-H250-B0-T10-s0", "trot H=250 B=0"), ("minH-H128-B0-T10-s0", "trot H=128 B=0"),
             ("minB-H12-B16-T10-s0", "trot H=12 B=16"), ("map-H12-B0-T10-s0", "trot H=12 B=0")]


def mse_trace(task_id: str) -> pd.DataFrame:
    """Training MSE (a priori error, mean over the 12 outputs), moving average over one gait period."""
    log, meta = load_run(task_id)
    t0 = _phase_start(log, "train1")
    tr = log[log["phase"].isin([PHASES["train1"], PHASES["train2"]])]
    if "mse_ma" in tr.columns:
        ma = tr["mse_ma"].to_numpy()
    else:
        ma = moving_average(tr["mse"].to_numpy(), PERIOD_STEPS)
    return pd.DataFrame({"t_train_s": tr["time_s"].to_numpy() - t0, "mse_ma": ma,
                         "kind": meta["eval"]["kind"], "N": meta["N"]})


def fig5(runs=FIG5_RUNS):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for tid, label in runs:
        try:
            d = mse_trace(tid)
        except FileNotFoundError:
            continue
        ax.semilogy(d["t_train_s"], d["mse_ma"], lw=1, label=f"{label} (N={d['N'].iloc[0]}): {d['kind'].iloc[0]}")
    ax.set_xlabel("time into training (s)")
    ax.set_ylabel("MSE (rad$^2$), moving average over one gait period")
    ax.set_title("Fig. 5: training MSE (seed 0 of each configuration)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


MAP_EXPERIMENTS = ("map", "equalN", "minB", "minH", "minT", "trot")


def unique_runs(s: pd.DataFrame) -> pd.DataFrame:
    """One row per distinct configuration (gait, H, B, training time, seed, variant): the first experiment's."""
    return s.sort_values("id").drop_duplicates(["gait", "H", "B", "train_s", "seed", "variant"], keep="first")


def map_runs(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The runs the map is made of: the map, minB, minH, minT and trot experiments (trot teacher, 10 s
    stages). The held-out seeds stay out (they would make one cell 40 seeds deep). Experiments share
    cells (map and trot at H = 50, B = 5; map and minB at H = 12, B = 0): a (H, B, seed) run by two
    experiments is the same deterministic run, kept once."""
    s = load_summary() if summary is None else summary
    return unique_runs(s[(s["gait"] == "trot") & (s["train_s"] == 10.0) & s["experiment"].isin(MAP_EXPERIMENTS)])


def map_frame(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every (H, B) configuration of `map_runs`: seeds, stable seeds, N."""
    s = map_runs(summary)
    g = s.groupby(["H", "B"]).agg(N=("N", "first"), seeds=("stable", "size"), stable=("stable", "sum")).reset_index()
    g["fraction"] = g["stable"] / g["seeds"]
    return g


def fig_map(summary: pd.DataFrame | None = None):
    import matplotlib.pyplot as plt
    g = map_frame(summary)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ax = axes[0]
    sc = ax.scatter(g["N"], g["fraction"] + 0.02 * (g["B"] > 0), c=np.log2(g["H"]), cmap="viridis", s=25 + 5 * g["B"])
    ax.set_xscale("log")
    ax.set_xlabel("N = (B+1)H + 1")
    ax.set_ylabel("fraction of seeds stable")
    ax.axvline(paper.ELM["realtime_max_N"], color="grey", ls=":", lw=1)
    ax.set_title("stability vs N (colour: log2 H, size: B)")
    fig.colorbar(sc, ax=ax, label="log2 H")
    ax = axes[1]
    m = map_frame(summary)
    sub = m[m["H"].isin([12, 25, 50, 100]) & m["B"].isin([0, 2, 5, 10])]
    piv = sub.pivot(index="H", columns="B", values="fraction")
    im = ax.imshow(piv.to_numpy(), origin="lower", cmap="RdYlGn", vmin=0, vmax=1)
    ax.set_xticks(range(len(piv.columns)), piv.columns)
    ax.set_yticks(range(len(piv.index)), piv.index)
    ax.set_xlabel("B")
    ax.set_ylabel("H")
    for i, h in enumerate(piv.index):
        for j, b in enumerate(piv.columns):
            v = piv.loc[h, b]
            if np.isfinite(v):
                ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=8)
    ax.set_title("fraction stable over the (H, B) grid")
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    return fig


def map_cell(H: int, B: int, summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The logged runs of one (H, B) cell (trot, 10 s stages): seed, kind, speeds."""
    s = map_runs(summary)
    s = s[(s["H"] == H) & (s["B"] == B)]
    return s[["id", "N", "seed", "kind", "run_speed_m_s", "train_mse_last_period"]].round(4).reset_index(drop=True)


def map_widget(summary: pd.DataFrame | None = None):
    """An ipywidgets control over H and B showing the logged runs of that cell (H = 50, B = 5 first)."""
    from IPython.display import display
    from . import figures
    s = load_summary() if summary is None else summary
    g = map_frame(s)
    Hs = sorted(g["H"].unique().tolist())
    Bs = sorted(g["B"].unique().tolist())
    H0, B0 = (50 if 50 in Hs else Hs[0]), (5 if 5 in Bs else Bs[0])

    def show_cell(H, B):
        cell = map_cell(H, B, s)
        if cell.empty:
            print(f"H={H}, B={B}: not run")
        else:
            print(f"H={H}, B={B}, N={int(cell['N'].iloc[0])}: "
                  f"{int((cell['kind'] == 'stable').sum())}/{len(cell)} seeds stable")
            display(cell)
    if figures.static_widgets():      # unattended run: the default cell, no live control
        show_cell(H0, B0)
        return None
    import ipywidgets as w
    out = w.Output()
    hs = w.SelectionSlider(options=Hs, value=H0, description="H")
    bs = w.SelectionSlider(options=Bs, value=B0, description="B")

    def show(*_):
        out.clear_output()
        with out:
            show_cell(hs.value, bs.value)
    hs.observe(show, "value")
    bs.observe(show, "value")
    show()
    return w.VBox([w.HBox([hs, bs]), out])


def clip_states(task_id: str = TROT_ID, before_cut_s: float = 3.0, after_s: float = 4.0, fps: float = 10.0):
    """Pose rows for a clip: the last `before_cut_s` of running, the power cut, `after_s` of recovery."""
    q = load_poses(task_id)
    _, meta = load_run(task_id)
    t4, t5 = meta["t_phases"][3], meta["t_phases"][4]
    sel = q[(q["time_s"] >= t4 - before_cut_s) & (q["time_s"] <= t5 + after_s)]
    t = sel["time_s"].to_numpy(dtype=np.float64)
    grid = np.arange(t[0], t[-1], 1.0 / fps)          # uniform in time: the clip plays in real time
    keep = np.unique(np.clip(np.searchsorted(t, grid), 0, len(t) - 1))
    sel = sel.iloc[keep]
    return sel[[c for c in sel.columns if c.startswith("qpos")]].to_numpy(), sel["time_s"].to_numpy(), (t4, t5)


def write_clip(path, task_id: str = TROT_ID, width: int = 320, height: int = 240, fps: float = 10.0):
    """Render the learned trot and its recovery after the power cut to a GIF (None without GL)."""
    import mujoco
    from . import render
    from .quadruped import load_model
    states, times, _ = clip_states(task_id, fps=fps)
    model = load_model()
    data = mujoco.MjData(model)

    def set_state(d, qpos):
        d.qpos[:] = qpos
    return render.clip(model, data, list(states), set_state, path, fps=fps, camera="side", width=width, height=height)


def n_bins_table(summary: pd.DataFrame | None = None, bins=(0, 60, 120, 250, 2000)) -> pd.DataFrame:
    """Stable seeds / seeds per band of N, memoryless (B = 0) beside buffered (B > 0) controllers: if N
    alone decides, the two columns of a band agree."""
    g = map_frame(summary)
    g = g.assign(band=pd.cut(g["N"], list(bins)).astype(str), kind=np.where(g["B"] == 0, "B=0", "B>0"))
    t = g.groupby(["band", "kind"], sort=False)[["stable", "seeds"]].sum()
    t["text"] = t["stable"].astype(int).astype(str) + "/" + t["seeds"].astype(int).astype(str)
    out = t["text"].unstack("kind").fillna("-")
    order = [str(b) for b in pd.cut(pd.Series([(a + b) / 2 for a, b in zip(bins[:-1], bins[1:])]), list(bins))]
    return out.reindex([o for o in order if o in out.index])


def _equal_n_cells(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The configurations of `map_frame` whose N is held by both a memoryless (B = 0) and a buffered (B > 0)
    configuration, with kind "B=0" or "B>0"."""
    g = map_frame(summary)
    both = g.groupby("N")["B"].agg(lambda b: (b == 0).any() and (b > 0).any())
    g = g[g["N"].isin(both.index[both])]
    return g.assign(kind=np.where(g["B"] == 0, "B=0", "B>0")).sort_values(["N", "B"])


def _fisher_b0_vs_buffered(cells: pd.DataFrame) -> float:
    """Fisher's exact test (two-sided) of the memoryless runs of `cells` against the buffered ones."""
    from scipy.stats import fisher_exact
    t = cells.groupby("kind")[["stable", "seeds"]].sum()
    return float(fisher_exact([[t.loc[c, "stable"], t.loc[c, "seeds"] - t.loc[c, "stable"]]
                               for c in ("B=0", "B>0")])[1])


def equal_n_table(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every N of `map_runs` held by both a memoryless (B = 0) and a buffered (B > 0) configuration: one row
    per configuration (stable / seeds, 95 % Wilson interval), and per N Fisher's exact test (two-sided) of
    memoryless against the buffered configurations pooled. If N alone decided, p would be large."""
    rows = []
    for n, cell in _equal_n_cells(summary).groupby("N"):
        p = _fisher_b0_vs_buffered(cell)
        for r in cell.itertuples():
            lo, hi = wilson_interval(int(r.stable), int(r.seeds))
            rows.append({"N": int(n), "H": int(r.H), "B": int(r.B), "stable": f"{int(r.stable)}/{int(r.seeds)}",
                         "fraction": round(r.fraction, 2), "ci95": f"{lo:.2f}-{hi:.2f}",
                         "fisher_p_B0_vs_buffered": round(p, 4)})
    return pd.DataFrame(rows)


def equal_n_pooled(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """`equal_n_table`'s configurations pooled over its N: memoryless and buffered stable / seeds, and
    Fisher's exact test (two-sided) of the two. Each N that counts holds both kinds."""
    cells = _equal_n_cells(summary)
    if cells.empty:
        return pd.DataFrame(columns=["kind", "configurations", "stable", "fraction", "fisher_p"])
    g = cells.groupby("kind").agg(configurations=("H", "size"), k=("stable", "sum"), n=("seeds", "sum"))
    p = _fisher_b0_vs_buffered(cells)
    return pd.DataFrame({"kind": list(g.index), "configurations": g["configurations"].to_numpy(),
                         "stable": [f"{int(r.k)}/{int(r.n)}" for r in g.itertuples()],
                         "fraction": [round(r.k / r.n, 2) for r in g.itertuples()], "fisher_p": round(p, 4)})


def stable_counts(runs: pd.DataFrame, **extra) -> dict:
    """A group of runs: seeds, stable seeds, a 95 % Wilson interval on the stable fraction, `extra` (other
    columns of the caller's row) and the failures counted by kind ("3 erratic, 1 no_return", or "-")."""
    n, k = len(runs), int(runs["stable"].sum())
    lo, hi = wilson_interval(k, n)
    kinds = runs.loc[~runs["stable"], "kind"].value_counts()
    return {"seeds": n, "stable": k, "ci95": f"{max(lo, 0.0):.2f}-{min(hi, 1.0):.2f}", **extra,
            "failures": ", ".join(f"{c} {kind}" for kind, c in kinds.items()) or "-"}


def _rates(s: pd.DataFrame, by: str, order=None) -> pd.DataFrame:
    """Per value of `by`: stable / seeds, a 95 % Wilson interval on the stable fraction, the failed seeds
    with their kind."""
    rows = []
    groups = dict(list(s.groupby(by)))
    for v in (order if order is not None else sorted(groups)):
        g = groups[v]
        n, k = len(g), int(g["stable"].sum())
        lo, hi = wilson_interval(k, n)
        bad = g[~g["stable"]].sort_values("seed")
        rows.append({by: v, "seeds": n, "stable": k, "fraction": round(k / n, 3), "ci95": f"{lo:.2f}-{hi:.2f}",
                     "failed": ", ".join(f"{int(r.seed)} {r.kind}" for r in bad.itertuples()) or "-"})
    return pd.DataFrame(rows)


def heldout_rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The held-out trot runs (H = 50, B = 5, seeds never used in tuning) per stage length: stable / seeds,
    a 95 % Wilson interval on the stable fraction, and the failed seeds with their kind."""
    s = load_summary() if summary is None else summary
    s = s[s["experiment"] == "heldout"].assign(train_s_per_stage=lambda d: d["train_s"].astype(float))
    return _rates(s, "train_s_per_stage")


def sensitivity_rates(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """The sensitivity sweep (trot, H = 50, B = 5, seeds 500-539), per variant (exp_elm.SENSITIVITY, the
    paper's reading first): stable / seeds, Wilson interval, failed seeds; `same_as_paper`: the seeds whose
    outcome (stable or not) is the paper variant's."""
    s = load_summary() if summary is None else summary
    s = s[s["experiment"] == "sensitivity"]
    out = _rates(s, "variant", [v for v in SENSITIVITY if v in set(s["variant"])])
    stable = s.pivot(index="seed", columns="variant", values="stable")
    out["same_as_paper"] = [int((stable[v] == stable["paper"]).sum()) for v in out["variant"]]
    return out


def failure_causes(summary: pd.DataFrame | None = None, variants=("paper", "servo-6")) -> pd.DataFrame:
    """The H = 50, B = 5 trot runs with 10 s stages (trot, heldout and sensitivity experiments, each
    distinct run once), per variant and kind: runs, and how many of them ended with the robot tipped over
    (the upright rule of gait_eval broken: in the run window for fixed_point and erratic, in the recovery
    window for no_return; for stable runs neither can be)."""
    s = load_summary() if summary is None else summary
    s = s[(s["gait"] == "trot") & (s["H"] == 50) & (s["B"] == 5) & (s["train_s"] == 10.0)
          & s["experiment"].isin(["trot", "heldout", "sensitivity"]) & s["variant"].isin(variants)]
    s = unique_runs(s)
    fell = np.where(s["kind"] == "no_return", ~s["rec_upright"].astype(bool), ~s["run_upright"].astype(bool))
    s = s.assign(fell_over=fell)
    rows = []
    for v in variants:
        g = s[s["variant"] == v]
        for kind in KINDS:
            k = g[g["kind"] == kind]
            rows.append({"variant": v, "kind": kind, "runs": len(k), "fell_over": int(k["fell_over"].sum())})
    return pd.DataFrame(rows)


def tanh_saturation(task_id: str = TROT_ID, scales=(1.0, 0.5)) -> pd.DataFrame:
    """How saturated the hidden layer of a logged run is for each scale of W_hidden (the N(0, 1) draws
    times `scale`): the SD of the pre-activations W_hidden x + w_bias (x: the standardised encoders, no
    noise; dimensionless) and the share of unit-samples with |tanh| > 0.9, over training phase 1, with the
    run's own draws (as run_episode draws them) and normalisation (its first 5 s). Needs a full log (seed 0
    of trot or walk): the sweep logs keep only one leg."""
    from .elm import ELMController
    from .errors import DataMissing
    from .quadruped import ENCODERS
    log, meta = load_run(task_id)
    cfg = meta["config"]
    cols = [f"enc_{e}" for e in ENCODERS]
    if not set(cols) <= set(log.columns):
        raise DataMissing(f"{task_id}: its log keeps only some encoders; tanh_saturation needs a full log")
    norm = log.loc[log["phase"] == PHASES["norm"], cols].to_numpy(np.float64)
    train1 = log.loc[log["phase"] == PHASES["train1"], cols].to_numpy(np.float64)
    rows = []
    for sc in scales:
        c = ELMController(cfg["H"], cfg["B"], np.random.default_rng([cfg["seed"], 1]), w_scale=sc)
        c.set_normalization(norm, f"{task_id} normalisation phase")
        pre = ((train1 - c.mean) / c.sd) @ c.W_hidden.T + c.w_bias
        rows.append({"w_scale": sc, "preactivation_sd": float(pre.std()),
                     "saturated_share": float((np.abs(np.tanh(pre)) > 0.9).mean())})
    return pd.DataFrame(rows)


@functools.lru_cache(maxsize=1)
def knee_spring_rest_rad() -> float:
    """The angle the right hind knee's spring pulls it to (springref in models/mjcf/oncilla.xml), rad
    (read once: fixed_point_poses asks for it per run)."""
    from .quadruped import load_model
    m = load_model()
    return float(m.qpos_spring[m.joint("RH_knee").qposadr[0]])


def fixed_point_poses(summary: pd.DataFrame | None = None, tol_rad: float = 0.02) -> pd.DataFrame:
    """Every distinct fixed_point run: the right hind leg's mean hip and knee encoder angles over the run
    window (rad; the sweep logs keep only that leg), and whether the knee rests within tol_rad of its
    spring's rest angle (that run's: `spring_rest_rad`). There the cable is slack: the knee can only be
    pulled, so a command above that angle moves nothing -- a dead zone in which the encoders, the
    controller's only input, stop changing."""
    from .gait_eval import phase_window
    s = load_summary() if summary is None else summary
    s = unique_runs(s[s["kind"] == "fixed_point"])
    rows = []
    for r in s.itertuples():
        rest = spring_rest_rad(r.variant)
        w = phase_window(load_run(r.id)[0], "run")
        knee = float(w["enc_RH_knee"].mean())
        rows.append({"id": r.id, "hip_rad": float(w["enc_RH_hip"].mean()), "knee_rad": knee,
                     "knee_sd_rad": float(w["enc_RH_knee"].std()), "spring_rest_rad": rest,
                     "knee_at_spring_rest": abs(knee - rest) <= tol_rad})
    return pd.DataFrame(rows, columns=["id", "hip_rad", "knee_rad", "knee_sd_rad", "spring_rest_rad",
                                       "knee_at_spring_rest"])


def spring_rest_rad(variant: str = "paper") -> float:
    """The knee springs' rest angle (rad) a run of this variant had: the MJCF's, unless the sensitivity
    variant sets its own (knee-pretension)."""
    ks = SENSITIVITY.get(variant, {}).get("knee_spring")
    return float(ks[0]) if ks is not None else knee_spring_rest_rad()


def leg_stalls(task_id: str, window_s: float = 1.0, frac: float = 0.3) -> pd.DataFrame:
    """Where the right hind leg stops during the 30 s run: the run phase cut into window_s windows (s); a
    window stalls when the hip encoder's SD in it is below frac of its SD over the reference window (the
    last 5 s of training phase 1). One row per stalled window: its start (s into the run), the hip's SD
    ratio and the knee's mean angle (rad), less the run's knee spring rest angle (`spring_rest_rad`)."""
    from .gait_eval import phase_window
    log, meta = load_run(task_id)
    ref_sd = float(phase_window(log, "train1")["enc_RH_hip"].std())
    run = log[log["phase"] == PHASES["run"]]
    t = run["time_s"].to_numpy() - float(run["time_s"].iloc[0])
    rest = spring_rest_rad(meta["task"].get("variant", "paper"))
    rows = []
    for k in range(int(np.floor(t[-1] / window_s))):
        w = run[(t >= k * window_s) & (t < (k + 1) * window_s)]
        ratio = float(w["enc_RH_hip"].std()) / ref_sd
        if ratio < frac:
            knee = float(w["enc_RH_knee"].mean())
            rows.append({"run_s": k * window_s, "hip_sd_ratio": ratio, "knee_rad": knee,
                         "knee_minus_rest_rad": knee - rest})
    return pd.DataFrame(rows, columns=["run_s", "hip_sd_ratio", "knee_rad", "knee_minus_rest_rad"])


def encoder_spread(task_ids=("trot-H50-B5-T10-s0", "walk-H50-B12-T30-s0"), share: float = 0.99) -> pd.DataFrame:
    """How the 8 encoders read each gait: over training phase 1 (the teacher drives the robot) of each run of
    data/elm (full logs), each encoder standardised, the principal components needed for `share` of the
    variance, the first component's share, and the correlation of the diagonal legs' hips and knees (the
    trot moves LF with RH and RF with LH)."""
    rows = []
    for tid in task_ids:
        log, meta = load_run(tid)
        enc = log.loc[log["phase"] == PHASES["train1"], [c for c in log.columns if c.startswith("enc_")]]
        x = ((enc - enc.mean()) / enc.std()).to_numpy(float)
        sv = np.linalg.svd(x, compute_uv=False) ** 2
        cum = np.cumsum(sv) / sv.sum()
        c = enc.corr()
        rows.append({"run": tid, "gait": meta["task"]["gait"], "encoders": x.shape[1],
                     f"components_{round(share * 100)}pct": int(np.searchsorted(cum, share) + 1),
                     "first_share": round(float(cum[0]), 3),
                     "r_hip_LF_RH": round(float(c.loc["enc_LF_hip", "enc_RH_hip"]), 3),
                     "r_hip_RF_LH": round(float(c.loc["enc_RF_hip", "enc_LH_hip"]), 3),
                     "r_knee_LF_RH": round(float(c.loc["enc_LF_knee", "enc_RH_knee"]), 3),
                     "r_knee_RF_LH": round(float(c.loc["enc_RF_knee", "enc_LH_knee"]), 3)})
    return pd.DataFrame(rows)


def teacher_support(gaits=("trot", "walk"), seconds: float = 10.0, settle_s: float = 3.0,
                    period_s: float = 0.0082) -> pd.DataFrame:
    """Each teacher gait (a name of quadruped.GAITS or a quadruped.Gait) run open loop on the MJCF body
    (simulated here, controller period period_s): after settle_s, the fraction of controller steps with 0 to
    4 feet touching the floor, and the trunk's roll and pitch SD (deg)."""
    from .quadruped import GAITS, LEGS, Quadruped
    rows = []
    for g in gaits:
        q, gait = Quadruped(), (GAITS[g] if isinstance(g, str) else g)
        m, d = q.model, q.data
        feet = {m.geom(f"{leg}_foot").id for leg in LEGS}
        floor = {i for i in range(m.ngeom) if m.geom_bodyid[i] == 0}
        counts, angles = [], []
        for _ in range(int(round(seconds / period_s))):
            q.command(gait.targets(q.time))
            q.advance(period_s)
            if q.time < settle_s:
                continue
            on = {a for c in d.contact[:d.ncon] for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1))
                  if a in feet and b in floor}
            counts.append(len(on))
            r = d.xmat[1].reshape(3, 3)
            angles.append((np.arctan2(r[2, 1], r[2, 2]), -np.arcsin(r[2, 0])))
        share = np.bincount(counts, minlength=5) / len(counts)
        sd = np.degrees(np.asarray(angles)).std(axis=0)
        rows.append({"gait": gait.name, **{f"feet_{k}": round(float(share[k]), 3) for k in range(5)},
                     "roll_sd_deg": round(float(sd[0]), 2), "pitch_sd_deg": round(float(sd[1]), 2)})
    return pd.DataFrame(rows)


def paired_rates(runs: pd.DataFrame, by: str, values, base, row=None, names=("only_this", "only_paper"),
                 digits: int = 4) -> pd.DataFrame:
    """Per value of column `by` that has runs (in the order of `values`): row(value)'s own columns,
    stable_counts, and against the runs at `base` on the same seeds, the seeds stable at this value only and
    at the base only (columns `names`), with McNemar's exact two-sided p on those (rounded to `digits`)."""
    base_stable = runs[runs[by] == base].set_index("seed")["stable"]
    rows = []
    for v in values:
        g = runs[runs[by] == v]
        if g.empty:
            continue
        r = g.set_index("seed")["stable"]
        b = base_stable.reindex(r.index)
        only_this, only_paper = int((r & (b == False)).sum()), int((~r & (b == True)).sum())   # noqa: E712
        rows.append({**(row(v) if row else {}), **stable_counts(g), names[0]: only_this, names[1]: only_paper,
                     "p_mcnemar": round(mcnemar_p(only_this, only_paper), digits)})
    return pd.DataFrame(rows)


def mcnemar_p(only_a: int, only_b: int) -> float:
    """McNemar's exact two-sided p on paired outcomes: a binomial test of the only_a seeds stable under one
    condition only against the only_b stable under the other only; 1 when no seed differs."""
    from scipy.stats import binomtest
    return float(binomtest(only_a, only_a + only_b).pvalue) if only_a + only_b else 1.0


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval for k successes of n."""
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return float(c - h), float(c + h)


def mse_by_kind(summary: pd.DataFrame | None = None) -> pd.DataFrame:
    """Training MSE over the last gait period of training, per outcome (all trot runs): the paper's
    Sec. VI suggests a high training MSE predicts failure, so the MSE could serve as a stopping rule.
    Only runs trained the paper's way (variant "paper")."""
    s = load_summary() if summary is None else summary
    s = unique_runs(s[(s["gait"] == "trot") & (s["variant"].fillna("paper") == "paper")])
    g = s.groupby("kind")["train_mse_last_period"].agg(["count", "median", "min", "max"])
    return g.map(lambda v: f"{v:.2g}" if isinstance(v, float) else v)
