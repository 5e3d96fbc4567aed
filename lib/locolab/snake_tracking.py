"""Gymnasium environment of the RL tracking paper: locolab/SnakeTracking-v0.

Frames and units (SI; angles in rad):
- world frame: x forward (the snake starts at the origin facing +x), y to its left, z up.
- a trajectory is a polyline of straight pieces, each (angle_deg, length_m) from the end of the previous
  one, starting at the robot's initial position p (below); angle 0 = +x, positive = counter-clockwise.
- the reference point moves along the polyline at V_REF_M_S, starting LEAD_M ahead of the robot
  (the trajectory is followed *in time*).
- errors are expressed in the frame of the piece holding the reference point (x along it, y to its left):
  (e_x, e_y) = R(-vartheta) (p_ref - p); e_d = |(e_x, e_y)|. e_x > 0: the reference is ahead.
  p is the robot's centre of mass (head 0.5 kg + 8 x 0.1 kg, so it lies near the front third): the
  paper plots the head's path, but the head swings sideways with every undulation; snake-robot LOS
  path following (Liljebaeck et al.) tracks the centre of mass, and so do we. The head path is logged too.
- heading theta = the mean yaw of the 9 segments; vartheta = the current piece's angle.
- e_theta = wrap(psi_los - theta): psi_los points from p to a look-ahead target LOOKAHEAD_M ahead
  of p's projection on the current piece, as in line-of-sight guidance.
State (23): [alpha_1..8, beta_1..8, gamma, e_d, e_x, e_y, e_theta, theta, vartheta].
With n_joints = n (beyond the paper; locolab.planar_snake) the state has 2n + 7 values and the action
2n + 1, in the same order; n = 8 is the paper's robot.
With speed_obs (beyond the paper) two more, 25 in all: [..., v_x, v_y], the centre of mass's mean velocity
(m/s) over the last speed_window_steps(omega) control steps (one period of the serpenoid wave, so the
undulation averages out: SPEED_WINDOW_STEPS for ours; fewer right after a reset, 0 at it), in the frame of
the piece holding the reference point.
With phase_obs (beyond the paper) two more after those: [..., sin(k omega), cos(k omega)], the phase of the
serpenoid wave that the next step's command (eq. 5) will carry. The paper's state holds the wave's parameters
but not where in its period the wave is, so the same state can come before a swing of the head to either side.
With corner_obs (beyond the paper) two more after those: [..., d_psi, d_corner], the turn (rad, wrap of the next
piece's angle less the current one's; 0 on the last piece) at the end of the piece holding the reference point,
and the reference point's distance to that end along the path (m), capped at CORNER_VIEW_M. The paper's state
is all in the frame of the current piece, so a corner is seen only once the reference point has turned it.
Action (17): [d_alpha_1..8, d_beta_1..8, d_gamma] in [-1, 1], scaled by serpenoid.DELTA_MAX and added.
Reward (eq. 6, C = 1e3, B = 1e6): -100 and the episode terminates when e_d >= 0.5 m or the reference
is passed (e_x < 0 and e_y < 0); otherwise -((e_d C)^2 / B + 0.2 (e_theta C)^2 / B). The episode is
truncated (no penalty) when the reference reaches the end of the trajectory.
With lag_weight = w > 0 (beyond the paper) a step that does not fail also pays -w (max(e_x, 0) C)^2 / B:
eq. 6's distance term charges lagging behind the reference (e_x > 0) as lightly as any other error, while
passing it costs -100, so this term makes the lag itself dearer; lead_weight = v > 0 charges being ahead of
it, -v (max(-e_x, 0) C)^2 / B, the same way (lag_reward); cross_weight = u > 0 charges the error across the
path, -u (e_y C)^2 / B (cross_reward). With w = v = u eq. 6's distance term is (1 + w) times as heavy.
With pass_rule = "along" (beyond the paper) the reference counts as passed once e_x < 0, on either side of
the path: eq. 6's rule never ends an episode while the robot is ahead of the point on its right (e_y > 0).
With pass_rule = "none" (the same) no pass ends an episode: only losing the point does.
With trail_m = tau > 0 (beyond the paper) the controller aims tau behind the reference, along its piece: the
state's e_x is e_x - tau and its e_d is recomputed from it (trail_obs), and the reward charges those; the
episode's end (lost, passed), the info and every reported error keep the reference itself.
With start = "path" (beyond the paper, evaluation only) the robot starts turned about its centre of mass to
the first piece's heading instead of facing +x ("x", where every policy trained): the paper does not say
which way its robot faced at the start of its +/-22.5 deg test trajectories.
With start_turn_deg = t > 0 (beyond the paper, training only) the robot is also turned at every reset by a yaw
drawn uniformly from [-t, t] deg (start_yaw): facing +x, it starts at any heading in that range instead of only
along +x, so that the heading it has to turn through onto a path is not only one of the training angles.
With wave_phase_rad = phi (beyond the paper, evaluation only) eq. 5's wave starts at phase phi instead of 0:
theta_i[k] = alpha_i sin(k omega + phi + sum beta) + gamma. At phi = pi every joint's command is the mirror
image (-theta_i) of the command of the parameters (alpha, beta, -gamma) at phi = 0 (exp_rl_mirror).
"""
from __future__ import annotations

import math
from collections import deque
from pathlib import Path

import gymnasium as gym
import numpy as np

import locolab  # noqa: F401  (selects the GL backend before mujoco)
import mujoco

from . import cpg as cpg_mod, paths, planar_snake, serpenoid as sp
from .errors import LocolabError, UsageError

