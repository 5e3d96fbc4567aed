"""lean_policy: PPO's policy calls in plain torch ops give SB3's results bit for bit, gradients included."""
import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, SAC

from locolab import lean_policy
from locolab.obs_norm import RunningObsNorm


def _env():
    return gym.make("Pendulum-v1")      # any Box -> Box environment: only the spaces are used


def _pair(**policy_kwargs):
    """Two policies with the same weights: SB3's and a lean one."""
    env = _env()
    env.observation_space = gym.spaces.Box(-5, 5, (23,), np.float32)
    env.action_space = gym.spaces.Box(-1, 1, (17,), np.float32)
    a = PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs=policy_kwargs).policy
    b = PPO("MlpPolicy", env, seed=1, device="cpu", policy_kwargs=policy_kwargs).policy
    b.load_state_dict(a.state_dict())
    with torch.no_grad():       # a log_std away from 0, so that the std enters every formula
        for p in (a, b):
            p.log_std.copy_(torch.linspace(-1.0, 0.5, 17))
    assert lean_policy.install(b)
    return a, b


@pytest.mark.parametrize("kwargs", [{}, {"activation_fn": torch.nn.Tanh, "net_arch": [64, 64]},
                                    {"activation_fn": torch.nn.ReLU, "net_arch": [32]},
                                    {"features_extractor_class": RunningObsNorm}])
def test_forward_and_evaluate_actions_are_bit_identical(kwargs):
    a, b = _pair(**kwargs)
    assert b.forward.__func__ is not type(b).forward
    obs = torch.as_tensor(np.random.default_rng(0).normal(0, 2, (5, 23)), dtype=torch.float32)
    for det in (False, True):
        torch.manual_seed(7)
        with torch.no_grad():
            ra = a(obs, deterministic=det)
        torch.manual_seed(7)
        with torch.no_grad():
            rb = b(obs, deterministic=det)
        assert all(torch.equal(x, y) for x, y in zip(ra, rb))
        assert ra[0].shape == (5, 17) and ra[1].shape == (5, 1) and ra[2].shape == (5,)
    acts = torch.as_tensor(np.random.default_rng(1).normal(0, 1, (64, 17)), dtype=torch.float32)
    obs = torch.as_tensor(np.random.default_rng(2).normal(0, 2, (64, 23)), dtype=torch.float32)
    grads = []
    for p in (a, b):
        p.zero_grad()
        v, lp, ent = p.evaluate_actions(obs, acts)
        (v.pow(2).mean() - lp.mean() * 0.3 + ent.mean() * 0.01).backward()
        grads.append(([x.detach().clone() for x in (v, lp, ent)], [q.grad.clone() for q in p.parameters()]))
    assert all(torch.equal(x, y) for x, y in zip(grads[0][0], grads[1][0]))
    assert all(torch.equal(x, y) for x, y in zip(grads[0][1], grads[1][1]))


def test_the_lean_calls_use_the_current_weights():
    """Bound to the modules, not to copies: an optimiser step on the policy moves the lean outputs."""
    a, b = _pair()
    obs = torch.ones(2, 23)
    before = b(obs, deterministic=True)[0].detach().clone()
    with torch.no_grad():
        b.action_net.bias.add_(1.0)
    assert torch.allclose(b(obs, deterministic=True)[0], before + 1.0)


def test_other_policies_are_left_alone():
    env = _env()
    sac = SAC("MlpPolicy", env, seed=0, device="cpu", buffer_size=100).policy
    assert not lean_policy.install(sac)
    ppo = PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs={"activation_fn": torch.nn.ELU}).policy
    assert not lean_policy.install(ppo)
    assert "forward" not in vars(ppo) and "evaluate_actions" not in vars(ppo)
