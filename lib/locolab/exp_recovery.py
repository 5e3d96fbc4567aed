"""Beyond the paper: close the loop on failure detection — detect on-line, rewind, try again.

The kinesthetic paper's future work (Sec. VI, item 4) is to "extend the failure detection scheme to
close the loop and apply corrective action in real-time". Here the paper's detector (Section V, as in
notebook 04: the head module's accelerometer averaged over the last 5 samples, minus the 1 Hz low-passed
accelerometer of the approach's Table I baseline trial at the same recording time) runs on-line during
the replay of each reference recording, and the corrective action is the simplest an operator has:

- when the error exceeds the approach's threshold, the slave is commanded back along the recording,
  REWIND_S of recording time at the recorded pace (the reference played backwards), and then forward
  again from there; the detector's 5-sample window starts afresh after the rewind;
- at most MAX_RETRIES rewinds per trial; a detection after the last one is ignored;
- the detector reads the 20 Hz log's samples (the sample logged at tick i averages tick i-1) and the
  rewind begins at tick i+1: 50 ms later than a robot that acted the moment the sample arrived.

The start poses are start-offsets' 14 (8 gaps, 6 headings), where the recordings fail often enough to
count (notebook 04 has 3 non-roll failures at the common pose). Per approach:

1. phase "tuning": the detector only observes (open loop), on TUNING_TRIALS tuning seeds per start pose
   that no committed trial uses; the approach's threshold is the one that makes the most correct
   decisions there (failure_detection.best_separation; no failure seen: above every maximum, so never
   acting);
2. phase "open": the detector observes with that threshold, on Table I's five trial seeds per pose: the
   same replays as start-offsets' "original" rows (a test checks the outcomes), now with their error
   signals: detected failures and false alarms on trials the threshold never saw;
3. phase "closed": the same seeds and poses with the rewind on;
4. phase "closed_once": the same with a single rewind, so that what the detector does after a rewind
   cannot matter: is it the rewind itself that fails?

A replay in which the detector never fires is the open-loop replay bit for bit. The rolls have no
successful Table I trial and so no baseline; they are left out.

One task per (obstacle, approach): data/recovery/<obstacle>-<approach>.parquet, one row per phase,
start pose and trial.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np
import pandas as pd

from . import exp_ledge_heights as lh, exp_recording, exp_start_offsets as so, failure_detection as fd
from . import kinesthetic_log as kl, logs, registry, replay
from . import snake_robot as sr
from .registry import Experiment

NAME = "recovery"
REWIND_S = 5.0           # recording time rewound per detection, s
MAX_RETRIES = 2
MODULE = 0               # the head module, as in the paper's Fig 6
TUNING_TRIALS = 3
TRIALS = exp_recording.N_TRIALS
PHASES = ("tuning", "open", "closed", "closed_once")
RETRIES = {"tuning": 0, "open": 0, "closed": MAX_RETRIES, "closed_once": 1}
_ACC0 = 1 + 2 * sr.N_MODULES + 3 * MODULE     # the module's acc_x column in a Slave log row


def approaches(summary) -> list[tuple[str, str]]:
    """(obstacle, approach) of every approach with a successful Table I trial (a baseline)."""
    return [(o, a) for o in kl.OBSTACLES for a in kl.APPROACHES
            if fd.baseline_trial(summary, o, a) is not None]


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "ledge-flop", "seed": exp_recording.tuning_seed("ledge", "flop", 1), "obstacle": "ledge",
                 "approach": "flop", "conditions": [[5.0, 0.0]], "tuning_trials": 1, "trials": 1}]
    return [{"id": f"{o}-{a}", "seed": exp_recording.tuning_seed(o, a, 1), "obstacle": o, "approach": a,
             "conditions": [list(c) for c in so.conditions()], "tuning_trials": TUNING_TRIALS, "trials": TRIALS}
            for o, a in approaches(kl.load_summary())]


def baseline(obstacle: str, approach: str, root=None) -> tuple[int, np.ndarray]:
    """(trial, its head accelerometer low-passed as failure_detection does, [n, 3] m/s^2)."""
    k = fd.baseline_trial(kl.load_summary(root), obstacle, approach)
    if k is None:
        raise ValueError(f"recovery: {obstacle} {approach} has no successful Table I trial to serve as baseline")
    return k, fd.lowpass(fd.trial_acc(obstacle, approach, k, MODULE, root)[1])


def closed_loop_trial(obstacle: str, reference, base_lp: np.ndarray, var: dict, threshold: float | None,
                      max_retries: int | None = None) -> tuple[bool, dict]:
    """Replay reference (t_s, theta_rad) with the on-line detector; rewind on detection, at most
    max_retries times (default MAX_RETRIES; 0: the detector only observes).

    threshold None: nothing is detected.
    Returns (success, info); info holds the error signal's maximum (m/s^2), the recording times (s) of
    the detections acted on (`retry_at_s`) and of the first crossing (`first_detect_s`, NaN if none), the
    simulated time, the final state and the 20 Hz log rows."""
    max_retries = MAX_RETRIES if max_retries is None else max_retries
    fn = replay.from_samples(*reference)
    n = int(round(replay.duration_s(reference[0]) * replay.RATE_HZ))
    s = replay.Slave(obstacle, var)
    window: deque = deque(maxlen=fd.WINDOW_SAMPLES)
    max_err, first, retries = 0.0, float("nan"), []
    i = 0
    while i < n:
        s.step_tick(fn(i / replay.RATE_HZ), log=True)
        window.append(s.rows[-1][_ACC0:_ACC0 + 3])
        err = float(np.linalg.norm(np.mean(window, axis=0) - base_lp[min(i, len(base_lp) - 1)]))
        max_err = max(max_err, err)
        if threshold is not None and err > threshold:
            if math.isnan(first):
                first = i / replay.RATE_HZ
            if len(retries) < max_retries:
                retries.append(i / replay.RATE_HZ)
                back = max(0, i - int(round(REWIND_S * replay.RATE_HZ)))
                for j in range(i - 1, back - 1, -1):           # the recording played backwards
                    s.step_tick(fn(j / replay.RATE_HZ), log=True)
                window.clear()
                i = back + 1
                continue
        i += 1
    ok, info = replay.settle_and_judge(s, fn(replay.duration_s(reference[0])))
    info.update({"max_error_m_s2": max_err, "first_detect_s": first, "retry_at_s": retries,
                 "sim_s": float(s.data.time), "qpos": s.data.qpos.copy(), "rows": s.rows})
    return ok, info


def _row(o, a, phase, gap, yaw, k, seed, ok, info) -> dict:
    row = {"obstacle": o, "approach": a, "phase": phase, "gap_cm": float(gap), "yaw_deg": float(yaw), "trial": k,
           "seed": seed, "success": bool(ok), "max_error_m_s2": info["max_error_m_s2"],
           "detected": not math.isnan(info["first_detect_s"]),
           "first_detect_s": -1.0 if math.isnan(info["first_detect_s"]) else info["first_detect_s"],
           "retries": len(info["retry_at_s"]),
           "retry_at_s": ",".join(f"{t:.2f}" for t in info["retry_at_s"]), "sim_s": info["sim_s"],
           "touch_floor": bool(info["touch_floor"]), "min_x_m": info["min_x_m"], "max_x_m": info["max_x_m"]}
    row.update({f"qpos_{i:02d}": float(x) for i, x in enumerate(info["qpos"])})
    return row


def choose_threshold(tuning: pd.DataFrame) -> float:
    """The threshold (m/s^2) with the most correct decisions on the tuning rows (best_separation), taken on
    the errors as stored (float32), so that the committed rows give the committed threshold again."""
    rows = tuning[["success", "max_error_m_s2"]].astype({"max_error_m_s2": np.float32})
    return float(fd.best_separation(rows)["threshold"])


def replay_phase(o, a, ref, base_lp, phase, conditions, trials, seed_of, threshold) -> list[dict]:
    rows = []
    for g, y in conditions:
        for k in range(1, trials + 1):
            seed = seed_of(o, a, k)
            ok, info = closed_loop_trial(o, ref, base_lp, so.offset_variation(seed, g, y), threshold,
                                         max_retries=RETRIES[phase])
            rows.append(_row(o, a, phase, g, y, k, seed, ok, info))
    return rows


def run(task: dict, out) -> dict:
    o, a = task["obstacle"], task["approach"]
    ref = lh.as_recorded(*kl.load_reference(o, a))
    base_k, base_lp = baseline(o, a)
    conds = task["conditions"]
    rows = replay_phase(o, a, ref, base_lp, "tuning", conds, task["tuning_trials"],
                        exp_recording.tuning_seed, None)
    # a task may name its threshold (a slice of a committed run); otherwise the tuning rows choose it
    threshold = task.get("threshold_m_s2") or choose_threshold(pd.DataFrame(rows))
    for phase in PHASES[1:]:
        rows += replay_phase(o, a, ref, base_lp, phase, conds, task["trials"], exp_recording.trial_seed, threshold)
    path = out.data / f"{o}-{a}.parquet"
    meta = {"threshold_m_s2": threshold, "baseline_trial": base_k, "rewind_s": REWIND_S, "max_retries": MAX_RETRIES,
            "module": MODULE, "units": {"gap": "cm", "yaw": "deg", "error": "m/s^2",
                                        "times": "s of recording time; first_detect_s -1: not detected",
                                        "qpos": "final state, MuJoCo qpos"}}
    logs.write_table(pd.DataFrame(rows), path, metadata=meta)
    return {"files": [path], "threshold_m_s2": threshold}


registry.experiment(Experiment(
    NAME, "beyond the kinesthetic paper: on-line failure detection closed by a rewind-and-retry, from "
    "start-offsets' start poses", tasks, run,
    config={"rewind_s": REWIND_S, "max_retries": MAX_RETRIES, "module": MODULE, "tuning_trials": TUNING_TRIALS,
            "trials": TRIALS, "gaps_cm": list(so.GAPS_CM), "yaws_deg": list(so.YAWS_DEG)},
    notebook="04-failure-detection"))


def load(root=None) -> pd.DataFrame:
    """Every replay, one row per (obstacle, approach, phase, gap, heading, trial)."""
    files = logs.experiment_files(NAME, root)
    cols = ["obstacle", "approach", "phase", "gap_cm", "yaw_deg", "trial", "seed", "success", "max_error_m_s2",
            "detected", "first_detect_s", "retries", "retry_at_s", "sim_s"]
    return pd.concat([logs.read_table(f, cols)[cols] for f in files], ignore_index=True)


def thresholds(root=None) -> dict:
    """{(obstacle, approach): the threshold chosen on its tuning seeds, m/s^2}."""
    out = {}
    for f in logs.experiment_files(NAME, root):
        o, a = f.stem.split("-", 1)
        out[(o, a)] = float(logs.read_metadata(f)["threshold_m_s2"])
    return out


def _frac(k: int, n: int) -> str:
    return f"{int(k)}/{int(n)}"


@registry.table("recovery", "beyond the kinesthetic paper: the paper's detector on-line from start-offsets' start "
                "poses, and a rewind-and-retry on detection", experiment=NAME)
def recovery_table(root=None) -> pd.DataFrame:
    """One row per approach: its threshold; on the tuning seeds and on Table I's seeds (open loop), the
    failures detected and the successes flagged; successes open loop, closed loop (up to MAX_RETRIES
    rewinds) and with one rewind (`once_`), with the trials the rewind turned from failure to success
    (rescued) and from success to failure (broken), and the rewinds done."""
    df, th = load(root), thresholds(root)
    key = ["gap_cm", "yaw_deg", "trial"]
    rows = []
    for (o, a), g in df.groupby(["obstacle", "approach"], sort=False):
        tun, op = g[g.phase == "tuning"], g[g.phase == "open"]
        thr = th[(o, a)]
        alarm = tun.max_error_m_s2 > thr
        row = {"obstacle": o, "approach": a, "threshold_m_s2": round(thr, 2),
               "tuning_detected": _frac((alarm & ~tun.success).sum(), (~tun.success).sum()),
               "tuning_false_alarms": _frac((alarm & tun.success).sum(), tun.success.sum()),
               "open_detected": _frac((op.detected & ~op.success).sum(), (~op.success).sum()),
               "open_false_alarms": _frac((op.detected & op.success).sum(), op.success.sum()),
               "open_successes": _frac(op.success.sum(), len(op))}
        for phase, pre in (("closed", "closed_"), ("closed_once", "once_")):
            cl = g[g.phase == phase]
            pair = op.merge(cl, on=key, suffixes=("_open", "_closed"))
            row.update({f"{pre}successes": _frac(cl.success.sum(), len(cl)),
                        f"{pre}rescued": int((~pair.success_open & pair.success_closed).sum()),
                        f"{pre}broken": int((pair.success_open & ~pair.success_closed).sum()),
                        f"{pre}rewinds": int(cl.retries.sum())})
        rows.append(row)
    order = {x: i for i, x in enumerate(kl.OBSTACLES + kl.APPROACHES)}
    out = pd.DataFrame(rows)
    return out.sort_values(["obstacle", "approach"], key=lambda c: c.map(order), ignore_index=True)


def plot_errors(root=None):
    """Each open-loop replay's maximum error (m/s^2) on Table I's seeds, failures against successes, per
    approach; the approach's threshold (chosen on the tuning seeds) as a bar."""
    import matplotlib.pyplot as plt
    df, th = load(root), thresholds(root)
    op = df[df.phase == "open"]
    groups = list(op.groupby(["obstacle", "approach"], sort=False))
    fig, ax = plt.subplots(figsize=(10, 3.8))
    rng = np.random.default_rng(0)                        # horizontal jitter only, for legibility
    for i, ((o, a), g) in enumerate(groups):
        for ok, color, dx in ((True, "C2", -0.15), (False, "C3", 0.15)):
            e = g[g.success == ok].max_error_m_s2
            ax.scatter(i + dx + rng.uniform(-0.08, 0.08, len(e)), e, s=9, color=color, alpha=0.7,
                       label=("success" if ok else "failure") if i == 0 else None)
        ax.hlines(th[(o, a)], i - 0.35, i + 0.35, color="k", lw=1.5, label="threshold (tuning seeds)" if i == 0 else None)
    ax.set_xticks(range(len(groups)), [f"{o}\n{a.replace('_', ' ')}" for (o, a), _ in groups], fontsize=8)
    ax.set_ylabel("max |Δ acceleration| (m/s²)")
    ax.set_title("the paper's detector (head module) over start-offsets' 14 start poses × 5 trial seeds", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def final_poses(obstacle: str, approach: str, gap_cm: float, yaw_deg: float, trial_k: int, root=None):
    """Renders of one trial's final pose open loop, closed loop and with one rewind; None without GL."""
    from .recording_figures import final_pose_grid
    full = logs.read_table(logs.experiment_files(NAME, root)[0].parent / f"{obstacle}-{approach}.parquet")
    sel = full[(full.gap_cm == gap_cm) & (full.yaw_deg == yaw_deg) & (full.trial == trial_k)]
    phases = ("open", "closed", "closed_once")
    rows = [sel[sel.phase == p].iloc[0] for p in phases]
    names = {"open": "open loop", "closed": "closed loop", "closed_once": "one rewind"}
    titles = [f"{names[p]}: {'success' if r['success'] else 'failure'}"
              + (f"\n(rewound at {r['retry_at_s'].replace(',', ' and ')} s)" if r["retries"] else "")
              for p, r in zip(phases, rows)]
    return final_pose_grid(obstacle, rows, titles)


def changed_trials(root=None) -> pd.DataFrame:
    """The trials whose outcome a rewind changed: obstacle, approach, gap, heading, trial, the open,
    closed and one-rewind outcomes, the closed loop's rewinds' recording times."""
    df = load(root)
    key = ["obstacle", "approach", "gap_cm", "yaw_deg", "trial"]
    m = df[df.phase == "open"].merge(df[df.phase == "closed"], on=key, suffixes=("_open", "_closed"))
    once = df[df.phase == "closed_once"][key + ["success"]].rename(columns={"success": "success_once"})
    m = m.merge(once, on=key)
    m = m[(m.success_open != m.success_closed) | (m.success_open != m.success_once)]
    return m[key + ["success_open", "success_closed", "success_once", "first_detect_s_open",
                    "retry_at_s_closed"]].reset_index(drop=True)


def redetections(root=None) -> dict:
    """Of the closed-loop trials the rewind acted on: how many the detector flagged again after a rewind,
    how many of those before the replay was back at the recording time of the first detection, and the
    median time (s) from the end of the rewind to the next detection."""
    df = load(root)
    cl = df[(df.phase == "closed") & (df.retries > 0)]
    times = [[float(x) for x in s.split(",")] for s in cl.retry_at_s]
    again = [t for t in times if len(t) > 1]
    resumed = [max(t[0] - REWIND_S, 0.0) for t in again]
    return {"acted_on": len(times), "flagged_again": len(again),
            "before_first_time": sum(t[1] <= t[0] for t in again),
            "median_s_after_rewind": float(np.median([t[1] - r for t, r in zip(again, resumed)])) if again else float("nan")}