XML = paths.MJCF / "planar_snake.xml"
FRAME_SKIP = 16                       # 16 x 4 ms = 64 ms control step (the paper's Webots step)
V_REF_M_S = 0.10                      # speed of the reference point along the trajectory
LEAD_M = 0.05                         # the reference starts this far ahead of the robot
LOOKAHEAD_M = 0.3                     # LOS look-ahead distance
C, B = 1e3, 1e6                       # eq. 6
FAIL_ERR_M = 0.5
FAIL_REWARD = -100.0
STARTS = ("x", "path")                # start facing +x, or along the first piece (SnakeTrackingEnv(start=))
POST_PARK_M = 100.0                    # obstacle_density: where the posts not in use stand (x and y, m)
TRAIN_ANGLES_DEG = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
TRAIN_LENGTHS_M = (1.0, 1.25, 1.5, 1.75, 2.0)
ANGLE_LIMIT_DEG = 45.0                # supported range of a piece's angle
LENGTH_RANGE_M = (0.2, 5.0)           # supported range of a piece's length
MAX_PIECES = 8
FRICTION_FACTOR_RANGE = (0.05, 20.0)  # supported factors on the ground friction (set_friction)
SLOPE_LIMIT_DEG = 30.0                # supported ground inclines (set_slope), each direction
PASS_RULES = ("eq6", "along", "none")  # when the reference counts as passed: eq. 6's (e_x < 0 and e_y < 0), e_x < 0 alone, never
TRAIN_PATHS = ("straight", "turns")    # the training paths: the paper's straight lines, or polylines of its angles
TURN_PIECES = (1, 2, 3)               # train_paths="turns": pieces per path, drawn uniformly
TRAIL_LIMIT_M = 0.2                   # trail_m: at most this far behind the reference
START_TURN_LIMIT_DEG = 90.0           # start_turn_deg: at most this far either way
DRIVES = ("eq5", "cpg")               # how the parameters make joint angles: eq. 5 directly, or a CPG (locolab.cpg)
CORNER_VIEW_M = 0.5                   # corner_obs: the distance to the next corner is capped at this (m; 5 s ahead)


def dims(n_joints: int = sp.N_JOINTS, speed_obs: bool = False, phase_obs: bool = False,
         corner_obs: bool = False) -> tuple[int, int]:
    """(state size, action size) for a snake of n_joints joints: (2n + 7 (+ 2 with speed_obs, + 2 with
    phase_obs, + 2 with corner_obs), 2n + 1)."""
    return (2 * n_joints + 7 + (2 if speed_obs else 0) + (2 if phase_obs else 0) + (2 if corner_obs else 0),
            2 * n_joints + 1)


OBS_DIM, ACT_DIM = dims()             # the paper's 23 and 17
SPEED_OBS_DIM = dims(speed_obs=True)[0]   # ... 25 with speed_obs


def n_joints_of(action_dim: int) -> int:
    """The number of joints whose action has `action_dim` values (2n + 1)."""
    return (int(action_dim) - 1) // 2
SPEED_WINDOW_STEPS = int(round(2 * math.pi / sp.OMEGA_RAD_PER_STEP))   # 63 steps = 4.03 s
SPEED_LIMIT_M_S = 1.0                 # observation bound on v_x, v_y


def speed_window_steps(omega: float) -> int:
    """speed_obs's window (control steps): one period of a wave of omega rad per control step."""
    return int(round(2 * math.pi / omega))


TEST_TRAJECTORIES = {
    "0": [(0.0, 2.0)],
    "+22.5": [(22.5, 2.0)],
    "-22.5": [(-22.5, 2.0)],
    "combined": [(0.0, 0.6), (22.5, 0.6), (-22.5, 0.6), (0.0, 0.6)],
}


class TrajectoryError(LocolabError, ValueError):
    """A trajectory spec outside the supported range."""


def check_trajectory(spec, name: str = "trajectory") -> list[tuple[float, float]]:
    """Validate a spec [(angle_deg, length_m), ...]; raise TrajectoryError naming the piece and field."""
    try:
        pieces = [(float(a), float(l)) for a, l in spec]
    except (TypeError, ValueError):
        raise TrajectoryError(f"{name}: expected a list of (angle_deg, length_m) pairs, got {spec!r}") from None
    if not 1 <= len(pieces) <= MAX_PIECES:
        raise TrajectoryError(f"{name}: {len(pieces)} pieces; 1 to {MAX_PIECES} are supported")
    for i, (a, l) in enumerate(pieces):
        if not (math.isfinite(a) and abs(a) <= ANGLE_LIMIT_DEG):
            raise TrajectoryError(f"{name}: piece {i} field 'angle_deg' = {a}: outside "
                                  f"[-{ANGLE_LIMIT_DEG}, {ANGLE_LIMIT_DEG}] deg")
        if not (math.isfinite(l) and LENGTH_RANGE_M[0] <= l <= LENGTH_RANGE_M[1]):
            raise TrajectoryError(f"{name}: piece {i} field 'length_m' = {l}: outside "
                                  f"[{LENGTH_RANGE_M[0]}, {LENGTH_RANGE_M[1]}] m")
    return pieces


