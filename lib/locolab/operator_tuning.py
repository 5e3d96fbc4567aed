"""How each approach's operator numbers were found: a small search in simulation against the success
criterion. `python -m locolab.operator_tuning [--pairs beam-flop ...] [--budget N]`.

For every obstacle/approach pair, candidates (a fixed, seeded list drawn from GRID) are scored in two
stages, on tuning seeds that the committed trials never use (TUNE_SEEDS):
  A. the intent is played directly on the slave (a perfect master) while the operator watches it; the
     resulting 20 Hz command stream is replayed open-loop under 3 seeded variations: successes / 3.
  B. a candidate with 3/3 goes through the full pipeline (operator -> master -> encoders -> slave),
     recorded with two operator seeds; each recording's live run and 2 seeded replays count (of 6).
The first candidate with B >= 5/6 wins; otherwise the best seen. Results go to
lib/locolab/operator_tuned.py (TUNED, read by locolab.operator) and .scratch/operator_tuning/log.jsonl.

Four pairs (ROBUST_PAIRS: beam roll, ledge roll, ledge pinch, beam pinch) are tuned by a second, stricter search
(`tune_pair_robust`), because a choice scored on 3 + 6 runs did not hold on the committed trials (beam
roll: 6/6 in tuning, 2/5 in the trials). Candidates are drawn in a seeded order from ROBUST_SPACE and go
through three stages, all on seeds disjoint from the committed ones (exp_recording: 3000..3199):
  screen. the intent played directly on the nominal slave (the run the operator watched) must succeed;
     a roll must also turn the body at least ROLL_MIN_TURNS times about its own axis (from the modules'
     accelerometers, `replay.axial_turns`): a lag of 0.6 rad gets over the beam, but as a sidewinding
     wave (under one turn), not by rolling;
  A. its command stream replayed under 8 seeded variations (ROBUST_SEEDS_A): >= 7/8 to go on;
  B. the full pipeline with 3 operator seeds, each recording's live run and 2 replays (of 9).
The first candidate with B >= 8/9 wins, otherwise the best A + B seen; if none passed stage A, the pair
keeps the first search's numbers (beam roll and ledge roll, so far). On the beam a run only counts if
the snake went over the beam, not round its end (`went_round`: no module in the beam's x span beyond
its end, checked once a second).
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import pprint
import time

import numpy as np

from . import kinesthetic, kinesthetic_log as kl, paths, replay
from . import operator as op

TUNE_SEEDS_A = (901, 902, 903)
TUNE_SEEDS_B = ((977, (911, 912)), (978, (913, 914)))    # (operator seed, replay seeds) pairs
RECORD_SEED = 977
B_MAX = sum(1 + len(r) for _, r in TUNE_SEEDS_B)           # live run + replays, per recording
GRID = {
    "f_hz": (0.15, 0.2, 0.3),
    "amp_pitch": (0.4, 0.5, 0.6),
    "amp_yaw": (0.7, 0.85, 1.0),
    "k": (0.6, 0.8, 1.0),
    "phi": (math.pi / 2, -math.pi / 2),
}
FLOP_GRID = {"lift": (0.8, 1.1), "swing": (0.6, -0.6)}
# the ledge is three diameters high: larger lifts
LEDGE_GRID = {"amp_pitch": (0.5, 0.7, 0.9), "amp_yaw": (0.8, 1.0, 1.2)}
# roll: nearly in step along the body (small phase lag k); pure rolling (k = 0) jams at the face
# (a first search with f_hz 0.2-0.3 found 3/3 with a perfect master but at most 2/6 through the master;
# the second search, below, tries slower rolls, which the person's hands follow more faithfully, and a
# person who, once they see the slave over, goes on rolling a little longer to make sure (extra_s))
ROLL_GRID = {"k": (0.4, 0.45, 0.5), "amp_pitch": (0.5, 0.6, 0.7), "amp_yaw": (0.8, 0.9, 1.0), "f_hz": (0.1, 0.15, 0.2),
             "extra_s": (4.0, 10.0, 16.0)}
# found by hand on the beam (tail_to_head) before the search was written
FIRST = {"f_hz": 0.3, "amp_pitch": 0.5, "amp_yaw": 0.7, "k": 0.8, "phi": math.pi / 2, "lift": 0.8, "swing": 0.6}
FIRST_LEDGE = {"f_hz": 0.3, "amp_pitch": 0.5, "amp_yaw": 1.0, "k": 0.8, "phi": math.pi / 2, "lift": 0.8, "swing": 0.6,
               "place": 1}
# the best of a 30-candidate run of the second search without extra_s (A 3/3, B 3/6), with extra_s 16
# (tried by hand on the tuning seeds: extra_s 4 gave B 3/6, 10 gave 5/6, 16 gave 6/6)
FIRST_ROLL = {"f_hz": 0.15, "amp_pitch": 0.5, "amp_yaw": 0.8, "k": 0.45, "phi": math.pi / 2, "extra_s": 16.0}
OUT = paths.REPO / "lib" / "locolab" / "operator_tuned.py"

# --- the stricter search for three pairs (see the module docstring) ---
ROBUST_PAIRS = (("beam", "roll"), ("ledge", "roll"), ("ledge", "pinch"), ("beam", "pinch"))
ROBUST_SEEDS_A = tuple(range(921, 929))
ROBUST_SEEDS_B = ((981, (931, 932)), (982, (933, 934)), (983, (935, 936)))
ROBUST_A_MIN = len(ROBUST_SEEDS_A) - 1
ROBUST_B_MAX = sum(1 + len(r) for _, r in ROBUST_SEEDS_B)
# a roll must roll: in the screen the body turns at least this often about its own axis (the committed
# beam roll, a lag of 0.45 rad, turns 17 times in its 141 s; the progressions and flops less than once)
ROLL_MIN_TURNS = 3.0
_ROLL_SPACE = {"place": (0, 1), "section": ("tail", "front"), "swing": (0.6, -0.6), "lift": (0.8, 1.1),
               "k": (0.3, 0.4, 0.5), "phi": (math.pi / 2, -math.pi / 2), "f_hz": (0.15, 0.2, 0.3),
               "amp_pitch": (0.5, 0.6, 0.7), "amp_yaw": (0.8, 0.9, 1.0)}
_PINCH_SPACE = {"onset_s": (1.0, 1.75, 2.5), "profile": ("pinch", "head_to_tail", "tail_to_head"),
                "place": (0, 1), "lift": (0.8,), "swing": (0.6,), "k": (0.6, 0.8, 1.0),
                "phi": (math.pi / 2, -math.pi / 2), "f_hz": (0.2, 0.3), "amp_pitch": (0.5, 0.7),
                "amp_yaw": (0.8, 1.0, 1.2)}
ROBUST_SPACE = {
    # beam: earlier runs of this search passed no screen with lags 0.3-0.5 (rolling toward the beam jams
    # at its face, rolling away goes round its end) and only non-rolling waves with 0.6, except one fast
    # roll toward the beam that rolled against the face until it popped over (1/8 in stage A). So: rolls
    # toward the beam (phi < 0) that go on long - up to 170 s, and long after the operator saw the
    # slave over (a roll carries on away from the beam on the far side, so going on costs nothing)
    # (a run with lags 0.45/0.6, 0.2/0.3 Hz, extra_s 10-60, move_max_s 120/170 found screens passing only
    # at 0.6 rad, 0.3 Hz, amplitudes 0.6/0.9, best A 4/8 with extra_s 60: the space below is around it)
    ("beam", "roll"): dict(_ROLL_SPACE, k=(0.55, 0.6), f_hz=(0.3, 0.4), phi=(-math.pi / 2,), amp_pitch=(0.6, 0.7),
                           amp_yaw=(0.8, 0.9, 1.0), extra_s=(30.0, 60.0, 90.0), move_max_s=(170.0,)),
    # the ledge is three diameters high: only with a section put up first, larger lifts, lags up to 0.6
    ("ledge", "roll"): dict(_ROLL_SPACE, place=(1,), k=(0.3, 0.4, 0.5, 0.6), amp_pitch=(0.5, 0.6, 0.7, 0.9),
                            amp_yaw=(0.8, 1.0, 1.2)),
    # pinch: the motion sets in at the middle and spreads to the ends (onset_s per pair); the wave that
    # then carries the body over travels out from the middle (pinch) or along the body
    ("ledge", "pinch"): _PINCH_SPACE,
    # beam pinch, searched again on the 20 m beam (its first choice only "climbed" the 3 m beam by going
    # round its end): the same middle-first space, with the beam's yaw amplitudes
    ("beam", "pinch"): dict(_PINCH_SPACE, amp_yaw=(0.7, 0.85, 1.0)),
}
# keys that only matter with place (section, lift, swing): dropped otherwise,
# so that equivalent candidates are not scored twice
def _canonical(c: dict) -> dict:
    c = dict(c)
    if not c.get("place"):
        for k in ("section", "lift", "swing"):
            c.pop(k, None)
    return c


def robust_candidates(obstacle: str, approach: str, n: int, seed: int | None = None) -> list[dict]:
    """The first n distinct candidates of the pair's seeded order (ROBUST_SPACE)."""
    space = ROBUST_SPACE[(obstacle, approach)]
    keys = sorted(space)
    if seed is None:
        seed = 1000 + kl.OBSTACLES.index(obstacle) * 10 + kl.APPROACHES.index(approach)
    rng = np.random.default_rng(seed)
    out, seen = [], set()
    for _ in range(50 * n):
        if len(out) >= n:
            break
        c = _canonical({k: space[k][int(rng.integers(len(space[k])))] for k in keys})
        key = json.dumps(c, sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(c)
    return out


def went_round(obstacle: str, states, model=None) -> bool:
    """Beam: did some module pass the beam's end (in the beam's x span, |y| beyond its half length)?"""
    if obstacle != "beam":
        return False
    import mujoco
    from . import snake_worlds as sw
    m = model if model is not None else sw.load_model("beam")
    d = mujoco.MjData(m)
    ids = sw.Ids(m)
    lo, hi = sw.NEAR_FACE_X_M - 0.06, sw.beam_far_face_x() + 0.06
    for _, q in states:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        p = d.xpos[ids.bodies]
        band = (p[:, 0] > lo) & (p[:, 0] < hi)
        if band.any() and float(np.abs(p[band, 1]).max()) > sw.BEAM_LENGTH_M / 2:
            return True
    return False


def _screen(obstacle: str, approach: str, t_s, theta) -> tuple[int, float]:
    """The nominal replay of the direct run: (success, the body's net turns about its own axis)."""
    fn = replay.from_samples(t_s, theta)
    dur = replay.duration_s(t_s)
    df, ok, info = replay.replay_trial(obstacle, fn, dur, None, log=True,
                                       keep_states=int(dur) if obstacle == "beam" else 0)
    turns = float(np.mean(replay.axial_turns(df)))
    ok = bool(ok) and not went_round(obstacle, info["states"])
    if approach == "roll":
        ok = ok and abs(turns) >= ROLL_MIN_TURNS
    return int(ok), turns


def tune_pair_robust(obstacle: str, approach: str, budget: int, log) -> dict:
    best = {"score": -1}
    for i, c in enumerate(robust_candidates(obstacle, approach, budget)):
        t0 = time.perf_counter()
        t_s, theta = direct_commands(obstacle, approach, c)
        screen, turns = _screen(obstacle, approach, t_s, theta)
        a = b = -1
        if screen:
            a = score_replays(obstacle, t_s, theta, ROBUST_SEEDS_A, over_only=True)
            if a >= ROBUST_A_MIN:
                b = 0
                for rec_seed, seeds in ROBUST_SEEDS_B:
                    ref, info = kinesthetic.record(obstacle, approach, rec_seed, params=c, keep_states=180)
                    b += score_replays(obstacle, ref["time_s"].to_numpy(), ref[kl.JOINT_COLS].to_numpy(), seeds,
                                       over_only=True)
                    live = [(t, q) for t, _, q in info["states"]]
                    b += int(info["live_success"]) and not went_round(obstacle, live)
        score = max(a, 0) + max(b, 0)
        log({"obstacle": obstacle, "approach": approach, "robust": True, "i": i, "params": c, "screen": screen,
             "turns": round(turns, 1), "A": a, "B": b, "move_s": float(t_s[-1]), "wall_s": round(time.perf_counter() - t0, 1)})
        if screen and score > best["score"]:
            best = {"score": score, "params": c, "A": a, "B": b}
        if b >= ROBUST_B_MAX - 1:
            break
    return best


def candidates(approach: str, n: int, seed: int = 0, obstacle: str = "beam") -> list[dict]:
    grid = dict(GRID)
    if approach == "flop":
        grid.update(FLOP_GRID)
    if obstacle == "ledge":
        grid.update(LEDGE_GRID)
        if approach in ("head_to_tail", "tail_to_head", "pinch"):
            grid.update(FLOP_GRID, place=(1,))
    if approach == "roll":
        grid.update(ROLL_GRID)
    keys = sorted(grid)
    allc = [dict(zip(keys, vals)) for vals in itertools.product(*(grid[k] for k in keys))]
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(allc))
    start = FIRST_ROLL if approach == "roll" else FIRST_LEDGE if obstacle == "ledge" else FIRST
    first = {k: v for k, v in start.items() if k in grid}     # a hand-found starting point goes first
    rest = [allc[i] for i in order if allc[i] != first]
    return ([first] + rest)[:n]


