"""Recovery (beyond the paper): the on-line detector computes failure_detection's error signal; a
rewind plays the recording backwards and then forward again; a detector that never fires leaves the
replay unchanged; the open loop is start-offsets again; committed rows regenerate; the threshold rule
and the table's counts."""
import numpy as np
import pandas as pd
import pytest

from locolab import exp_ledge_heights as lh, exp_recording, exp_recovery as er, exp_start_offsets as so
from locolab import failure_detection as fd, kinesthetic_log as kl, logs, paths, replay
from locolab import snake_robot as sr

SHORT_S = 4.0


@pytest.fixture(scope="module")
def short():
    """The first SHORT_S of the ledge flop recording, its baseline and trial 1's variation."""
    t, th = lh.as_recorded(*kl.load_reference("ledge", "flop"))
    keep = t < SHORT_S
    _, base_lp = er.baseline("ledge", "flop")
    return (t[keep], th[keep]), base_lp, replay.variation(exp_recording.trial_seed("ledge", "flop", 1))


def _head_acc(rows):
    return np.array(rows)[:, er._ACC0:er._ACC0 + 3]


def test_online_error_is_failure_detection_error_signal(short):
    _, base_lp, var = short
    ref = lh.as_recorded(*kl.load_reference("ledge", "flop"))        # whole: as long as the baseline
    ok, info = er.closed_loop_trial("ledge", ref, base_lp, var, None, max_retries=0)
    acc = _head_acc(info["rows"])
    raw = fd.trial_acc("ledge", "flop", fd.baseline_trial(kl.load_summary(), "ledge", "flop"), 0)[1]
    assert len(acc) == len(ref[0]) == len(raw)
    offline = fd.error_signal(acc, raw)            # notebook 04's signal, computed after the trial
    assert info["max_error_m_s2"] == pytest.approx(offline.max(), rel=1e-9)
    assert not info["retry_at_s"] and np.isnan(info["first_detect_s"])
    # and at a threshold under the maximum the first crossing is failure_detection.detect's
    thr = 0.9 * offline.max()
    _, seen = er.closed_loop_trial("ledge", ref, base_lp, var, thr, max_retries=0)
    assert seen["first_detect_s"] == pytest.approx(fd.detect(offline, np.arange(len(acc)) / replay.RATE_HZ, thr).time_s)
    assert not seen["retry_at_s"] and np.array_equal(seen["qpos"], info["qpos"])


def test_a_detector_that_never_fires_changes_nothing(short):
    ref, base_lp, var = short
    _, a = er.closed_loop_trial("ledge", ref, base_lp, var, None, max_retries=0)
    _, b = er.closed_loop_trial("ledge", ref, base_lp, var, 1e9)
    assert np.array_equal(np.array(a["rows"]), np.array(b["rows"]))
    assert np.array_equal(a["qpos"], b["qpos"]) and not b["retry_at_s"]


def test_rewind_plays_the_recording_backwards_then_forward(short, monkeypatch):
    ref, _, var = short
    monkeypatch.setattr(er, "REWIND_S", 1.0)
    k, i0, n = 20, 40, len(ref[0])          # 1 s back at 20 Hz; the detector fires at tick i0 only
    _, open_ = er.closed_loop_trial("ledge", ref, np.zeros((n, 3)), var, None, max_retries=0)
    fake = fd.moving_average(_head_acc(open_["rows"]))     # the trial's own signal: error ~0 ...
    fake[i0] += 100.0                                      # ... except at tick i0
    _, info = er.closed_loop_trial("ledge", ref, fake, var, 50.0)
    assert info["retry_at_s"] == [i0 / replay.RATE_HZ] * er.MAX_RETRIES == [2.0, 2.0]
    back = list(range(i0 - 1, i0 - k - 1, -1))
    seq = list(range(i0 + 1)) + back + list(range(i0 - k + 1, i0 + 1)) + back + list(range(i0 - k + 1, n))
    cmds = np.array(info["rows"])[:, 1:1 + sr.N_MODULES]
    fn = replay.from_samples(*ref)
    assert cmds.shape[0] == len(seq)
    assert np.array_equal(cmds, np.array([fn(j / replay.RATE_HZ) for j in seq]))
    assert info["sim_s"] == pytest.approx((len(seq) / replay.RATE_HZ) + replay.SETTLE_S, abs=1e-6)
    # one rewind at most: back once, then forward to the end past the second crossing
    _, once = er.closed_loop_trial("ledge", ref, fake, var, 50.0, max_retries=1)
    assert once["retry_at_s"] == [2.0]
    seq1 = list(range(i0 + 1)) + back + list(range(i0 - k + 1, n))
    assert np.array_equal(np.array(once["rows"])[:, 1:1 + sr.N_MODULES], np.array([fn(j / replay.RATE_HZ) for j in seq1]))


