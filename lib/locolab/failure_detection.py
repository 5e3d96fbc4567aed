"""Failure detection from accelerometers (kinesthetic paper, Section V).

A running trial's accelerometer vector (m/s^2) is averaged over the last `window` samples (causal,
as it would run on the robot), subtracted from a low-pass filtered successful baseline trial of the
same approach at the same sample, and the magnitude of the difference is the error signal (m/s^2).
Failure is declared the first time the error exceeds a threshold.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from . import figures

WINDOW_SAMPLES = 5       # paper: "a simple 5 timestep averaging window"
SAMPLE_HZ = 20.0         # paper: logs at about 20 Hz
BASELINE_CUTOFF_HZ = 1.0  # our choice; the paper does not state its low-pass filter


def _check(acc: np.ndarray, name: str) -> np.ndarray:
    acc = np.asarray(acc, dtype=np.float64)
    if acc.ndim != 2 or acc.shape[1] != 3:
        raise ValueError(f"{name}: expected an (n, 3) accelerometer array, got shape {acc.shape}")
    if len(acc) < 2:
        raise ValueError(f"{name}: needs at least 2 samples, got {len(acc)}")
    if not np.isfinite(acc).all():
        raise ValueError(f"{name}: contains NaN or inf")
    return acc


def moving_average(acc: np.ndarray, window: int = WINDOW_SAMPLES) -> np.ndarray:
    """Causal mean over the last `window` samples (fewer at the start); shape kept."""
    if window < 1:
        raise ValueError(f"window must be >= 1 sample, got {window}")
    acc = np.asarray(acc, dtype=np.float64)
    c = np.cumsum(np.vstack([np.zeros((1, acc.shape[1])), acc]), axis=0)
    idx = np.arange(1, len(acc) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)[:, None]


def lowpass(acc: np.ndarray, cutoff_hz: float = BASELINE_CUTOFF_HZ, sample_hz: float = SAMPLE_HZ) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass (the baseline is a recorded trial, so offline is fine)."""
    if not 0 < cutoff_hz < sample_hz / 2:
        raise ValueError(f"cutoff_hz must lie in (0, {sample_hz / 2}) Hz, got {cutoff_hz}")
    b, a = signal.butter(2, cutoff_hz / (sample_hz / 2))
    acc = np.asarray(acc, dtype=np.float64)
    if len(acc) <= 3 * max(len(a), len(b)):
        return acc.copy()
    return signal.filtfilt(b, a, acc, axis=0)


def causal_lowpass(acc: np.ndarray, cutoff_hz: float, sample_hz: float = SAMPLE_HZ) -> np.ndarray:
    """Causal 2nd-order Butterworth low-pass (runs on-line), started at the first sample's value."""
    b, a = signal.butter(2, cutoff_hz / (sample_hz / 2))
    acc = np.asarray(acc, dtype=np.float64)
    zi = signal.lfilter_zi(b, a)[:, None] * acc[0][None, :]
    return signal.lfilter(b, a, acc, axis=0, zi=zi)[0]


def error_signal(trial_acc, baseline_acc, window: int = WINDOW_SAMPLES,
                 cutoff_hz: float = BASELINE_CUTOFF_HZ, sample_hz: float = SAMPLE_HZ,
                 trial_cutoff_hz: float | None = None) -> np.ndarray:
    """|moving_average(trial) - lowpass(baseline)| per sample (m/s^2), over the common length.

    trial_cutoff_hz: also low-pass the running trial (causally) at this frequency, keeping only the
    slow, gravity-dominated part (the module's tilt) — beyond the paper, which uses the 5-sample mean alone.
    """
    trial = _check(trial_acc, "trial accelerometer")
    base = _check(baseline_acc, "baseline accelerometer")
    n = min(len(trial), len(base))
    run = moving_average(trial[:n], window)
    if trial_cutoff_hz is not None:
        run = causal_lowpass(run, trial_cutoff_hz, sample_hz)
    diff = run - lowpass(base[:n], cutoff_hz, sample_hz)
    return np.linalg.norm(diff, axis=1)


@dataclass
class Detection:
    detected: bool
    time_s: float | None   # first time the error exceeds the threshold
    max_error: float       # m/s^2