def direct_commands(obstacle: str, approach: str, params: dict, max_s: float = kinesthetic.MAX_S):
    """Stage A recording: the intent itself is sent to the slave (perfect master). Returns (t_s, theta)."""
    intent = op.Intent(obstacle, approach, params, rng=np.random.default_rng(RECORD_SEED))
    s = replay.Slave(obstacle)
    ts, rows = [], []
    for i in range(int(max_s * replay.RATE_HZ)):
        t = i / replay.RATE_HZ
        cmd = intent.step(op.observe(s.model, s.data, s.ids), 1.0 / replay.RATE_HZ, kinesthetic.MIN_S)
        ts.append(t)
        rows.append(cmd.copy())
        s.step_tick(cmd, log=False)
        if intent.done():
            break
    return np.array(ts), np.array(rows)


def score_replays(obstacle, t_s, theta, seeds, over_only: bool = False) -> int:
    """Successful replays of a command stream under the seeded variations; over_only (the stricter
    search): on the beam a success only counts if no module went round the beam's end."""
    fn = replay.from_samples(t_s, theta)
    dur = replay.duration_s(t_s)
    check = over_only and obstacle == "beam"
    n = 0
    for s in seeds:
        _, ok, info = replay.replay_trial(obstacle, fn, dur, s, log=False, keep_states=int(dur) if check else 0)
        n += bool(ok) and not (check and went_round(obstacle, info["states"]))
    return n


