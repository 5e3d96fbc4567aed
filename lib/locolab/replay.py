"""Replay a commanded-angle trajectory on the slave snake in an obstacle world; log it; judge success.

`replay_trial(obstacle, command_fn, duration_s, seed)` accepts any command source: a callable
theta(t_s) -> array[16] (rad). Commands reach the modules at 20 Hz (zero-order hold, as over the
robot's bus); each servo moves its set point toward the latest command no faster than the speed
limit, after a small latency, and its position loop is force-limited at the torque limit.

Trial-to-trial variation (seeded, `variation(seed)`), the kinds the real robot meets:
- start pose: heading ~ U(-3, 3) deg, turned about the body's middle; the body's nearest point
  START_GAP_M + dx from the obstacle's near face, dx ~ U(-1, 1) cm (so 2 to 4 cm, never inside it);
  along the face dy ~ U(-1, 1) cm;
- friction: every surface's sliding friction scaled by ~ U(0.85, 1.15);
- servo response: position gain scaled by ~ U(0.85, 1.15), command latency ~ U(0, 50) ms.

Logged at 20 Hz: time_s, cmd_00..15 (the command received at that tick), fb_00..15 (encoders, 14 bit),
acc_00_x..acc_15_z (each module's accelerometer in its IMU frame, m/s^2, including gravity, averaged
over the 50 ms sample period as the IMU's output filter does; the first row, which has no period before
it, holds the mean over the first period). Gyros are simulated but not logged
(the 60 MB data budget).
"""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from . import snake_robot as sr
from . import snake_worlds as sw

RATE_HZ = 20.0
SETTLE_S = 2.0          # hold the last command this long before judging success
LEDGE_WINDOW_S = 1.0    # ledge: no floor contact during the last second

VARIATION = {"dx_m": 0.01, "dy_m": 0.01, "yaw_deg": 3.0, "friction_scale": 0.15, "kp_scale": 0.15,
             "latency_s": 0.05}


def variation(seed: int | None) -> dict:
    """The seeded per-trial variation; seed None gives the nominal setting (no variation)."""
    if seed is None:
        return {"dx_m": 0.0, "dy_m": 0.0, "yaw_deg": 0.0, "friction_scale": 1.0, "kp_scale": 1.0, "latency_s": 0.0}
    rng = np.random.default_rng(seed)
    v = VARIATION
    return {"dx_m": float(rng.uniform(-v["dx_m"], v["dx_m"])),
            "dy_m": float(rng.uniform(-v["dy_m"], v["dy_m"])),
            "yaw_deg": float(rng.uniform(-v["yaw_deg"], v["yaw_deg"])),
            "friction_scale": float(1 + rng.uniform(-v["friction_scale"], v["friction_scale"])),
            "kp_scale": float(1 + rng.uniform(-v["kp_scale"], v["kp_scale"])),
            "latency_s": float(rng.uniform(0, v["latency_s"]))}


def start_head_xy(obstacle: str, dx_m: float, dy_m: float, yaw_deg: float) -> tuple[float, float]:
    """Head position (m) of a start pose turned by yaw_deg about the body's middle, then placed so that
    the body's nearest point to the near face is dx_m closer than in the common start pose (and dy_m
    along the face). Turning about the head instead would swing the tail by up to L sin 3 deg = 5.4 cm,
    more than the 3 cm gap: the tail would start inside the obstacle."""
    x0, y0, _ = sw.start_head_pos(obstacle)
    half = sr.N_MODULES * sr.MODULE_LENGTH_M / 2          # head tip to the body's middle, along its axis
    yaw = sw.START_YAW_RAD + math.radians(yaw_deg)
    tail = (-math.cos(yaw), -math.sin(yaw))                 # unit vector from the head toward the tail
    tail0 = (-math.cos(sw.START_YAW_RAD), -math.sin(sw.START_YAW_RAD))   # the common pose: along +y
    cx, cy = x0 + half * tail0[0], y0 + half * tail0[1]     # the common pose's middle
    # the axis's ends are at cx -+ half * tail_x; the one nearer the face (+x) keeps the gap (tail0's
    # x is 0 up to rounding; it stays in the sum because the committed trials were computed so)
    cx += dx_m - half * abs(tail[0] - tail0[0])
    return cx - half * tail[0], cy + dy_m - half * tail[1]