def detect(error: np.ndarray, time_s: np.ndarray, threshold: float) -> Detection:
    """First crossing of `threshold` (m/s^2) by the error signal."""
    if threshold <= 0:
        raise ValueError(f"threshold must be > 0 m/s^2, got {threshold}")
    error = np.asarray(error)
    above = np.flatnonzero(error > threshold)
    if len(above) == 0:
        return Detection(False, None, float(error.max()))
    return Detection(True, float(np.asarray(time_s)[above[0]]), float(error.max()))


def confusion(max_errors: np.ndarray, failed: np.ndarray, threshold: float) -> dict:
    """Counts of detected failures and false alarms at one threshold, from per-trial maximum errors."""
    max_errors, failed = np.asarray(max_errors), np.asarray(failed, dtype=bool)
    alarm = max_errors > threshold
    return {"threshold": threshold, "true_alarms": int((alarm & failed).sum()), "failures": int(failed.sum()),
            "false_alarms": int((alarm & ~failed).sum()), "successes": int((~failed).sum())}


# --- on the recording experiment's replay trials (data/recording/) ---------------------------------

def trial_acc(obstacle: str, approach: str, trial: int, module: int = 0, root=None):
    """(time_s[n], acc[n, 3]) of one module's accelerometer in a logged replay trial."""
    from .kinesthetic_log import load_trial
    df = load_trial(obstacle, approach, trial, root)
    cols = [f"acc_{module:02d}_{a}" for a in "xyz"]
    return df["time_s"].to_numpy(np.float64), df[cols].to_numpy(np.float64)


def baseline_trial(summary, obstacle: str, approach: str) -> int | None:
    """The baseline of an approach: its first successful trial (None when no trial succeeded)."""
    rows = summary[(summary.obstacle == obstacle) & (summary.approach == approach) & summary.success]
    return int(rows.trial.min()) if len(rows) else None


def trial_errors(summary, module: int | str = 0, window: int = WINDOW_SAMPLES,
                 cutoff_hz: float = BASELINE_CUTOFF_HZ, trial_cutoff_hz: float | None = None, root=None) -> dict:
    """Error signals of every non-baseline trial against its approach's baseline.

    module: a module index, or "all" for the mean of the 16 modules' error signals (beyond the paper).
    Returns {(obstacle, approach, trial): (time_s, error_m_s2)}.
    """
    modules = range(16) if module == "all" else [int(module)]
    out = {}
    for (obstacle, approach), rows in summary.groupby(["obstacle", "approach"], sort=False):
        base = baseline_trial(summary, obstacle, approach)
        if base is None:
            continue
        baselines = {m: trial_acc(obstacle, approach, base, m, root)[1] for m in modules}
        for k in rows.trial:
            if k == base:
                continue
            errs = []
            for m in modules:
                t, a = trial_acc(obstacle, approach, int(k), m, root)
                errs.append(error_signal(a, baselines[m], window, cutoff_hz, trial_cutoff_hz=trial_cutoff_hz))
            n = min(len(e) for e in errs)
            out[(obstacle, approach, int(k))] = (t[:n], np.mean([e[:n] for e in errs], axis=0))
    return out


def evaluate(summary, errors: dict, threshold: float):
    """One row per trial: success, baseline, max error (m/s^2), detected, first detection time (s)."""
    import pandas as pd
    rows = []
    for (obstacle, approach, k), (t, e) in errors.items():
        d = detect(e, t, threshold)
        ok = bool(summary[(summary.obstacle == obstacle) & (summary.approach == approach)
                          & (summary.trial == k)].success.iloc[0])
        rows.append({"obstacle": obstacle, "approach": approach, "trial": k, "success": ok,
                     "baseline_trial": baseline_trial(summary, obstacle, approach),
                     "max_error_m_s2": d.max_error, "detected": d.detected,
                     "detect_time_s": d.time_s if d.detected else np.nan, "duration_s": float(t[-1])})
    return pd.DataFrame(rows)


def roc(evaluation, thresholds) -> "pd.DataFrame":
    """Detected failures and false alarms over a range of thresholds (m/s^2)."""
    import pandas as pd
    failed = ~evaluation.success.to_numpy(bool)
    return pd.DataFrame([confusion(evaluation.max_error_m_s2.to_numpy(), failed, float(th)) for th in thresholds])


# --- figures ------------------------------------------------------------------------------------