def tune_pair(obstacle: str, approach: str, budget: int, log) -> dict:
    best = {"score": -1}
    seed = kl.OBSTACLES.index(obstacle) * 10 + kl.APPROACHES.index(approach)
    for i, c in enumerate(candidates(approach, budget, seed, obstacle)):
        t0 = time.perf_counter()
        t_s, theta = direct_commands(obstacle, approach, c)
        a = score_replays(obstacle, t_s, theta, TUNE_SEEDS_A)
        b = -1
        if a == len(TUNE_SEEDS_A):
            b = 0
            for rec_seed, seeds in TUNE_SEEDS_B:
                ref, info = kinesthetic.record(obstacle, approach, rec_seed, params=c)
                b += score_replays(obstacle, ref["time_s"].to_numpy(), ref[kl.JOINT_COLS].to_numpy(), seeds)
                b += int(info["live_success"])
        score = a + max(b, 0)
        rec = {"obstacle": obstacle, "approach": approach, "i": i, "params": c, "A": a, "B": b,
               "move_s": float(t_s[-1]), "wall_s": round(time.perf_counter() - t0, 1)}
        log(rec)
        if score > best["score"]:
            best = {"score": score, "params": c, "A": a, "B": b}
        if b >= B_MAX - 1:
            break
    return best


