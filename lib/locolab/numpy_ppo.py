"""PPO's update and its rollout-step policy call in numpy, for SB3's PPO with an MLP actor-critic and a
diagonal Gaussian (`update: numpy` in a run's settings; the `ppof` runs). The same algorithm as SB3 2.9's
PPO.train -- clipped surrogate, value loss, entropy term, minibatches drawn by the same np.random
permutation, global gradient-norm clipping, Adam with torch's update rule -- with the gradients written out
by hand instead of autograd. Measured inside PPO's loop on this machine: one update (10 epochs x 32
minibatches of 64) 0.14 s instead of 0.88 s, one rollout-step call 0.12 ms instead of 0.33 ms; the whole
run about 1.6x faster (`python -m locolab bench rl`).

Two settings of the original PPO code (OpenAI baselines ppo1; the `ppo1` and `ppo1u` runs) that SB3 lacks:
advantages standardised over the whole rollout instead of each minibatch (install(adv_norm="rollout")) and
no gradient clipping (max_grad_norm None); and the running observation filter (locolab.obs_norm) is applied
to the observations before both networks.

Not bit-identical to SB3's torch update (other rounding: numpy's float32 matrix products, another order
of sums), so a run trained with it is a run of its own; tests/test_numpy_ppo.py checks the loss and every
gradient against torch autograd and one update against SB3's. Deterministic on one machine, like torch
(OpenBLAS's float32 products split no sum across threads: 1 or 2 BLAS threads give the same bits).

The torch parameters and Adam's moments become views of flat float32 arrays, so SB3's save, load,
predict and the checkpoints see every update; `install` rebuilds the views after a load. Install it last:
a later set_parameters, optimizer.load_state_dict or policy.to(...) would replace what the views share.
"""
from __future__ import annotations

import math
import types

import numpy as np

_LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))
_ENTROPY_CONST = 0.5 + 0.5 * math.log(2 * math.pi)
ADV_NORMS = ("minibatch", "rollout")


class _Net:
    """A tanh or ReLU MLP given as (W, b) views, with its forward and backward passes."""

    def __init__(self, layers, relu: bool):
        self.layers, self.relu = layers, relu        # [(W, b, gW, gb), ...]; the last one has no activation

    def forward(self, x):
        acts = [x]
        for i, (w, b, _, _) in enumerate(self.layers):
            y = x @ w.T + b
            if i < len(self.layers) - 1:
                y = np.maximum(y, 0) if self.relu else np.tanh(y)
            acts.append(y)
            x = y
        return acts

    def backward(self, acts, g) -> None:
        """Write d(loss)/d(W, b) into the gradient views, given g = d(loss)/d(output)."""
        n = len(self.layers)
        for i in range(n - 1, -1, -1):
            w, _, gw, gb = self.layers[i]
            if i < n - 1:
                h = acts[i + 1]
                g = g * (h > 0) if self.relu else g * (1 - h * h)
            np.matmul(g.T, acts[i], out=gw)
            np.sum(g, axis=0, out=gb)
            if i:
                g = g @ w


