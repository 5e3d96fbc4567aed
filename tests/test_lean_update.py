"""lean_update: SB3's PPO.train without its bookkeeping trains the same parameters, Adam state and logs."""
import io
import types
import zipfile

import pytest
import torch
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.ppo import PPO

from locolab import flat_adam, lean_update, rl_training

_RECORD = Logger.record
HP = {**rl_training.load_hparams("ppo"), "n_steps": 128}       # 2 x 128 steps per rollout, 4 minibatches


def _bytes(obj) -> bytes:
    f = io.BytesIO()
    torch.save(obj, f)
    return f.getvalue()


def _train(tmp_path, name, train=None, steps=3 * 256, hp=HP, monkeypatch=None):
    """(policy bytes, optimiser bytes, the logged train/* values, the model) after `steps` steps."""
    logs = []
    record = _RECORD

    def rec(self, key, value, exclude=None):
        if key.startswith("train/"):
            logs.append((key, float(value)))
        record(self, key, value, exclude)
    monkeypatch.setattr(Logger, "record", rec)
    set_random_seed(0)
    venv = rl_training.make_vec_env(2, tmp_path / name)
    try:
        model = rl_training.build_model(hp, venv, 0, None)
        if train is not None:
            model.train = types.MethodType(train, model)
        model.learn(steps)
    finally:
        venv.close()
    return _bytes(model.policy.state_dict()), _bytes(model.policy.optimizer.state_dict()), logs, model


def test_it_trains_exactly_as_sb3s_train(tmp_path, monkeypatch):
    ours = _train(tmp_path, "lean", monkeypatch=monkeypatch)
    assert ours[3].train.__func__ is lean_update.train          # build_model put it in
    sb3 = _train(tmp_path, "sb3", train=PPO.train, monkeypatch=monkeypatch)
    assert ours[0] == sb3[0] and ours[1] == sb3[1]
    assert ours[2] == sb3[2] and len(ours[2]) == 3 * 11         # 11 train/* values per update, three updates
    untrained = _train(tmp_path, "none", steps=256, monkeypatch=monkeypatch)
    assert untrained[0] != ours[0]                               # it did train


def test_with_torchs_adam_it_still_trains_as_sb3(tmp_path, monkeypatch):
    """A FlatAdam turned back into torch's Adam after install (numpy_ppo does so): the two torch calls."""
    def plain_then_lean(self):
        flat_adam.uninstall(self.policy)
        return lean_update.train(self)
    ours = _train(tmp_path, "lean", train=plain_then_lean, monkeypatch=monkeypatch)
    sb3 = _train(tmp_path, "sb3", train=PPO.train, monkeypatch=monkeypatch)
    assert ours[0] == sb3[0]


def test_supported_refuses_what_it_does_not_copy(tmp_path):
    set_random_seed(0)
    venv = rl_training.make_vec_env(2, tmp_path / "m")
    try:
        model = rl_training.build_model(HP, venv, 0, None)
        assert lean_update.supported(model) is None
        model.target_kl = 0.01
        assert "target_kl" in lean_update.supported(model)
        model.target_kl = None
        flat_adam.uninstall(model.policy)
        assert "FlatAdam" in lean_update.supported(model)
        fresh = rl_training.build_model({**HP, "clip_range_vf": 0.2}, venv, 0, None)
        assert fresh.train.__func__ is PPO.train                # not installed: SB3's own
        assert not lean_update.install(fresh)
    finally:
        venv.close()


def test_it_is_not_saved(tmp_path):
    set_random_seed(0)
    venv = rl_training.make_vec_env(2, tmp_path / "m")
    try:
        model = rl_training.build_model(HP, venv, 0, None)
        model.save(tmp_path / "model.zip")
    finally:
        venv.close()
    with zipfile.ZipFile(tmp_path / "model.zip") as z:
        data = z.read("data").decode()
    assert '"train"' not in data and "_excluded_save_params" not in data
    assert '"n_steps"' in data                                   # the file does hold the model's settings
