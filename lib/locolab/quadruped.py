"""The Oncilla-like compliant quadruped (models/mjcf/oncilla.xml) and its open-loop teacher gaits.

12 actuators, ordered per leg (LF, RF, LH, RH) as [abduction, hip flexion, knee cable]; 8 encoders
(hip flexion and knee of each leg) are the only signals a controller sees.

Time stepping: the controller runs at irregular instants (8.2 ms +- up to 15 %); between two of them
the physics takes n = ceil(period / MAX_DT) equal steps, so every controller instant is hit exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import paths

MJCF_PATH = paths.MJCF / "oncilla.xml"
LEGS = ("LF", "RF", "LH", "RH")
ACTUATORS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("abd", "hip", "knee"))
ENCODERS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("hip", "knee"))
SIDE = np.array([1.0, -1.0, 1.0, -1.0])      # +1 left, -1 right (abduction splays feet outward)
# s, largest physics step. Convergence check (teacher trot, mean speed over 10-15 s, seed-0 jitter):
# 0.225 m/s at 2.5 ms, 0.230 at 1 ms, 0.226 at 0.5 ms, 0.219 at 0.25 ms; walk 0.365 / 0.362 / 0.331 / 0.331.
# The differences between steps are of the size of the run-to-run spread (the contacts make the gait
# sensitive); 1 ms is used for every logged run.
MAX_DT = 0.001
# Unpowered, a high-ratio servo gearbox resists being back-driven from its output far more than it resists
# being driven by its motor: modelled as a Coulomb friction on the hip and abduction joints (enough to hold
# the standing robot) that acts only
# while the power is off (our modelling choice, not a published figure).
BACKDRIVE_FRICTION_NM = 1.5
HIP_ACT = np.array([3 * i + 1 for i in range(4)])
KNEE_ACT = np.array([3 * i + 2 for i in range(4)])
ABD_ACT = np.array([3 * i for i in range(4)])


def load_model():
    import mujoco
    return mujoco.MjModel.from_xml_path(str(MJCF_PATH))


def set_knee_spring(model, rest_rad: float, stiffness_nm_rad: float) -> None:
    """Give every knee spring this rest angle (rad, inside the knee's range) and stiffness (N m/rad, > 0)."""
    lo, hi = model.joint(f"{LEGS[0]}_knee").range
    if not (np.isfinite(rest_rad) and lo <= rest_rad <= hi and np.isfinite(stiffness_nm_rad) and stiffness_nm_rad > 0):
        raise ValueError(f"knee spring: need a rest angle in [{lo:g}, {hi:g}] rad and a stiffness > 0, "
                         f"got {rest_rad!r}, {stiffness_nm_rad!r}")
    for leg in LEGS:
        j = model.joint(f"{leg}_knee")
        model.qpos_spring[j.qposadr[0]] = rest_rad
        model.jnt_stiffness[j.id] = stiffness_nm_rad


def set_hip_kp(model, kp_nm_rad: float) -> None:
    """Give every hip flexion position servo this stiffness (N m/rad, > 0); its damping and force limit stay."""
    if not (np.isfinite(kp_nm_rad) and kp_nm_rad > 0):
        raise ValueError(f"hip servo: need a stiffness kp > 0 N m/rad, got {kp_nm_rad!r}")
    model.actuator_gainprm[HIP_ACT, 0] = kp_nm_rad
    model.actuator_biasprm[HIP_ACT, 1] = -kp_nm_rad


class Quadruped:
    """A MuJoCo model + data with the initial pose, power on/off, and exact-instant stepping.

    servo_speed_rad_s (off by default): a powered servo's set point moves toward the command at no more
    than this speed, and starts from where the limp joint is when the power comes back, instead of jumping
    to the command in one step. The sensitivity sweep's servo-6 variant (exp_elm.SENSITIVITY) uses
    6 rad/s; the teacher gaits need at most 3.2 rad/s at the hips and 5.2 at the knees.
    knee_spring (rest angle rad, stiffness N m/rad): other knee springs than the MJCF's (`set_knee_spring`;
    the sweep's knee-pretension variant). hip_kp_nm_rad: another hip flexion servo stiffness than the
    MJCF's 40 N m/rad (`set_hip_kp`; experiment elm-body)."""

    def __init__(self, knee0_rad: float = -0.3, servo_speed_rad_s: float | None = None,
                 knee_spring: tuple | None = None, hip_kp_nm_rad: float | None = None):
        import mujoco
        self._mj = mujoco
        self.model = load_model()
        m = self.model
        if knee_spring is not None:
            set_knee_spring(m, *knee_spring)
        if hip_kp_nm_rad is not None:
            set_hip_kp(m, hip_kp_nm_rad)
        self.data = mujoco.MjData(self.model)
        self._gain = m.actuator_gainprm[:, 0].copy()
        self._bias = m.actuator_biasprm[:, :3].copy()
        self.ctrl_lo = m.actuator_ctrlrange[:, 0].copy()
        self.ctrl_hi = m.actuator_ctrlrange[:, 1].copy()
        self.knee_qpos = np.array([m.joint(f"{leg}_knee").qposadr[0] for leg in LEGS])
        self.ankle_qpos = np.array([m.joint(f"{leg}_ankle").qposadr[0] for leg in LEGS])
        self.enc_qpos = np.array([m.joint(n).qposadr[0] for n in ENCODERS])
        self._servo_dofs = np.array([m.joint(f"{leg}_{j}").dofadr[0] for leg in LEGS for j in ("abd", "hip")])
        self._friction = m.dof_frictionloss.copy()
        self._act_qpos = m.jnt_qposadr[m.actuator_trnid[:, 0]]
        self._command = np.zeros(m.nu)
        self._setpoint = None          # None: start from the joints' angles at the next advance
        if servo_speed_rad_s is not None and not servo_speed_rad_s > 0:
            raise ValueError(f"servo_speed_rad_s must be > 0 or None (no limit), got {servo_speed_rad_s!r}")
        self.servo_speed = servo_speed_rad_s
        self.data.qpos[self.knee_qpos] = knee0_rad
        self.data.qpos[self.ankle_qpos] = -knee0_rad
        mujoco.mj_forward(m, self.data)
        self.powered = True

    @property
    def time(self) -> float:
        return float(self.data.time)

    def encoders(self) -> np.ndarray:
        """The 8 encoder angles, rad (hip flexion, knee per leg)."""
        return self.data.qpos[self.enc_qpos].copy()

    def set_power(self, on: bool) -> None:
        """Power off: every servo goes limp (zero gain, zero damping term), the hip and abduction gearboxes
        resist back-driving (BACKDRIVE_FRICTION_NM); the knee springs stay."""
        m = self.model
        if on:
            m.actuator_gainprm[:, 0] = self._gain
            m.actuator_biasprm[:, :3] = self._bias
            m.dof_frictionloss[:] = self._friction
        else:
            m.actuator_gainprm[:, 0] = 0.0
            m.actuator_biasprm[:, :3] = 0.0
            m.dof_frictionloss[self._servo_dofs] = BACKDRIVE_FRICTION_NM
            self._setpoint = None
        self.powered = on

    def command(self, targets: np.ndarray) -> np.ndarray:
        """Set the 12 servo targets (rad), clipped to the actuator ranges; returns what was sent."""
        u = np.clip(targets, self.ctrl_lo, self.ctrl_hi)
        self._command = u
        self.data.ctrl[:] = u
        return u

    def _slew(self, period_s: float) -> None:
        """The servos' set points (data.ctrl) move toward the commands by at most servo_speed period_s;
        a set point within reach is the command itself, bit for bit."""
        start = self.data.qpos[self._act_qpos] if self._setpoint is None else self._setpoint
        reach = self.servo_speed * period_s
        d = self._command - start
        sp = np.where(np.abs(d) <= reach, self._command, start + np.clip(d, -reach, reach))
        self.data.ctrl[:] = sp
        self._setpoint = sp

    def advance(self, period_s: float) -> None:
        """Advance the physics by exactly period_s in equal steps of at most MAX_DT (with a servo speed
        limit, the set points first slew toward the last command)."""
        if self.powered and self.servo_speed is not None:
            self._slew(period_s)
        n = max(1, math.ceil(period_s / MAX_DT - 1e-9))
        self.model.opt.timestep = period_s / n
        self._mj.mj_step(self.model, self.data, nstep=n)

    def trunk_state(self) -> tuple[float, float, float, float]:
        """Trunk x, y, z (m) and the z component of its up axis (1 upright, < 0 upside down)."""
        q = self.data.qpos
        return float(q[0]), float(q[1]), float(q[2]), float(self.data.xmat[1][8])


@dataclass(frozen=True)
class Gait:
    """Open-loop teacher: per leg, hip = hip_amp sin(phi), knee = knee_stance - knee_lift ((1+cos phi)/2)^2,
    phi = 2 pi f t + offset; the knee is flexed (cable pulled) while the leg swings forward."""
    name: str
    freq_hz: float
    offsets_rad: tuple
    hip_amp_rad: float = 0.3
    knee_stance_rad: float = -0.3
    knee_lift_rad: float = 0.75
    abd_rad: float = 0.2
    ramp_s: float = 1.0

    def targets(self, t: float) -> np.ndarray:
        ramp = min(1.0, t / self.ramp_s) if self.ramp_s > 0 else 1.0
        phi = 2 * np.pi * self.freq_hz * t + np.asarray(self.offsets_rad)
        out = np.empty(12)
        out[ABD_ACT] = SIDE * self.abd_rad
        out[HIP_ACT] = ramp * self.hip_amp_rad * np.sin(phi)
        out[KNEE_ACT] = self.knee_stance_rad - ramp * self.knee_lift_rad * ((1 + np.cos(phi)) / 2) ** 2
        return out

    @property
    def period_s(self) -> float:
        return 1.0 / self.freq_hz


# Trot: diagonal pairs (LF+RH, RF+LH) in phase. Walk: every leg its own phase (lateral sequence
# LH -> LF -> RH -> RF, a quarter period apart). Both at 1.7 Hz: the paper's trot frequency (Sec. IV), and
# its walk buffer of B = 12 steps = 103 ms = 17.5 % of the period (Sec. V) also gives a 0.59 s period.
GAITS = {
    "trot": Gait("trot", 1.7, (0.0, np.pi, np.pi, 0.0)),
    "walk": Gait("walk", 1.7, (np.pi / 2, 3 * np.pi / 2, 0.0, np.pi)),
}