class NumpyPPO:
    """The policy's numbers as flat float32 arrays (parameters, gradients, Adam's two moments), shared with
    the torch modules; forward() for the rollout steps, train() for PPO's update."""

    def __init__(self, model, adv_norm: str = "minibatch"):
        import torch
        from torch import nn
        from .obs_norm import CLIP, EPS, RunningObsNorm
        if adv_norm not in ADV_NORMS:
            raise ValueError(f"adv_norm must be one of {ADV_NORMS}, not {adv_norm!r}")
        pol = model.policy
        self.model, self.pol = model, pol
        self.adv_norm = adv_norm
        ext = pol.features_extractor
        # the filter's running mean and variance (float64 buffers, updated in place once per rollout)
        self.obs_stats = (ext.mean.numpy(), ext.var.numpy()) if isinstance(ext, RunningObsNorm) else None
        self._clip, self._eps = CLIP, EPS
        self.opt = pol.optimizer
        params = list(pol.parameters())
        sizes = [p.numel() for p in params]
        offs = np.concatenate([[0], np.cumsum(sizes)])
        self.flat = np.empty(offs[-1], dtype=np.float32)
        self.grad = np.zeros_like(self.flat)
        self.m, self.v = np.zeros_like(self.flat), np.zeros_like(self.flat)
        views = {}
        st = self.opt.state
        steps = set()
        for p, a, b in zip(params, offs[:-1], offs[1:]):
            shape = tuple(p.shape)
            view, g = self.flat[a:b].reshape(shape), self.grad[a:b].reshape(shape)
            view[...] = p.detach().numpy()
            s = st.get(p)
            if s:       # Adam's state from a loaded checkpoint
                self.m[a:b] = s["exp_avg"].numpy().ravel()
                self.v[a:b] = s["exp_avg_sq"].numpy().ravel()
                steps.add(int(s["step"]))
            p.data = torch.from_numpy(view)
            views[id(p)] = (view, g)
        if len(steps) > 1:
            raise ValueError(f"Adam state: parameters at different step counts {sorted(steps)}")
        self.t = steps.pop() if steps else 0
        # Adam's state as views too, so that SB3's save writes it and a checkpoint resumes it
        for p, a, b in zip(params, offs[:-1], offs[1:]):
            shape = tuple(p.shape)
            st[p] = {"step": torch.tensor(float(self.t)),
                     "exp_avg": torch.from_numpy(self.m[a:b].reshape(shape)),
                     "exp_avg_sq": torch.from_numpy(self.v[a:b].reshape(shape))}
        self._params = params

        def lin(m):
            (w, gw), (b, gb) = views[id(m.weight)], views[id(m.bias)]
            return w, b, gw, gb
        relu = any(type(m) is nn.ReLU for net in (pol.mlp_extractor.policy_net, pol.mlp_extractor.value_net)
                   for m in net)
        self.pi = _Net([lin(m) for m in pol.mlp_extractor.policy_net if type(m) is nn.Linear]
                       + [lin(pol.action_net)], relu)
        self.vf = _Net([lin(m) for m in pol.mlp_extractor.value_net if type(m) is nn.Linear]
                       + [lin(pol.value_net)], relu)
        self.log_std, self.g_log_std = views[id(pol.log_std)]
        g = self.opt.param_groups[0]
        self.beta1, self.beta2 = g["betas"]
        self.eps = g["eps"]

    def features(self, x: np.ndarray) -> np.ndarray:
        """The networks' input: the observations, or with the running filter RunningObsNorm.forward's
        clip((obs - mean) / sqrt(var + 1e-8), -5, 5) in float64, then float32 (the same operations)."""
        if self.obs_stats is None:
            return x.astype(np.float32, copy=False)
        mean, var = self.obs_stats
        z = (x.astype(np.float64) - mean) / np.sqrt(var + self._eps)
        return np.clip(z, -self._clip, self._clip).astype(np.float32)

    def sync_step(self) -> None:
        for p in self._params:
            self.opt.state[p]["step"].fill_(float(self.t))

    # -- the rollout-step call (SB3 ActorCriticPolicy.forward) -----------------------------------------
    def forward(self, obs, deterministic: bool = False):
        import torch
        x = self.features(obs.numpy().reshape(len(obs), -1))
        mean = self.pi.forward(x)[-1]
        values = self.vf.forward(x)[-1]
        std = np.exp(self.log_std)
        if deterministic:
            actions = mean
        else:       # Normal.rsample: mean + eps * std, eps from torch's generator as SB3 draws it
            actions = mean + torch.empty(mean.shape).normal_().numpy() * std
        z = (actions - mean) / std
        lp = (-0.5 * z * z - self.log_std - _LOG_SQRT_2PI).sum(axis=1)
        shape = self.pol.action_space.shape
        return (torch.from_numpy(actions.reshape((-1, *shape))), torch.from_numpy(values),
                torch.from_numpy(lp))

    # -- one minibatch: loss and gradients, then clipping and Adam --------------------------------------
    def gradients(self, obs, actions, old_log_prob, adv, returns, clip_range: float) -> dict:
        """PPO's loss on one minibatch (SB3's terms, returned for the logs) and its gradient, written into
        self.grad (the parameters' layout)."""
        mdl = self.model
        n = len(obs)
        pa, va = self.pi.forward(obs), self.vf.forward(obs)
        mean, values = pa[-1], va[-1][:, 0]
        std = np.exp(self.log_std)
        z = (actions - mean) / std
        log_prob = (-0.5 * z * z - self.log_std - _LOG_SQRT_2PI).sum(axis=1)
        if mdl.normalize_advantage and self.adv_norm == "minibatch" and n > 1:
            adv = (adv - adv.mean()) / (adv.std(ddof=1) + 1e-8)
        log_ratio = log_prob - old_log_prob
        ratio = np.exp(log_ratio)
        l1, l2 = adv * ratio, adv * np.clip(ratio, 1 - clip_range, 1 + clip_range)
        policy_loss = -np.minimum(l1, l2).mean()
        value_loss = np.mean((returns - values) ** 2)
        entropy_loss = -(_ENTROPY_CONST + self.log_std).sum()       # -mean(entropy); entropy is per sample
        # d(loss)/d(ratio): the unclipped term where it is the smaller one (inside the clip range both are
        # equal and the clipped one's slope is 1 too); the clipped term outside its range has slope 0
        g_lp = np.where(l1 <= l2, -adv / n, 0.0).astype(np.float32) * ratio
        g_mean = g_lp[:, None] * z / std
        self.pi.backward(pa, g_mean)
        self.g_log_std[...] = (g_lp[:, None] * (z * z - 1)).sum(axis=0) - mdl.ent_coef
        g_v = (mdl.vf_coef * 2.0 / n) * (values - returns)
        self.vf.backward(va, g_v[:, None].astype(np.float32))
        return {"pg": float(policy_loss), "vf": float(value_loss), "ent": float(entropy_loss),
                "clip": float(np.mean(np.abs(ratio - 1) > clip_range)),
                "kl": float(np.mean((ratio - 1) - log_ratio)),
                "loss": float(policy_loss + mdl.ent_coef * entropy_loss + mdl.vf_coef * value_loss)}

    def step(self, lr: float) -> None:
        """th.nn.utils.clip_grad_norm_ (one norm over every gradient; none when max_grad_norm is None),
        then torch.optim.Adam's update."""
        mdl = self.model
        if mdl.max_grad_norm is not None:
            total = float(np.sqrt(np.dot(self.grad, self.grad)))
            coef = min(mdl.max_grad_norm / (total + 1e-6), 1.0)
            if coef < 1.0:
                self.grad *= np.float32(coef)
        self.t += 1           # torch.optim.Adam, no weight decay, no amsgrad
        self.m += (self.grad - self.m) * np.float32(1 - self.beta1)
        self.v *= np.float32(self.beta2)
        self.v += np.float32(1 - self.beta2) * self.grad * self.grad
        bc1, bc2 = 1 - self.beta1 ** self.t, 1 - self.beta2 ** self.t
        denom = np.sqrt(self.v) / np.float32(math.sqrt(bc2)) + np.float32(self.eps)
        self.flat -= np.float32(lr / bc1) * self.m / denom

    # -- PPO.train -------------------------------------------------------------------------------------
    def train(self) -> None:
        from stable_baselines3.common.utils import explained_variance
        mdl, buf = self.model, self.model.rollout_buffer
        mdl.policy.set_training_mode(True)
        mdl._update_learning_rate(self.opt)
        lr = float(self.opt.param_groups[0]["lr"])
        clip_range = float(mdl.clip_range(mdl._current_progress_remaining))
        if not buf.generator_ready:       # RolloutBuffer.get's first call: (steps, envs) -> (steps * envs)
            for name in ("observations", "actions", "values", "log_probs", "advantages", "returns"):
                buf.__dict__[name] = buf.swap_and_flatten(buf.__dict__[name])
            buf.generator_ready = True
        total = buf.buffer_size * buf.n_envs
        obs = self.features(buf.observations.reshape(total, -1))
        cols = {k: buf.__dict__[k].reshape(total, -1) if k == "actions" else buf.__dict__[k].reshape(total)
                for k in ("actions", "log_probs", "advantages", "returns")}
        if mdl.normalize_advantage and self.adv_norm == "rollout":     # ppo1: over the whole rollout, once
            a = cols["advantages"]
            cols["advantages"] = (a - a.mean()) / (a.std() + 1e-8)
        logs: dict[str, list] = {k: [] for k in ("pg", "vf", "ent", "clip")}
        for epoch in range(mdl.n_epochs):
            kls = []
            idx = np.random.permutation(total)        # RolloutBuffer.get's draw
            for start in range(0, total, mdl.batch_size):
                i = idx[start:start + mdl.batch_size]
                r = self.gradients(obs[i], cols["actions"][i].astype(np.float32, copy=False), cols["log_probs"][i],
                                   cols["advantages"][i], cols["returns"][i], clip_range)
                self.step(lr)
                for k in logs:
                    logs[k].append(r[k])
                kls.append(r["kl"])
                last = r["loss"]
            mdl._n_updates += 1
        self.sync_step()
        ev = explained_variance(buf.values.flatten(), buf.returns.flatten())
        rec = mdl.logger.record
        rec("train/entropy_loss", np.mean(logs["ent"]))
        rec("train/policy_gradient_loss", np.mean(logs["pg"]))
        rec("train/value_loss", np.mean(logs["vf"]))
        rec("train/approx_kl", np.mean(kls))
        rec("train/clip_fraction", np.mean(logs["clip"]))
        rec("train/loss", last)
        rec("train/explained_variance", ev)
        rec("train/std", float(np.exp(self.log_std).mean()))
        rec("train/n_updates", mdl._n_updates, exclude="tensorboard")
        rec("train/clip_range", clip_range)


