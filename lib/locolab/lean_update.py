"""SB3 2.9's PPO.train for the configuration locolab trains (a Box action space, no value clipping, no
target KL, a FlatAdam optimiser): the same torch operations in the same order, without the per-minibatch
bookkeeping around them. Three things differ from SB3's loop, none in what is computed:
- the minibatches are gathered from tensors of the whole rollout (one index_select per field) instead of
  numpy fancy indexing and a copy per field, with SB3's permutation drawn the same way;
- the gradients are set to None directly instead of through Optimizer.zero_grad;
- clip_grad_norm_ and Adam's step run as one call on FlatAdam's flat gradient (FlatAdam.clip_and_step).
The parameters, Adam's state and the logged values are bit-identical to SB3's (tests/test_lean_update.py,
and the committed-run slice tests of test_rl_training.py, which train through it).
"""
from __future__ import annotations

import types

import numpy as np
import torch as th
import torch.nn.functional as F

_FIELDS = ("observations", "actions", "values", "log_probs", "advantages", "returns")


def supported(model) -> str | None:
    """None if `model` can use this update, else why not."""
    from gymnasium import spaces
    from stable_baselines3 import PPO
    from stable_baselines3.common.buffers import RolloutBuffer
    from .flat_adam import FlatAdam
    if type(model) is not PPO:
        return f"not SB3's PPO ({type(model).__name__})"
    if not isinstance(model.action_space, spaces.Box):
        return "the action space is not a Box"
    if model.clip_range_vf is not None or model.target_kl is not None:
        return "clip_range_vf and target_kl must be None"
    if type(model.rollout_buffer) is not RolloutBuffer:
        return f"the rollout buffer is a {type(model.rollout_buffer).__name__}"
    if type(model.policy.optimizer) is not FlatAdam:
        return "the optimiser is not a FlatAdam"
    return None


def _minibatches(buf, batch_size: int):
    """RolloutBuffer.get(batch_size) of SB3 2.9: the same permutation (np.random) and the same samples, as
    tensors gathered from the whole flattened rollout."""
    indices = np.random.permutation(buf.buffer_size * buf.n_envs)
    if not buf.generator_ready:
        for name in _FIELDS:
            buf.__dict__[name] = buf.swap_and_flatten(buf.__dict__[name])
        buf.generator_ready = True
    n = len(indices)
    whole = [th.as_tensor(buf.observations), th.as_tensor(buf.actions.astype(np.float32, copy=False)),
             *(th.as_tensor(getattr(buf, f).reshape(n)) for f in _FIELDS[2:])]
    idx = th.from_numpy(indices)
    for start in range(0, n, batch_size):
        rows = idx[start:start + batch_size]
        yield [t.index_select(0, rows) for t in whole]


def train(self) -> None:
    """PPO.train of SB3 2.9 (stable_baselines3/ppo/ppo.py) for supported() models, line for line."""
    from .flat_adam import FlatAdam
    self.policy.set_training_mode(True)
    self._update_learning_rate(self.policy.optimizer)
    clip_range = self.clip_range(self._current_progress_remaining)
    entropy_losses, pg_losses, value_losses, clip_fractions = [], [], [], []
    params = list(self.policy.parameters())
    optimizer = self.policy.optimizer
    for epoch in range(self.n_epochs):
        approx_kl_divs = []
        for observations, actions, old_values, old_log_prob, advantages, returns in _minibatches(
                self.rollout_buffer, self.batch_size):
            values, log_prob, entropy = self.policy.evaluate_actions(observations, actions)
            values = values.flatten()
            if self.normalize_advantage and len(advantages) > 1:
                advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
            ratio = th.exp(log_prob - old_log_prob)
            policy_loss_1 = advantages * ratio
            policy_loss_2 = advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)
            policy_loss = -th.min(policy_loss_1, policy_loss_2).mean()
            pg_losses.append(policy_loss.item())
            clip_fractions.append(th.mean((th.abs(ratio - 1) > clip_range).float()).item())
            value_loss = F.mse_loss(returns, values)
            value_losses.append(value_loss.item())
            entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
            entropy_losses.append(entropy_loss.item())
            loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss
            with th.no_grad():
                log_ratio = log_prob - old_log_prob
                approx_kl_divs.append(th.mean((th.exp(log_ratio) - 1) - log_ratio).cpu().numpy())
            for p in params:                    # Optimizer.zero_grad(set_to_none=True)
                p.grad = None
            loss.backward()
            if isinstance(optimizer, FlatAdam):
                optimizer.clip_and_step(params, self.max_grad_norm)
            else:                               # a FlatAdam turned back into torch's Adam since install
                th.nn.utils.clip_grad_norm_(params, self.max_grad_norm)
                optimizer.step()
        self._n_updates += 1
    from stable_baselines3.common.utils import explained_variance
    explained_var = explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten())
    self.logger.record("train/entropy_loss", np.mean(entropy_losses))
    self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
    self.logger.record("train/value_loss", np.mean(value_losses))
    self.logger.record("train/approx_kl", np.mean(approx_kl_divs))
    self.logger.record("train/clip_fraction", np.mean(clip_fractions))
    self.logger.record("train/loss", loss.item())
    self.logger.record("train/explained_variance", explained_var)
    if hasattr(self.policy, "log_std"):
        self.logger.record("train/std", th.exp(self.policy.log_std).mean().item())
    self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
    self.logger.record("train/clip_range", clip_range)


def replace_train(model, fn) -> None:
    """model.train = fn on this instance, kept out of the saved zip (SB3 saves an instance's attributes);
    this update's install and locolab.numpy_ppo's both put theirs in through it."""
    model.train = fn
    keep_out = model._excluded_save_params
    model._excluded_save_params = lambda: [*keep_out(), "train", "_excluded_save_params"]


def install(model) -> bool:
    """Make `model.train` this update (on this instance, never saved). Returns False and changes nothing
    for a model it does not support (supported)."""
    if supported(model) is not None:
        return False
    if getattr(model.train, "__func__", None) is not train:     # not already installed
        replace_train(model, types.MethodType(train, model))
    return True