class Polyline:
    """Straight pieces from (0, 0); positions by arc length."""

    def __init__(self, pieces, origin=(0.0, 0.0)):
        self.pieces = check_trajectory(pieces)
        self.angle = [math.radians(a) for a, _ in self.pieces]
        self.length = [l for _, l in self.pieces]
        self.cos = [math.cos(a) for a in self.angle]
        self.sin = [math.sin(a) for a in self.angle]
        self.start_s, self.start_xy = [], []
        s, x, y = 0.0, float(origin[0]), float(origin[1])
        for c, si, l in zip(self.cos, self.sin, self.length):
            self.start_s.append(s)
            self.start_xy.append((x, y))
            s, x, y = s + l, x + c * l, y + si * l
        self.total = s

    def piece(self, s: float) -> int:
        for i in range(len(self.length) - 1, 0, -1):
            if s >= self.start_s[i]:
                return i
        return 0

    def point(self, s: float) -> tuple[float, float]:
        s = min(max(s, 0.0), self.total)
        i = self.piece(s)
        x0, y0 = self.start_xy[i]
        d = s - self.start_s[i]
        return x0 + self.cos[i] * d, y0 + self.sin[i] * d

    def as_xy(self) -> np.ndarray:
        return np.array(self.start_xy + [self.point(self.total)])


def tracking_reward(e_d_m: float, e_theta_rad: float) -> float:
    """Eq. 6's reward for a step that does not fail: -((e_d C)^2 / B + 0.2 (e_theta C)^2 / B), C = 1e3, B = 1e6."""
    return -((e_d_m * C) ** 2 / B + 0.2 * (e_theta_rad * C) ** 2 / B)


def lag_reward(e_x_m: float, lag_weight: float, lead_weight: float = 0.0) -> float:
    """Beyond the paper: the extra charge on the error along the path e_x (m), -w (max(e_x, 0) C)^2 / B behind
    the reference point (lag_weight w) and -v (max(-e_x, 0) C)^2 / B ahead of it (lead_weight v); 0 at w = v = 0."""
    w = lag_weight if e_x_m > 0.0 else lead_weight
    return -w * (e_x_m * C) ** 2 / B if w else 0.0


def cross_reward(e_y_m: float, cross_weight: float) -> float:
    """Beyond the paper: the extra charge on the error across the path e_y (m), -u (e_y C)^2 / B; 0 at u = 0."""
    return -cross_weight * (e_y_m * C) ** 2 / B if cross_weight else 0.0


def _bounded(value, lo: float, hi: float, message: str) -> float:
    """`value` as a float if it is a finite number (not a bool) in [lo, hi], else UsageError(message)."""
    f = _to_float(value)
    if not (math.isfinite(f) and lo <= f <= hi) or isinstance(value, bool):
        raise UsageError(message)
    return f


def check_weight(name: str, w) -> float:
    """lag_weight, lead_weight or cross_weight: a finite number >= 0 (0: eq. 6 alone), else a UsageError naming it."""
    return _bounded(w, 0.0, math.inf,
                    f"{name}={w!r}: expected a finite weight >= 0 on a tracking error (0: eq. 6 alone)")


OMEGA_RANGE = (0.02, 0.5)             # rad per control step: periods of 20 s to 0.8 s


def check_omega(omega) -> float:
    """The wave's angular frequency (rad per control step), a number in OMEGA_RANGE; UsageError otherwise."""
    f = _to_float(omega)
    lo, hi = OMEGA_RANGE
    if not (math.isfinite(f) and lo <= f <= hi):
        raise UsageError(f"SnakeTrackingEnv: omega={omega!r}: expected rad per control step in [{lo:g}, {hi:g}]")
    return f


def sample_path(rng: np.random.Generator, kind: str = "straight") -> list[tuple[float, float]]:
    """A training path [(angle_deg, length_m), ...] drawn from rng. "straight" (the paper's): one piece, its
    angle from TRAIN_ANGLES_DEG and length from TRAIN_LENGTHS_M. "turns" (beyond the paper): a length from
    TRAIN_LENGTHS_M split into n equal pieces (n from TURN_PIECES), each at an angle drawn from TRAIN_ANGLES_DEG
    (two pieces may share one: a straight stretch)."""
    if kind == "straight":
        a = TRAIN_ANGLES_DEG[int(rng.integers(len(TRAIN_ANGLES_DEG)))]
        return [(a, TRAIN_LENGTHS_M[int(rng.integers(len(TRAIN_LENGTHS_M)))])]
    if kind != "turns":
        raise UsageError(f"sample_path: kind={kind!r}; expected one of {', '.join(TRAIN_PATHS)}")
    n = TURN_PIECES[int(rng.integers(len(TURN_PIECES)))]
    l = TRAIN_LENGTHS_M[int(rng.integers(len(TRAIN_LENGTHS_M)))]
    return [(TRAIN_ANGLES_DEG[int(rng.integers(len(TRAIN_ANGLES_DEG)))], l / n) for _ in range(n)]


def check_start_turn(start_turn_deg) -> float:
    """start_turn_deg (deg): a finite angle in [0, START_TURN_LIMIT_DEG], else a UsageError naming it."""
    return _bounded(start_turn_deg, 0.0, START_TURN_LIMIT_DEG, f"SnakeTrackingEnv: start_turn_deg={start_turn_deg!r}: "
                    f"expected an angle (deg) in [0, {START_TURN_LIMIT_DEG:g}]")


def check_wave_phase(wave_phase_rad) -> float:
    """wave_phase_rad (rad): a finite phase in [-2 pi, 2 pi], else a UsageError naming it."""
    return _bounded(wave_phase_rad, -2 * math.pi, 2 * math.pi,
                    f"SnakeTrackingEnv: wave_phase_rad={wave_phase_rad!r}: expected a phase (rad) in [-2 pi, 2 pi]")


def check_trail(trail_m) -> float:
    """trail_m (m): a finite distance in [0, TRAIL_LIMIT_M], else a UsageError naming it."""
    return _bounded(trail_m, 0.0, TRAIL_LIMIT_M,
                    f"trail_m={trail_m!r}: expected a distance (m) in [0, {TRAIL_LIMIT_M:g}] behind the reference")


