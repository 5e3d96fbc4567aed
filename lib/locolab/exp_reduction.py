"""Plugin: kinesthetic paper, Sec. III (piecewise-linear reduction and refinement; notebook 02-reduction).

    python -m locolab regenerate reduction    # data/reduction/{obstacle}-{approach}.json (keyframes) + joints.parquet
    python -m locolab table reduction         # one row per recording
    python -m locolab bench reduction         # speed vs the O(n^2) reference, baselines, all 10 recordings

The keyframe files are what the reduced-trial replays load (`locolab.keyframes.load(path, variant)`,
variant "reduced" or "refined"). Each records the sha256 of the recording it was reduced from; a
recording that changed since is reported as stale.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from . import keyframes as kfm
from . import figures, paper, paths, registry
from . import reduction as red
from . import wavelet_reduction as wav
from .errors import DataMissing, LogError
from .logs import read_table, write_table
from .manifest import sha256
from .registry import BenchResult, Experiment

NAME = "reduction"
OBSTACLES = ("beam", "ledge")
APPROACHES = ("flop", "roll", "head_to_tail", "tail_to_head", "pinch")
RECORDINGS = tuple((o, a) for o in OBSTACLES for a in APPROACHES)
JOINTS = tuple(f"joint_{k:02d}" for k in range(16))
THRESHOLD_RAD2 = red.DEFAULT_THRESHOLD_RAD2      # per joint, rad^2 (the paper's setting, Fig. 4)
CONFIG = {"threshold_rad2": THRESHOLD_RAD2, "refine_rtol": red.REFINE_RTOL,
          "refine_max_cycles": red.REFINE_MAX_CYCLES, "wavelet": wav.DEFAULT_WAVELET, "wavelet_mode": wav.DEFAULT_MODE,
          "wavelet_detrend": True}
REGEN = "python -m locolab regenerate reduction"
OBSTACLE_LABEL = {"beam": "4x4 beam", "ledge": "15 cm ledge"}


def rec_id(obstacle: str, approach: str) -> str:
    return f"{obstacle}-{approach}"


def recording_path(obstacle: str, approach: str) -> Path:
    return paths.DATA / "recording" / "reference" / f"{rec_id(obstacle, approach)}.parquet"


def keyframe_path(obstacle: str, approach: str, data: Path | None = None) -> Path:
    return Path(data or paths.DATA / NAME) / f"{rec_id(obstacle, approach)}.json"


def available_recordings() -> list[tuple[str, str]]:
    return [r for r in RECORDINGS if recording_path(*r).exists()]


def _reference_loader():
    """issue 3's `locolab.kinesthetic_log.load_reference`, once it exists (else None: read the parquet)."""
    try:
        from .kinesthetic_log import load_reference
    except ImportError:
        return None
    return load_reference


def load_recording(obstacle: str, approach: str) -> tuple[np.ndarray, np.ndarray]:
    """(t_s[n], theta_rad[n, 16]) of a reference recording (issue 3's data)."""
    path = recording_path(obstacle, approach)
    if not path.exists():
        raise DataMissing(f"{paths.rel(path) if path.is_relative_to(paths.REPO) else path}: recording missing; "
                          f"run `python -m locolab regenerate recording` first")
    load_reference = _reference_loader()
    if load_reference is not None:
        t, th = load_reference(obstacle, approach)
    else:
        df = read_table(path, columns=["time_s", *JOINTS], increasing="time_s")
        t, th = df["time_s"].to_numpy(), df[list(JOINTS)].to_numpy()
    return red.check_trajectory(t, th, path)


# ---------------------------------------------------------------------------------------------
# experiment
# ---------------------------------------------------------------------------------------------
def tasks(quick: bool) -> list[dict]:
    return [{"id": rec_id(o, a), "obstacle": o, "approach": a, "seed": 0} for o, a in RECORDINGS]


