"""PPO's two policy calls in plain torch operations: SB3's ActorCriticPolicy.forward (once per rollout step)
and evaluate_actions (once per minibatch) for an MLP actor-critic with a diagonal Gaussian over a Box
observation, as SB3 2.9 and torch.distributions compute them -- the same operations in the same order,
without the per-call nn.Module and torch.distributions bookkeeping (about 50 of 120 us per rollout-step
call on this machine). The results are bit-identical, gradients included (tests/test_lean_policy.py, and the
committed-run slice tests of test_rl_training.py, which train through these calls).
"""
from __future__ import annotations

import math
import types

import torch
import torch.nn.functional as F
from torch import nn

_LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))     # torch.distributions.Normal.log_prob's constant
_ENTROPY_CONST = 0.5 + 0.5 * math.log(2 * math.pi)   # ... and Normal.entropy's
_ACTIVATIONS = {nn.Tanh: torch.tanh, nn.ReLU: torch.relu}


def _layers(seq: nn.Module) -> list | None:
    """(function, Linear or None) per module of an MLP Sequential; None if it holds anything else."""
    out = []
    for m in seq:
        if type(m) is nn.Linear:
            out.append((F.linear, m))
        elif type(m) in _ACTIVATIONS:
            out.append((_ACTIVATIONS[type(m)], None))
        else:
            return None
    return out


def _run(layers: list, x: torch.Tensor) -> torch.Tensor:
    for f, m in layers:
        x = f(x, m.weight, m.bias) if m is not None else f(x)
    return x


def mlp_gaussian(policy) -> bool:
    """Whether `policy` is an MLP actor-critic (Linear layers with Tanh or ReLU) with a shared features
    extractor and a diagonal Gaussian over a Box observation: the shape this module (and numpy_ppo)
    handles."""
    from gymnasium import spaces
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import MlpExtractor
    return (isinstance(policy, ActorCriticPolicy) and type(policy.mlp_extractor) is MlpExtractor
            and policy.share_features_extractor and isinstance(policy.observation_space, spaces.Box)
            and type(policy.action_dist) is DiagGaussianDistribution and type(policy.action_net) is nn.Linear
            and type(policy.value_net) is nn.Linear and _layers(policy.mlp_extractor.policy_net) is not None
            and _layers(policy.mlp_extractor.value_net) is not None)


def install(policy) -> bool:
    """Replace `policy`'s forward and evaluate_actions (on this instance) by their plain-op equivalents.
    Returns False and changes nothing for a policy of another shape (mlp_gaussian)."""
    from stable_baselines3.common.torch_layers import FlattenExtractor
    if not mlp_gaussian(policy):
        return False
    pi, vf = _layers(policy.mlp_extractor.policy_net), _layers(policy.mlp_extractor.value_net)
    flat = type(policy.features_extractor) is FlattenExtractor
    shape = policy.action_space.shape

    def features(self, obs):        # preprocess_obs of a Box is obs.float()
        return obs.float().flatten(1) if flat else self.features_extractor(obs.float())

    def gaussian(self, latent_pi):  # proba_distribution: mean, std = ones_like(mean) * exp(log_std)
        mean = F.linear(latent_pi, self.action_net.weight, self.action_net.bias)
        return mean, torch.ones_like(mean) * self.log_std.exp()

    def log_prob(actions, mean, std):   # Normal.log_prob, summed over the action dimensions
        return (-((actions - mean) ** 2) / (2 * std ** 2) - std.log() - _LOG_SQRT_2PI).sum(dim=1)

    def forward(self, obs, deterministic=False):
        x = features(self, obs)
        latent_pi, latent_vf = _run(pi, x), _run(vf, x)
        values = F.linear(latent_vf, self.value_net.weight, self.value_net.bias)
        mean, std = gaussian(self, latent_pi)
        if deterministic:
            actions = mean
        else:                       # Normal.rsample: loc + eps * scale, eps from Tensor.normal_
            actions = mean + torch.empty(mean.shape, dtype=mean.dtype, device=mean.device).normal_() * std
        return actions.reshape((-1, *shape)), values, log_prob(actions, mean, std)

    def evaluate_actions(self, obs, actions):
        # the order of SB3's evaluate_actions: autograd sums a shared input's gradients in the order the
        # graph was built, so the same order keeps the gradients bit-identical
        x = features(self, obs)
        latent_pi, latent_vf = _run(pi, x), _run(vf, x)
        mean, std = gaussian(self, latent_pi)
        lp = log_prob(actions, mean, std)
        values = F.linear(latent_vf, self.value_net.weight, self.value_net.bias)
        return values, lp, (_ENTROPY_CONST + torch.log(std)).sum(dim=1)

    policy.forward = types.MethodType(forward, policy)
    policy.evaluate_actions = types.MethodType(evaluate_actions, policy)
    return True