def trail_obs(obs: np.ndarray, trail_m: float, act_dim: int) -> np.ndarray:
    """The state `obs` (float32) as a controller aiming trail_m (m) behind the reference along its piece reads
    it: e_x - trail_m, and e_d = |(e_x - trail_m, e_y)|, within the state's bounds; `obs` itself if trail_m is 0.
    act_dim: the action size (the errors follow the 2n + 1 parameters)."""
    if trail_m == 0.0:
        return obs
    o = np.array(obs, dtype=np.float32)
    ex = float(o[act_dim + 1]) - trail_m
    o[act_dim] = min(math.hypot(ex, float(o[act_dim + 2])), 10.0)
    o[act_dim + 1] = max(ex, -10.0)
    return o


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def failure_kind(e_d_m: float, e_x_m: float, e_y_m: float, pass_rule: str = "eq6") -> str | None:
    """Eq. 6's failure rule: "lost" when the position error e_d reaches FAIL_ERR_M (0.5 m), "passed" when the
    robot is past the reference point (e_x < 0 and e_y < 0, m); None while the episode goes on.
    pass_rule="along" (beyond the paper, training only): passed when e_x < 0 on either side of the path;
    "none" (the same): never passed, only lost."""
    if pass_rule not in PASS_RULES:
        raise UsageError(f"failure_kind: pass_rule={pass_rule!r}; expected one of {', '.join(PASS_RULES)}")
    if e_d_m >= FAIL_ERR_M:
        return "lost"
    if pass_rule != "none" and e_x_m < 0.0 and (e_y_m < 0.0 or pass_rule == "along"):
        return "passed"
    return None