def _committed(o, a):
    path = paths.DATA / er.NAME / f"{o}-{a}.parquet"
    return logs.read_table(path), logs.read_metadata(path)


def test_slice_regenerates_committed_rows(tmp_path):
    from locolab.runner import outputs_for
    full, meta = _committed("ledge", "flop")
    closed = full[(full.phase == "closed") & (full.retries > 0)].iloc[0]      # a trial the rewind acted on
    cond = [float(closed.gap_cm), float(closed.yaw_deg)]
    out = outputs_for(er.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in er.tasks(False) if t["id"] == "ledge-flop"), "conditions": [cond], "tuning_trials": 1,
            "trials": int(closed.trial), "threshold_m_s2": meta["threshold_m_s2"]}
    er.run(task, out)
    fresh = logs.read_table(out.data / "ledge-flop.parquet")
    want = full[(full.gap_cm == cond[0]) & (full.yaw_deg == cond[1])
                & (((full.phase == "tuning") & (full.trial == 1)) | (full.phase != "tuning"))
                & (full.trial <= closed.trial)].reset_index(drop=True)
    pd.testing.assert_frame_equal(fresh, want)


def test_open_loop_is_start_offsets_original_replays():
    df = er.load()
    op = df[df.phase == "open"]
    so_rows = so.load()
    m = op.merge(so_rows[so_rows.variant == "original"], on=["obstacle", "approach", "gap_cm", "yaw_deg", "trial"],
                 suffixes=("", "_so"))
    assert len(m) == len(op) == len(er.tasks(False)) * len(so.conditions()) * er.TRIALS
    assert (m.seed == m.seed_so).all() and (m.success == m.success_so).all()


def test_committed_thresholds_are_the_tuning_choice_and_detections_follow_them():
    df, th = er.load(), er.thresholds()
    assert set(th) == set(er.approaches(kl.load_summary())) and all(a != "roll" for _, a in th)
    for (o, a), thr in th.items():
        g = df[(df.obstacle == o) & (df.approach == a)]
        tun = g[g.phase == "tuning"]
        assert len(tun) == len(so.conditions()) * er.TUNING_TRIALS
        assert not set(tun.seed) & set(range(3000, 3200))              # tuning never sees a trial seed
        assert er.choose_threshold(tun) == thr       # chosen on the errors as stored (float32)
        assert not tun.detected.any()                                   # observed before any threshold
        op = g[g.phase == "open"]
        assert (op.detected == (op.max_error_m_s2 > thr)).all() and (op.retries == 0).all()
        for phase, most in (("closed", er.MAX_RETRIES), ("closed_once", 1)):
            cl = g[g.phase == phase]
            assert len(cl) == len(op) and ((cl.retries > 0) == cl.detected).all() and (cl.retries <= most).all()
            # up to the first crossing a closed-loop replay is the open loop's: the same trials fire, as early
            assert (cl.detected.to_numpy() == op.detected.to_numpy()).all()
            assert (cl.first_detect_s.to_numpy() == op.first_detect_s.to_numpy()).all()
        # a replay the detector left alone is the open loop's
        quiet = g[(g.phase == "closed_once") & ~g.detected].merge(op, on=["gap_cm", "yaw_deg", "trial"])
        assert (quiet.success_x == quiet.success_y).all() and (quiet.sim_s_x == quiet.sim_s_y).all()


def test_table_counts_add_up():
    t = er.recovery_table()
    num = lambda col: t[col].str.split("/").str[0].astype(int)      # noqa: E731
    for pre in ("closed_", "once_"):
        assert (num(f"{pre}successes") == num("open_successes") + t[f"{pre}rescued"] - t[f"{pre}broken"]).all()
    assert (t.once_rewinds == num("open_detected") + num("open_false_alarms")).all()   # one per flagged trial
    assert (num("open_detected") + num("open_false_alarms") <= len(so.conditions()) * er.TRIALS).all()


def test_threshold_choice_makes_the_most_correct_decisions():
    rows = pd.DataFrame({"success": [True, True, True, False, False], "max_error_m_s2": [2.0, 3.0, 9.0, 8.0, 12.0]})
    # above 3 and at most 8: 2 successes kept, 2 failures flagged, 1 false alarm (9.0): 4 of 5 correct
    assert 3.0 < er.choose_threshold(rows) < 8.0
    assert er.choose_threshold(rows.assign(success=True)) > 12.0          # no failure: never act
