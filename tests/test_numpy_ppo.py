"""numpy_ppo: PPO's loss gradients against torch autograd, one whole update against SB3's, the rollout-step
call against SB3's policy (exact resume of a ppof run: test_rl_training)."""
import copy

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from locolab import lean_policy, numpy_ppo, rl_training as rt


def _model(tmp_path, activation="tanh", **hp_over):
    """A PPO model with the paper's settings; its log_std drawn in [-0.7, 0.7] (std 0.5-2), so that every
    power of std in the gradients shows."""
    hp = rt.load_hparams("ppo")
    hp.update(activation=activation, **hp_over)
    venv = rt.make_vec_env(2, tmp_path / "monitor")
    model = rt.build_model(hp, venv, 0, None)
    with torch.no_grad():
        model.policy.log_std.copy_(torch.as_tensor(np.random.default_rng(7).uniform(-0.7, 0.7, 17)))
    return model, venv


def _copy(policy):
    """A copy of a policy with its own lean_policy calls (the installed ones close over the original's
    layers)."""
    ref = copy.deepcopy(policy)
    assert lean_policy.install(ref)
    return ref


def _fill_buffer(model, seed=0):
    """A full rollout buffer of made-up samples whose old log-probabilities are near the policy's own (so
    that some ratios fall inside the clip range and some outside)."""
    buf, rng = model.rollout_buffer, np.random.default_rng(seed)
    shape = buf.observations.shape
    buf.observations[...] = rng.normal(0, 1, shape).astype(np.float32)
    buf.actions[...] = rng.normal(0, 1, buf.actions.shape).astype(np.float32)
    with torch.no_grad():
        _, lp, _ = model.policy.evaluate_actions(torch.as_tensor(buf.observations.reshape(-1, shape[-1])),
                                                 torch.as_tensor(buf.actions.reshape(-1, buf.actions.shape[-1])))
    buf.log_probs[...] = lp.numpy().reshape(buf.log_probs.shape) + rng.normal(0, 0.3, buf.log_probs.shape)
    buf.advantages[...] = rng.normal(0, 1, buf.advantages.shape)
    buf.returns[...] = rng.normal(-5, 3, buf.returns.shape)
    buf.values[...] = rng.normal(-5, 3, buf.values.shape)
    buf.full, buf.pos, buf.generator_ready = True, buf.buffer_size, False


def _torch_loss(model, obs, actions, old_lp, adv, returns, clip):
    """SB3 2.9 PPO.train's loss for one minibatch, by autograd."""
    values, log_prob, entropy = model.policy.evaluate_actions(obs, actions)
    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    ratio = torch.exp(log_prob - old_lp)
    pl = -torch.min(adv * ratio, adv * torch.clamp(ratio, 1 - clip, 1 + clip)).mean()
    return pl + model.ent_coef * -torch.mean(entropy) + model.vf_coef * F.mse_loss(returns, values.flatten())


@pytest.mark.parametrize("activation", ["tanh", "relu"])
def test_gradients_match_autograd(tmp_path, activation):
    model, venv = _model(tmp_path, activation, ent_coef=0.01)
    try:
        ref = _copy(model.policy)
        npp = numpy_ppo.install(model)
        _fill_buffer(model)
        b = model.rollout_buffer
        o = b.observations.reshape(-1, b.observations.shape[-1])[:64]
        a = b.actions.reshape(-1, b.actions.shape[-1])[:64]
        lp, adv, ret = (b.__dict__[k].reshape(-1)[:64] for k in ("log_probs", "advantages", "returns"))
        r = npp.gradients(o, a, lp.astype(np.float32), adv, ret, 0.2)
        m2 = copy.copy(model)
        m2.policy = ref
        loss = _torch_loss(m2, *(torch.as_tensor(x) for x in (o, a, lp.astype(np.float32), adv, ret)), 0.2)
        ref.zero_grad()
        loss.backward()
        assert r["loss"] == pytest.approx(loss.item(), rel=1e-5)
        for (name, p), q in zip(ref.named_parameters(), model.policy.parameters()):
            g = npp.grad[_offset(npp, q)]
            ref_g = p.grad.numpy().ravel()      # float32 rounding: ~2e-6 of the largest entry
            assert np.abs(g - ref_g).max() <= 2e-5 * np.abs(ref_g).max() and np.abs(ref_g).max() > 0, name
        ratio = np.exp(-(lp - _lp_now(ref, o, a)))
        clipped = np.mean(np.abs(ratio - 1) > 0.2)
        assert 0.05 < clipped < 0.95       # both branches of the clipped objective were exercised
    finally:
        venv.close()


def _offset(npp, p):
    a = (p.data.numpy().ctypes.data - npp.flat.ctypes.data) // 4
    return slice(a, a + p.numel())


