"""Robust lift (beyond the paper): a regenerated tuning slice equals the committed rows; the committed
choice is the tuning's best; tuning and evaluation seeds are what they claim; the choice rule."""
import pandas as pd

from locolab import exp_recording, exp_robust_lift as rl, exp_start_offsets as so, logs, paths
from locolab.runner import outputs_for


def test_tuning_slice_regenerates_committed_rows(tmp_path):
    out = outputs_for(rl.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in rl.tasks(False) if t["id"] == "flop"), "scales": [1.2], "conditions": [[7.0, 0.0]],
            "tuning_trials": 1, "trials": 0}
    rl.run(task, out)
    fresh = logs.read_table(out.data / "flop.parquet")
    committed = logs.read_table(paths.DATA / rl.NAME / "flop.parquet")
    want = committed[(committed.phase == "tuning") & (committed.pitch_scale == 1.2) & (committed.gap_cm == 7.0)
                     & (committed.yaw_deg == 0) & (committed.trial == 1)].reset_index(drop=True)
    pd.testing.assert_frame_equal(fresh, want)


def test_committed_choice_is_the_best_tuning_scale_and_is_evaluated_on_table1_seeds():
    df = rl.load()
    trial_seeds = {exp_recording.trial_seed("ledge", a, k) for a in rl.APPROACHES for k in range(1, 6)}
    for a in rl.APPROACHES:
        g = df[df.approach == a]
        tun, ch = g[g.phase == "tuning"], g[g.phase == "chosen"]
        scores = tun.groupby("pitch_scale").success.sum().to_dict()
        assert set(scores) == set(rl.SCALES)
        assert len(tun) == len(rl.SCALES) * len(so.conditions()) * rl.TUNING_TRIALS
        assert ch.pitch_scale.nunique() == 1 and ch.pitch_scale.iloc[0] == rl.choose(scores)
        assert logs.read_metadata(paths.DATA / rl.NAME / f"{a}.parquet")["chosen_pitch_scale"] == rl.choose(scores)
        assert len(ch) == len(so.conditions()) * rl.TRIALS and set(ch.seed) <= trial_seeds
        assert not set(tun.seed) & set(range(3000, 3200))          # tuning never sees a trial seed


def test_choice_prefers_most_successes_then_the_scale_nearest_one():
    assert rl.choose({0.9: 3, 1.0: 5, 1.1: 5, 1.2: 2}) == 1.0
    assert rl.choose({0.9: 5, 1.1: 5, 1.3: 4}) == 0.9
    assert rl.choose({1.0: 1, 1.2: 7}) == 1.2


def test_table_compares_on_the_same_start_poses():
    t = rl.lift_table()
    assert list(t.approach) == list(rl.APPROACHES)
    n = len(so.conditions()) * rl.TRIALS
    assert (t.recording_all.str.endswith(f"/{n}") & t.chosen_all.str.endswith(f"/{n}")).all()