class Slave:
    """The slave snake in an obstacle world, with servo model, variation and 20 Hz logging."""

    def __init__(self, obstacle: str, var: dict | None = None, model=None):
        import mujoco
        self.mj = mujoco
        self.obstacle = obstacle
        self.model = model if model is not None else sw.load_model(obstacle)
        self.data = mujoco.MjData(self.model)
        self.ids = sw.Ids(self.model)
        self.var = var or variation(None)
        m = self.model
        m.geom_friction[:, 0] *= self.var["friction_scale"]
        kp = sr.SERVO_KP_NM_RAD * self.var["kp_scale"]
        m.actuator_gainprm[:, 0] = kp
        m.actuator_biasprm[:, 1] = -kp
        self._set_start()
        self.setpoint = np.zeros(sr.N_MODULES)
        self.latest = np.zeros(sr.N_MODULES)
        self.pending: list[tuple[float, np.ndarray]] = []
        self.steps_per_tick = int(round(1.0 / RATE_HZ / m.opt.timestep))
        self._dq = np.zeros(sr.N_MODULES)
        self._settled = False
        a = self.ids.acc.reshape(sr.N_MODULES, 3)
        stride = int(a[1, 0] - a[0, 0])
        if not ((a == a[0, 0] + stride * np.arange(sr.N_MODULES)[:, None] + np.arange(3)).all()):
            raise ValueError(f"{obstacle}: accelerometer sensors are not evenly strided in sensordata: {a[:, 0]}")
        # a view of the 16 accelerometers' readings in sensordata: no copy per physics step
        self._acc_view = self.data.sensordata[a[0, 0]:a[0, 0] + stride * sr.N_MODULES].reshape(
            sr.N_MODULES, stride)[:, :3]
        self.rows: list[np.ndarray] = []
        self.acc_sum = np.zeros(3 * sr.N_MODULES)
        self.acc_n = 0
        self.floor_in_window = False
        self.obst_in_window = False

    def _set_start(self):
        d, v = self.data, self.var
        x, y = start_head_xy(self.obstacle, v["dx_m"], v["dy_m"], v["yaw_deg"])
        d.qpos[0:3] = [x, y, sw.start_head_pos(self.obstacle)[2]]
        yaw = sw.START_YAW_RAD + math.radians(v["yaw_deg"])
        d.qpos[3:7] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        self.mj.mj_forward(self.model, d)

    def set_current_limit(self, torque_nm: float):
        """Motor current (torque) limit of every servo; 0 makes the joints backdrivable."""
        self.model.actuator_forcerange[:, 0] = -torque_nm
        self.model.actuator_forcerange[:, 1] = torque_nm

    def encoders(self) -> np.ndarray:
        q = self.data.qpos[self.ids.qadr]
        res = 2 * math.pi / 2 ** sr.ENCODER_BITS
        return np.round(q / res) * res

    def receive(self, cmd: np.ndarray):
        """A 20 Hz command packet arrives now; it takes effect after the latency."""
        self.pending.append((self.data.time + self.var["latency_s"], np.clip(cmd, -sr.JOINT_RANGE_RAD, sr.JOINT_RANGE_RAD)))

    def step_tick(self, cmd: np.ndarray | None, log: bool = True, judge_window: bool = False):
        """One 1/20 s tick: log (time, command, feedback, IMU), receive `cmd`, then simulate."""
        d, m = self.data, self.model
        first = False
        if cmd is not None:
            cmd = np.asarray(cmd, dtype=float)
            if log:
                # the IMU's output is the mean over the last 50 ms; the first sample has no interval
                # before it (the snake is set down 1 mm above the floor, in free fall): it gets the mean
                # over the first interval's substeps, filled in below
                first = not self.rows
                acc = self.acc_sum / self.acc_n if self.acc_n else np.zeros(3 * sr.N_MODULES)
                self.rows.append(np.concatenate([[d.time], cmd, self.encoders(), acc]))
            self.receive(cmd)
        dt = m.opt.timestep
        vmax = sr.SPEED_LIMIT_RAD_S * dt
        self.acc_sum = np.zeros(3 * sr.N_MODULES)
        self.acc_n = 0
        step, ctrl, setpoint, dq = self.mj.mj_step, d.ctrl, self.setpoint, self._dq
        acc_sum, acc_view = self.acc_sum.reshape(sr.N_MODULES, 3), self._acc_view
        for _ in range(self.steps_per_tick):
            while self.pending and self.pending[0][0] <= d.time + 1e-9:
                self.latest = self.pending.pop(0)[1]
                self._settled = False
            # the servo's set point moves toward the latest command at most at the speed limit (once it
            # has arrived the step is zero and is skipped: the same numbers, less work)
            if not self._settled:
                np.subtract(self.latest, setpoint, out=dq)
                np.maximum(dq, -vmax, out=dq)
                np.minimum(dq, vmax, out=dq)
                setpoint += dq
                self._settled = bool((setpoint == self.latest).all())
            ctrl[:] = setpoint      # every step: MuJoCo's reset after an instability zeroes ctrl
            step(m, d)
            if log:
                acc_sum += acc_view
                self.acc_n += 1
            if judge_window:
                f, o = sw.contacts(m, d, self.ids)
                self.floor_in_window |= f
                self.obst_in_window |= o
        if log and cmd is not None and first and self.acc_n:
            self.rows[-1][1 + 2 * sr.N_MODULES:] = self.acc_sum / self.acc_n

    def log_frame(self) -> pd.DataFrame:
        cols = (["time_s"] + [f"cmd_{k:02d}" for k in range(sr.N_MODULES)] + [f"fb_{k:02d}" for k in range(sr.N_MODULES)]
                + [f"acc_{k:02d}_{a}" for k in range(sr.N_MODULES) for a in "xyz"])
        df = pd.DataFrame(np.array(self.rows, dtype=np.float64), columns=cols)
        df["time_s"] = np.round(df["time_s"], 4)
        return df

    def judge(self) -> tuple[bool, dict]:
        lo, hi = sw.snake_extent_x(self.model, self.data, self.ids)
        floor, obst = sw.contacts(self.model, self.data, self.ids)
        # a simulation that went unstable (MuJoCo resets it) is never a success
        unstable = int(self.data.warning[self.mj.mjtWarning.mjWARN_BADQACC].number) > 0
        info = {"min_x_m": lo, "max_x_m": hi, "touch_floor": floor, "touch_obstacle": obst, "unstable": unstable}
        if self.obstacle == "beam":
            # the beam's far face (or a gap's far edge, on the far platform, none in the trench)
            info["fell_in"] = sw.fallen_in(self.model, self.data, self.ids)    # always False off a gap world
            ok = lo > sw.far_face_x(self.model) and not info["fell_in"]
        else:
            info["floor_in_last_s"] = self.floor_in_window
            ok = (not self.floor_in_window) and self.obst_in_window
        return bool(ok) and not unstable, info


