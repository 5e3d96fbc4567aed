"""Reduced trials: a regenerated slice equals the committed replays; Table II is built from them."""
import pandas as pd

from locolab import exp_reduced_trials as rt, logs, paths
from locolab.runner import outputs_for


def _first_trial_matches_committed(tmp_path, task_id):
    """Run the first trial of a task into tmp_path and compare it with the committed file's first row."""
    out = outputs_for(rt.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in rt.tasks(False) if t["id"] == task_id), "trials": 1}
    rt.run(task, out)
    fresh = logs.read_table(out.data / f"{task_id}.parquet")
    committed = logs.read_table(paths.DATA / rt.NAME / f"{task_id}.parquet")
    pd.testing.assert_frame_equal(fresh, committed.iloc[:1].reset_index(drop=True))
    return out.data / f"{task_id}.parquet"


def test_slice_regenerates_the_committed_first_trial(tmp_path):
    _first_trial_matches_committed(tmp_path, "beam-flop-refined")


def test_table2_counts_every_committed_replay():
    t2 = rt.table2()
    df = rt.load()
    assert len(t2) == 10
    for v in ("original", "reduced", "refined"):
        assert t2[f"{v}_trials"].sum() == (df.variant == v).sum() == 50
        assert t2[f"{v}_successes"].sum() == df[df.variant == v].success.sum()
    paper_rows = t2[t2.paper_original != ""]
    assert sorted(zip(paper_rows.obstacle, paper_rows.approach)) == sorted(rt.PAPER_PAIRS)


def test_quick_tasks_are_a_subset():
    quick = rt.tasks(True)
    assert {t["id"] for t in quick} <= {t["id"] for t in rt.tasks(False)}
    assert all(t["trials"] == 1 for t in quick)


def test_speedup_replays_regenerate_and_are_counted(tmp_path):
    assert rt.FAST == {"original-2x": 2.0, "original-5x": 5.0, "original-10x": 10.0}
    path = _first_trial_matches_committed(tmp_path, "beam-flop-original-5x")
    assert logs.read_metadata(path)["speedup"] == 5.0
    t = rt.speedup_table()
    df = rt.load()
    assert len(t) == 10
    for x, v in [(1, "original"), (2, "original-2x"), (5, "original-5x"), (10, "original-10x")]:
        assert t[f"trials_{x}x"].sum() == (df.variant == v).sum() == 50
        assert t[f"successes_{x}x"].sum() == df[df.variant == v].success.sum()


def test_reference_speeds_on_a_ramp_of_known_speed(monkeypatch):
    """Joint 5 ramps at 1 rad/s (20 Hz samples), the others stand still: the 99th-percentile speed is
    1 rad/s and the speed-up at the servo limit is the limit itself."""
    import numpy as np
    from locolab import kinesthetic_log as kl
    from locolab.snake_robot import SPEED_LIMIT_RAD_S
    t = np.arange(200) / 20.0
    th = np.zeros((200, 16))
    th[:, 5] = t * 1.0
    th[100:, 7] = 0.5 * (t[100:] - t[100])       # slower: never the fastest joint
    monkeypatch.setattr(kl, "load_reference", lambda o, a, root=None: (t, th))
    f = rt.reference_speed_frame()
    assert len(f) == 10
    assert np.allclose(f["p99_joint_speed_rad_s"], 1.0)
    assert np.allclose(f["speedup_at_limit"], SPEED_LIMIT_RAD_S)
