"""Evaluation of a learned gait from its logged trajectories, and the paper's three kinds of failure.

Windows (from the episode log, times relative to the phase starts):
  reference : the last 5 s of training phase 1 (teacher driving the motors, steady state)
  run       : the last 5 s of the 30 s running phase (the paper's Fig. 4 shows 25-30 s into it)
  recovery  : the last 5 s of the recovery time after the power cut

A window "keeps the gait" when all of these hold (the rules, with their thresholds):
  alive   : median over the 8 hip/knee commands of SD(window) / SD(reference) >= AMP_MIN (0.3)
  cycle   : the dominant frequency of the hip commands is within FREQ_TOL (15 %) of the teacher's
  shape   : the best lag-aligned correlation of the 8 encoder signals with the reference,
            averaged over the encoders with one common lag, >= SHAPE_MIN (0.8) (same cycle and the
            same phase relation between joints and legs)
  upright : trunk up-axis z >= 0.5 and trunk height >= 0.10 m throughout the window, and over the whole
            run phase for the run window
Speed (reported, not a rule): the trunk's straight-line ground distance over the window / its duration, in
any direction (learned gaits often turn away from the teacher's +x heading).

Classification (the paper's Sec. IV list):
  fixed_point : the run window is not alive (outputs die out, the robot freezes)
  erratic     : the run window is alive but fails cycle, shape or upright (wrong or no limit cycle)
  no_return   : the run window keeps the gait but the recovery window does not
  stable      : both windows keep the gait
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .elm import PHASES
from .quadruped import ACTUATORS, ENCODERS

WINDOW_S = 5.0
AMP_MIN = 0.3
FREQ_TOL = 0.15
SHAPE_MIN = 0.8
UP_MIN = 0.5
Z_MIN = 0.10
KINDS = ("stable", "fixed_point", "erratic", "no_return")
KIND_COLORS = {"stable": "tab:green", "no_return": "tab:orange", "erratic": "tab:purple", "fixed_point": "0.5"}
CMD_HK = [f"cmd_{a}" for a in ACTUATORS if not a.endswith("abd")]
TEACH_HK = [f"teach_{a}" for a in ACTUATORS if not a.endswith("abd")]
ENC = [f"enc_{e}" for e in ENCODERS]


def phase_window(log: pd.DataFrame, phase: str, last_s: float = WINDOW_S) -> pd.DataFrame:
    rows = log[log["phase"] == PHASES[phase]]
    if len(rows) == 0:
        return rows
    t_end = rows["time_s"].iloc[-1]
    return rows[rows["time_s"] > t_end - last_s]


def _resample(df: pd.DataFrame, cols, dt: float = 0.005):
    t = df["time_s"].to_numpy(dtype=np.float64)
    grid = np.arange(t[0], t[-1], dt)
    return grid, np.stack([np.interp(grid, t, df[c].to_numpy(dtype=np.float64)) for c in cols], axis=1)


def dominant_freq(df: pd.DataFrame, cols, dt: float = 0.005) -> float:
    _, x = _resample(df, cols, dt)
    x = x - x.mean(axis=0)
    n = 8 * len(x)
    spec = (np.abs(np.fft.rfft(x, n=n, axis=0)) ** 2).sum(axis=1)
    f = np.fft.rfftfreq(n, dt)
    spec[f < 0.3] = 0.0
    return float(f[int(np.argmax(spec))])


def shape_corr(win: pd.DataFrame, ref: pd.DataFrame, period_s: float, dt: float = 0.005) -> float:
    """max over lags (one period) of the mean over encoders of corr(win_c(t), ref_c(t + lag))."""
    _, a = _resample(win, ENC, dt)
    _, b = _resample(ref, ENC, dt)
    m = min(len(a), len(b)) - int(period_s / dt) - 1
    if m < int(period_s / dt):
        return float("nan")
    a = a[:m]
    best = -1.0
    for lag in range(int(period_s / dt) + 1):
        bb = b[lag:lag + m]
        num = ((a - a.mean(0)) * (bb - bb.mean(0))).sum(0)
        den = np.sqrt(((a - a.mean(0)) ** 2).sum(0) * ((bb - bb.mean(0)) ** 2).sum(0)) + 1e-12
        best = max(best, float(np.mean(num / den)))
    return best


def window_metrics(win: pd.DataFrame, ref: pd.DataFrame, freq_hz: float, upright_span=None) -> dict:
    sd_ref = ref[TEACH_HK].to_numpy().std(axis=0)
    sd_win = win[CMD_HK].to_numpy().std(axis=0)
    amp = float(np.median(sd_win / np.maximum(sd_ref, 1e-9)))
    span = win if upright_span is None else upright_span
    up_ok = bool((span["trunk_up"] >= UP_MIN).all() and (span["trunk_z_m"] >= Z_MIN).all())
    out = {"amp_ratio": amp, "upright": up_ok, "freq_hz": float("nan"), "shape_corr": float("nan")}
    if amp >= 0.05:
        out["freq_hz"] = dominant_freq(win, [c for c in CMD_HK if "hip" in c])
        out["shape_corr"] = shape_corr(win, ref, 1.0 / freq_hz)
    out["alive"] = amp >= AMP_MIN
    out["cycle"] = bool(abs(out["freq_hz"] - freq_hz) <= FREQ_TOL * freq_hz) if out["alive"] else False
    out["shape"] = bool(out["shape_corr"] >= SHAPE_MIN) if out["alive"] else False
    out["keeps_gait"] = out["alive"] and out["cycle"] and out["shape"] and up_ok
    t = win["time_s"].to_numpy()
    x, y = win["trunk_x_m"].to_numpy(), win["trunk_y_m"].to_numpy()
    # ground speed in any direction (a learned gait may turn away from +x): straight-line distance
    # between the window's first and last trunk positions over its duration
    out["speed_m_s"] = float(np.hypot(x[-1] - x[0], y[-1] - y[0]) / (t[-1] - t[0])) if len(t) > 1 else float("nan")
    return out


def evaluate(log: pd.DataFrame, freq_hz: float) -> dict:
    """Metrics of the run and recovery windows and the failure kind (see the module docstring)."""
    ref = phase_window(log, "train1")
    run_all = log[log["phase"] == PHASES["run"]]
    run = phase_window(log, "run")
    rec = phase_window(log, "recover")
    r = window_metrics(run, ref, freq_hz, upright_span=run_all)
    out = {f"run_{k}": v for k, v in r.items()}
    out["teacher_speed_m_s"] = window_metrics(ref, ref, freq_hz)["speed_m_s"]
    if len(rec):
        c = window_metrics(rec, ref, freq_hz, upright_span=rec)
        out.update({f"rec_{k}": v for k, v in c.items()})
    else:
        out["rec_keeps_gait"] = False
    if not r["alive"]:
        kind = "fixed_point"
    elif not r["keeps_gait"]:
        kind = "erratic"
    elif not out["rec_keeps_gait"]:
        kind = "no_return"
    else:
        kind = "stable"
    out["kind"] = kind
    out["stable"] = kind == "stable"
    tr = log[log["phase"].isin([PHASES["train1"], PHASES["train2"]])]
    out["train_mse_last_period"] = float(tr["mse"].iloc[-int(round(1 / freq_hz / 0.0082)):].mean()) if len(tr) else float("nan")
    return out


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Trailing moving average over n samples (shorter at the start)."""
    x = np.asarray(x, dtype=np.float64)
    c = np.cumsum(np.insert(x, 0, 0.0))
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(0, idx - n)
    return (c[idx] - c[lo]) / (idx - lo)
