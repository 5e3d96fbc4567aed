"""The paper's controller (Degrave et al. 2015, Sec. III-IV): normalisation, ELM hidden layer, delay
buffer, bias input, RLS readout; and one training-and-evaluation episode on the simulated quadruped.

Episode timeline (times in s of simulated time):
  [0, 5)                 normalisation phase: teacher drives the motors, encoder mean and SD are measured
  [5, 5+T1)              training phase 1: teacher drives, RLS learns (inputs with N(0, 0.01^2) noise)
  [5+T1, 5+T1+T2)        training phase 2: motors get a*teacher + (1-a)*controller, a falls 1 -> 0 linearly
                         (the paper's "reduced over time until it becomes zero"; `teacher_share` has two
                         other schedules for the sensitivity sweep); RLS still learns
  next run_s (30 s)      running phase: RLS off, no input noise, controller alone
  next cut_s             power cut: every servo limp (the controller keeps computing, its output is ignored)
  next recover_s         power back on, controller alone: the gait must return
The controller period is 8.2 ms times (1 + u), u ~ U(-0.15, 0.15) drawn per step from the task's seed.
EpisodeConfig's mix, jitter and noise2_sd default to the paper's reading above; other values are only used
by the sensitivity sweep (exp_elm.SENSITIVITY).
With stop_mse set (experiment elm-stop, the paper's Sec. VI "MSE as a dynamic stopping criterion"), phase 1
ends early: at the first controller step at least one gait period into it at which the mean squared RLS error
of the phase's last gait period of updates is below stop_mse, and at 5 + T1 at the latest; phase 2 then
lasts as long as phase 1 did (the paper's equal stages).
With train_cuts set (experiment elm-cut, beyond the paper), the power is also cut for cut_s at each of those
times (s after the start of phase 1) during training: the servos go limp, the controller keeps computing,
RLS does not learn (phase "train_cut"); then training goes on where its schedule is, from the rest pose.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict, replace

import numpy as np
import pandas as pd

from .errors import LogError, UsageError
from .rls import RLS, PanelRLS, check_p0

N_SENSORS = 8
N_MOTORS = 12
PERIOD_S = 0.0082
JITTER = 0.15
NORM_S = 5.0
NOISE_SD = 0.01
PHASES = {"norm": 0, "train1": 1, "train2": 2, "run": 3, "cut": 4, "recover": 5, "train_cut": 6}
MIXES = ("linear", "cosine", "early")
EARLY_ZERO = 0.6         # "early": the teacher's share reaches zero at this fraction of phase 2


def teacher_share(frac: float, mix: str = "linear") -> float:
    """The teacher's share a of the motor command at fraction frac (0..1) of training phase 2:
    linear 1 - frac (the paper's reading); cosine (1 + cos(pi frac)) / 2; early max(0, 1 - frac / 0.6)
    (the controller drives alone, RLS still on, for the last 40 % of the phase)."""
    if mix == "linear":
        return 1.0 - frac
    if mix == "cosine":
        return 0.5 * (1.0 + float(np.cos(np.pi * frac)))
    if mix == "early":
        return max(0.0, 1.0 - frac / EARLY_ZERO)
    raise UsageError(f"ELM: unknown phase-2 schedule mix={mix!r} (known: {', '.join(MIXES)})")


def check_sizes(H, B) -> tuple[int, int]:
    if isinstance(H, bool) or not isinstance(H, (int, np.integer)) or H < 1:
        raise UsageError(f"ELM: the number of hidden units H must be an integer >= 1, got {H!r}")
    if isinstance(B, bool) or not isinstance(B, (int, np.integer)) or B < 0:
        raise UsageError(f"ELM: the buffer length B must be an integer >= 0, got {B!r}")
    return int(H), int(B)


def n_rls(H: int, B: int) -> int:
    """N = (B + 1) H + 1: the RLS input length (Sec. IV)."""
    return (B + 1) * H + 1


class ELMController:
    """tanh(W_hidden x + w_bias) with W_hidden, w_bias ~ N(0, 1) (never trained), a buffer of the last
    B hidden vectors and a constant bias input, read out by RLS."""

    def __init__(self, H: int, B: int, rng: np.random.Generator, n_in: int = N_SENSORS,
                 n_out: int = N_MOTORS, kernel: str = "packed", w_scale: float = 1.0, p0: float = 1.0):
        self.H, self.B = check_sizes(H, B)
        self.n_in, self.n_out = n_in, n_out
        if not (isinstance(w_scale, (int, float, np.floating)) and np.isfinite(w_scale) and w_scale > 0):
            raise UsageError(f"ELM: the input weight scale w_scale must be > 0, got {w_scale!r}")
        # w_scale != 1 (beyond the paper): W_hidden ~ N(0, w_scale^2), the same draws scaled (x 1.0 is exact)
        self.W_hidden = rng.standard_normal((self.H, n_in)) * w_scale
        self.w_bias = rng.standard_normal(self.H)
        self.N = n_rls(self.H, self.B)
        self.x_rls = np.zeros(self.N)
        self.x_rls[-1] = 1.0                            # constant bias input
        # "packed": BLAS dspmv + dspr on the packed triangle (used for every logged run);
        # "panel": the one-pass panel kernel (same numbers to rounding; faster at large N)
        try:
            check_p0(p0)
        except ValueError as e:
            raise UsageError(f"ELM: {e}") from None
        self.rls = {"packed": RLS, "panel": PanelRLS}[kernel](self.N, n_out, p0=p0)   # P = p0 I (paper: 1)
        self.mean = None
        self.sd = None

    def set_normalization(self, samples: np.ndarray, where: str = "normalisation samples") -> None:
        samples = check_sensors(samples, where)
        self.mean = samples.mean(axis=0)
        self.sd = samples.std(axis=0)
        if np.any(self.sd <= 1e-9):
            i = int(np.argmin(self.sd))
            raise LogError(where, f"sensor {i}", "zero standard deviation over the normalisation phase")

    def features(self, sensors: np.ndarray, noise: np.ndarray | None = None) -> np.ndarray:
        """Push one encoder reading; returns x_rls = [x_nl(t), x_nl(t-dt), ..., x_nl(t-B dt), 1]."""
        s = np.asarray(sensors, dtype=np.float64)
        if s.shape != (self.n_in,):
            raise ValueError(f"ELM: sensor vector has shape {s.shape}, expected ({self.n_in},)")
        if not np.all(np.isfinite(s)):
            raise ValueError(f"ELM: sensor vector contains NaN/inf at index {int(np.argmax(~np.isfinite(s)))}")
        x = (s - self.mean) / self.sd
        if noise is not None:
            x = x + noise
        h = np.tanh(self.W_hidden @ x + self.w_bias)
        H = self.H
        if self.B:
            self.x_rls[H:(self.B + 1) * H] = self.x_rls[:self.B * H]   # shift the buffer by one slot
        self.x_rls[:H] = h
        return self.x_rls

    def output(self) -> np.ndarray:
        return self.rls.W @ self.x_rls


def check_sensors(samples, where: str = "sensor log") -> np.ndarray:
    """An (n, 8) array of encoder readings, finite; otherwise LogError naming `where` and the problem."""
    a = np.asarray(samples, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != N_SENSORS:
        raise LogError(where, "encoders", f"expected {N_SENSORS} encoder columns, got shape {a.shape}")
    if len(a) == 0:
        raise LogError(where, "encoders", "no samples")
    bad = ~np.isfinite(a)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise LogError(where, f"encoder {c}", f"non-finite value at row {r}")
    return a


def load_sensor_log(path, columns=None) -> np.ndarray:
    """Encoder columns (enc_*) of an episode log, checked: exactly 8, finite."""
    from . import logs
    df = logs.read_table(path, finite=False)
    enc = [c for c in df.columns if c.startswith("enc_")]
    if columns is not None:
        enc = list(columns)
    if len(enc) != N_SENSORS:
        raise LogError(path, "enc_*", f"expected {N_SENSORS} encoder columns, found {len(enc)}: {enc}")
    return check_sensors(df[enc].to_numpy(), str(path))


@dataclass(frozen=True)
class EpisodeConfig:
    gait: str = "trot"
    H: int = 50
    B: int = 5
    train1_s: float = 10.0
    train2_s: float = 10.0
    run_s: float = 30.0
    cut_s: float = 1.0
    recover_s: float = 10.0
    seed: int = 0
    qpos_every: int = 4          # log the full pose every k controller steps (for clips); 0: never
    log_every: int = 1           # log a controller step every k steps
    mix: str = "linear"          # phase-2 teacher share schedule (teacher_share)
    jitter: float = JITTER       # controller period 8.2 ms x (1 + U(-jitter, jitter))
    noise2_sd: float = NOISE_SD  # input noise SD in training phase 2 (phase 1: always NOISE_SD)
    servo_speed_rad_s: float | None = None   # the robot's servo speed limit (Quadruped); None: none
    w_scale: float = 1.0         # W_hidden ~ N(0, w_scale^2); the paper: 1
    knee_stance_rad: float | None = None     # the teacher's stance knee command (rad); None: the gait's (-0.30)
    knee_spring: tuple | None = None         # (rest angle rad, stiffness N m/rad) of the knee springs; None: the MJCF's
    stop_mse: float | None = None            # rad^2: end phase 1 by the MSE rule above (train1_s its cap); None: never
    hip_kp_nm_rad: float | None = None       # hip flexion servo stiffness (N m/rad); None: the MJCF's 40
    train_cuts: tuple = ()                   # s after the start of phase 1: a cut_s power cut during training
    p0: float = 1.0                          # RLS's P starts as p0 I (the paper: I); beyond it, a ridge 1/p0 on W

    def to_dict(self) -> dict:
        """The fields; servo_speed_rad_s, w_scale, p0, knee_stance_rad, knee_spring, stop_mse and hip_kp_nm_rad only
        when not the default (they came after the first runs, whose files hold every other field and stay as
        they were)."""
        d = asdict(self)
        for k in ("servo_speed_rad_s", "knee_stance_rad", "knee_spring", "stop_mse", "hip_kp_nm_rad"):
            if d[k] is None:
                del d[k]
        if d["train_cuts"]:
            d["train_cuts"] = [float(c) for c in d["train_cuts"]]
        else:
            del d["train_cuts"]
        if d["w_scale"] == 1.0:
            del d["w_scale"]
        if d["p0"] == 1.0:
            del d["p0"]
        if "knee_spring" in d:
            d["knee_spring"] = list(d["knee_spring"])
        return d


def check_train_cuts(cfg: EpisodeConfig) -> None:
    """Each training cut (s after the start of phase 1) must lie inside training, end at least a gait-evaluation
    window (5 s) before phase 1 ends if it starts in phase 1 (that window is the teacher's reference cycle),
    and not overlap another; not with stop_mse (whose phase 1 has no fixed length)."""
    from .gait_eval import WINDOW_S
    cuts = cfg.train_cuts
    where = f"ELM: train_cuts={cuts!r}"
    if not isinstance(cuts, tuple):
        raise UsageError(f"{where}: expected a tuple of times (s after the start of training phase 1)")
    if cuts and cfg.stop_mse is not None:
        raise UsageError(f"{where}: training cuts cannot be combined with stop_mse")
    for c in cuts:
        if isinstance(c, bool) or not isinstance(c, (int, float, np.integer, np.floating)) or not np.isfinite(c):
            raise UsageError(f"{where}: {c!r} is not a finite number of seconds")
        if c < 0 or c + cfg.cut_s > cfg.train1_s + cfg.train2_s:
            raise UsageError(f"{where}: the cut at {c!r} s does not fit in training "
                             f"(0 to {cfg.train1_s + cfg.train2_s:g} s, each cut {cfg.cut_s:g} s)")
        if c < cfg.train1_s and c + cfg.cut_s > cfg.train1_s - WINDOW_S:
            raise UsageError(f"{where}: the cut at {c!r} s overlaps the last {WINDOW_S:g} s of phase 1, the "
                             "teacher's reference cycle of the evaluation")
    s = sorted(cuts)
    if any(b < a + cfg.cut_s for a, b in zip(s, s[1:])):
        raise UsageError(f"{where}: cuts overlap (each lasts {cfg.cut_s:g} s)")


def run_episode(cfg: EpisodeConfig):
    """Train and evaluate one controller. Returns (log DataFrame, qpos DataFrame or None, info dict)."""
    from .quadruped import GAITS, Quadruped, ENCODERS, ACTUATORS
    check_sizes(cfg.H, cfg.B)
    if cfg.gait not in GAITS:
        raise UsageError(f"unknown gait {cfg.gait!r} (known: {sorted(GAITS)})")
    gait = GAITS[cfg.gait]
    if cfg.knee_stance_rad is not None:
        gait = replace(gait, knee_stance_rad=float(cfg.knee_stance_rad))
    teacher_share(0.0, cfg.mix)                     # an unknown schedule fails before the episode
    if not 0.0 <= cfg.jitter < 1.0 or not cfg.noise2_sd >= 0.0:
        raise UsageError(f"ELM: need 0 <= jitter < 1 and noise2_sd >= 0, got {cfg.jitter!r}, {cfg.noise2_sd!r}")
    if cfg.stop_mse is not None and not (isinstance(cfg.stop_mse, (int, float)) and not isinstance(cfg.stop_mse, bool)
                                         and np.isfinite(cfg.stop_mse) and cfg.stop_mse > 0):
        raise UsageError(f"ELM: stop_mse must be a positive number of rad^2 (or None), got {cfg.stop_mse!r}")
    check_train_cuts(cfg)
    period_steps = int(round(gait.period_s / PERIOD_S))      # one gait period of controller steps (72)
    stage1_mse: list[float] = []
    stop_now = False
    rng = np.random.default_rng(cfg.seed)
    ctrl = ELMController(cfg.H, cfg.B, np.random.default_rng([cfg.seed, 1]), w_scale=cfg.w_scale, p0=cfg.p0)
    robot = Quadruped(servo_speed_rad_s=cfg.servo_speed_rad_s, knee_spring=cfg.knee_spring,
                      hip_kp_nm_rad=cfg.hip_kp_nm_rad)
    t1 = NORM_S
    t2 = t1 + cfg.train1_s
    train2_s = cfg.train2_s
    t3 = t2 + train2_s
    t4 = t3 + cfg.run_s
    t5 = t4 + cfg.cut_s
    t6 = t5 + cfg.recover_s
    rows, qrows, norm_samples = [], [], []
    k = 0
    t = 0.0
    while t < t6 - 1e-9:
        s = robot.encoders()
        y = gait.targets(t)
        mse = np.nan
        if t < t1:
            phase = "norm"
            norm_samples.append(s)
            u = y
        else:
            if ctrl.mean is None:
                ctrl.set_normalization(np.array(norm_samples), "normalisation phase")
            training = t < t3
            in_cut = training and any(c <= t - t1 < c + cfg.cut_s for c in cfg.train_cuts)
            noise = rng.normal(0.0, NOISE_SD if t < t2 else cfg.noise2_sd, N_SENSORS) if training else None
            x = ctrl.features(s, noise)
            if in_cut:
                phase, u = "train_cut", y          # limp: the command is ignored, RLS does not learn
            elif training:
                yhat = ctrl.output()
                e = ctrl.rls.update(x, y, check=False)
                mse = float(np.mean(e * e))
                if t < t2:
                    phase, u = "train1", y
                    if cfg.stop_mse is not None:
                        stage1_mse.append(mse)
                        stop_now = (len(stage1_mse) >= period_steps
                                    and float(np.mean(stage1_mse[-period_steps:])) < cfg.stop_mse)
                else:
                    a = teacher_share((t - t2) / train2_s, cfg.mix)
                    phase, u = "train2", a * y + (1.0 - a) * yhat
            else:
                u = ctrl.output()
                phase = "run" if t < t4 else ("cut" if t < t5 else "recover")
        if phase in ("cut", "train_cut") and robot.powered:
            robot.set_power(False)
        elif phase not in ("cut", "train_cut") and not robot.powered:
            robot.set_power(True)
        sent = robot.command(u)
        if k % cfg.log_every == 0:
            rows.append((t, PHASES[phase], *s, *sent, *y, mse, *robot.trunk_state()))
        if cfg.qpos_every and k % cfg.qpos_every == 0:
            qrows.append((t, *robot.data.qpos))
        dt = PERIOD_S * (1.0 + rng.uniform(-cfg.jitter, cfg.jitter))
        robot.advance(dt)
        t = robot.time
        k += 1
        if stop_now:            # the rule fired: phase 2 starts now and lasts as long as phase 1 did
            stop_now = False
            t2 = min(t, t2)
            train2_s = t2 - t1
            t3 = t2 + train2_s
            t4 = t3 + cfg.run_s
            t5 = t4 + cfg.cut_s
            t6 = t5 + cfg.recover_s
    cols = (["time_s", "phase"] + [f"enc_{n}" for n in ENCODERS] + [f"cmd_{n}" for n in ACTUATORS]
            + [f"teach_{n}" for n in ACTUATORS] + ["mse", "trunk_x_m", "trunk_y_m", "trunk_z_m", "trunk_up"])
    log = pd.DataFrame(rows, columns=cols)
    log["phase"] = log["phase"].astype(np.int8)
    qlog = None
    if qrows:
        qlog = pd.DataFrame(qrows, columns=["time_s"] + [f"qpos{i}" for i in range(robot.model.nq)])
    info = {"N": ctrl.N, "steps": k, "t_phases": [t1, t2, t3, t4, t5, t6],
            "norm_mean": ctrl.mean.tolist(), "norm_sd": ctrl.sd.tolist()}
    return log, qlog, info
