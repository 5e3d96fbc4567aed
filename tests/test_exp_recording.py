"""The recording experiment: one task regenerated from scratch gives the committed files byte for byte;
the committed data holds together (manifest, schema, Table I from the trial outcomes)."""
import locolab  # noqa: F401
import numpy as np
import pytest

from locolab import exp_recording as er, kinesthetic_log as kl, logs, manifest, paths, runner

TASK = "beam-flop"          # the shortest recording


@pytest.fixture(scope="module")
def committed():
    if not kl.summary_path().exists():
        pytest.skip("no committed recording data")
    return kl.load_summary()


@pytest.mark.parametrize("task", [TASK, "ledge-pinch"])     # ledge-pinch: tuned by the stricter search
def test_regenerating_one_task_reproduces_the_committed_files(tmp_path, committed, task):
    summaries = runner.regenerate("recording", only=[task], root=tmp_path)
    assert len(summaries) == 1
    o, a = task.split("-", 1)
    new = [kl.reference_path(o, a, tmp_path)] + [kl.trial_path(o, a, k, tmp_path) for k in range(1, 6)]
    old = [kl.reference_path(o, a)] + [kl.trial_path(o, a, k) for k in range(1, 6)]
    for n, c in zip(new, old):
        assert manifest.sha256(n) == manifest.sha256(c), f"{c.name} differs when regenerated"
    got = [t["success"] for t in summaries[0]["trials"]]
    want = committed[(committed.obstacle == o) & (committed.approach == a)].sort_values("trial").success.tolist()
    assert got == want


def test_committed_data_is_complete_and_in_the_manifest(committed):
    assert manifest.verify(experiment="recording") == []
    assert len(committed) == 50
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            t, th = kl.load_reference(o, a)
            assert th.shape[1] == 16 and 60.0 - 0.1 <= t[-1] <= 180.0
            assert np.allclose(np.diff(t), 0.05, atol=1e-4)
            df = kl.load_trial(o, a, 1)
            # the commands of a trial are the reference, sample by sample
            n = min(len(df), len(t))
            assert np.allclose(df[kl.CMD_COLS].to_numpy()[:n], th[:n], atol=1e-6)
    size = sum(p.stat().st_size for p in kl.data_dir().rglob("*.parquet"))
    assert size < 60e6


def test_table1_counts_the_trial_outcomes(committed):
    t1 = er.table1()
    assert list(t1.columns) == ["obstacle", "approach", "successes", "trials", "paper_successes", "paper_trials"]
    assert len(t1) == 10 and t1.trials.sum() == 50
    for r in t1.itertuples():
        m = [logs.read_metadata(kl.trial_path(r.obstacle, r.approach, k))["success"] for k in range(1, 6)]
        assert r.successes == sum(m)
    assert tuple(t1[["paper_successes", "paper_trials"]].sum()) == (46, 49)


def test_trial_summary_holds_the_variation(committed):
    for col in ("dx_m", "dy_m", "yaw_deg", "friction_scale", "kp_scale", "latency_s"):
        assert col in committed.columns
    assert committed.seed.nunique() == 50
    assert (committed.friction_scale.between(0.85, 1.15)).all() and (committed.latency_s.between(0, 0.05)).all()


def test_motion_check_reads_the_committed_logs(committed):
    m = er.motion_frame()
    assert len(m) == 10 and list(m.columns) == ["obstacle", "approach", "turns_about_axis_t1", "round_the_end"]
    row = {(r.obstacle, r.approach): r for r in m.itertuples()}
    # the progressions carry the body over with bending waves: it hardly turns about its own axis
    for o in kl.OBSTACLES:
        assert abs(row[(o, "head_to_tail")].turns_about_axis_t1) < 1.5
    assert abs(row[("beam", "roll")].turns_about_axis_t1) >= 3.0      # roll rolls


# This check found that on the first, 3 m beam the beam roll and beam pinch snakes went round its end in
# all five trials; the beam is now 20 m long (snake_worlds.BEAM_LENGTH_M), and no trial may go round it.
@pytest.mark.parametrize("approach", kl.APPROACHES)
def test_no_beam_trial_goes_round_the_beam(approach):
    m = er.motion_frame()
    r = m[(m.obstacle == "beam") & (m.approach == approach)].iloc[0]
    assert r.round_the_end == "0/5", (approach, r.round_the_end)
