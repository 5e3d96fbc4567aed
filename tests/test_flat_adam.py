"""flat_adam: torch's Adam over one flat copy gives torch's parameters, moments and saved state bit for bit."""
import io

import pytest
import torch

from locolab import flat_adam

SHAPES = [(64, 23), (64,), (64, 64), (64,), (17, 64), (17,), (1, 64), (1,), (17,)]


def _params(seed=0):
    g = torch.Generator().manual_seed(seed)
    return [torch.nn.Parameter(torch.randn(s, generator=g)) for s in SHAPES]


def _grads(n, seed=1):
    g = torch.Generator().manual_seed(seed)
    # gradients over eight orders of magnitude, so that eps and the bias corrections all matter
    return [[torch.randn(s, generator=g) * 10.0 ** (4 * torch.rand((), generator=g).item() - 6) for s in SHAPES]
            for _ in range(n)]


def _train(cls, grads, reload_at=None, drop_grad_at=None, **kw):
    ps = _params()
    opt = cls(ps, lr=3e-4, eps=1e-5, **kw)
    for i, gs in enumerate(grads):
        for j, (p, g) in enumerate(zip(ps, gs)):
            p.grad = None if (i == drop_grad_at and j == 3) else g.clone()
        if i == len(grads) // 2:
            opt.param_groups[0]["lr"] = 3e-5        # as SB3's schedule sets it
        if i == reload_at:                           # a save and load, as a checkpoint does
            sd = opt.state_dict()
            opt = cls(ps, lr=3e-4, eps=1e-5, **kw)
            opt.load_state_dict(sd)
        opt.step()
    return ps, opt


def _bytes(obj) -> bytes:
    f = io.BytesIO()
    torch.save(obj, f)
    return f.getvalue()


def _saved(opt) -> dict:
    """opt's state dict through a file, as a checkpoint holds it (torch's own shares its live tensors)."""
    return torch.load(io.BytesIO(_bytes(opt.state_dict())))


@pytest.mark.parametrize("case", [{}, {"reload_at": 60}, {"drop_grad_at": 40}])
def test_steps_are_bit_identical_to_torch_adam(case):
    grads = _grads(120)
    (pa, oa), (pb, ob) = _train(torch.optim.Adam, grads, **case), _train(flat_adam.FlatAdam, grads, **case)
    assert all(torch.equal(a, b) for a, b in zip(pa, pb))
    assert _bytes(oa.state_dict()) == _bytes(ob.state_dict())       # the same saved file
    assert not torch.equal(pa[0], _params()[0])                      # it did train


def test_it_takes_the_flat_path():
    """The flat buffers exist after a step, and moving them moves the saved state: the update went there."""
    ps, opt = _train(flat_adam.FlatAdam, _grads(3))
    assert opt._flat is not None
    m = opt._flat[0]
    m.add_(1.0)
    assert torch.equal(opt.state_dict()["state"][0]["exp_avg"].reshape(-1), m[:SHAPES[0][0] * SHAPES[0][1]])


def test_a_plain_adam_loads_its_state_and_the_other_way():
    grads = _grads(30)
    ps, fa = _train(flat_adam.FlatAdam, grads[:20])
    ps_a = [p.detach().clone() for p in ps]
    pa = [torch.nn.Parameter(p.clone()) for p in ps_a]
    plain = torch.optim.Adam(pa, lr=3e-4, eps=1e-5)
    plain.load_state_dict(_saved(fa))
    pb = [torch.nn.Parameter(p.clone()) for p in ps_a]
    flat = flat_adam.FlatAdam(pb, lr=3e-4, eps=1e-5)
    flat.load_state_dict(_saved(plain))
    for gs in grads[20:]:
        for p, q, g in zip(pa, pb, gs):
            p.grad, q.grad = g.clone(), g.clone()
        plain.step()
        flat.step()
    assert all(torch.equal(a, b) for a, b in zip(pa, pb))