def run(task: dict, out) -> dict:
    o, a = task["obstacle"], task["approach"]
    t, th = load_recording(o, a)
    reduced, refined, info = red.reduce_and_refine(t, th, CONFIG["threshold_rad2"], source=recording_path(o, a),
                                                   rtol=CONFIG["refine_rtol"], max_cycles=CONFIG["refine_max_cycles"])
    compact, cinfo = red.compact(t, th, CONFIG["threshold_rad2"], source=recording_path(o, a),
                                 rtol=CONFIG["refine_rtol"], max_cycles=CONFIG["refine_max_cycles"])
    src = recording_path(o, a)
    path = kfm.save(keyframe_path(o, a, out.data), {"reduced": reduced, "refined": refined, "compact": compact},
                    threshold_rad2=CONFIG["threshold_rad2"],
                    source={"path": paths.rel(src), "sha256": sha256(src), "samples": int(len(t)),
                            "obstacle": o, "approach": a},
                    extra={"refine_cycles": [int(c) for c in info["cycles"]],
                           "refine_converged": [bool(c) for c in info["converged"]],
                           "refine_criterion": f"a cycle lowers the joint's squared error by <= {CONFIG['refine_rtol']:g} "
                                               f"of it (max {CONFIG['refine_max_cycles']} cycles)",
                           "variants": {"reduced": "greedy removal within the threshold (paper, Sec. III.A)",
                                        "refined": "reduced, then every endpoint moved by gradient descent (paper)",
                                        "compact": "beyond the paper: fewest endpoints whose refined MSE is within "
                                                   "the threshold"}})
    return {"files": [path], "samples": int(len(t)), "endpoints": int(reduced.endpoints.sum())}


def joint_rows(obstacle: str, approach: str, data: Path | None = None) -> list[dict]:
    """Per-joint figures of one recording, from its keyframe file (as stored) and the recording."""
    t, th = load_recording(obstacle, approach)
    path = keyframe_path(obstacle, approach, data)
    check_fresh(path)
    r, f, c = kfm.load(path, "reduced"), kfm.load(path, "refined"), kfm.load(path, "compact")
    wv = wav.reduce(t, th, CONFIG["threshold_rad2"], CONFIG["wavelet"], CONFIG["wavelet_mode"], CONFIG["wavelet_detrend"])
    mr, mf, mc = r.mse(t, th), f.mse(t, th), c.mse(t, th)
    return [{"obstacle": obstacle, "approach": approach, "joint": j, "samples": len(t),
             "endpoints": int(r.endpoints[j]), "endpoints_refined": int(f.endpoints[j]),
             "mse_reduced": float(mr[j]), "mse_refined": float(mf[j]),
             "endpoints_compact": int(c.endpoints[j]), "mse_compact": float(mc[j]),
             "wavelet_coefficients": wv[j].coefficients, "wavelet_parameters": wv[j].parameters,
             "mse_wavelet": wv[j].mse_rad2} for j in range(th.shape[1])]


def finalize(summaries: list[dict], out) -> list:
    rows = []
    for o, a in RECORDINGS:
        if keyframe_path(o, a, out.data).exists():
            rows += joint_rows(o, a, out.data)
    if not rows:
        return []
    df = pd.DataFrame(rows)
    return [write_table(df, out.data / "joints.parquet", metadata={"threshold_rad2": CONFIG["threshold_rad2"]})]


registry.experiment(Experiment(NAME, "Piecewise-linear reduction + refinement of the 10 reference recordings "
                               "(kinesthetic Sec. III)", tasks, run, finalize, config=CONFIG, notebook="02-reduction"))


# ---------------------------------------------------------------------------------------------
# reading committed results
# ---------------------------------------------------------------------------------------------
def check_fresh(path: Path) -> dict:
    """The keyframe document; raises LogError when its recording changed since it was reduced."""
    doc = kfm.read(path)
    src = doc.get("source", {})
    rp = paths.REPO / src.get("path", "")
    if not rp.is_file():
        raise LogError(path, "source.path", f"recording {src.get('path')!r} not found")
    if sha256(rp) != src.get("sha256"):
        raise LogError(path, "source.sha256", f"{src.get('path')} changed since it was reduced; run `{REGEN}`")
    return doc


def load_joints() -> pd.DataFrame:
    """data/reduction/joints.parquet: one row per recording and joint."""
    path = paths.DATA / NAME / "joints.parquet"
    if not path.exists():
        raise DataMissing(f"{paths.rel(path)} missing; run `{REGEN}`")
    return read_table(path, columns=["obstacle", "approach", "joint", "samples", "endpoints", "mse_reduced",
                                     "mse_refined", "endpoints_compact", "mse_compact", "wavelet_parameters",
                                     "mse_wavelet"])


