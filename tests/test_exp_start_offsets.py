"""Start offsets (beyond the paper): a regenerated slice equals the committed replays; the common start
pose is Table I (original) and Table II (refined) again; the start pose is where the condition says;
the table's tolerated ranges."""
import pandas as pd
import pytest

from locolab import exp_reduced_trials as rt, exp_start_offsets as so, kinesthetic_log as kl, logs, paths, replay
from locolab import snake_worlds as sw
from locolab.runner import outputs_for


def test_slice_regenerates_committed_rows(tmp_path):
    out = outputs_for(so.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {**next(t for t in so.tasks(False) if t["id"] == "ledge-pinch"), "conditions": [[7.0, 0.0], [3.0, -10.0]],
            "variants": ["original", "refined"], "trials": 1}
    so.run(task, out)
    fresh = logs.read_table(out.data / "ledge-pinch.parquet")
    committed = logs.read_table(paths.DATA / so.NAME / "ledge-pinch.parquet")
    want = committed[(committed.trial == 1)
                     & (((committed.gap_cm == 7) & (committed.yaw_deg == 0))
                        | ((committed.gap_cm == 3) & (committed.yaw_deg == -10)))].reset_index(drop=True)
    pd.testing.assert_frame_equal(fresh, want)


def test_common_start_pose_reproduces_tables_1_and_2():
    df = so.load()
    nominal = df[(df.gap_cm == so.NOMINAL_GAP_CM) & (df.yaw_deg == 0)]
    table = rt.load()                       # original (Table I's trials), reduced and refined
    merged = nominal.merge(table, on=["obstacle", "approach", "variant", "trial"], suffixes=("", "_t"))
    assert len(merged) == len(nominal) == len(kl.OBSTACLES) * len(kl.APPROACHES) * len(so.VARIANTS) * so.TRIALS
    assert (merged.seed == merged.seed_t).all()
    assert (merged.success == merged.success_t).all()


def test_every_task_covers_every_condition_variant_and_trial():
    df = so.load()
    assert len(df) == len(so.tasks(False)) * len(so.conditions()) * len(so.VARIANTS) * so.TRIALS
    assert not df.duplicated(["obstacle", "approach", "variant", "gap_cm", "yaw_deg", "trial"]).any()


@pytest.mark.parametrize("gap_cm,yaw_deg", [(1.0, 0.0), (12.0, 0.0), (3.0, 20.0), (3.0, -20.0)])
def test_start_pose_is_at_the_conditions_gap(gap_cm, yaw_deg):
    seed = 3001
    v = so.offset_variation(seed, gap_cm, yaw_deg)
    base = replay.variation(seed)
    assert v["yaw_deg"] == pytest.approx(base["yaw_deg"] + yaw_deg)
    s = replay.Slave("beam", v)
    gap = sw.obstacle_gap_m(s.model, s.data)
    # the trial's own dx (within +-1 cm) comes on top of the condition's gap
    assert gap == pytest.approx(gap_cm / 100 - base["dx_m"], abs=1e-6)
    # the heading is the body's: the head-to-tail direction turned by the total yaw
    head = s.data.xpos[s.model.body("link_00").id][:2]
    tail = s.data.xpos[s.model.body("link_16").id][:2]
    d = tail - head
    import math
    assert math.degrees(math.atan2(-d[0], d[1])) == pytest.approx(v["yaw_deg"], abs=1e-6)


def test_tolerated_range_is_contiguous_around_the_nominal():
    assert so.tolerated([1, 2, 3, 4, 5, 7], [5, 1, 5, 4, 2, 5], [5] * 6, 3) == "3..4"
    assert so.tolerated([1, 2, 3], [5, 5, 5], [5] * 3, 3) == "1..3"
    assert so.tolerated([-5, 0, 5], [5, 3, 5], [5] * 3, 0) == "-"


def test_bad_variant_is_refused():
    with pytest.raises(ValueError, match="variant"):
        so.command("beam", "flop", "reduced-twice", None)


def test_gap_and_heading_conditions_include_the_common_pose_once():
    c = so.conditions()
    assert c.count((so.NOMINAL_GAP_CM, 0.0)) == 1 and len(set(c)) == len(c)
    assert so.NOMINAL_GAP_CM == pytest.approx(sw.START_GAP_M * 100)


def test_load_without_data_names_the_command(tmp_path):
    from locolab.errors import DataMissing
    with pytest.raises(DataMissing, match="regenerate start-offsets"):
        so.load(tmp_path)


def test_final_poses_titles_follow_the_committed_outcomes():
    fig = so.final_poses("ledge", "flop", [3.0, 9.0])
    if fig is None:
        pytest.skip("no offscreen GL")
    df = so.load()
    want = [bool(df[(df.obstacle == "ledge") & (df.approach == "flop") & (df.variant == "original") & (df.gap_cm == g)
                    & (df.yaw_deg == 0) & (df.trial == 1)].success.iloc[0]) for g in (3.0, 9.0)]
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert [t.endswith("success") for t in titles] == want and len(titles) == 2