def test_other_settings_fall_back_to_torch():
    grads = _grads(20)
    for kw in ({"weight_decay": 0.01}, {"amsgrad": True}):
        (pa, _), (pb, ob) = _train(torch.optim.Adam, grads, **kw), _train(flat_adam.FlatAdam, grads, **kw)
        assert all(torch.equal(a, b) for a, b in zip(pa, pb))
        assert ob._flat is None


def test_install_replaces_a_plain_adam_only():
    class P:
        pass
    pol = P()
    ps = _params()
    pol.optimizer = torch.optim.Adam(ps, lr=1e-3, eps=1e-5)
    assert flat_adam.install(pol) and type(pol.optimizer) is flat_adam.FlatAdam
    assert pol.optimizer.param_groups[0]["lr"] == 1e-3 and pol.optimizer.param_groups[0]["eps"] == 1e-5
    pol.optimizer = torch.optim.SGD(ps, lr=1e-3)
    assert not flat_adam.install(pol) and type(pol.optimizer) is torch.optim.SGD


def test_uninstall_gives_back_torch_adam_with_the_state():
    class P:
        pass
    pol = P()
    ps, pol.optimizer = _train(flat_adam.FlatAdam, _grads(10))
    before = _bytes(pol.optimizer.state_dict())
    flat_adam.uninstall(pol)
    assert type(pol.optimizer) is torch.optim.Adam and _bytes(pol.optimizer.state_dict()) == before
    flat_adam.uninstall(pol)                      # a plain Adam stays as it is
    assert type(pol.optimizer) is torch.optim.Adam


def _clip_train(fused: bool, grads, max_norm):
    """Steps as SB3's PPO takes them: clip_grad_norm_ then step(), or FlatAdam.clip_and_step."""
    ps = _params()
    opt = flat_adam.FlatAdam(ps, lr=3e-4, eps=1e-5)
    norms = []
    for gs in grads:
        for p, g in zip(ps, gs):
            p.grad = g.clone()
        norms.append(torch.linalg.vector_norm(torch.cat([g.reshape(-1) for g in gs])).item())
        if fused:
            opt.clip_and_step(ps, max_norm)
        else:
            torch.nn.utils.clip_grad_norm_(ps, max_norm)
            opt.step()
    return ps, opt, norms


def test_clip_and_step_is_clip_grad_norm_then_step_bit_for_bit():
    grads = _grads(80)
    (pa, oa, norms), (pb, ob, _) = _clip_train(False, grads, 0.5), _clip_train(True, grads, 0.5)
    assert all(torch.equal(a, b) for a, b in zip(pa, pb))
    assert _bytes(oa.state_dict()) == _bytes(ob.state_dict())
    # both sides of the clip were taken: some steps scaled down, some left as they were
    assert min(norms) < 0.5 < max(norms)
    assert ob._flat is not None


def test_clip_and_step_clips():
    """One step with a huge gradient moves each parameter by about lr whatever max_norm is (Adam), so look
    at the first moment instead: it holds (1 - beta1) times the clipped gradient."""
    ps = _params()
    opt = flat_adam.FlatAdam(ps, lr=3e-4, eps=1e-5)
    for p in ps:
        p.grad = torch.full_like(p, 10.0)
    opt.clip_and_step(ps, 1.0)
    m = opt._flat[0]
    assert torch.linalg.vector_norm(m).item() == pytest.approx(0.1 * 1.0, rel=1e-5)


def test_clip_and_step_in_another_order_falls_back_to_torch():
    grads = _grads(10)
    ps = _params()
    opt = flat_adam.FlatAdam(ps, lr=3e-4, eps=1e-5)
    ref = _params()
    ref_opt = torch.optim.Adam(ref, lr=3e-4, eps=1e-5)
    for gs in grads:
        for p, q, g in zip(ps, ref, gs):
            p.grad, q.grad = g.clone(), g.clone()
        opt.clip_and_step(ps[::-1], 0.5)            # not the group's order: clip_grad_norm_ + step
        torch.nn.utils.clip_grad_norm_(ref[::-1], 0.5)
        ref_opt.step()
    assert all(torch.equal(a, b) for a, b in zip(ps, ref))