def load_keyframes(obstacle: str, approach: str, variant: str = "refined") -> kfm.Keyframes:
    path = keyframe_path(obstacle, approach)
    if not path.exists():
        raise DataMissing(f"{paths.rel(path)} missing; run `{REGEN}`")
    check_fresh(path)
    return kfm.load(path, variant)


@registry.table("reduction", "Reduction summary per recording (kinesthetic Sec. III.B)", experiment=NAME)
def reduction_table() -> pd.DataFrame:
    j = load_joints()
    rows = []
    for o, a in RECORDINGS:
        g = j[(j["obstacle"] == o) & (j["approach"] == a)]
        if len(g) == 0:
            continue
        n, k = int(g["samples"].iloc[0]), len(g)
        e = g["endpoints"].to_numpy()
        rows.append({"obstacle": o, "approach": a, "samples": n, "endpoints_min": int(e.min()),
                     "endpoints_median": float(np.median(e)), "endpoints_max": int(e.max()),
                     "reduction_factor": n * k / (2.0 * e.sum()),
                     "mse_reduced": float(g["mse_reduced"].mean()), "mse_refined": float(g["mse_refined"].mean())})
    if not rows:
        raise DataMissing(f"no reduced recordings in data/{NAME}/joints.parquet; run `{REGEN}`")
    return pd.DataFrame(rows)


def summary_table() -> pd.DataFrame:
    """Sec. III.B's typical figures, ours (over the recordings present) beside the paper's."""
    j = load_joints()
    per_rec = j.groupby(["obstacle", "approach"], sort=False)
    samples = per_rec["samples"].first()
    params = 2 * per_rec["endpoints"].sum()
    wparams = per_rec["wavelet_parameters"].sum()
    factor = samples * per_rec.size() / params
    p = paper.KINESTHETIC
    lo, hi = p["endpoints_per_joint"]
    rows = [
        ("recordings", f"{len(samples)}", "10"),
        ("samples per recording (median)", f"{samples.median():.0f}", f"{p['samples_typical'][0]}-{p['samples_typical'][1]}"),
        ("endpoints per joint (median; 10th-90th pct)",
         f"{j['endpoints'].median():.0f} ({j['endpoints'].quantile(0.1):.0f}-{j['endpoints'].quantile(0.9):.0f})",
         f"{lo}-{hi}"),
        ("reduction factor (median)", f"{factor.median():.0f}", f"about {p['reduction_factor']}"),
        ("parameters per recording (median)", f"{params.median():.0f}", f"about {p['parameters']}"),
        ("parameters per joint (median)", f"{2 * j['endpoints'].median():.0f}", f"about {p['parameters_per_joint']}"),
        ("eq. 1 MSE reduced, rad^2 (median)", f"{j.groupby(['obstacle', 'approach'])['mse_reduced'].mean().median():.5f}",
         f"per joint <= {p['reduction_threshold_rad2']}"),
        ("eq. 1 MSE refined, rad^2 (median)", f"{j.groupby(['obstacle', 'approach'])['mse_refined'].mean().median():.5f}",
         "lower (not given)"),
        ("beyond: compact endpoints per joint (median)", f"{j['endpoints_compact'].median():.0f}", "-"),
        ("beyond: compact parameters per recording (median)",
         f"{(2 * per_rec['endpoints_compact'].sum()).median():.0f}", "-"),
        ("beyond: wavelet parameters per recording (median)", f"{wparams.median():.0f}", "future work"),
    ]
    return pd.DataFrame(rows, columns=["quantity", "ours", "paper"])