def _lp_now(policy, o, a):
    with torch.no_grad():
        return policy.evaluate_actions(torch.as_tensor(o), torch.as_tensor(a))[1].numpy()


@pytest.mark.parametrize("obs_norm", [False, True])
def test_one_update_matches_sb3s(tmp_path, obs_norm):
    """PPO.train on the same buffer, same permutations, entropy term on: 10 epochs x 32 minibatches of Adam
    steps move every parameter as SB3's do, to 2 % of the largest move in that tensor, and the logged
    losses agree. obs_norm: with the running observation filter (statistics far from 0 / 1), which the
    numpy update applies to the buffer's observations as SB3's policy does."""
    torch_model, v1 = _model(tmp_path / "a", ent_coef=0.01, obs_norm=obs_norm)
    np_model, v2 = _model(tmp_path / "b", ent_coef=0.01, obs_norm=obs_norm)
    try:
        if obs_norm:
            torch_model.policy.features_extractor.update(np.random.default_rng(6).normal(0.5, 0.3, (300, 23)))
        np_model.policy.load_state_dict(torch_model.policy.state_dict())
        before = [p.detach().numpy().copy() for p in torch_model.policy.parameters()]
        numpy_ppo.install(np_model)
        from stable_baselines3.common.logger import configure
        for m in (torch_model, np_model):
            m.set_logger(configure(None, []))
            _fill_buffer(m)
            m._current_progress_remaining = 1.0
            np.random.seed(3)
            m.train()
        for (name, p), q, b in zip(torch_model.policy.named_parameters(), np_model.policy.parameters(), before):
            d_torch, d_np = p.detach().numpy() - b, q.detach().numpy() - b
            assert np.abs(d_torch).max() > 1e-4, name          # the update moved it
            assert np.abs(d_np - d_torch).max() <= 0.02 * np.abs(d_torch).max(), name
        lt, ln = torch_model.logger.name_to_value, np_model.logger.name_to_value
        for key in ("policy_gradient_loss", "value_loss", "entropy_loss", "approx_kl", "std", "loss"):
            assert ln[f"train/{key}"] == pytest.approx(lt[f"train/{key}"], rel=0.02, abs=1e-4), key
        assert ln["train/clip_fraction"] == pytest.approx(lt["train/clip_fraction"], abs=0.02)
        assert ln["train/n_updates"] == lt["train/n_updates"] == 10
        assert np_model._excluded_save_params()[-2:] == ["train", "_excluded_save_params"]
    finally:
        v1.close()
        v2.close()


def test_rollout_step_call_matches_sb3s_policy(tmp_path):
    model, venv = _model(tmp_path)
    try:
        ref = _copy(model.policy)
        numpy_ppo.install(model)
        obs = torch.as_tensor(np.random.default_rng(1).normal(0, 1, (2, 23)).astype(np.float32))
        _same_calls(model.policy, ref, obs)
    finally:
        venv.close()


def _same_calls(policy, ref, obs):
    """The installed rollout-step call and SB3's policy `ref` give the same actions (deterministic and
    sampled from the same torch seed), values and log-probabilities."""
    for det in (True, False):
        torch.manual_seed(5)
        a1, v1, l1 = policy(obs, deterministic=det)
        torch.manual_seed(5)
        with torch.no_grad():
            a2, v2, l2 = ref(obs, deterministic=det)
        for x, y in ((a1, a2), (v1, v2), (l1, l2)):
            assert x.shape == y.shape and np.allclose(x.numpy(), y.numpy(), rtol=1e-5, atol=1e-5)