def _to_float(v) -> float:
    """float(v), or nan where v is not a number (the callers' range checks then refuse it by name)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def check_friction_factor(name: str, factor) -> float:
    """A factor on the ground friction: finite and within FRICTION_FACTOR_RANGE, else a UsageError."""
    lo, hi = FRICTION_FACTOR_RANGE
    f = _to_float(factor)
    if not (math.isfinite(f) and lo <= f <= hi):
        raise UsageError(f"friction scale {name}={factor!r}: expected a finite factor in [{lo:g}, {hi:g}]")
    return f


class SnakeTrackingEnv(gym.Env):
    """See the module docstring. `trajectory`: fixed spec for every episode (tests, evaluation);
    None samples one of TRAIN_ANGLES_DEG and TRAIN_LENGTHS_M per episode (training). end_on_pass=False
    (diagnosis only, never training) lets an episode go on past the reference point, with eq. 6's
    ordinary reward; e_d >= 0.5 m still ends it. friction_range=(lo, hi) (beyond the paper: domain
    randomisation): at every reset the ground friction along and across the segments is multiplied by
    two factors drawn log-uniformly from [lo, hi] (set_friction); None keeps the MJCF's. speed_obs=True
    (beyond the paper) adds the measured velocity to the state (module docstring); phase_obs=True (beyond the
    paper) adds the wave's phase, sin and cos of k omega, and corner_obs=True (the same) the next corner's turn and
    distance (module docstring). n_joints (beyond the
    paper) builds the robot with that many joints (locolab.planar_snake; `xml_file` is then not read).
    obstacles (beyond the paper): ((x, y), ...) m, fixed vertical posts on the ground
    (planar_snake.with_posts; `xml_file` is then not read); None: the paper's open ground.
    obstacle_density (beyond the paper, training among posts): posts per m^2, drawn anew at every reset
    around the episode's path (planar_snake.place_posts, from the environment's np_random); None: none.
    slope_range=(x, y) deg (beyond the paper, training on inclines): at every reset the ground's rise toward +x
    and +y are drawn uniformly from [-x, x] and [-y, y] (set_slope); None keeps the flat ground.
    drive (beyond the paper): "eq5" (the paper's) sets the joints by eq. 5 from the parameters; "cpg" makes the
    parameters the targets of a central pattern generator (locolab.cpg.SerpenoidCPG), whose output at step k
    is held over that step; the state still holds the parameters (the targets). cpg_obs=True (beyond the paper)
    puts in the state's first 2n + 1 values the wave the joints receive instead (wave_params): with the CPG its
    amplitudes, phase differences and offset; with eq. 5 the parameters themselves. lag_weight (beyond the
    paper, training only) and lead_weight add lag_reward, cross_weight cross_reward, to every step that does not
    fail; 0 is eq. 6. pass_rule (beyond the paper, training only): "eq6" (the paper's: passed when e_x < 0 and
    e_y < 0), "along" (passed when e_x < 0, on either side of the path) or "none" (never passed; failure_kind).
    omega (beyond the paper, which gives no value): the wave's angular frequency in eq. 5, rad per control step; ours
    serpenoid.OMEGA_RAD_PER_STEP (0.1, a 4.0 s period) unless set (eq. 5's drive only). train_paths (beyond
    the paper, training only; a fixed `trajectory` overrides it): "straight" (the paper's: one piece at one of
    TRAIN_ANGLES_DEG, TRAIN_LENGTHS_M long) or "turns" (sample_path: 1-3 equal pieces, each at an angle drawn
    from TRAIN_ANGLES_DEG, so that a path turns by up to 90 deg at each corner). trail_m (beyond the paper, m): the
    controller aims this far behind the reference (module docstring, trail_obs); 0 is the paper's. start
    (beyond the paper, evaluation only): "x" faces the robot along +x at every reset, "path" along the first
    piece of the episode's trajectory (module docstring). start_turn_deg (beyond the paper, training only, deg):
    the start is also turned by a yaw drawn uniformly from [-start_turn_deg, start_turn_deg]; 0 is the paper's."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": int(round(1.0 / (FRAME_SKIP * 0.004)))}

    def __init__(self, trajectory=None, xml_file: str | Path = XML, frame_skip: int = FRAME_SKIP,
                 render_mode: str | None = None, end_on_pass: bool = True,
                 friction_range: tuple[float, float] | None = None, speed_obs: bool = False,
                 n_joints: int = sp.N_JOINTS, obstacles=None, obstacle_density: float | None = None,
                 slope_range: tuple[float, float] | None = None, drive: str = "eq5", cpg_obs: bool = False,
                 lag_weight: float = 0.0, lead_weight: float = 0.0, cross_weight: float = 0.0,
                 pass_rule: str = "eq6", omega: float = sp.OMEGA_RAD_PER_STEP, train_paths: str = "straight",
                 trail_m: float = 0.0, start: str = "x", start_turn_deg: float = 0.0, phase_obs: bool = False,
                 corner_obs: bool = False, wave_phase_rad: float = 0.0):
        if drive not in DRIVES:
            raise UsageError(f"SnakeTrackingEnv: drive={drive!r}; expected one of {', '.join(DRIVES)}")
        if pass_rule not in PASS_RULES:
            raise UsageError(f"SnakeTrackingEnv: pass_rule={pass_rule!r}; expected one of {', '.join(PASS_RULES)}")
        if train_paths not in TRAIN_PATHS:
            raise UsageError(f"SnakeTrackingEnv: train_paths={train_paths!r}; expected one of {', '.join(TRAIN_PATHS)}")
        if start not in STARTS:
            raise UsageError(f"SnakeTrackingEnv: start={start!r}; expected one of {', '.join(STARTS)}")
        self.start = start
        self.start_turn_deg = check_start_turn(start_turn_deg)
        self.drive = drive
        self.pass_rule = pass_rule
        self.train_paths = train_paths
        self.omega = check_omega(omega)
        if self.omega != sp.OMEGA_RAD_PER_STEP and drive != "eq5":
            raise UsageError(f"SnakeTrackingEnv: omega={omega!r} needs drive='eq5' (the CPG is set for the "
                             "default wave)")
        self.speed_window = speed_window_steps(self.omega)
        self.lag_weight = check_weight("lag_weight", lag_weight)
        self.lead_weight = check_weight("lead_weight", lead_weight)
        self.cross_weight = check_weight("cross_weight", cross_weight)
        self.trail_m = check_trail(trail_m)
        self.cpg_obs = bool(cpg_obs)
        self.end_on_pass = bool(end_on_pass)
        self.speed_obs = bool(speed_obs)
        self.phase_obs = bool(phase_obs)
        if self.phase_obs and drive != "eq5":
            raise UsageError("SnakeTrackingEnv: phase_obs=True needs drive='eq5' (the phase of eq. 5's wave)")
        self.corner_obs = bool(corner_obs)
        self.wave_phase = check_wave_phase(wave_phase_rad)
        if self.wave_phase and drive != "eq5":
            raise UsageError("SnakeTrackingEnv: wave_phase_rad needs drive='eq5' (the phase of eq. 5's wave)")
        self.n_joints = n = planar_snake.check_n_joints(n_joints)
        self.obs_dim, self.act_dim = dims(n, self.speed_obs, self.phase_obs, self.corner_obs)
        self._low, self._high, self._delta, self._params0 = sp.vectors(n)
        if friction_range is not None:
            lo, hi = (check_friction_factor(n, f) for n, f in zip(("range low", "range high"), friction_range))
            if lo > hi:
                raise UsageError(f"friction_range {tuple(friction_range)!r}: low above high")
            friction_range = (lo, hi)
        self.friction_range = friction_range
        if slope_range is not None:
            try:
                vals = [_to_float(v) for v in slope_range]
            except TypeError:
                vals = []
            if len(vals) != 2 or not all(math.isfinite(v) and 0.0 <= v <= SLOPE_LIMIT_DEG for v in vals):
                raise UsageError(f"slope_range={slope_range!r}: expected two largest inclines (deg) in "
                                 f"[0, {SLOPE_LIMIT_DEG:g}], toward x and y")
            slope_range = (vals[0], vals[1])
        self.slope_range = slope_range
        self.fixed = check_trajectory(trajectory) if trajectory is not None else None
        self.obstacles = planar_snake.check_posts(obstacles) if obstacles is not None else None
        self.obstacle_density = None
        if obstacle_density is not None:
            if self.obstacles is not None:
                raise UsageError("SnakeTrackingEnv: give obstacles (fixed posts) or obstacle_density, not both")
            d = float(obstacle_density) if isinstance(obstacle_density, (int, float)) else float("nan")
            longest = Polyline(self.fixed or [(0.0, max(TRAIN_LENGTHS_M))])
            if not (math.isfinite(d) and d > 0 and planar_snake.n_posts(longest, d) <= planar_snake.MAX_POSTS):
                raise UsageError(f"obstacle_density={obstacle_density!r}: expected posts per m^2 > 0, at most "
                                 f"{planar_snake.MAX_POSTS} posts on the longest path")
            self.obstacle_density = d
            k = planar_snake.n_posts(longest, d)
            self.obstacles = tuple((POST_PARK_M + 0.2 * j, POST_PARK_M) for j in range(k))   # off the ground used
        if self.obstacles is not None:
            self.model = planar_snake.with_posts(self.obstacles, n)
            self._post_ids = [self.model.geom(f"post{j}").id for j in range(len(self.obstacles))]
            self._post_park = self.model.geom_pos[self._post_ids].copy()
        else:
            self.model = (mujoco.MjModel.from_xml_path(str(xml_file)) if n == sp.N_JOINTS
                          else planar_snake.model(n))
        self.data = mujoco.MjData(self.model)
        self.frame_skip = int(frame_skip)
        self.dt = self.model.opt.timestep * self.frame_skip
        self.render_mode = render_mode
        hi = np.concatenate([self._high, [10.0, 10.0, 10.0, math.pi, math.pi, math.pi]]).astype(np.float32)
        lo = np.concatenate([self._low, [0.0, -10.0, -10.0, -math.pi, -math.pi, -math.pi]]).astype(np.float32)
        if self.speed_obs:
            hi = np.concatenate([hi, [SPEED_LIMIT_M_S] * 2]).astype(np.float32)
            lo = np.concatenate([lo, [-SPEED_LIMIT_M_S] * 2]).astype(np.float32)
        if self.phase_obs:
            hi = np.concatenate([hi, [1.0, 1.0]]).astype(np.float32)
            lo = np.concatenate([lo, [-1.0, -1.0]]).astype(np.float32)
        if self.corner_obs:
            hi = np.concatenate([hi, [math.pi, CORNER_VIEW_M]]).astype(np.float32)
            lo = np.concatenate([lo, [-math.pi, 0.0]]).astype(np.float32)
        self.observation_space = gym.spaces.Box(lo, hi, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (self.act_dim,), dtype=np.float32)
        self._obs_lo, self._obs_hi = lo, hi
        self._ctrl = self.data.ctrl
        self._qpos = self.data.qpos
        self._half = float(self.model.site("head").pos[0])          # half a segment length, m
        self._mass = [float(self.model.body_mass[self.model.body(f"seg{i}").id]) for i in range(n + 1)]
        self._mtot = sum(self._mass)
        self._spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._friction0 = self.model.pair_friction[:, :2].copy()
        self.friction_scale = (1.0, 1.0)
        self._gravity0 = self.model.opt.gravity.copy()
        self.slope_deg = (0.0, 0.0)
        self.params = self._params0.copy()
        self.k = 0
        self.cpg = cpg_mod.SerpenoidCPG(n, self.dt) if drive == "cpg" else None
        self.path = Polyline(self.fixed or [(0.0, 1.0)])
        self._com_hist = deque(maxlen=self.speed_window + 1)   # speed_obs: the last positions, (x, y) m
        self._renderer = None

    # -- geometry -------------------------------------------------------------------------------
    def heading(self) -> float:
        """Mean yaw of the n + 1 segments (rad, wrapped)."""
        q = self._qpos
        yaw = 2.0 * math.atan2(q[6], q[3])
        acc, tot = yaw, yaw
        for j in range(7, 7 + self.n_joints):
            acc += q[j]
            tot += acc
        return wrap(tot / (self.n_joints + 1))

    def head_xy(self) -> tuple[float, float]:
        """The head tip (site 'head'), from qpos alone (valid right after mj_step, unlike site_xpos)."""
        q = self._qpos
        yaw = 2.0 * math.atan2(q[6], q[3])
        return q[0] + self._half * math.cos(yaw), q[1] + self._half * math.sin(yaw)

    def com_xy(self) -> tuple[float, float]:
        """The robot's centre of mass in the plane (m), from qpos alone: the tracked position."""
        q = self._qpos
        yaw = 2.0 * math.atan2(q[6], q[3])
        cx, cy = q[0], q[1]
        ux, uy = math.cos(yaw), math.sin(yaw)
        w = self._mass
        sx, sy = w[0] * cx, w[0] * cy
        h = self._half
        for j in range(self.n_joints):
            yaw += q[7 + j]
            vx, vy = math.cos(yaw), math.sin(yaw)
            cx -= h * (ux + vx)
            cy -= h * (uy + vy)
            sx += w[j + 1] * cx
            sy += w[j + 1] * cy
            ux, uy = vx, vy
        return sx / self._mtot, sy / self._mtot

    def s_ref(self) -> float:
        """Arc length (m) of the reference point along the path at the current step."""
        return min(LEAD_M + self.k * self.dt * V_REF_M_S, self.path.total)

    def errors(self, com: tuple[float, float] | None = None):
        """(e_d, e_x, e_y, e_theta, theta, vartheta, s_ref, ref_xy) at the current state; `com`: com_xy(),
        when the caller has it already."""
        s_ref = self.s_ref()
        rx, ry = self.path.point(s_ref)
        i = self.path.piece(s_ref)
        c, si = self.path.cos[i], self.path.sin[i]
        hx, hy = self.com_xy() if com is None else com
        dx, dy = rx - hx, ry - hy
        ex, ey = c * dx + si * dy, -si * dx + c * dy
        x0, y0 = self.path.start_xy[i]
        ct = -si * (hx - x0) + c * (hy - y0)           # cross-track offset of p (left positive)
        psi_los = self.path.angle[i] - math.atan2(ct, LOOKAHEAD_M)
        theta = self.heading()
        return math.hypot(ex, ey), ex, ey, wrap(psi_los - theta), theta, self.path.angle[i], s_ref, (rx, ry)

    def velocity(self) -> tuple[float, float]:
        """speed_obs's (v_x, v_y), m/s: the centre of mass's mean velocity over the positions kept, in the
        frame of the piece holding the reference point; (0, 0) with one position (right after a reset)."""
        h = self._com_hist
        if len(h) < 2:
            return 0.0, 0.0
        t = (len(h) - 1) * self.dt
        dx, dy = (h[-1][0] - h[0][0]) / t, (h[-1][1] - h[0][1]) / t
        i = self.path.piece(self.s_ref())
        c, si = self.path.cos[i], self.path.sin[i]
        return c * dx + si * dy, -si * dx + c * dy

    def phase(self) -> tuple[float, float]:
        """phase_obs's (sin, cos) of k omega (+ wave_phase_rad): the phase of eq. 5's wave in the command of the
        next step."""
        a = self.k * self.omega + self.wave_phase
        return math.sin(a), math.cos(a)

    def corner(self) -> tuple[float, float]:
        """corner_obs's (d_psi, d_corner): the turn (rad) at the end of the piece holding the reference point (0 on
        the last piece) and the reference point's distance to that end (m, at most CORNER_VIEW_M)."""
        s = self.s_ref()
        i = self.path.piece(s)
        a = self.path.angle
        turn = wrap(a[i + 1] - a[i]) if i + 1 < len(a) else 0.0
        return turn, min(self.path.start_s[i] + self.path.length[i] - s, CORNER_VIEW_M)

    def wave_params(self) -> np.ndarray:
        """[alpha_1..n, beta_1..n, gamma] (rad) of the wave the joints receive: the parameters under eq. 5; the
        CPG's amplitudes, phase differences between neighbours (the first against the clock) and offset."""
        if self.cpg is None:
            return self.params
        c = self.cpg
        return np.concatenate([c.r, np.diff(c.psi, prepend=0.0), [c.x]])

    def _obs(self, err) -> np.ndarray:
        o = np.empty(self.obs_dim, dtype=np.float32)
        m = self.act_dim
        o[:m] = self.wave_params() if self.cpg_obs else self.params
        o[m:m + 6] = err[:6]
        j = m + 6
        if self.speed_obs:
            o[j:j + 2] = self.velocity()
            j += 2
        if self.phase_obs:
            o[j:j + 2] = self.phase()
            j += 2
        if self.corner_obs:
            o[j:j + 2] = self.corner()
        o = np.minimum(np.maximum(o, self._obs_lo, out=o), self._obs_hi, out=o)   # = np.clip, faster
        return trail_obs(o, self.trail_m, m)

    # -- gym API --------------------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        spec = (options or {}).get("trajectory", self.fixed)
        if spec is None:
            spec = sample_path(self.np_random, self.train_paths)
        if self.friction_range is not None:
            lo, hi = np.log(self.friction_range)
            self.set_friction(*np.exp(self.np_random.uniform(lo, hi, size=2)))
        if self.slope_range is not None:
            sx, sy = self.slope_range
            self.set_slope(float(self.np_random.uniform(-sx, sx)), float(self.np_random.uniform(-sy, sy)))
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        if self.start == "path" or self.start_turn_deg:
            self._turn_body(self.start_yaw(spec))
        com = self.com_xy()
        self.path = Polyline(spec, origin=com)
        if self.obstacle_density is not None:
            self.set_posts(planar_snake.place_posts(self.path, planar_snake.body_xy(self._qpos.copy()),
                                                    self.obstacle_density, self.np_random,
                                                    where="SnakeTrackingEnv(obstacle_density)"))
        self.params = self._params0.copy()
        self.k = 0
        if self.cpg is not None:
            self.cpg.reset(self.params)
        self._ctrl[:] = sp.joint_angles(self.params, 0, self.omega)[::-1]
        self._com_hist.clear()
        if self.speed_obs:
            self._com_hist.append(com)
        err = self.errors(com)
        return self._obs(err), self._info(err)

    def start_yaw(self, spec) -> float:
        """The yaw (rad) the robot is turned by at a reset onto path `spec`: the first piece's angle for
        start="path", else 0; plus, with start_turn_deg, one draw from U(-start_turn_deg, start_turn_deg)."""
        yaw = math.radians(spec[0][0]) if self.start == "path" else 0.0
        if self.start_turn_deg:
            yaw += math.radians(float(self.np_random.uniform(-self.start_turn_deg, self.start_turn_deg)))
        return yaw

    def _turn_body(self, yaw: float) -> None:
        """Turn the robot at rest (facing +x) by yaw (rad) about its centre of mass, in the plane."""
        q = self.data.qpos
        cx, cy = self.com_xy()
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = q[0] - cx, q[1] - cy
        q[0], q[1] = cx + c * x - s * y, cy + s * x + c * y
        turned = np.empty(4)
        mujoco.mju_mulQuat(turned, np.array([math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]), q[3:7].copy())
        q[3:7] = turned
        mujoco.mj_forward(self.model, self.data)

    def step(self, action):
        self.params = sp.update(self.params, action, self._low, self._high, self._delta)
        if self.cpg is None:
            self._ctrl[:] = sp.joint_angles(self.params, self.k, self.omega, self.wave_phase)[::-1]   # ctrl[0]: joint behind the head (i=8)
        else:
            self._ctrl[:] = self.cpg.angles(self.k)[::-1]       # the CPG's output now; it then moves toward params
            self.cpg.step(self.params)
        mujoco.mj_step(self.model, self.data, self.frame_skip)
        self.k += 1
        com = self.com_xy()
        if self.speed_obs:
            self._com_hist.append(com)
        err = self.errors(com)
        ed, ex, ey, eth = err[0], err[1], err[2], err[3]
        kind = failure_kind(ed, ex, ey, self.pass_rule)
        terminated = kind == "lost" or (kind == "passed" and self.end_on_pass)
        if terminated:
            reward = FAIL_REWARD
        else:
            if self.trail_m:                          # the point the controller aims at
                ex -= self.trail_m
                ed = math.hypot(ex, ey)
            reward = (tracking_reward(ed, eth) + lag_reward(ex, self.lag_weight, self.lead_weight)
                      + cross_reward(ey, self.cross_weight))
        truncated = (not terminated) and err[6] >= self.path.total
        return self._obs(err), reward, terminated, truncated, self._info(err)

    def _info(self, err) -> dict:
        return {"e_x_m": err[1], "e_y_m": err[2], "e_theta_rad": err[3]}

    def set_friction(self, along: float, across: float) -> None:
        """Ground friction of every segment-floor pair = the MJCF's times `along` (the sliding coefficient
        along the segment, 0.1) and `across` (across it, 1.0); factors in FRICTION_FACTOR_RANGE."""
        along, across = check_friction_factor("along", along), check_friction_factor("across", across)
        g = self.n_joints + 1              # the ground pairs come first (posts' pairs after them)
        self.model.pair_friction[:g, 0] = self._friction0[:g, 0] * along
        self.model.pair_friction[:g, 1] = self._friction0[:g, 1] * across
        self.friction_scale = (along, across)

    def set_slope(self, rise_x_deg: float, rise_y_deg: float) -> None:
        """Incline the ground (beyond the paper): it rises by rise_x_deg toward world +x and, across that,
        by rise_y_deg toward +y (deg, each within +-SLOPE_LIMIT_DEG; (0, 0) is flat). Done by turning gravity
        in the world frame, which then is the ground's frame: for a robot on one infinite plane the same
        dynamics as tilting the plane, and the capsule-plane contact frames, which carry the anisotropic
        friction, stay those of the flat ground. Gravity in that frame:
        -g (sin a, cos a sin b, cos a cos b), a = rise_x_deg, b = rise_y_deg."""
        vals = []
        for name, v in (("rise_x_deg", rise_x_deg), ("rise_y_deg", rise_y_deg)):
            f = _to_float(v)
            if not (math.isfinite(f) and abs(f) <= SLOPE_LIMIT_DEG):
                raise UsageError(f"ground slope {name}={v!r}: expected a finite angle within "
                                 f"+-{SLOPE_LIMIT_DEG:g} deg")
            vals.append(f)
        a, b = (math.radians(v) for v in vals)
        g = float(np.linalg.norm(self._gravity0))
        self.model.opt.gravity[:] = (self._gravity0 if vals == [0.0, 0.0] else
                                     (-g * math.sin(a), -g * math.cos(a) * math.sin(b),
                                      -g * math.cos(a) * math.cos(b)))
        self.slope_deg = (vals[0], vals[1])

    def set_posts(self, posts) -> None:
        """Move the posts (obstacle_density) to `posts` ((x, y) m, at most as many as the model has); the
        others stay parked far off."""
        posts = planar_snake.check_posts(posts, "set_posts")
        if self.obstacle_density is None or len(posts) > len(self._post_ids):
            raise UsageError(f"set_posts: {len(posts)} posts for an environment built with "
                             f"{len(self._post_ids) if self.obstacle_density is not None else 'no'} movable ones")
        self.model.geom_pos[self._post_ids] = self._post_park
        for gid, (x, y) in zip(self._post_ids, posts):
            self.model.geom_pos[gid, :2] = (x, y)
        self.posts = posts

    # -- checkpoints (exact resume) ---------------------------------------------------------------
    def get_state(self) -> dict:
        st = np.empty(mujoco.mj_stateSize(self.model, self._spec))
        mujoco.mj_getState(self.model, self.data, st, self._spec)
        return {"mj": st, "params": self.params.copy(), "k": self.k, "pieces": self.path.pieces,
                "origin": self.path.start_xy[0], "rng": self.np_random.bit_generator.state,
                "friction": self.friction_scale, "com_hist": list(self._com_hist),
                **({"posts": [list(p) for p in self.posts]} if self.obstacle_density is not None else {}),
                **({"slope": list(self.slope_deg)} if self.slope_deg != (0.0, 0.0) else {}),
                **({"cpg": self.cpg.get_state()} if self.cpg is not None else {})}

    def set_state(self, state: dict) -> None:
        mujoco.mj_setState(self.model, self.data, np.asarray(state["mj"]), self._spec)
        self.params = np.array(state["params"], dtype=np.float64)
        self.k = int(state["k"])
        self.path = Polyline(state["pieces"], origin=state["origin"])
        self.np_random.bit_generator.state = state["rng"]
        self.set_friction(*state.get("friction", (1.0, 1.0)))
        self._com_hist = deque((tuple(p) for p in state.get("com_hist", [])), maxlen=self.speed_window + 1)
        if "posts" in state:
            self.set_posts(state["posts"])
        self.set_slope(*state.get("slope", (0.0, 0.0)))
        if (self.cpg is None) != ("cpg" not in state):
            raise UsageError(f"set_state: a state {'with' if 'cpg' in state else 'without'} a CPG for an "
                             f"environment with drive={self.drive!r}")
        if self.cpg is not None:
            self.cpg.set_state(state["cpg"])

    def render(self):
        from . import render
        if self._renderer is None:
            self._renderer = True
        return render.still(self.model, self.data, camera="top")


def register() -> None:
    if "locolab/SnakeTracking-v0" not in gym.registry:
        gym.register("locolab/SnakeTracking-v0", entry_point="locolab.snake_tracking:SnakeTrackingEnv",
                     max_episode_steps=None)


register()
