"""Running observation normalisation inside the policy, as in the original PPO code (OpenAI baselines
ppo1: observations standardised by their running mean and SD, clipped to +-5) -- the RL tracking paper
says its PPO hyperparameters are those of the original PPO study.

The statistics are buffers of the policy's features extractor, so they travel with the model file and the
checkpoints. They change once per rollout, before the rollout is collected, from the observations of the
rollout before it (rl_training's callback calls `update`): a rollout is collected and trained on with the
same statistics, so PPO's stored log-probabilities stay those of the policy it trains.
"""
from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

CLIP = 5.0
EPS = 1e-8


class RunningObsNorm(BaseFeaturesExtractor):
    """features = clip((obs - mean) / sqrt(var + 1e-8), -5, 5); mean, var over every observation seen."""

    def __init__(self, observation_space):
        n = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=n)
        self.register_buffer("mean", torch.zeros(n, dtype=torch.float64))
        self.register_buffer("var", torch.ones(n, dtype=torch.float64))
        self.register_buffer("count", torch.tensor(1e-4, dtype=torch.float64))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        z = (obs.flatten(1).double() - self.mean) / torch.sqrt(self.var + EPS)
        return torch.clamp(z, -CLIP, CLIP).to(obs.dtype)

    @torch.no_grad()
    def update(self, x: np.ndarray) -> None:
        """Fold a batch of observations (rows) into the running mean and variance (Chan et al.'s parallel
        update, as SB3's RunningMeanStd)."""
        x = torch.as_tensor(np.asarray(x, dtype=np.float64).reshape(-1, self.features_dim))
        if not torch.isfinite(x).all():
            raise ValueError("RunningObsNorm.update: non-finite observation")
        b_mean, b_var, b_n = x.mean(0), x.var(0, unbiased=False), x.shape[0]
        delta = b_mean - self.mean
        tot = self.count + b_n
        m2 = self.var * self.count + b_var * b_n + delta ** 2 * self.count * b_n / tot
        self.mean.add_(delta * b_n / tot)
        self.var.copy_(m2 / tot)
        self.count.fill_(tot)
