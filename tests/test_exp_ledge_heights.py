"""Ledge heights (beyond the paper): a regenerated slice equals the committed replays; at the recorded
height and scale 1 the replays are Table I's ledge trials; the table counts every replay."""
import numpy as np
import pandas as pd
import pytest

from locolab import exp_ledge_heights as lh, kinesthetic_log as kl, logs, paths
from locolab.runner import outputs_for


def test_slice_regenerates_committed_rows(tmp_path):
    out = outputs_for(lh.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in lh.tasks(False) if t["id"] == "pinch-pitch1.1"), "heights_in": [7.5], "trials": 1}
    lh.run(task, out)
    fresh = logs.read_table(out.data / "pinch-pitch1.1.parquet")
    committed = logs.read_table(paths.DATA / lh.NAME / "pinch-pitch1.1.parquet")
    want = committed[(committed.height_in == 7.5) & (committed.trial == 1)].reset_index(drop=True)
    pd.testing.assert_frame_equal(fresh, want)


@pytest.mark.parametrize("variant", [lh.REPLAYED, lh.RERECORDED])
def test_recorded_height_unscaled_reproduces_table1_ledge_trials(variant):
    """At 6 in, unscaled, both variants replay the committed recording with Table I's seeds."""
    df = lh.load()
    at6 = df[(df.height_in == lh.RECORDED_IN) & (df.pitch_scale == 1.0) & (df.variant == variant)]
    summary = kl.load_summary()
    ledge = summary[summary.obstacle == "ledge"]
    merged = at6.merge(ledge, on=["approach", "trial"], suffixes=("", "_table1"))
    n_approaches = len(kl.APPROACHES) - (variant == lh.RERECORDED)       # roll is not re-recorded
    assert len(merged) == len(at6) == n_approaches * lh.TRIALS
    assert (merged.seed == merged.seed_table1).all()
    assert (merged.success == merged.success_table1).all()


def test_rerecording_at_the_recorded_height_is_the_committed_recording():
    t, th, attempts = lh.rerecord("pinch", lh.RECORDED_IN)
    t0, th0 = kl.load_reference("ledge", "pinch")
    assert np.allclose(t, t0, rtol=0, atol=1e-5) and np.allclose(th, th0, rtol=0, atol=1e-6)   # the file: float32
    rec = lh.recordings()
    row = rec[(rec.approach == "pinch") & (rec.height_in == lh.RECORDED_IN)].iloc[0]
    assert row.recordings == len(attempts) and row.duration_s == pytest.approx(t[-1])


def test_every_task_covers_every_height_and_trial():
    df = lh.load()
    assert len(df) == len(lh.tasks(False)) * len(lh.HEIGHTS_IN) * lh.TRIALS
    assert not df.duplicated(["approach", "variant", "pitch_scale", "height_in", "trial"]).any()
    assert set(df.variant) == {lh.REPLAYED, lh.RERECORDED}


def test_table_counts_and_highest_height_on_hand_made_rows(tmp_path, monkeypatch):
    rows = [{"approach": "pinch", "variant": lh.REPLAYED, "pitch_scale": 1.0, "height_in": h, "trial": k, "seed": k, "success": ok}
            for h, wins in ((3.0, 5), (4.0, 4), (5.0, 3), (6.0, 5)) for k, ok in
            zip(range(1, 6), [True] * wins + [False] * (5 - wins))]
    rows += [{"approach": "flop", "variant": lh.RERECORDED, "pitch_scale": 1.0, "height_in": 3.0, "trial": k, "seed": k, "success": False}
             for k in range(1, 6)]
    monkeypatch.setattr(lh, "load", lambda root=None: pd.DataFrame(rows))
    t = lh.heights_table()
    assert list(t.approach) == ["flop", "pinch"]           # the paper's approach order
    pinch = t[t.approach == "pinch"].iloc[0]
    assert (pinch["3in"], pinch["4in"], pinch["5in"], pinch["6in"]) == ("5/5", "4/5", "3/5", "5/5")
    assert pinch.highest_4of5_in == 6.0
    assert np.isnan(t[t.approach == "flop"].iloc[0].highest_4of5_in)


def test_scaled_reference_scales_pitch_joints_only():
    t, th = lh.as_recorded(*kl.load_reference("ledge", "pinch"))
    t2, th2 = lh.scaled_reference("pinch", 0.5)
    assert np.array_equal(t, t2)
    assert np.allclose(th2[:, 0::2], 0.5 * th[:, 0::2], rtol=0, atol=1e-12)
    assert np.array_equal(th2[:, 1::2], th[:, 1::2])


def test_as_recorded_restores_the_encoder_stream_of_a_recording():
    """A recording made here, stored as float32 and restored, is the in-memory stream again, bit for bit."""
    from locolab import kinesthetic
    ref, _ = kinesthetic.record("ledge", "pinch", 7, max_s=3.0, min_s=0.0)
    stored = ref.astype("float32").astype("float64")
    t, th = lh.as_recorded(stored["time_s"].to_numpy(), stored[kl.JOINT_COLS].to_numpy())
    assert np.array_equal(t, ref["time_s"].to_numpy())
    assert np.array_equal(th, ref[kl.JOINT_COLS].to_numpy())
    assert not np.array_equal(stored[kl.JOINT_COLS].to_numpy(), ref[kl.JOINT_COLS].to_numpy())


def test_missing_data_names_the_command(tmp_path):
    from locolab.errors import DataMissing
    with pytest.raises(DataMissing, match="regenerate ledge-heights"):
        lh.load(tmp_path)
