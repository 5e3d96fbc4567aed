"""The scripted operator: a simulated person who shapes the master snake toward the shapes an approach
intends, watching the slave as they go.

Intent. The snake starts parallel to the obstacle (Fig. 2). For each approach the person moves the
master through a sequence of shapes that carries body sections up and sideways over the obstacle
(see the approach notes above `DEFAULT`), watching the slave, and stops once they see the slave over
the obstacle (after a human reaction time), then holds the shape. The numbers of each approach were
tuned with `python -m locolab.operator_tuning` (results in TUNED).

Hands. The person has two hands. Each (with its forearm) holds a span of HAND_SPAN joints of the master
(about half of it) and twists them
toward the intended angles with a saturated spring-damper law (a torque pair on the two links of each
joint, applied as external wrenches, never as joint torques), with physiological tremor (8-12 Hz) and
slowly drifting misjudgement of the angles. Every 0.25-0.55 s (random) each hand moves to the span of
its half of the body where the shape is most wrong. Timing varies: the person's tempo drifts (a slow
random time warp of +-8 %) and reaction times are 0.2-0.4 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import snake_robot as sr
from . import snake_worlds as sw

N = sr.N_MODULES
P_IDX = np.arange(N // 2)          # pitch joint index 0..7 (joint 2p)
HAND_SPAN = 8
HAND_TORQUE_NM = 1.2
HAND_KP_NM_RAD = 8.0
HAND_KD_NMS_RAD = 0.25
TREMOR_NM = 0.03
TREMOR_HZ = (8.0, 12.0)
MISJUDGE_RAD = 0.03
TEMPO_DRIFT = 0.08
REACTION_S = (0.2, 0.4)

APPROACH_NAMES = ("flop", "roll", "head_to_tail", "tail_to_head", "pinch")


def _ramp(tau, T):
    x = min(max(tau / max(T, 1e-6), 0.0), 1.0)
    return x * x * (3 - 2 * x)


@dataclass
class Obs:
    """What the operator sees of the slave."""
    head_x: float
    tail_x: float
    head_z: float
    min_z: float


def observe(model, data, ids) -> Obs:
    lo, hi = sw.snake_extent_x(model, data, ids)
    z = data.xpos[ids.bodies, 2]
    return Obs(hi, lo, float(data.xpos[ids.bodies[0], 2]), float(z.min()))


def is_over(obstacle: str, obs: "Obs", ledge_height_m: float = sw.LEDGE_HEIGHT_M,
            far_face_x_m: float | None = None) -> bool:
    """What the operator waits for: beam - the tail is past the far face (far_face_x_m, m: the beam's
    by default; a gap's far edge); ledge - every module is up."""
    if obstacle == "beam":
        far = sw.beam_far_face_x() if far_face_x_m is None else far_face_x_m
        return obs.tail_x > far + 0.04
    return obs.min_z > ledge_height_m + 0.01       # every module up (some may overhang the edge)


# Each approach moves body sections over the obstacle with a travelling wave of lifted (pitch) and
# sideways (yaw) bends; the approaches differ in where along the body the motion starts and how it
# travels (the phase profile over the 8 pitch/yaw pairs, p = 0 at the head):
#   head_to_tail: phase -k p (the kink starts at the head and travels to the tail)
#   tail_to_head: phase +k p (starts at the tail, travels to the head)
#   pinch:        phase -k |p - 3.5| (the middle lifts first, then the sides); or, with onset_s > 0,
#                 the motion sets in at the middle and spreads to the ends, pair p joining
#                 onset_s * |p - 3.5| s after the middle (the ends 6 s later with onset_s = 1.75): the
#                 middle is lifted (onto the ledge) first, the sides after it. Once all of the body
#                 moves, the wave is that of `profile` (pinch's own, or a head-to-tail or tail-to-head
#                 one): the search chooses.
#   roll:         phase +k p with small k (k <= 0.6, below the progressions' 0.8; nearly every joint in
#                 step: the arched body mostly rolls about its own axis; with k = 0 exactly, a pure
#                 roll, it jams against the obstacle's face). With place = 1 a section (`section`: the
#                 front or the tail) is raised and put toward the obstacle first, then the roll.
#   flop:         the front is raised high and swung toward the obstacle, flopped down onto or over
#                 it, then a head-to-tail wave brings the rest.
# With place = 1 (tried on the ledge) head-to-tail, tail-to-head and pinch also begin by raising the
# section where they start (front, tail, middle) and putting it onto the obstacle, then their wave.
# Tried and not kept (the stricter search for beam roll, ledge roll and ledge pinch,
# locolab.operator_tuning.ROBUST_PAIRS): a tall arch of the middle (a 4-module trapezoid up to 19 cm)
# topples sideways within seconds on its round 2-module feet, leaning it toward the face made it fall
# flat; a pinch whose yaw lead changes sign at the middle (both halves sidewinding the same way) thrashed.
# Numbers: f_hz, amp_pitch, amp_yaw (rad), k (rad per pair), phi (yaw lead, rad); tuned per obstacle by
# locolab.operator_tuning (its results are pasted into TUNED below, with the tuning score).
DEFAULT = {"f_hz": 0.15, "amp_pitch": 0.5, "amp_yaw": 1.0, "k": 0.9, "phi": 1.5708,
           "lift": 1.0, "swing": 0.8, "lift_s": 4.0, "flop_s": 0.8, "place_s": 3.0, "settle_s": 1.0, "ramp_s": 4.0,
           "move_max_s": 120.0, "extra_s": 4.0, "place": 0}
try:
    from .operator_tuned import TUNED
except ImportError:      # before the first tuning run
    TUNED: dict[tuple[str, str], dict] = {}


def approach_params(obstacle: str, approach: str) -> dict:
    p = dict(DEFAULT)
    if obstacle == "ledge":
        p["extra_s"] = 0.0      # on the ledge, going on swings the tail back over the edge: stop at once
    p.update({k: v for k, v in TUNED.get((obstacle, approach), {}).items() if not k.startswith("score")})
    return p


def phase_profile(approach: str, k: float) -> np.ndarray:
    if approach in ("head_to_tail", "flop"):
        return -k * P_IDX
    if approach == "tail_to_head":
        return k * P_IDX
    if approach == "pinch":
        return -k * np.abs(P_IDX - 3.5)
    if approach == "roll":
        return k * P_IDX        # k small (<= 0.5): nearly in step, the body mostly rolls
    raise ValueError(approach)


def gait(tau: float, p: dict, approach: str) -> np.ndarray:
    prof = phase_profile(p.get("profile", approach), p["k"])
    w = 2 * np.pi * p["f_hz"] * tau
    th = np.zeros(N)
    if p.get("onset_s"):
        # the motion sets in at the middle first and spreads to the ends, onset_s later per pitch/yaw pair
        env = np.array([_ramp(tau - p["onset_s"] * abs(i - 3.5), p["ramp_s"]) for i in P_IDX])
        th[0::2] = env * p["amp_pitch"] * np.sin(w + prof)
        th[1::2] = env * p["amp_yaw"] * np.sin(w + prof + p["phi"])
        return th
    th[0::2] = p["amp_pitch"] * np.sin(w + prof)
    th[1::2] = p["amp_yaw"] * np.sin(w + prof + p["phi"])
    return th * _ramp(tau, p["ramp_s"])


def flop_shape(p: dict, section: str = "front") -> tuple[np.ndarray, np.ndarray]:
    """(raised, put-down) shapes of a body section: the front (pitch joints 2-6 raise it, yaw joints 3-7
    swing it toward the obstacle), the tail (the mirror image: pitch 12-8, yaw 13-9) or the middle (an
    arch on pitch 6-10, a sideways bulge on yaw 7-11)."""
    up = np.zeros(N)
    if section == "middle":
        up[[6, 8, 10]] = p["lift"] * np.array([0.4, -0.8, 0.4])
        up[[7, 9, 11]] = p["swing"] * np.array([-0.3, 0.6, -0.3])
        down = up.copy()
        down[[6, 8, 10]] = 0.0
        return up, down
    pitch, yaw = ([2, 4, 6], [3, 5, 7]) if section == "front" else ([12, 10, 8], [13, 11, 9])
    up[pitch] = p["lift"] * np.array([0.3, 0.5, 0.6])
    up[yaw] = p["swing"] * np.array([0.3, 0.4, 0.5])
    down = up.copy()
    down[pitch] = p["lift"] * np.array([-0.3, -0.4, 0.1])
    return up, down


# with place = 1 the person first puts the section where the approach starts onto the obstacle
PLACE_SECTION = {"flop": "front", "head_to_tail": "front", "tail_to_head": "tail", "pinch": "middle", "roll": "tail"}


class Intent:
    """The operator's intended shape over time for one approach; step(obs, dt) -> angles (rad).

    Phases: settle (straight); move (the approach, until the operator sees the slave over the obstacle,
    plus a reaction time and extra_s to make sure, or move_max_s); freeze (the operator stops: the shape
    is held); hold (until at least min_s); done."""

    def __init__(self, obstacle: str, approach: str, params: dict | None = None, rng=None,
                 ledge_height_m: float = sw.LEDGE_HEIGHT_M, far_face_x_m: float | None = None):
        if approach not in APPROACH_NAMES:
            raise ValueError(f"unknown approach {approach!r} (known: {', '.join(APPROACH_NAMES)})")
        self.obstacle, self.approach = obstacle, approach
        self.ledge_height_m = ledge_height_m      # what the person sees as "up" on a ledge (m)
        self.far_face_x_m = far_face_x_m          # what they see as "over" on the beam (None: its far face)
        self.p = approach_params(obstacle, approach)
        self.p.update(params or {})
        self.rng = rng or np.random.default_rng(0)
        self.t = 0.0
        self.phase = "settle"
        self.t_phase = 0.0
        self.react = None
        self.last = np.zeros(N)
        self.frozen = None

    def done(self) -> bool:
        return self.phase == "done"

    def phase_name(self) -> str:
        return self.phase

    def _move(self, tau: float) -> np.ndarray:
        p = self.p
        if self.approach != "flop" and not (p["place"] and self.approach in PLACE_SECTION):
            return gait(tau, p, self.approach)
        up, down = flop_shape(p, p.get("section", PLACE_SECTION[self.approach]))
        # flop drops the raised front in flop_s; the other approaches put their section down slowly
        drop_s = p["flop_s"] if self.approach == "flop" else p["place_s"]
        t1, t2 = p["lift_s"], p["lift_s"] + drop_s
        if tau < t1:
            return up * _ramp(tau, t1)
        if tau < t2 + 1.0:
            return up + (down - up) * _ramp(tau - t1, drop_s)
        tw = tau - t2 - 1.0
        return down * (1 - _ramp(tw, p["ramp_s"])) + gait(tw, p, self.approach)

    def step(self, obs: Obs | None, dt: float, min_s: float = 60.0) -> np.ndarray:
        """Advance by dt (s) of operator time; returns the intended angles."""
        self.t += dt
        self.t_phase += dt
        p = self.p
        if self.phase == "settle":
            th = np.zeros(N)
            if self.t_phase >= p["settle_s"]:
                self.phase, self.t_phase = "move", 0.0
        elif self.phase == "move":
            th = self._move(self.t_phase)
            if self.react is None and obs is not None and (is_over(self.obstacle, obs, self.ledge_height_m, self.far_face_x_m) or self.t_phase > p["move_max_s"]):
                self.react = float(self.rng.uniform(*REACTION_S))
            if self.react is not None:
                # after seeing it over (and reacting), the person goes on a little to make sure
                self.react -= dt
                if self.react <= -p["extra_s"]:
                    self.phase, self.t_phase, self.frozen = "freeze", 0.0, th.copy()
        elif self.phase == "freeze":
            th = self.frozen
            if self.t_phase >= 3.0:
                self.phase, self.t_phase = "hold", 0.0
        elif self.phase == "hold":
            th = self.frozen
            if self.t >= min_s:
                self.phase = "done"
        else:
            th = self.last
        self.last = np.clip(th, -sr.JOINT_RANGE_RAD * 0.95, sr.JOINT_RANGE_RAD * 0.95)
        return self.last


class Hands:
    """Two hands shaping the master toward the intent with wrench pairs (see module docstring)."""

    def __init__(self, model, ids, rng):
        self.model, self.ids, self.rng = model, ids, rng
        self.spans = [0, N - HAND_SPAN]
        self.next_move = [0.0, 0.0]
        self.misjudge = np.zeros(N)
        self.tremor_f = rng.uniform(*TREMOR_HZ, size=2)
        self.tremor_ph = rng.uniform(0, 2 * np.pi, size=(2, N))

    def apply(self, data, intent: np.ndarray, t: float, dt: float):
        q = data.qpos[self.ids.qadr]
        qd = data.qvel[self.ids.vadr]
        # drifting misjudgement of the angles (Ornstein-Uhlenbeck, 2 s time constant)
        self.misjudge += -self.misjudge * dt / 2.0 + MISJUDGE_RAD * math.sqrt(dt) * self.rng.standard_normal(N)
        err = intent + self.misjudge - q
        data.xfrc_applied[:] = 0
        halves = [(0, N // 2 + 2), (N // 2 - 2, N)]
        for h in range(2):
            if t >= self.next_move[h]:
                lo, hi = halves[h]
                best, best_e = self.spans[h], -1.0
                for s in range(lo, hi - HAND_SPAN + 1):
                    e = float(np.abs(err[s:s + HAND_SPAN]).sum())
                    if e > best_e + 1e-9:
                        best, best_e = s, e
                self.spans[h] = best
                self.next_move[h] = t + float(self.rng.uniform(0.25, 0.55))
        active = np.zeros(N, bool)
        for h in range(2):
            active[self.spans[h]:self.spans[h] + HAND_SPAN] = True
        tau = np.clip(HAND_KP_NM_RAD * err - HAND_KD_NMS_RAD * qd, -HAND_TORQUE_NM, HAND_TORQUE_NM)
        tremor = TREMOR_NM * np.sin(2 * np.pi * self.tremor_f[0] * t + self.tremor_ph[0]) \
            + 0.5 * TREMOR_NM * np.sin(2 * np.pi * self.tremor_f[1] * t + self.tremor_ph[1])
        tau = np.where(active, tau + tremor, 0.0)
        for k in range(N):
            if tau[k] == 0.0:
                continue
            parent, child = self.ids.bodies[k], self.ids.bodies[k + 1]
            axis_local = np.array([0.0, 1.0, 0.0]) if k % 2 == 0 else np.array([0.0, 0.0, 1.0])
            axis = data.xmat[child].reshape(3, 3) @ axis_local
            data.xfrc_applied[child, 3:6] += tau[k] * axis
            data.xfrc_applied[parent, 3:6] -= tau[k] * axis
        return tau


class Tempo:
    """The operator's drifting tempo: operator time advances at 1 +- TEMPO_DRIFT of real time."""

    def __init__(self, rng):
        self.rng, self.rate = rng, 1.0

    def dt(self, dt_real: float) -> float:
        self.rate += (1.0 - self.rate) * dt_real / 5.0 + TEMPO_DRIFT * 0.3 * math.sqrt(dt_real) * self.rng.standard_normal()
        self.rate = min(max(self.rate, 1 - TEMPO_DRIFT), 1 + TEMPO_DRIFT)
        return dt_real * self.rate
