"""Failure detection: the error signal separates a deviating trial from a matching one."""
import numpy as np
import pytest

from locolab import failure_detection as fd


def _trial(rng, n=1200, deviate_at=None):
    t = np.arange(n) / fd.SAMPLE_HZ
    acc = np.stack([np.sin(0.2 * t), np.cos(0.1 * t), 9.81 + 0 * t], axis=1)
    if deviate_at is not None:  # the module rolls over: gravity moves from z to y
        k = int(deviate_at * fd.SAMPLE_HZ)
        acc[k:, 1] += 6.0
        acc[k:, 2] -= 4.0
    return t, acc + rng.normal(scale=0.3, size=acc.shape)


def test_moving_average_is_causal_and_exact():
    x = np.arange(10, dtype=float)[:, None].repeat(3, 1)
    ma = fd.moving_average(x, 5)
    assert ma[0, 0] == 0 and ma[1, 0] == 0.5 and ma[4, 0] == 2.0 and ma[9, 0] == 7.0
    y = x.copy()
    y[6:] = 100  # the future does not leak into the past
    assert np.array_equal(fd.moving_average(y, 5)[:6], ma[:6])


def test_failed_trial_detected_after_deviation_success_not():
    rng = np.random.default_rng(0)
    t, base = _trial(rng)
    _, ok = _trial(rng)
    _, bad = _trial(rng, deviate_at=45.0)
    e_ok, e_bad = fd.error_signal(ok, base), fd.error_signal(bad, base)
    d_ok, d_bad = fd.detect(e_ok, t, 3.0), fd.detect(e_bad, t, 3.0)
    assert not d_ok.detected and d_ok.max_error < 1.5
    assert d_bad.detected and 45.0 <= d_bad.time_s < 45.5


def test_confusion_counts():
    c = fd.confusion([1, 5, 2, 8], [False, True, False, False], 4.0)
    assert c == {"threshold": 4.0, "true_alarms": 1, "failures": 1, "false_alarms": 1, "successes": 3}


@pytest.mark.parametrize("bad", [np.zeros((5, 2)), np.zeros((1, 3)), np.full((5, 3), np.nan)])
def test_bad_input(bad):
    with pytest.raises(ValueError, match="trial accelerometer"):
        fd.error_signal(bad, np.zeros((5, 3)))


def test_bad_threshold():
    with pytest.raises(ValueError, match="threshold must be > 0"):
        fd.detect(np.zeros(3), np.arange(3), 0.0)


def test_best_separation_picks_a_separating_threshold():
    import pandas as pd
    ev = pd.DataFrame({"max_error_m_s2": [1.0, 2.0, 9.0, 10.0], "success": [True, True, False, False]})
    best = fd.best_separation(ev)
    assert 2.0 < best["threshold"] < 9.0
    assert best["true_alarms"] == 2 and best["false_alarms"] == 0


def test_best_separation_puts_no_threshold_on_repeated_errors():
    import pandas as pd
    # four successes share one maximum error: a threshold equal to it would tie with the gap's midpoint
    # and win as the lower one; between distinct values only, the threshold is the midpoint
    ev = pd.DataFrame({"max_error_m_s2": [1.0, 4.0, 4.0, 4.0, 4.0, 20.0, 30.0],
                       "success": [True] * 5 + [False, True]})
    best = fd.best_separation(ev)
    assert best["threshold"] == 12.0
    assert best["true_alarms"] == 1 and best["false_alarms"] == 1


def test_on_committed_trials_every_non_baseline_trial_is_evaluated():
    from locolab import kinesthetic_log as kl
    s = kl.load_summary()
    ev = fd.evaluate(s, fd.trial_errors(s), 8.0)
    with_baseline = s.groupby(["obstacle", "approach"]).success.any()
    expected = sum(int(len(s[(s.obstacle == o) & (s.approach == a)])) - 1 for (o, a), ok in with_baseline.items() if ok)
    assert len(ev) == expected
    assert (ev.max_error_m_s2 > 0).all() and set(ev.success) <= {True, False}