def supported(model) -> str | None:
    """None if `model` can use the numpy update, else why not."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from torch import nn
    from .lean_policy import mlp_gaussian
    from .obs_norm import RunningObsNorm
    pol = getattr(model, "policy", None)
    if not isinstance(model, PPO):
        return "not a PPO model"
    if not (mlp_gaussian(pol) and type(pol.features_extractor) in (FlattenExtractor, RunningObsNorm)
            and not model.use_sde):
        return "policy is not a flat-observation MLP actor-critic with a diagonal Gaussian"
    if pol.observation_space.dtype != np.float32:
        return f"observations of dtype {pol.observation_space.dtype} (float32 only: no preprocessing here)"
    acts = {type(m) for net in (pol.mlp_extractor.policy_net, pol.mlp_extractor.value_net) for m in net} - {nn.Linear}
    if len(acts) > 1:
        return "both Tanh and ReLU hidden layers"
    if model.clip_range_vf is not None:
        return "clip_range_vf is not implemented"
    if model.target_kl is not None:
        return "target_kl is not implemented"
    g = pol.optimizer.param_groups[0]
    if type(pol.optimizer).__name__ != "Adam" or g.get("weight_decay") or g.get("amsgrad") or g.get("maximize"):
        return "optimizer is not plain Adam"
    return None


def install(model, adv_norm: str = "minibatch") -> NumpyPPO:
    """Make `model` (an SB3 PPO) collect and train with numpy; raises ValueError if it cannot.
    adv_norm: standardise the advantages per "minibatch" (SB3) or over the whole "rollout" (ppo1)."""
    from . import flat_adam, lean_update
    flat_adam.uninstall(model.policy)       # this update keeps Adam's state itself, in torch's Adam
    why = supported(model)
    if why:
        raise ValueError(f"numpy PPO update: {why}")
    npp = NumpyPPO(model, adv_norm)
    model.policy.forward = types.MethodType(lambda self, obs, deterministic=False: npp.forward(obs, deterministic),
                                            model.policy)
    lean_update.replace_train(model, npp.train)         # not saved
    return npp
