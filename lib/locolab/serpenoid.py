"""Eq. 5 of the RL tracking paper: the serpenoid joint-angle generator.

    theta_i[k] = alpha_i * sin(k * omega + sum_{n=1..i} beta_n) + gamma,   i = 1..8

Our reading of the sum: the paper prints sum_{n=0}^{i} beta_i, which taken literally is (i+1) beta_i;
the text says "the gradual increase of the phase components depending on the joint number", i.e. a
cumulative phase, so we sum the per-joint phase shifts beta_1..beta_i (there is no beta_0).
k is the control-step index (64 ms per step) and omega the wave's angular frequency per step, rad.
Joint numbering: i = 1 is the joint nearest the tail, i = 8 the one behind the head, so that positive
beta (phase growing with i) makes the wave run from the head to the tail and the snake move head first.
"""
from __future__ import annotations

import numpy as np

N_JOINTS = 8
OMEGA_RAD_PER_STEP = 0.1          # 4.0 s period at 64 ms steps (the paper gives no value)
CONTROL_DT_S = 0.064

# Parameter bounds (rad); the policy's increments are clipped into these.
ALPHA_RANGE_RAD = (0.0, 1.0)
BETA_RANGE_RAD = (-1.2, 1.2)
GAMMA_RANGE_RAD = (-0.3, 0.3)
# Per-step increments for an action of +-1 (rad).
D_ALPHA_MAX_RAD = 0.05
D_BETA_MAX_RAD = 0.05
D_GAMMA_MAX_RAD = 0.02
# Reset values: a forward-travelling wave of about 0.1 m/s.
ALPHA0_RAD = 0.4
BETA0_RAD = 0.9
GAMMA0_RAD = 0.0

LOW = np.array([ALPHA_RANGE_RAD[0]] * N_JOINTS + [BETA_RANGE_RAD[0]] * N_JOINTS + [GAMMA_RANGE_RAD[0]])
HIGH = np.array([ALPHA_RANGE_RAD[1]] * N_JOINTS + [BETA_RANGE_RAD[1]] * N_JOINTS + [GAMMA_RANGE_RAD[1]])
DELTA_MAX = np.array([D_ALPHA_MAX_RAD] * N_JOINTS + [D_BETA_MAX_RAD] * N_JOINTS + [D_GAMMA_MAX_RAD])
PARAMS0 = np.array([ALPHA0_RAD] * N_JOINTS + [BETA0_RAD] * N_JOINTS + [GAMMA0_RAD])


def vectors(n_joints: int = N_JOINTS) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(LOW, HIGH, DELTA_MAX, PARAMS0) for a snake of `n_joints` joints (2n + 1 values each; the same
    per-joint bounds, increments and reset values as the paper's 8)."""
    n = int(n_joints)
    if n == N_JOINTS:
        return LOW, HIGH, DELTA_MAX, PARAMS0
    per = lambda a, b, g: np.array([a] * n + [b] * n + [g])        # noqa: E731
    return (per(ALPHA_RANGE_RAD[0], BETA_RANGE_RAD[0], GAMMA_RANGE_RAD[0]),
            per(ALPHA_RANGE_RAD[1], BETA_RANGE_RAD[1], GAMMA_RANGE_RAD[1]),
            per(D_ALPHA_MAX_RAD, D_BETA_MAX_RAD, D_GAMMA_MAX_RAD), per(ALPHA0_RAD, BETA0_RAD, GAMMA0_RAD))


def joint_angles(params: np.ndarray, k: int, omega: float = OMEGA_RAD_PER_STEP, phase0: float = 0.0) -> np.ndarray:
    """Eq. 5 for all n joints. params = [alpha_1..n, beta_1..n, gamma] (rad; n = 8 in the paper);
    k: step index; phase0 (rad, beyond the paper): the wave's phase at k = 0 (eq. 5's is 0)."""
    n = (len(params) - 1) // 2
    alpha = params[:n]
    phase = np.cumsum(params[n:2 * n])
    return alpha * np.sin(k * omega + phase0 + phase) + params[2 * n]


def update(params: np.ndarray, action: np.ndarray, low: np.ndarray = LOW, high: np.ndarray = HIGH,
           delta: np.ndarray = DELTA_MAX) -> np.ndarray:
    """params + action * delta, clipped to [low, high] (action in [-1, 1]^(2n + 1), clipped too); the
    defaults are the paper's 8 joints', other numbers of joints pass their vectors()."""
    a = np.minimum(np.maximum(action, -1.0), 1.0)           # np.clip's values, without its overhead
    return np.minimum(np.maximum(params + a * delta, low), high)