def settle_and_judge(s: Slave, last_cmd) -> tuple[bool, dict]:
    """Hold the last command SETTLE_S (unlogged; on the ledge, watch floor contact over the last
    LEDGE_WINDOW_S), then judge success: Slave.judge."""
    last = np.asarray(last_cmd, dtype=float)
    nsettle = int(round(SETTLE_S * RATE_HZ))
    for i in range(nsettle):
        window = s.obstacle == "ledge" and i >= nsettle - int(LEDGE_WINDOW_S * RATE_HZ)
        s.step_tick(last, log=False, judge_window=window)
    return s.judge()


def replay_trial(obstacle: str, command_fn, duration_s: float, seed: int | None, *, speedup: float = 1.0,
                 var: dict | None = None, log: bool = True, model=None, keep_states: int = 0):
    """Replay `command_fn` (theta(t_s) -> 16 angles, rad) for `duration_s` of recording time.

    speedup: replay the recording this many times faster (the paper tried 10x).
    Returns (log DataFrame at 20 Hz, success, info). info holds the variation, the final extent, wall
    time and, if keep_states > 0, about that many (time, qpos) states for rendering.
    """
    var = var if var is not None else variation(seed)
    s = Slave(obstacle, var, model=model)
    t0 = time.perf_counter()
    n = int(round(duration_s / speedup * RATE_HZ))
    states = []
    every = max(1, n // keep_states) if keep_states else 0
    for i in range(n):
        t_rec = i / RATE_HZ * speedup
        s.step_tick(command_fn(t_rec), log=log)
        if every and i % every == 0:
            states.append((s.data.time, s.data.qpos.copy()))
    success, info = settle_and_judge(s, command_fn(duration_s))
    if keep_states:
        states.append((s.data.time, s.data.qpos.copy()))
    info.update({"variation": var, "wall_s": time.perf_counter() - t0, "sim_s": float(s.data.time),
                 "states": states})
    df = s.log_frame() if log else None
    return df, success, info


def duration_s(t_s) -> float:
    """Replay length (s) of a 20 Hz reference with sample times t_s: its last sample plus one tick, so
    the last command is held for its own tick before the settle."""
    return float(t_s[-1]) + 1.0 / RATE_HZ


def from_samples(t_s, theta_rad):
    """A command_fn holding the last sample at or before t (the 20 Hz stream as received)."""
    t_s = np.asarray(t_s, dtype=float)
    theta = np.asarray(theta_rad, dtype=float)

    def fn(t):
        i = int(np.searchsorted(t_s, t + 1e-9, side="right")) - 1
        return theta[min(max(i, 0), len(theta) - 1)]
    return fn


def axial_turns(log: pd.DataFrame) -> np.ndarray:
    """Net turns of each module about its own long axis over a logged trial, from its accelerometer:
    the direction of gravity in the module's cross-section (atan2 of the IMU's y and z), unwrapped.
    A rolling body turns many times; a body carried over by bending waves hardly turns."""
    out = np.zeros(sr.N_MODULES)
    for k in range(sr.N_MODULES):
        ang = np.unwrap(np.arctan2(log[f"acc_{k:02d}_y"].to_numpy(), log[f"acc_{k:02d}_z"].to_numpy()))
        out[k] = (ang[-1] - ang[0]) / (2 * math.pi)
    return out
