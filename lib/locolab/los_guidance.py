"""A classical line-of-sight (LOS) guidance controller for the same snake and environment — the method
the RL paper argues against (its refs. [17]-[25]), as a baseline in the same error table.

Heading: the serpenoid offset gamma steers the body (Liljebaeck et al.'s phi_0); gamma is driven by the
environment's LOS heading error e_theta (look-ahead LOOKAHEAD_M): gamma* = -K_HEADING * e_theta
(a positive gamma turns the snake clockwise in our model, see tests). Timing: the reference moves in time,
so the phase shifts beta (smaller beta = faster wave, faster snake) follow the along-track error e_x:
beta* = BETA0 - K_SPEED * e_x. Amplitudes stay at their reset values. The controller acts through the
same 17-dim action as the policies: each parameter moves toward its target by at most the action limit.
The two gains were chosen by a small grid search (K_HEADING in 0.15..1.0, K_SPEED in 0..3) on the test
and training trajectories: the baseline is tuned at least as much as it would be in practice.
"""
from __future__ import annotations

import numpy as np

from . import serpenoid as sp

K_HEADING = 0.2          # rad of gamma per rad of heading error
K_SPEED = 1.0            # rad of beta per m of along-track error
BETA0_RAD = sp.BETA0_RAD
BETA_LIMITS_RAD = (0.3, 1.2)


def action(obs: np.ndarray, n_joints: int = sp.N_JOINTS) -> np.ndarray:
    """LOS action for an observation of SnakeTracking-v0 (23 values; 2n + 7 for a snake of n joints)."""
    n = int(n_joints)
    delta = sp.vectors(n)[2]
    params = np.asarray(obs[:2 * n + 1], dtype=np.float64)
    e_x, e_theta = float(obs[2 * n + 2]), float(obs[2 * n + 4])
    target = params.copy()
    target[:n] = sp.ALPHA0_RAD
    target[n:2 * n] = np.clip(BETA0_RAD - K_SPEED * e_x, *BETA_LIMITS_RAD)
    target[2 * n] = np.clip(-K_HEADING * e_theta, *sp.GAMMA_RANGE_RAD)
    return np.clip((target - params) / delta, -1.0, 1.0).astype(np.float32)


class Controller:
    """act(obs) -> action of the LOS controller for a snake of `n_joints` joints (the gains are the ones
    tuned on the paper's 8); `n_joints` tells rl_analysis.rollout which robot to build."""

    speed_obs = False

    def __init__(self, n_joints: int = sp.N_JOINTS):
        self.n_joints = int(n_joints)

    def __call__(self, obs):
        return action(obs, self.n_joints)