def wavelet_grid(wavelets=wav.WAVELETS, threshold_rad2: float = THRESHOLD_RAD2) -> pd.DataFrame:
    """Parameters per recording of the wavelet reduction for several wavelets, beside piecewise-linear."""
    rows = []
    j = load_joints()
    for o, a in available_recordings():
        if not keyframe_path(o, a).exists():
            continue
        t, th = load_recording(o, a)
        row = {"obstacle": o, "approach": a,
               "piecewise_linear": int(2 * j[(j.obstacle == o) & (j.approach == a)]["endpoints"].sum())}
        for w in wavelets:
            row[w] = sum(r.parameters for r in wav.reduce(t, th, threshold_rad2, w, CONFIG["wavelet_mode"], True))
        rows.append(row)
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------------------------
def fig4_panels() -> list[dict]:
    """The three panels of Fig. 4; module k is joint_k (the repository's numbering, 0-based)."""
    return paper.KINESTHETIC["fig4"]


def plot_fig4(threshold_rad2: float | None = None, panels=None):
    """Fig. 4: original, reduced and refined trajectory of one joint per panel, deviations on a right axis.

    threshold_rad2=None plots the committed keyframes; a number reduces and refines those joints
    afresh at that threshold (for the notebook's slider)."""
    import matplotlib.pyplot as plt
    panels = panels or fig4_panels()
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 3.0 * len(panels)), squeeze=False)
    for ax, pnl in zip(axes[:, 0], panels):
        o, a, j = pnl["obstacle"], pnl["approach"], pnl["module"]
        if not recording_path(o, a).exists():
            ax.text(0.5, 0.5, f"recording {rec_id(o, a)} missing", ha="center", va="center", transform=ax.transAxes)
            ax.set_axis_off()
            continue
        t, th = load_recording(o, a)
        y = th[:, j]
        if threshold_rad2 is None:
            r = load_keyframes(o, a, "reduced")
            f = load_keyframes(o, a, "refined")
            rt, ra, ft, fa = r.times[j], r.angles[j], f.times[j], f.angles[j]
        else:
            rk = red.reduce(t, y[:, None], threshold_rad2)
            fk, _ = red.refine(t, y[:, None], rk)
            rt, ra, ft, fa = rk.times[0], rk.angles[0], fk.times[0], fk.angles[0]
        yr, yf = np.interp(t, rt, ra), np.interp(t, ft, fa)
        ax.plot(t, y, "k-", lw=1.2, label="original")
        ax.plot(rt, ra, "o--", color="tab:blue", ms=5, lw=0.8, mfc="none", label=f"reduced ({len(rt)} endpoints)")
        ax.plot(ft, fa, "^-", color="tab:red", ms=5, lw=0.8, mfc="none", label=f"refined ({len(ft)} endpoints)")
        ax.set_ylabel("angle (rad)")
        ax2 = ax.twinx()
        ax2.plot(t, yr - y, ":", color="tab:blue", lw=0.8)
        ax2.plot(t, yf - y, "-", color="tab:red", lw=0.6, alpha=0.8)
        ax2.set_ylabel("deviation (rad)")
        mr, mf = np.mean((yr - y) ** 2), np.mean((yf - y) ** 2)
        ax.set_title(f"Module {j}, \"{a.replace('_', ' ')}\" on the {OBSTACLE_LABEL[o]}: {len(t)} samples -> "
                     f"{len(rt)} endpoints (paper: {pnl['samples']} -> {pnl['endpoints']}); "
                     f"MSE {mr:.4f} -> {mf:.4f} rad$^2$", fontsize=9)
        ax.legend(loc="upper left", fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def plot_parameters():
    """Parameters per recording: piecewise-linear keyframes vs wavelet reduction at the same budget."""
    import matplotlib.pyplot as plt
    j = load_joints()
    g = j.groupby(["obstacle", "approach"], sort=False)
    pl, wv, cp = 2 * g["endpoints"].sum(), g["wavelet_parameters"].sum(), 2 * g["endpoints_compact"].sum()
    labels = [f"{o}\n{a.replace('_', ' ')}" for o, a in pl.index]
    x = np.arange(len(labels))
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.bar(x - 0.27, pl.to_numpy(), 0.27, label="piecewise linear, reduced/refined (2 per endpoint)")
    ax.bar(x, cp.to_numpy(), 0.27, label="piecewise linear, compact (beyond the paper)")
    ax.bar(x + 0.27, wv.to_numpy(), 0.27, label=f"wavelet {CONFIG['wavelet']} (2 per coefficient)")
    ax.axhline(paper.KINESTHETIC["parameters"], color="k", ls=":", lw=1, label="paper: about 360")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("parameters")
    ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------
# benchmark
# ---------------------------------------------------------------------------------------------
def bench_input(n: int = 3000) -> tuple[np.ndarray, np.ndarray, str]:
    """A 3000-sample, 16-joint recording: the first n samples of the longest recording with >= n samples;
    else a seeded synthetic trajectory (labelled so)."""
    recs = [(len(load_recording(*r)[0]), r) for r in available_recordings()]
    recs = [x for x in recs if x[0] >= n]
    if recs:
        _, r = max(recs)
        t, th = load_recording(*r)
        return t[:n], th[:n], f"{rec_id(*r)} (first {n} samples)"
    return (*synthetic(0, n), f"synthetic seed 0 ({n} samples; no recording has {n})")


def synthetic(seed: int, n: int = 3000, k: int = 16, dt_s: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """A seeded stand-in with the recordings' shape: slow sinusoids + a random walk + jitter, rad."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt_s
    th = np.zeros((n, k))
    for j in range(k):
        for _ in range(4):
            f, ph, amp = rng.uniform(0.005, 0.05), rng.uniform(0, 2 * np.pi), rng.uniform(0.1, 0.5)
            th[:, j] += amp * np.sin(2 * np.pi * f * t + ph)
        th[:, j] += np.cumsum(rng.normal(0, 0.003, n)) + rng.normal(0, 0.01, n)
    return t, th


def _mse_idx(t, y, idx):
    return float(np.mean((np.interp(t, t[idx], y[idx]) - y) ** 2))


def bottomup_endpoints(t, y, threshold_rad2):
    """ruptures BottomUp, continuous linear cost, jump 1: fewest endpoints of its merge sequence with
    MSE <= threshold. Its epsilon rule stops after the merge that crosses the budget, so when the
    result is over, the state one merge earlier (one more breakpoint) is taken."""
    import ruptures as rpt
    n = len(y)
    algo = rpt.BottomUp(model="clinear", jump=1).fit(y)
    b = algo.predict(epsilon=threshold_rad2 * n)
    idx = np.array([0] + [x - 1 for x in b])
    if _mse_idx(t, y, idx) > threshold_rad2:
        b = algo.predict(n_bkps=len(b))
        idx = np.array([0] + [x - 1 for x in b])
    return idx


def vw_endpoints(t, y, threshold_rad2, iters: int = 60):
    """simplification's Visvalingam-Whyatt on (t_s, angle_rad): the largest area threshold (bisection in
    log space) whose result has MSE <= threshold."""
    from simplification.cutil import simplify_coords_vw_idx
    coords = np.ascontiguousarray(np.column_stack([t, y]))
    lo, hi = -12.0, 4.0
    best = np.arange(len(y))
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        idx = np.asarray(simplify_coords_vw_idx(coords, 10.0 ** mid), dtype=np.int64)
        if _mse_idx(t, y, idx) <= threshold_rad2:
            lo, best = mid, idx
        else:
            hi = mid
    return best


@registry.bench(NAME, "reduction: speed vs O(n^2), endpoints vs BottomUp/VW, all recordings < 5 s")
def bench_reduction() -> list[BenchResult]:
    thr = THRESHOLD_RAD2
    t, th, label = bench_input()
    k = th.shape[1]
    c0 = time.process_time()
    fast = [red.reduce_joint(t, th[:, j], thr) for j in range(k)]
    c1 = time.process_time()
    ref = [red.reduce_joint_reference(t, th[:, j], thr) for j in range(k)]
    c2 = time.process_time()
    same = all(np.array_equal(a, b) for a, b in zip(fast, ref))
    speedup = (c2 - c1) / max(c1 - c0, 1e-9)
    out = [BenchResult("reduction-speedup", speedup, ">= 20x faster than the O(n^2) reference", speedup >= 20 and same,
                       f"{speedup:.0f}x ({c1 - c0:.2f} s vs {c2 - c1:.2f} s CPU, 16 joints; same endpoints: {same})",
                       {"input": label, "fast_cpu_s": round(c1 - c0, 3), "reference_cpu_s": round(c2 - c1, 3),
                        "same_endpoints": same})]
    # baselines at equal MSE
    c0 = time.process_time()
    bu = [bottomup_endpoints(t, th[:, j], thr) for j in range(k)]
    c1 = time.process_time()
    vw = [vw_endpoints(t, th[:, j], thr) for j in range(k)]
    c2 = time.process_time()
    ours_n = sum(len(i) for i in fast)
    bu_n, vw_n = sum(len(i) for i in bu), sum(len(i) for i in vw)
    mses = {name: max(_mse_idx(t, th[:, j], ii[j]) for j in range(k)) for name, ii in
            (("ours", fast), ("bottomup", bu), ("vw", vw))}
    c3 = time.process_time()
    comp, _ = red.compact(t, th, thr)
    c4 = time.process_time()
    comp_n = int(comp.endpoints.sum())
    ok = ours_n <= bu_n and ours_n <= vw_n
    out.append(BenchResult("reduction-endpoints", ours_n / min(bu_n, vw_n), "no more endpoints than BottomUp or VW "
                           "at the same MSE", ok,
                           f"ours {ours_n}, BottomUp-clinear {bu_n}, VW {vw_n} endpoints (16 joints, MSE <= {thr})",
                           {"input": label, "ours_endpoints": ours_n, "bottomup_endpoints": bu_n, "vw_endpoints": vw_n,
                            "bottomup_cpu_s": round(c1 - c0, 3), "vw_cpu_s": round(c2 - c1, 3),
                            "max_joint_mse": {a: round(b, 6) for a, b in mses.items()}}))
    out.append(BenchResult("reduction-endpoints-refined", comp_n / min(bu_n, vw_n),
                           "beyond the paper: compact (refined within the budget) vs BottomUp and VW", comp_n <= min(bu_n, vw_n),
                           f"compact {comp_n} endpoints vs BottomUp {bu_n}, VW {vw_n} (MSE <= {thr} per joint)",
                           {"compact_cpu_s": round(c4 - c3, 3),
                            "compact_max_joint_mse": round(float(comp.mse(t, th).max()), 6)}))
    # all recordings, reduced and refined
    recs = available_recordings()
    data = [load_recording(*r) for r in recs]
    c0 = time.process_time()
    for tt, tth in data:
        red.reduce_and_refine(tt, tth, thr)
    cpu = time.process_time() - c0
    full = len(recs) == len(RECORDINGS)
    out.append(BenchResult("reduction-all", cpu, "all 10 recordings reduced and refined in < 5 s on one core",
                           full and cpu < 5.0, f"{cpu:.2f} s CPU for {len(recs)} of {len(RECORDINGS)} recordings",
                           {"recordings": len(recs), "samples": int(sum(len(d[0]) for d in data))}))
    return out


# ---------------------------------------------------------------------------------------------
# notebook helpers
# ---------------------------------------------------------------------------------------------
def status() -> pd.DataFrame:
    """Which recordings and keyframe files are present, and whether the keyframes are up to date."""
    rows = []
    for o, a in RECORDINGS:
        kp = keyframe_path(o, a)
        state = "missing"
        if kp.exists():
            try:
                check_fresh(kp)
                state = "ok"
            except LogError as exc:
                state = f"stale ({exc.field})"
        rows.append({"obstacle": o, "approach": a, "recording": recording_path(o, a).exists(), "keyframes": state})
    return pd.DataFrame(rows)


def have_data() -> bool:
    """True when joints.parquet exists and every keyframe file in it is up to date."""
    if not (paths.DATA / NAME / "joints.parquet").exists():
        return False
    s = status()
    return bool((s["keyframes"] == "ok").any()) and not s["keyframes"].str.startswith("stale").any()


def threshold_explorer():
    """An ipywidgets slider over the threshold that redraws Fig. 4 (reduced and refined afresh).
    Executed without a live kernel it shows the figure at the default threshold."""
    import ipywidgets as widgets
    import matplotlib.pyplot as plt

    def show(threshold_rad2):
        fig = plot_fig4(threshold_rad2)
        plt.show()
        plt.close(fig)
    slider = widgets.FloatLogSlider(value=THRESHOLD_RAD2, base=10, min=-4, max=-1, step=0.1,
                                    description="MSE rad^2", readout_format=".4f", continuous_update=False)
    return figures.interactive(show, threshold_rad2=slider)
