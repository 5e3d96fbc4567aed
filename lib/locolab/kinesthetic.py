"""Kinesthetic input, both modes of the paper (Sec. II).

simultaneous: the master snake (models/mjcf/snake_master.xml), its servos at zero current limit so its
    joints are backdriven, is shaped by the scripted operator's hands; its encoders are sampled at
    20 Hz and each sample is sent as the commanded angles of the slave in the obstacle world, which the
    operator watches.
pre-recorded: one snake in the obstacle world records at zero current while the operator moves it,
    is reset to the start pose and replays what its own encoders recorded.

The reference recording is always the 20 Hz encoder stream: columns time_s, joint_00 .. joint_15 (rad).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from . import operator as op
from . import replay
from . import snake_robot as sr
from . import snake_worlds as sw

MIN_S, MAX_S = 60.0, 180.0
HOLD_DAMPING = 0.5      # N s/m and N m s/rad on the master's root (our choice)


class Master:
    def __init__(self, model=None):
        import mujoco
        self.mj = mujoco
        self.model = model if model is not None else sw.load_model("master")
        self.data = mujoco.MjData(self.model)
        self.ids = sw.Ids(self.model)
        # zero current limit: the servos exert nothing, the encoders keep reading
        self.model.actuator_forcerange[:] = 0.0
        # the person's grip steadies the dolly in space: damping on its free (root) motion
        self.model.dof_damping[0:6] = HOLD_DAMPING
        mujoco.mj_forward(self.model, self.data)

    def encoders(self) -> np.ndarray:
        q = self.data.qpos[self.ids.qadr]
        res = 2 * math.pi / 2 ** sr.ENCODER_BITS
        return np.round(q / res) * res


def _frame(times, rows):
    df = pd.DataFrame(np.array(rows, dtype=np.float64), columns=[f"joint_{k:02d}" for k in range(sr.N_MODULES)])
    df.insert(0, "time_s", np.round(np.array(times), 4))
    return df


def record(obstacle: str, approach: str, seed: int, *, params: dict | None = None, max_s: float = MAX_S,
           min_s: float = MIN_S, keep_states: int = 0, ledge_height_m: float | None = None,
           gap_m: float | None = None):
    """Simultaneous mode. Returns (reference DataFrame, info); info['live_success'] is the outcome of the
    slave during the recording, info['phases'] the operator's phase times. ledge_height_m: record on a
    ledge of this height (m) instead of the stock 6 in one (the operator watches for that height).
    gap_m: record a beam approach over a gap this wide (m) instead of the beam (sw.gap_model; the
    operator watches for the tail past the gap's far edge)."""
    if ledge_height_m is not None and obstacle != "ledge":
        raise ValueError(f"ledge_height_m is for the ledge world, not {obstacle!r}")
    if gap_m is not None and obstacle != "beam":
        raise ValueError(f"gap_m replaces the beam by a gap: obstacle must be 'beam', not {obstacle!r}")
    rng = np.random.default_rng(seed)
    h = sw.LEDGE_HEIGHT_M if ledge_height_m is None else ledge_height_m
    far = None if gap_m is None else sw.NEAR_FACE_X_M + gap_m
    intent = op.Intent(obstacle, approach, params, rng=np.random.default_rng(seed + 1), ledge_height_m=h,
                       far_face_x_m=far)
    master = Master()
    model = sw.ledge_model(h) if ledge_height_m is not None else sw.gap_model(gap_m) if gap_m is not None else None
    slave = replay.Slave(obstacle, model=model)
    hands = op.Hands(master.model, master.ids, rng)
    tempo = op.Tempo(rng)
    dt = master.model.opt.timestep
    steps = slave.steps_per_tick
    times, rows, phases, states, intents = [], [], [], [], []
    target = np.zeros(sr.N_MODULES)
    n_max = int(round(max_s * replay.RATE_HZ))
    t = 0.0
    last_phase = None
    for i in range(n_max):
        t = i / replay.RATE_HZ
        enc = master.encoders()
        times.append(t)
        rows.append(enc)
        slave.step_tick(enc, log=False)          # the slave receives the sample and moves for 1/20 s
        obs = op.observe(slave.model, slave.data, slave.ids)
        target = intent.step(obs, tempo.dt(1.0 / replay.RATE_HZ), min_s)
        intents.append(target.copy())
        if intent.phase_name() != last_phase:
            last_phase = intent.phase_name()
            phases.append((round(t, 2), last_phase))
        for _ in range(steps):
            hands.apply(master.data, target, master.data.time, dt)
            master.mj.mj_step(master.model, master.data)
        if keep_states and i % max(1, int(max_s * replay.RATE_HZ) // keep_states) == 0:
            states.append((t, master.data.qpos.copy(), slave.data.qpos.copy()))
        if intent.done() and t >= min_s:        # the operator's own clock drifts: at least min_s of real time
            break
    # judge the live slave as the trials are judged
    last = rows[-1]
    for j in range(int(replay.SETTLE_S * replay.RATE_HZ)):
        window = obstacle == "ledge" and j >= int((replay.SETTLE_S - replay.LEDGE_WINDOW_S) * replay.RATE_HZ)
        slave.step_tick(last, log=False, judge_window=window)
    ok, judge = slave.judge()
    judge["master_unstable"] = int(master.data.warning[master.mj.mjtWarning.mjWARN_BADQACC].number) > 0
    info = {"live_success": ok, "judge": judge, "phases": phases, "duration_s": times[-1], "states": states,
            "mode": "simultaneous", "intent": np.array(intents)}
    return _frame(times, rows), info


def record_prerecorded(obstacle: str, approach: str, seed: int, *, params: dict | None = None,
                       max_s: float = MAX_S, min_s: float = MIN_S):
    """Pre-recorded mode: the operator moves the snake itself (zero current, in the obstacle world);
    it is then reset to the start pose and replays its own encoder recording.
    Returns (reference DataFrame, replay log, success, info)."""
    rng = np.random.default_rng(seed)
    intent = op.Intent(obstacle, approach, params, rng=np.random.default_rng(seed + 1))
    snake = replay.Slave(obstacle)
    snake.set_current_limit(0.0)
    hands = op.Hands(snake.model, snake.ids, rng)
    tempo = op.Tempo(rng)
    dt = snake.model.opt.timestep
    times, rows = [], []
    for i in range(int(round(max_s * replay.RATE_HZ))):
        t = i / replay.RATE_HZ
        times.append(t)
        rows.append(snake.encoders())
        target = intent.step(op.observe(snake.model, snake.data, snake.ids), tempo.dt(1.0 / replay.RATE_HZ), min_s)
        for _ in range(snake.steps_per_tick):
            hands.apply(snake.data, target, snake.data.time, dt)
            snake.mj.mj_step(snake.model, snake.data)
        if intent.done() and t >= min_s:
            break
    ref = _frame(times, rows)
    fn = replay.from_samples(ref["time_s"].to_numpy(), ref[[f"joint_{k:02d}" for k in range(sr.N_MODULES)]].to_numpy())
    log, ok, info = replay.replay_trial(obstacle, fn, float(ref["time_s"].iloc[-1]), None)
    info["mode"] = "pre-recorded"
    return ref, log, ok, info
