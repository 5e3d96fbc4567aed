"""Gaps (beyond the paper): a regenerated slice of each variant equals the committed trials; the
operator watches the gap's far edge; every task covers every width; the table counts every trial."""
import numpy as np
import pandas as pd
import pytest

from locolab import exp_gaps as eg, kinesthetic, logs, paths, snake_worlds as sw
from locolab import operator as op
from locolab.runner import outputs_for


@pytest.mark.parametrize("task_id,width_cm", [("pinch-replayed", 8), ("flop-re-recorded", 4)])
def test_slice_regenerates_committed_rows(tmp_path, task_id, width_cm):
    out = outputs_for(eg.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in eg.tasks(False) if t["id"] == task_id), "widths_cm": [width_cm], "trials": 1}
    eg.run(task, out)
    fresh = logs.read_table(out.data / f"{task_id}.parquet")
    committed = logs.read_table(paths.DATA / eg.NAME / f"{task_id}.parquet")
    want = committed[(committed.width_cm == width_cm) & (committed.trial == 1)].reset_index(drop=True)
    pd.testing.assert_frame_equal(fresh, want)


def test_every_task_covers_every_width_and_trial():
    df = eg.load()
    assert len(df) == len(eg.tasks(False)) * len(eg.WIDTHS_CM) * eg.TRIALS
    assert not df.duplicated(["approach", "variant", "width_cm", "trial"]).any()
    assert set(df.variant) == set(eg.VARIANTS)
    # a success has every module past the far edge; a trial in the trench is never one
    assert (df[df.success].min_x_m > df[df.success].width_cm / 100).all()
    assert not (df.success & df.fell_in).any()
    # the world is larger than any motion travels: nobody reached the far side round the trench's end
    assert not df.off_platforms.any()


def test_operator_over_a_gap_waits_for_the_tail_past_its_far_edge():
    obs = op.Obs(head_x=0.4, tail_x=0.14, head_z=0.03, min_z=0.02)
    assert op.is_over("beam", obs)                                  # past the beam's far face + 4 cm
    assert not op.is_over("beam", obs, far_face_x_m=0.12)          # not past a 12 cm gap's edge
    assert op.is_over("beam", obs, far_face_x_m=0.05)


def test_record_over_a_gap_is_for_the_beam_approaches_only():
    with pytest.raises(ValueError, match="obstacle must be 'beam'"):
        kinesthetic.record("ledge", "pinch", 1, gap_m=0.1)


def test_the_gap_world_is_larger_than_a_recording_travels():
    """Platforms wider than 0.1 m/s for 180 s each way: the far side is reached only across the trench."""
    m = sw.gap_model(0.2)
    ids = sw.Ids(m)
    for g in (ids.floor, ids.obstacle):
        assert 2 * m.geom_size[g][0] >= 0.1 * 180 and m.geom_size[g][1] >= 0.1 * 180


def test_table_counts_widest_gap_and_trench_on_hand_made_rows(monkeypatch):
    rows = [{"approach": "pinch", "variant": eg.REPLAYED, "width_cm": w, "trial": k, "success": ok, "fell_in": not ok,
             "off_platforms": False}
            for w, wins in ((2.0, 5), (4.0, 4), (6.0, 2), (8.0, 4)) for k, ok in
            zip(range(1, 6), [True] * wins + [False] * (5 - wins))]
    rows += [{"approach": "flop", "variant": eg.RERECORDED, "width_cm": 2.0, "trial": k, "success": False,
              "fell_in": k == 1, "off_platforms": k == 1} for k in range(1, 6)]    # trial 1 left the platforms
    monkeypatch.setattr(eg, "load", lambda root=None: pd.DataFrame(rows))
    t = eg.gaps_table()
    assert list(t.approach) == ["flop", "pinch"]           # the paper's approach order
    pinch = t[t.approach == "pinch"].iloc[0]
    assert (pinch["2cm"], pinch["4cm"], pinch["6cm"], pinch["8cm"]) == ("5/5", "4/5", "2/5", "4/5")
    assert pinch.widest_4of5_cm == 8.0 and pinch.up_to_cm == 4.0 and pinch.fell_in == "5/20"
    flop = t[t.approach == "flop"].iloc[0]
    assert np.isnan(flop.widest_4of5_cm) and np.isnan(flop.up_to_cm) and flop.fell_in == "1/5"
    assert flop.left_platforms == 1 and pinch.left_platforms == 0


def test_unknown_variant_is_refused(tmp_path):
    out = outputs_for(eg.NAME, False, tmp_path)
    with pytest.raises(ValueError, match="unknown variant 'bridged'"):
        eg.run({"id": "pinch-bridged", "approach": "pinch", "variant": "bridged", "widths_cm": [4], "trials": 1}, out)


def test_missing_data_names_the_command(tmp_path):
    from locolab.errors import DataMissing
    with pytest.raises(DataMissing, match="regenerate gaps"):
        eg.load(tmp_path)


def test_tuned_rows_follow_from_the_chosen_numbers():
    """A tuned row regenerated from the committed choice (skipping the search): recorded on the width
    with the recording seeds, replayed with the trial seed."""
    committed = logs.read_table(paths.DATA / eg.NAME / "flop-tuned.parquet")
    params = logs.read_metadata(paths.DATA / eg.NAME / "flop-tuned.parquet")["params"]
    ref, _, _ = eg.exp_recording.record_until_up(eg.OBSTACLE, "flop", gap_m=0.04, params=params)
    row = eg.trial("flop", eg.TUNED, 4, 1, (ref["time_s"].to_numpy(), ref[eg.kl.JOINT_COLS].to_numpy()))
    want = committed[(committed.width_cm == 4) & (committed.trial == 1)].iloc[0]
    assert row["success"] == want.success and row["min_x_m"] == pytest.approx(want.min_x_m, abs=1e-9)


def test_search_starts_from_the_beams_numbers_and_rescores_its_first_candidate():
    first = eg.tune_candidates("pinch", 1)[0]
    beam = op.approach_params("beam", "pinch")
    assert first == {k: beam[k] for k in first}
    cands = eg.tune_candidates("pinch", eg.TUNE_BUDGET)
    assert len({tuple(sorted(c.items())) for c in cands}) == len(cands) == eg.TUNE_BUDGET
    _, log = eg.tune("pinch", budget=1)
    assert log[0]["score"] == eg.search("pinch").score.iloc[0]
