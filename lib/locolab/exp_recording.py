"""Plugin: kinesthetic paper, Sec. II - recording by kinesthetic input and replay trials (Table I).

One task per obstacle and approach: the scripted operator records the reference trajectory through
the master snake (simultaneous mode; recorded again, up to 3 times, if the slave did not get over
during the recording), then the reference is replayed 5 times on the slave with seeded
trial variation (locolab.replay.VARIATION). `python -m locolab regenerate recording` writes
data/recording/reference/*.parquet, data/recording/trials/*.parquet and data/recording/trials.parquet.
"""
from __future__ import annotations

import time

import numpy as np
import pandas as pd

from . import kinesthetic, kinesthetic_log as kl, logs, paper, registry, replay
from . import operator as op
from .errors import DataMissing
from .registry import BenchResult, Experiment

N_TRIALS = 5
BASE_SEED = 3000
MAX_ATTEMPTS = 3
SNAPSHOTS = 8


def _seed(obstacle, approach):
    return BASE_SEED + 100 * kl.OBSTACLES.index(obstacle) + 10 * kl.APPROACHES.index(approach)


def trial_seed(obstacle, approach, k):
    return _seed(obstacle, approach) + k


TUNING_BASE_SEED = 5000   # seeds for choices made beyond the paper (robust-lift, recovery): never a trial's


def tuning_seed(obstacle, approach, k):
    """Tuning seed k of an approach: trial_seed's layout moved to TUNING_BASE_SEED, disjoint from 3000..3199."""
    return trial_seed(obstacle, approach, k) - BASE_SEED + TUNING_BASE_SEED


def tasks(quick: bool) -> list[dict]:
    out = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            out.append({"id": f"{o}-{a}", "seed": _seed(o, a), "obstacle": o, "approach": a,
                        "trials": 1 if quick else N_TRIALS})
    return out


def _r(x, nd=5):
    return [round(float(v), nd) for v in np.ravel(x)]


def record_until_up(obstacle: str, approach: str, seed: int | None = None, **record_kw):
    """Record as a person does: again (up to MAX_ATTEMPTS times, seeds seed, +51, +52; seed defaults to
    _seed) while the slave did not get over during the recording. Returns (reference, info, attempts) of
    the last recording; record_kw go to kinesthetic.record."""
    seed = _seed(obstacle, approach) if seed is None else seed
    attempts = []
    for n in range(MAX_ATTEMPTS):
        rec_seed = seed if n == 0 else seed + 50 + n
        ref, info = kinesthetic.record(obstacle, approach, rec_seed, **record_kw)
        attempts.append({"seed": rec_seed, "live_success": bool(info["live_success"])})
        if info["live_success"]:
            break
    return ref, info, attempts


def run(task: dict, out) -> dict:
    o, a, seed = task["obstacle"], task["approach"], task["seed"]
    root = out.data.parent.parent
    # like a person, the operator records again (up to MAX_ATTEMPTS times) when the slave did not get
    # over the obstacle during the recording; the replay trials never enter this choice
    ref, info, attempts = record_until_up(o, a, keep_states=SNAPSHOTS)
    snaps = [{"t_s": round(t, 2), "master_qpos": _r(qm), "slave_qpos": _r(qs)} for t, qm, qs in info["states"]]
    meta = {"obstacle": o, "approach": a, "seed": seed, "mode": info["mode"], "rate_hz": replay.RATE_HZ,
            "operator_params": op.approach_params(o, a), "phases": info["phases"],
            "live_success": bool(info["live_success"]), "attempts": attempts, "snapshots": snaps, "units": "rad"}
    files = [kl.write_reference(ref, kl.reference_path(o, a, root), meta)]
    t_s = ref["time_s"].to_numpy()
    theta = ref[kl.JOINT_COLS].to_numpy()
    fn = replay.from_samples(t_s, theta)
    duration = replay.duration_s(t_s)
    trials = []
    for k in range(1, task["trials"] + 1):
        ts = trial_seed(o, a, k)
        # trial 1 keeps its state once a second (for the notebook's stills), the others 8 times a trial
        keep = int(duration) if k == 1 else SNAPSHOTS
        df, ok, tinfo = replay.replay_trial(o, fn, duration, ts, keep_states=keep)
        tmeta = {"obstacle": o, "approach": a, "trial": k, "seed": ts, "success": bool(ok),
                 "variation": {kk: round(v, 6) for kk, v in tinfo["variation"].items()},
                 "final": {kk: (round(v, 5) if isinstance(v, float) else v) for kk, v in tinfo.items()
                           if kk in ("min_x_m", "max_x_m", "touch_floor", "touch_obstacle", "floor_in_last_s")},
                 "snapshots": [{"t_s": round(t, 2), "qpos": _r(q, 4)} for t, q in tinfo["states"]]}
        files.append(kl.write_trial(df, kl.trial_path(o, a, k, root), tmeta))
        trials.append({"trial": k, "success": bool(ok)})
    return {"files": files, "live_success": bool(info["live_success"]), "attempts": len(attempts), "trials": trials,
            "duration_s": duration}


def finalize(summaries: list[dict], out) -> list:
    """trials.parquet from every trial file on disk (their metadata holds outcome and variation)."""
    root = out.data.parent.parent
    rows = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            for k in range(1, N_TRIALS + 1):
                p = kl.trial_path(o, a, k, root)
                if not p.exists():
                    continue
                m = logs.read_metadata(p)
                v = m["variation"]
                rows.append({"obstacle": o, "approach": a, "trial": k, "success": bool(m["success"]),
                             "seed": int(m["seed"]), **{kk: float(v[kk]) for kk in sorted(v)}})
    if not rows:
        return []
    df = pd.DataFrame(rows)
    return [logs.write_table(df, kl.summary_path(root))]


