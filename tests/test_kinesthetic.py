"""Both kinesthetic modes: the reference is the encoder stream, and the slave is commanded with it."""
import locolab  # noqa: F401
import numpy as np
import pytest

from locolab import kinesthetic, kinesthetic_log as kl, replay


def test_simultaneous_reference_is_the_master_encoder_stream():
    ref, info = kinesthetic.record("beam", "head_to_tail", seed=5, max_s=6.0, min_s=0.0)
    assert list(ref.columns) == ["time_s"] + kl.JOINT_COLS
    assert np.allclose(np.diff(ref.time_s), 0.05)
    th = ref[kl.JOINT_COLS].to_numpy()
    res = 2 * np.pi / 2 ** 14
    assert np.allclose(th / res, np.round(th / res), atol=1e-6)     # quantised like 14-bit encoders
    assert np.abs(th[-1]).max() > 0.05                               # the operator moved the master
    assert not info["judge"]["master_unstable"]


def test_prerecorded_mode_replays_its_own_recording():
    ref, log, ok, info = kinesthetic.record_prerecorded("ledge", "pinch", seed=3, max_s=4.0, min_s=0.0)
    assert info["mode"] == "pre-recorded"
    n = min(len(ref), len(log))
    assert np.allclose(log[kl.CMD_COLS].to_numpy()[:n], ref[kl.JOINT_COLS].to_numpy()[:n])


def test_a_ledge_height_is_refused_for_the_beam():
    with pytest.raises(ValueError, match="ledge_height_m is for the ledge world"):
        kinesthetic.record("beam", "flop", 0, ledge_height_m=0.2)
