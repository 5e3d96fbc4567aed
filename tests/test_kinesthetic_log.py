"""Bad logs are refused with the file and the problem named."""
import numpy as np
import pandas as pd
import pytest

from locolab import kinesthetic_log as kl, logs
from locolab.errors import LogError


def _ref(n=20, joints=16):
    df = pd.DataFrame(np.zeros((n, joints)), columns=[f"joint_{k:02d}" for k in range(joints)])
    df.insert(0, "time_s", np.arange(n) / 20.0)
    return df


def _write(tmp_path, df):
    p = kl.reference_path("beam", "flop", tmp_path)
    logs.write_table(df, p)
    return p


def test_good_reference_loads(tmp_path):
    _write(tmp_path, _ref())
    t, th = kl.load_reference("beam", "flop", root=tmp_path)
    assert t.shape == (20,) and th.shape == (20, 16)


@pytest.mark.parametrize("mutate,field,words", [
    (lambda d: d.drop(columns=["time_s"]), "time_s", "missing"),
    (lambda d: d.drop(columns=["joint_07"]), "joint", "expected 16 joints"),
    (lambda d: d.assign(joint_16=0.0), "joint", "unexpected"),
    (lambda d: d.assign(joint_03=np.where(np.arange(len(d)) == 5, np.nan, 0.0)), "joint_03", "non-finite"),
    (lambda d: d.assign(time_s=np.r_[0.0, 0.05, 0.05, np.arange(3, len(d)) / 20.0]), "time_s", "not strictly increasing"),
])
def test_bad_reference_is_refused(tmp_path, mutate, field, words):
    p = _write(tmp_path, mutate(_ref()))
    with pytest.raises(LogError) as e:
        kl.load_reference("beam", "flop", root=tmp_path)
    msg = str(e.value)
    assert str(p) in msg and field in msg and words in msg


def test_missing_file_names_the_command(tmp_path):
    with pytest.raises(LogError, match="regenerate recording"):
        kl.load_reference("ledge", "pinch", root=tmp_path)


def test_unknown_names():
    with pytest.raises(ValueError, match="unknown obstacle"):
        kl.reference_path("wall", "flop")
    with pytest.raises(ValueError, match="unknown approach"):
        kl.reference_path("beam", "jump")


def _trial(n=20):
    df = pd.DataFrame(np.zeros((n, len(kl.TRIAL_COLS) - 1)), columns=kl.TRIAL_COLS[1:])
    df.insert(0, "time_s", np.arange(n) / 20.0)
    return df


@pytest.mark.parametrize("mutate,field,words", [
    (lambda d: d, None, None),
    (lambda d: d.assign(acc_16_x=0.0), "acc", "unexpected ['acc_16_x']"),
    (lambda d: d.drop(columns=["acc_04_y"]), "acc", "missing ['acc_04_y']"),
    (lambda d: d.drop(columns=["fb_15"]), "fb", "expected 16 joints"),
])
def test_trial_module_counts(tmp_path, mutate, field, words):
    p = kl.trial_path("beam", "flop", 1, tmp_path)
    logs.write_table(mutate(_trial()), p)
    if field is None:
        assert kl.load_trial("beam", "flop", 1, tmp_path).shape == (20, len(kl.TRIAL_COLS))
        return
    with pytest.raises(LogError) as e:
        kl.load_trial("beam", "flop", 1, tmp_path)
    msg = str(e.value)
    assert str(p) in msg and f"'{field}'" in msg and words in msg