def example_pair(summary, prefer=("ledge", "roll")) -> dict | None:
    """An approach with a baseline, a failed and a second successful trial (the paper's Fig 6 roles);
    the paper's (ledge, roll) when it qualifies. None when no approach has a failure and two successes."""
    groups = list(summary.groupby(["obstacle", "approach"], sort=False))
    groups.sort(key=lambda g: g[0] != tuple(prefer))
    for (obstacle, approach), rows in groups:
        ok = sorted(int(k) for k in rows[rows.success].trial)
        bad = sorted(int(k) for k in rows[~rows.success].trial)
        if len(ok) >= 2 and bad:
            return {"obstacle": obstacle, "approach": approach, "baseline_trial": ok[0],
                    "failed_trial": bad[0], "successful_trial": ok[1]}
    return None


def plot_fig6(pair: dict | None, module: int = 0, root=None):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    if pair is None:
        for ax in axes:
            ax.text(0.5, 0.5, "no approach has a failed and two successful trials", ha="center",
                    transform=ax.transAxes)
        return fig
    o, a = pair["obstacle"], pair["approach"]
    t0, base = trial_acc(o, a, pair["baseline_trial"], module, root)
    for ax, key in zip(axes, ("failed_trial", "successful_trial")):
        t, acc = trial_acc(o, a, pair[key], module, root)
        for j, (axis, color) in enumerate(zip("xyz", ("C0", "C1", "C2"))):
            ax.plot(t0, base[:, j], color=color, lw=1.2, label=f"baseline {axis}")
            ax.plot(t, acc[:, j], color=color, lw=1.0, ls=":", label=f"trial {pair[key]} {axis}")
        ax.set_ylabel("acceleration (m/s²)")
        ax.set_title(f"{o}, {a}: baseline trial {pair['baseline_trial']} vs "
                     f"{key.split('_')[0]} trial {pair[key]}")
        ax.legend(ncol=3, fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def plot_fig7(pair: dict | None, errors: dict, threshold: float):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 3.2))
    if pair is not None:
        o, a = pair["obstacle"], pair["approach"]
        for key, style in (("failed_trial", "C3"), ("successful_trial", "C2")):
            t, e = errors[(o, a, pair[key])]
            ax.plot(t, e, color=style, lw=1, label=f"{key.split('_')[0]} trial {pair[key]}")
        ax.set_title(f"{o}, {a}: error against baseline trial {pair['baseline_trial']}")
    ax.axhline(threshold, color="k", ls="--", lw=1, label=f"threshold {threshold:g} m/s²")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("|Δ acceleration| (m/s²)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_roc(evaluations: dict, thresholds=None):
    """Fraction of failures detected and of successes flagged against the threshold, per detector."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 3.5))
    for i, (label, ev) in enumerate(evaluations.items()):
        th = thresholds if thresholds is not None else np.linspace(0.5, max(1.0, ev.max_error_m_s2.max()), 200)
        r = roc(ev, th)
        if r.failures.iloc[0]:
            ax.plot(r.threshold, r.true_alarms / r.failures, color=f"C{i}", label=f"{label}: failures detected")
        if r.successes.iloc[0]:
            ax.plot(r.threshold, r.false_alarms / r.successes, color=f"C{i}", ls="--",
                    label=f"{label}: successes flagged")
    ax.set_xlabel("threshold (m/s²)")
    ax.set_ylabel("fraction of trials")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def best_separation(evaluation) -> dict:
    """The threshold (between distinct observed maximum errors) with the most correct decisions; ties: lowest."""
    e = np.unique(evaluation.max_error_m_s2.to_numpy())
    candidates = np.concatenate([[e[0] - 0.1], (e[1:] + e[:-1]) / 2, [e[-1] + 0.1]])
    failed = ~evaluation.success.to_numpy(bool)
    scores = [confusion(evaluation.max_error_m_s2, failed, float(th)) for th in candidates if th > 0]
    return max(scores, key=lambda c: (c["true_alarms"] + c["successes"] - c["false_alarms"], -c["threshold"]))


def threshold_explorer(pair, errors: dict, threshold: float):
    """An ipywidgets slider over the threshold that redraws Fig 7 on the logged trials."""
    import ipywidgets as widgets
    import matplotlib.pyplot as plt

    def show(threshold_m_s2):
        fig = plot_fig7(pair, errors, threshold_m_s2)
        plt.show()
        plt.close(fig)
    slider = widgets.FloatSlider(value=threshold, min=0.5, max=30.0, step=0.5, description="m/s²",
                                 continuous_update=False)
    return figures.interactive(show, threshold_m_s2=slider)