def write_tuned(tuned: dict) -> None:
    body = pprint.pformat({k: v for k, v in sorted(tuned.items())}, width=110, sort_dicts=True)
    OUT.write_text('"""Operator numbers per (obstacle, approach), written by `python -m locolab.operator_tuning`;\n'
                   'each entry also holds its tuning score (A: x/3 direct, B: x/6 full pipeline incl. live runs; where\n'
                   'score_A_n / score_B_n are given, of that many: the stricter search of ROBUST_PAIRS)."""\n'
                   f"TUNED = {body}\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m locolab.operator_tuning", description=__doc__)
    ap.add_argument("--pairs", nargs="*", default=None, help="obstacle-approach pairs, e.g. beam-flop")
    ap.add_argument("--budget", type=int, default=24, help="candidates per pair")
    ap.add_argument("--robust-budget", type=int, default=200, help="candidates per pair of ROBUST_PAIRS")
    args = ap.parse_args(argv)
    pairs = [tuple(p.split("-", 1)) for p in args.pairs] if args.pairs else \
        [(o, a) for o in kl.OBSTACLES for a in kl.APPROACHES]
    logdir = paths.SCRATCH / "operator_tuning"
    logdir.mkdir(parents=True, exist_ok=True)
    logf = open(logdir / "log.jsonl", "a")

    def log(rec):
        print(json.dumps(rec), flush=True)
        logf.write(json.dumps(rec) + "\n")
        logf.flush()
    try:
        from .operator_tuned import TUNED
        tuned = {k: dict(v) for k, v in TUNED.items()}
    except ImportError:
        tuned = {}
    for o, a in pairs:
        if (o, a) in ROBUST_PAIRS:
            best = tune_pair_robust(o, a, args.robust_budget, log)
            # only a candidate that passed stage A replaces the first search's choice
            if best["score"] >= 0 and best["A"] >= ROBUST_A_MIN:
                tuned[(o, a)] = dict(best["params"], score_A=best["A"], score_A_n=len(ROBUST_SEEDS_A),
                                     score_B=best["B"], score_B_n=ROBUST_B_MAX)
                write_tuned(tuned)
            continue
        best = tune_pair(o, a, args.budget, log)
        if best["score"] >= 0:
            tuned[(o, a)] = dict(best["params"], score_A=best["A"], score_B=best["B"])
            write_tuned(tuned)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