registry.experiment(Experiment(
    "recording", "kinesthetic Sec. II: master-slave recordings and replay trials (Table I)", tasks, run, finalize,
    config={"trials": N_TRIALS, "variation": replay.VARIATION, "rate_hz": replay.RATE_HZ},
    notebook="01-recording"))


def _score(t: dict | None, stage: str, n: int) -> str:
    """A tuning score as 'successes/runs' ('-' where that stage was not reached or the pair not tuned)."""
    if not t or t.get(f"score_{stage}", -1) < 0:
        return "-"
    return f"{t[f'score_{stage}']}/{t.get(f'score_{stage}_n', n)}"


def _start(approach: str, p: dict) -> str:
    """How the intent begins, in a few words."""
    if p.get("onset_s"):
        return f"middle first (+{p['onset_s']:g} s/pair), {p.get('profile', approach)} wave"
    if approach == "flop":
        return "front flopped"
    if p.get("place"):
        return f"{p.get('section', op.PLACE_SECTION.get(approach))} put up first"
    return "wave"


def tuning_frame() -> pd.DataFrame:
    """The operator numbers of every pair and their tuning scores (locolab.operator_tuned)."""
    rows = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            t = op.TUNED.get((o, a))
            p = op.approach_params(o, a)
            rows.append({"obstacle": o, "approach": a, "tuned": t is not None, "f_hz": p["f_hz"],
                         "amp_pitch": p["amp_pitch"], "amp_yaw": p["amp_yaw"], "k": p["k"],
                         "phi": round(p["phi"], 3), "start": _start(a, p),
                         "score_A": _score(t, "A", 3), "score_B": _score(t, "B", 6)})
    return pd.DataFrame(rows)


def motion_frame(root=None) -> pd.DataFrame:
    """What each approach's trials did, from the committed logs: the body's net turns about its own axis
    in trial 1 (from the accelerometers, mean over the modules: a roll turns many times, a wave that
    carries the body over hardly at all) and, on the beam, in how many trials some module passed the
    beam's end on the way over (the success criterion does not see the way over; on the first, 3 m beam
    the rolling and pinching snakes went round it; checked on each trial's stored snapshots)."""
    from . import operator_tuning as ot, snake_worlds as sw
    model = sw.load_model("beam")
    rows = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            turns = float(np.mean(replay.axial_turns(kl.load_trial(o, a, 1, root))))
            row = {"obstacle": o, "approach": a, "turns_about_axis_t1": round(turns, 1)}
            if o == "beam":
                n = 0
                for k in range(1, N_TRIALS + 1):
                    snaps = logs.read_metadata(kl.trial_path(o, a, k, root))["snapshots"]
                    n += ot.went_round(o, [(s["t_s"], np.array(s["qpos"])) for s in snaps], model=model)
                row["round_the_end"] = f"{n}/{N_TRIALS}"
            else:
                row["round_the_end"] = "-"
            rows.append(row)
    return pd.DataFrame(rows)


def table1_frame(root=None) -> pd.DataFrame:
    try:
        s = kl.load_summary(root)
    except DataMissing:
        raise
    rows = []
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            sub = s[(s.obstacle == o) & (s.approach == a)]
            ps, pt = paper.KINESTHETIC["table1"][(o, a)]
            rows.append({"obstacle": o, "approach": a, "successes": int(sub.success.sum()), "trials": int(len(sub)),
                         "paper_successes": ps, "paper_trials": pt})
    return pd.DataFrame(rows)


@registry.table("table1", "Kinesthetic Table I: replays of the recorded trajectories, successes/trials",
                experiment="recording")
def table1() -> pd.DataFrame:
    return table1_frame()


BENCH_REPEATS = 3


@registry.bench("recording", "replay: simulated seconds per wall second on one core (target >= 50x)")
def bench_recording() -> list[BenchResult]:
    """One whole logged replay trial (world built from its MJCF, variation applied, 20 Hz logging), timed
    BENCH_REPEATS times; the fastest counts (as timeit does: the others carry other load on a shared
    machine, and the first also warm-up), every time is reported."""
    out = []
    for o, a in (("beam", "tail_to_head"), ("ledge", "head_to_tail")):
        try:
            t_s, theta = kl.load_reference(o, a)
        except Exception:
            continue
        fn = replay.from_samples(t_s, theta)
        dur = float(t_s[-1])
        walls = []
        for _ in range(BENCH_REPEATS):
            t0 = time.perf_counter()
            _, ok, info = replay.replay_trial(o, fn, dur, trial_seed(o, a, 1))
            walls.append(time.perf_counter() - t0)
        ratio = info["sim_s"] / min(walls)
        each = ", ".join(f"{info['sim_s'] / w:.0f}x" for w in walls)
        out.append(BenchResult(f"recording-{o}", ratio, ">= 50x real time", ratio >= 50,
                               f"{ratio:.0f}x real time (fastest of {BENCH_REPEATS}: {each})",
                               {"sim_s": round(info["sim_s"], 1), "wall_s": [round(w, 2) for w in walls],
                                "logging": "on (20 Hz: commands, encoders, accelerometers)"}))
    if not out:
        raise DataMissing("no reference recordings: run `python -m locolab regenerate recording`")
    return out
