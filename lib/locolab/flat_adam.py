"""torch's Adam (its single-tensor update, the one it takes on CPU) done on one flat float32 copy of all
parameters instead of one tensor at a time: PPO's policy has 13 small tensors, and torch's per-tensor loop
costs about 0.53 ms per minibatch on this machine, over the flat copy 0.13 ms (about a tenth off SB3's PPO
update). Every element goes through the same float32 operations with the same Python-float
constants (lerp, mul + addcmul, sqrt / c + eps, addcdiv), so the parameters and moments are bit-identical
to torch's (tests/test_flat_adam.py; the committed-run slice tests of test_rl_training.py train through
it). state_dict() and load_state_dict() keep torch Adam's format, so a saved model or checkpoint is the
same file, and a plain Adam loads it. clip_and_step() is clip_grad_norm_ and step() in one call, the clipping
done on the flat gradient (locolab.lean_update's PPO loop calls it).
"""
from __future__ import annotations

import torch


class FlatAdam(torch.optim.Adam):
    """Adam whose step() works on flat copies when it can (one group of float32 CPU parameters, all with a
    gradient; no weight decay, amsgrad, maximize, capturable, differentiable or fused); otherwise torch's."""

    def __init__(self, params, **kwargs):
        super().__init__(params, **kwargs)
        self._flat = None       # flat buffers over the parameters in group order, and views of them

    def _can_flatten(self) -> bool:
        """The group's settings allow the flat update (checked every step: they are plain dict entries)."""
        if len(self.param_groups) != 1:
            return False
        g = self.param_groups[0]
        return not (g["weight_decay"] or g["amsgrad"] or g["maximize"] or g["capturable"] or g["differentiable"]
                    or g["fused"] or torch.is_tensor(g["lr"]) or torch.is_tensor(g["betas"][0])
                    or torch.is_tensor(g["betas"][1]))

    def _build_flat(self) -> bool:
        """Moments (and step counts) as views of flat tensors, taking over any state already there (from a
        load). False, and nothing changed, where the parameters' step counts differ."""
        params = self.param_groups[0]["params"]
        if not all(p.dtype == torch.float32 and p.device.type == "cpu" and not p.is_sparse for p in params):
            return False
        states = [self.state[p] for p in params]
        if any(s and set(s) != {"step", "exp_avg", "exp_avg_sq"} for s in states):
            return False
        counts = {float(s["step"]) if s else 0.0 for s in states}
        if len(counts) != 1:
            return False
        n = sum(p.numel() for p in params)
        m, v = torch.zeros(n), torch.zeros(n)
        steps = torch.full((len(params),), counts.pop(), dtype=torch.float32)
        off = 0
        for i, (p, s) in enumerate(zip(params, states)):
            k = p.numel()
            if s:
                m[off:off + k] = s["exp_avg"].reshape(-1)
                v[off:off + k] = s["exp_avg_sq"].reshape(-1)
            # the order torch's _init_group writes them, so state_dict() keeps torch's layout
            self.state[p] = {"step": steps[i], "exp_avg": m[off:off + k].view_as(p),
                             "exp_avg_sq": v[off:off + k].view_as(p)}
            off += k
        theta, grad = torch.empty(n), torch.empty(n)
        cut = lambda flat: [t.view_as(p) for p, t in zip(params, flat.split([p.numel() for p in params]))]
        self._flat = (m, v, steps, theta, grad, torch.empty(n), cut(theta), cut(grad), list(params))
        return True

    def _flat_ready(self) -> bool:
        """Whether the flat update can take this step: settings, buffers, and a dense gradient everywhere."""
        if not self._can_flatten() or (self._flat is None and not self._build_flat()):
            return False
        return all(p.grad is not None and not p.grad.is_sparse for p in self._flat[-1])

    @torch.no_grad()
    def step(self, closure=None):
        if closure is not None or not self._flat_ready():   # torch's step skips a parameter without a gradient
            return self._torch_step(closure)
        torch._foreach_copy_(self._flat[7], [p.grad for p in self._flat[-1]])
        self._flat_step()
        return None

    @torch.no_grad()
    def clip_and_step(self, parameters: list, max_norm: float) -> None:
        """torch.nn.utils.clip_grad_norm_(parameters, max_norm) followed by step(), as SB3's PPO calls them,
        with the clipping done on the flat gradient: the same per-tensor norms (torch._foreach_norm), the
        same total and coefficient, and one multiplication by it, so the step is bit-identical. `parameters`
        must be the group's, in its order (a policy's parameters()); otherwise, or where the flat update
        cannot run, the two torch calls. The parameters' own .grad stay unclipped (SB3 discards them)."""
        if not self._flat_ready() or len(parameters) != len(self._flat[-1]) or any(
                a is not b for a, b in zip(parameters, self._flat[-1])):
            torch.nn.utils.clip_grad_norm_(parameters, max_norm)
            self.step()
            return
        grad, grad_views = self._flat[4], self._flat[7]
        torch._foreach_copy_(grad_views, [p.grad for p in parameters])
        # torch 2.13's _get_total_norm and _clip_grads_with_norm_ for one device and dtype, norm_type 2
        total_norm = torch.linalg.vector_norm(torch.stack(torch._foreach_norm(grad_views, 2.0)), 2.0)
        clip_coef = float(max_norm) / (total_norm + 1e-6)
        grad.mul_(torch.clamp(clip_coef, max=1.0))
        self._flat_step()

    def _flat_step(self) -> None:
        """Adam's single-tensor update over the flat buffers, the gradient already in the flat one."""
        g = self.param_groups[0]
        m, v, steps, theta, grad, denom, theta_views, grad_views, params = self._flat
        beta1, beta2 = g["betas"]
        lr, eps = g["lr"], g["eps"]
        torch._foreach_copy_(theta_views, params)
        steps += 1
        step = steps[0].item()
        m.lerp_(grad, 1 - beta1)
        v.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
        bias_correction1 = 1 - beta1 ** step
        bias_correction2 = 1 - beta2 ** step
        step_size = lr / bias_correction1
        bias_correction2_sqrt = bias_correction2 ** 0.5
        torch.sqrt(v, out=denom).div_(bias_correction2_sqrt).add_(eps)
        theta.addcdiv_(m, denom, value=-step_size)
        torch._foreach_copy_(params, theta_views)

    def _torch_step(self, closure):
        """torch's own step, on the same state (the views); the flat buffers are rebuilt from that state
        at the next flat step, since torch's may advance some parameters' step counts and not others."""
        self._flat = None
        return super().step(closure)

    def state_dict(self):
        """torch Adam's state dict, each tensor a copy of its own (a view would save the whole flat tensor)."""
        sd = super().state_dict()
        sd["state"] = {k: {n: t.clone() if torch.is_tensor(t) else t for n, t in s.items()}
                       for k, s in sd["state"].items()}
        return sd

    def load_state_dict(self, state_dict) -> None:
        super().load_state_dict(state_dict)
        self._flat = None       # rebuilt from the loaded state at the next step

    def add_param_group(self, param_group) -> None:
        super().add_param_group(param_group)
        self._flat = None


def _replace(policy, cls) -> None:
    """policy.optimizer rebuilt as a `cls` with the same groups, settings and state."""
    opt = policy.optimizer
    groups = [dict(g) for g in opt.param_groups]
    new = cls(groups[0]["params"], **{k: v for k, v in groups[0].items() if k != "params"})
    for g in groups[1:]:
        new.add_param_group(g)
    new.load_state_dict(opt.state_dict())
    policy.optimizer = new


def install(policy) -> bool:
    """Replace `policy.optimizer` (a torch Adam) by a FlatAdam with the same settings and state. Returns False
    and changes nothing for another optimiser."""
    if type(policy.optimizer) is not torch.optim.Adam:
        return False
    _replace(policy, FlatAdam)
    return True


def uninstall(policy) -> None:
    """A FlatAdam at `policy.optimizer` back to torch's Adam, the same settings and state (for code that
    takes over Adam's state itself: locolab.numpy_ppo); anything else is left as it is."""
    if type(policy.optimizer) is FlatAdam:
        _replace(policy, torch.optim.Adam)