def test_rollout_advantage_norm_standardises_once_over_the_rollout(tmp_path, monkeypatch):
    """adv_norm="rollout" (ppo1): train() hands every minibatch the advantages standardised over the whole
    rollout, and gradients() leaves them as they are: the gradient is that of the loss without SB3's
    per-minibatch normalisation."""
    model, venv = _model(tmp_path)
    try:
        ref = _copy(model.policy)
        npp = numpy_ppo.install(model, "rollout")
        _fill_buffer(model)
        b = model.rollout_buffer
        raw = b.advantages.reshape(-1).copy()
        seen = []
        real = npp.gradients
        def spy(o, a, lp, adv, ret, c):
            seen.append(adv.copy())
            return real(o, a, lp, adv, ret, c)
        monkeypatch.setattr(npp, "gradients", spy)
        from stable_baselines3.common.logger import configure
        model.set_logger(configure(None, []))
        model._current_progress_remaining = 1.0
        np.random.seed(3)
        model.train()
        assert len(seen) == 10 * 32 and all(len(x) == 64 for x in seen)
        epoch = np.concatenate(seen[:32])
        assert epoch.mean() == pytest.approx(0.0, abs=1e-5) and epoch.std() == pytest.approx(1.0, rel=1e-4)
        assert np.allclose(np.sort(epoch), np.sort((raw - raw.mean()) / raw.std()), atol=1e-5)
        # one minibatch's gradient: the loss with the advantages as given (no renormalisation)
        monkeypatch.setattr(npp, "gradients", real)
        o = b.observations.reshape(-1, b.observations.shape[-1])[:64]
        a = b.actions.reshape(-1, b.actions.shape[-1])[:64]
        lp, ret = b.log_probs.reshape(-1)[:64].astype(np.float32), b.returns.reshape(-1)[:64]
        adv = np.linspace(-2.0, 3.0, 64).astype(np.float32)       # mean 0.5: normalising would change it
        npp.gradients(o, a, lp, adv, ret, 0.2)
        for p, q in zip(ref.parameters(), model.policy.parameters()):
            p.data.copy_(q.data)
        values, log_prob, _ = ref.evaluate_actions(torch.as_tensor(o), torch.as_tensor(a))
        ratio = torch.exp(log_prob - torch.as_tensor(lp))
        at = torch.as_tensor(adv)
        loss = (-torch.min(at * ratio, at * torch.clamp(ratio, 0.8, 1.2)).mean()
                + model.vf_coef * F.mse_loss(torch.as_tensor(ret), values.flatten()))
        ref.zero_grad()
        loss.backward()
        for p, q in zip(ref.parameters(), model.policy.parameters()):
            g, ref_g = npp.grad[_offset(npp, q)], p.grad.numpy().ravel()
            assert np.abs(g - ref_g).max() <= 2e-5 * np.abs(ref_g).max() and np.abs(ref_g).max() > 0
    finally:
        venv.close()


def test_no_gradient_clipping_when_max_grad_norm_is_none(tmp_path):
    """max_grad_norm None (ppo1): Adam gets the gradient as it is; with SB3's 0.5 it is scaled down."""
    moves = {}
    for norm in (None, 0.5):
        model, venv = _model(tmp_path / str(norm), update="numpy", max_grad_norm=norm)
        try:
            npp = model.train.__self__                 # the installed NumpyPPO
            npp.grad[...] = np.float32(3.0)            # norm ~ 3 sqrt(n), far above 0.5
            npp.m[...] = 0.0
            npp.v[...] = 0.0
            npp.t = 0
            npp.step(1e-3)
            moves[norm] = npp.m.copy()                 # Adam's first moment: 0.1 x the gradient it got
        finally:
            venv.close()
    assert np.allclose(moves[None], 0.1 * 3.0)                       # the gradient as it was
    assert np.all(moves[0.5] < 0.01) and np.all(moves[0.5] > 0)      # scaled down to norm 0.5


def test_obs_filter_is_applied_as_sb3s_policy_applies_it(tmp_path):
    """With the running observation filter, the numpy rollout-step call gives SB3's policy's actions,
    values and log-probabilities (statistics far from 0 / 1, some observations beyond the +-5 clip)."""
    model, venv = _model(tmp_path, obs_norm=True)
    try:
        fe = model.policy.features_extractor
        rng = np.random.default_rng(4)
        fe.update(rng.normal(3.0, 2.0, (500, 23)))
        ref = _copy(model.policy)
        npp = numpy_ppo.install(model)
        obs = torch.as_tensor(rng.normal(3.0, 8.0, (4, 23)).astype(np.float32))
        assert (np.abs(npp.features(obs.numpy())) == 5.0).any()
        _same_calls(model.policy, ref, obs)
        with torch.no_grad():
            assert np.array_equal(npp.features(obs.numpy()), fe(obs).numpy())    # the same operations
        fe.update(rng.normal(-1.0, 0.5, (100, 23)))            # updated in place: the numpy side sees it
        with torch.no_grad():
            assert np.array_equal(npp.features(obs.numpy()), fe(obs).numpy())
    finally:
        venv.close()


def test_unsupported_settings_are_refused(tmp_path):
    from locolab.errors import UsageError
    with pytest.raises(UsageError, match="need update: numpy"):
        _model(tmp_path, adv_norm="rollout")
    with pytest.raises(UsageError, match="need update: numpy"):
        _model(tmp_path / "c", max_grad_norm=None)
    with pytest.raises(UsageError, match="adv_norm must be"):
        _model(tmp_path / "d", update="numpy", adv_norm="episode")
    with pytest.raises(UsageError, match="update must be"):
        _model(tmp_path / "b", update="jax")
    for kw, why in (({"target_kl": 0.05}, "target_kl"), ({"clip_range_vf": 0.2}, "clip_range_vf")):
        with pytest.raises(UsageError, match=why):
            _model(tmp_path / why, update="numpy", **kw)
