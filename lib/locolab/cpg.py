"""A central pattern generator (CPG) whose fixed point is eq. 5 of the RL tracking paper (beyond the paper).

The paper's closing section names "integrating CPG-based controllers" as its next step. This is the usual
snake-robot CPG (Ijspeert et al. 2007, Science 315: amplitude-controlled phase oscillators): one oscillator
per joint, each coupled to the one on its tail side, the first to a clock; critically damped second-order
dynamics for the amplitudes and the common offset. The policy's parameters [alpha_1..n, beta_1..n, gamma]
are no longer the wave itself but the CPG's targets: the amplitudes R_i = alpha_i, the phase biases between
neighbours beta_i, the offset X = gamma.

With psi_i the phase of oscillator i relative to the clock (psi_0 = 0; the clock runs at omega per control
step, serpenoid.OMEGA_RAD_PER_STEP):
    d psi_i / dt = W (sin(psi_{i-1} + beta_i - psi_i))                      (1/s)
    d2 r_i / dt2 = A (A / 4 (alpha_i - r_i) - d r_i / dt)                    (1/s^2)
    d2 x / dt2   = A (A / 4 (gamma - x) - d x / dt)
    theta_i      = r_i sin(k omega + psi_i) + x
At the fixed point psi_i = beta_1 + ... + beta_i, r_i = alpha_i, x = gamma: eq. 5 exactly, so with
constant parameters the CPG drives the robot exactly as eq. 5 does (a test checks qpos for qpos). When the
parameters change, phases stay continuous (eq. 5 jumps by the change of the cumulative sum) and amplitudes
and offset follow with time constants 1 / W (phase links, chained) and 2 / A.
Integration: explicit Euler, SUBSTEPS per control step (16 ms); stable for W h, A h / 2 < 1.
"""
from __future__ import annotations

import numpy as np

from . import serpenoid as sp

W_PHASE_1_S = 15.0           # phase coupling gain (1/s): a link settles in about 1 / W = 67 ms (one step)
A_AMP_1_S = 20.0             # amplitude / offset gain (1/s): critically damped, poles at -A / 2 (100 ms)
SUBSTEPS = 4                 # Euler substeps per 64 ms control step


class SerpenoidCPG:
    """The CPG of the module docstring for n joints (paper numbering, 1 = tail); `dt_s`: the control step
    (s), over which step() integrates; state in psi (rad), r, dr (rad, rad/s), x, dx (rad, rad/s)."""

    def __init__(self, n_joints: int = sp.N_JOINTS, dt_s: float = sp.CONTROL_DT_S,
                 omega: float = sp.OMEGA_RAD_PER_STEP, w_phase: float = W_PHASE_1_S, a_amp: float = A_AMP_1_S,
                 substeps: int = SUBSTEPS):
        self.n = int(n_joints)
        self.omega = float(omega)
        self.w, self.a = float(w_phase), float(a_amp)
        self.substeps = int(substeps)
        self.h = float(dt_s) / self.substeps
        if not (self.w * self.h < 1.0 and self.a * self.h / 2.0 < 1.0):
            raise ValueError(f"SerpenoidCPG: Euler step {self.h} s unstable for W={self.w}, A={self.a}")
        self.reset(sp.vectors(self.n)[3])

    def reset(self, params: np.ndarray) -> None:
        """Put the CPG at the fixed point of `params` ([alpha, beta, gamma], rad), clock phase 0."""
        n = self.n
        p = np.asarray(params, dtype=np.float64)
        self.psi = np.cumsum(p[n:2 * n])
        self.r, self.dr = p[:n].copy(), np.zeros(n)
        self.x, self.dx = float(p[2 * n]), 0.0

    def angles(self, k: int) -> np.ndarray:
        """Joint angles theta_1..n (rad) at control step k."""
        return self.r * np.sin(k * self.omega + self.psi) + self.x

    def step(self, params: np.ndarray) -> None:
        """Integrate one control step toward the targets `params` ([alpha, beta, gamma], rad)."""
        n, h, w, a = self.n, self.h, self.w, self.a
        alpha, beta, gamma = params[:n], params[n:2 * n], float(params[2 * n])
        psi, r, dr, x, dx = self.psi, self.r, self.dr, self.x, self.dx
        prev = np.empty(n)
        for _ in range(self.substeps):
            prev[0] = 0.0
            prev[1:] = psi[:-1]
            psi = psi + h * w * np.sin(prev + beta - psi)
            ddr = a * (0.25 * a * (alpha - r) - dr)
            r, dr = r + h * dr, dr + h * ddr
            ddx = a * (0.25 * a * (gamma - x) - dx)
            x, dx = x + h * dx, dx + h * ddx
        self.psi, self.r, self.dr, self.x, self.dx = psi, r, dr, x, dx

    def get_state(self) -> dict:
        return {"psi": self.psi.tolist(), "r": self.r.tolist(), "dr": self.dr.tolist(), "x": self.x, "dx": self.dx}

    def set_state(self, state: dict) -> None:
        self.psi, self.r, self.dr = (np.array(state[k], dtype=np.float64) for k in ("psi", "r", "dr"))
        self.x, self.dx = float(state["x"]), float(state["dx"])
