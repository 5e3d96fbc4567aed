"""The running observation normalisation of the ppo4n variant."""
import gymnasium as gym
import numpy as np
import pytest
import torch

from locolab.obs_norm import CLIP, RunningObsNorm


def _norm(n=3):
    return RunningObsNorm(gym.spaces.Box(-np.inf, np.inf, (n,), np.float32))


def test_batches_give_the_statistics_of_all_rows():
    rng = np.random.default_rng(0)
    batches = [rng.normal([1.0, -2.0, 0.5], [0.1, 3.0, 1.0], (k, 3)) for k in (7, 50, 1)]
    f = _norm()
    for b in batches:
        f.update(b)
    x = np.concatenate(batches)
    assert np.allclose(f.mean.numpy(), x.mean(0), rtol=0, atol=1e-4)    # the 1e-4 prior count
    assert np.allclose(f.var.numpy(), x.var(0), rtol=1e-3)
    assert f.count.item() == pytest.approx(len(x) + 1e-4)


def test_features_are_standardised_and_clipped():
    rng = np.random.default_rng(1)
    x = rng.normal([0.05, 3.0], [0.01, 2.0], (5000, 2)).astype(np.float32)
    f = _norm(2)
    f.update(x)
    z = f(torch.as_tensor(x)).numpy()
    assert z.dtype == np.float32
    assert np.allclose(z.mean(0), 0.0, atol=0.01) and np.allclose(z.std(0), 1.0, atol=0.01)
    far = f(torch.tensor([[1.0, -100.0]])).numpy()
    assert far.tolist() == [[CLIP, -CLIP]]


def test_statistics_are_saved_with_the_state_dict():
    f, g = _norm(), _norm()
    f.update(np.arange(12.0).reshape(4, 3))
    g.load_state_dict(f.state_dict())
    assert torch.equal(g.mean, f.mean) and torch.equal(g.var, f.var) and g.count == f.count


def test_non_finite_observation_is_refused():
    with pytest.raises(ValueError, match="non-finite"):
        _norm().update(np.array([[0.0, np.nan, 1.0]]))
