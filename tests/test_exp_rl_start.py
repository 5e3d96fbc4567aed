"""Experiment rl-start: rl-aim's procedure with the robot starting along its path's first piece."""
import pandas as pd
import pytest

from locolab import exp_rl_aim as ra, exp_rl_lag, exp_rl_start as rs, snake_tracking as st
from _close import assert_close, check_regenerated_rollouts, need, quick_outputs


def test_regenerated_policy_matches_committed(tmp_path):
    """One policy's whole task (60 validation rollouts, the choice, 24 test rollouts) regenerated."""
    check_regenerated_rollouts(tmp_path, rs.NAME, "ppow2trail30e6-s2", rs.DATA,
                               (ra.VALIDATION_COLUMNS, ra.TEST_COLUMNS), kinds=("-validation", "-test"))


def test_a_path_that_starts_along_x_gives_rl_aims_rollouts_and_the_others_differ():
    """Where the first piece lies along +x (0 deg, the combined path) the start is rl-aim's, and so is every
    rollout; the validation paths all start off +x, and every one of their rollouts differs."""
    need(rs.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    keys = ["controller", "aim_m", "path"]
    a, s = ra.load_validation().set_index(keys), ra.load_validation(experiment=rs.NAME).set_index(keys)
    assert list(s.index) == list(a.index) and (s.spec == a.spec).all()
    assert all(p[0][0] != 0.0 for p in ra.validation_paths())
    assert (s.max_err_y_m != a.max_err_y_m).all()
    keys = ["controller", "aim_m", "trajectory"]
    ta = ra.load_test(chosen_only=False).set_index(keys)
    ts = ra.load_test(chosen_only=False, experiment=rs.NAME).set_index(keys)
    same = ts.index.get_level_values("trajectory").isin(["0", "combined"])
    assert list(ts.index) == list(ta.index)
    cols = ["steps", "cause", "max_err_x_m", "max_err_y_m"]
    pd.testing.assert_frame_equal(ts.loc[same, cols], ta.loc[same, cols])
    assert (ts.loc[~same, "max_err_y_m"] != ta.loc[~same, "max_err_y_m"]).all()


def test_table_is_the_committed_choices_beside_rl_aims():
    need(rs.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    t = rs.start_table()
    val, every = ra.load_validation(experiment=rs.NAME), ra.load_test(chosen_only=False, experiment=rs.NAME)
    assert list(t.controller) == list(ra.TURN_POLICIES)
    x = ra.aim_table().set_index("controller")
    for r in t.itertuples():
        assert r.chosen_aim_m == ra.choose_aim(val[val.controller == r.controller])
        e = every[every.controller == r.controller]
        assert r.test_below_paper == int(e[e.aim_m == r.chosen_aim_m].below_paper.sum())
        assert r.trained_aim_below_paper == int(e[e.aim_m == exp_rl_lag.trail_of(r.controller)].below_paper.sum())
        assert r.best_aim_below_paper == e.groupby("aim_m").below_paper.sum().max()
        assert r.facing_x_chosen_aim_m == x.loc[r.controller, "chosen_aim_m"]
        assert r.facing_x_test_below_paper == x.loc[r.controller, "test_below_paper"]


def test_quick_run_is_a_slice_of_the_committed_one(tmp_path):
    """--quick: the first policy at the first two aims and on -22.5 deg only, into the scratch folder."""
    task = ra.TURN_POLICIES[0]
    committed = need(rs.DATA / f"{task}-test.parquet")
    out = quick_outputs(tmp_path, rs.NAME, committed)
    quick = ra.read(out.data / f"{task}-test.parquet", ra.TEST_COLUMNS)
    assert list(quick.trajectory) == [rs.QUICK_TRAJECTORY] * 2 and list(quick.aim_m) == list(ra.AIMS_M[:2])
    old = ra.read(committed, ra.TEST_COLUMNS)
    old = old[(old.trajectory == rs.QUICK_TRAJECTORY) & old.aim_m.isin(ra.AIMS_M[:2])].reset_index(drop=True)
    cols = ["aim_m", "trajectory", "steps", "cause", "max_err_x_m", "max_err_y_m"]
    assert_close(quick[cols], old[cols])
    new_val = ra.read(out.data / f"{task}-validation.parquet", ra.VALIDATION_COLUMNS)
    assert quick.chosen.sum() == 1 and quick[quick.chosen].aim_m.item() == ra.choose_aim(new_val)
    assert st.TEST_TRAJECTORIES[rs.QUICK_TRAJECTORY][0][0] != 0.0      # a trajectory where the start differs


def test_start_errors_are_the_committed_rollouts_of_both_experiments():
    """start_errors over the whole run: from each start, the maxima of the committed test rollout (rl-aim facing
    +x, rl-start along the path); start_summary reads them back."""
    need(rs.DATA / "ppow2trail30e6-s2-test.parquet")
    df = rs.start_errors("ppow2trail30e6-s2", 0.01, "-22.5", seconds=1e3)
    summary = rs.start_summary(df).set_index("start")
    for start, exp in (("x", ra.NAME), ("path", rs.NAME)):
        t = ra.load_test(chosen_only=False, experiment=exp)
        r = t[(t.controller == "ppow2trail30e6-s2") & (t.aim_m == 0.01) & (t.trajectory == "-22.5")].iloc[0]
        assert summary.loc[start, "max_abs_e_x_m"] == pytest.approx(r.max_err_x_m, abs=1e-6)
        assert summary.loc[start, "max_abs_e_y_m"] == pytest.approx(r.max_err_y_m, abs=1e-6)
        g = df[df.start == start]
        assert summary.loc[start, "t_of_max_e_y_s"] in set(g.t_s) and g.t_s.is_monotonic_increasing
    assert list(summary.index) == list(st.STARTS)


def test_runs_table_puts_each_runs_reward_beside_its_counts_from_both_starts():
    need(rs.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    runs = ("ppow2trail30e6-s2", "ppow2trail30e6x2-s1", "ppow2trail30e6h-s0")
    x, p = ra.aim_table(), rs.start_table()
    t = rs.runs_table(runs, x, p).set_index("controller")
    assert list(t.index) == list(runs)
    x, p = x.set_index("controller"), p.set_index("controller")
    r = exp_rl_lag.reward_at(runs).set_index("controller")
    for c in runs:
        assert t.loc[c, "reward_at_1e6"] == r.loc[c, "reward_at_1e6"]
        for col in ("chosen_aim_m", "test_below_paper", "trained_aim_below_paper", "best_aim_below_paper"):
            assert t.loc[c, col] == x.loc[c, col] and t.loc[c, f"{col}_path_start"] == p.loc[c, col]
    assert pd.isna(t.loc["ppow2trail30e6-s2", "reward_at_2e6"]) and t.loc["ppow2trail30e6x2-s1", "reward_at_2e6"] < 0


def test_family_report_sums_each_prefix_and_keeps_one_familys_error_rows():
    need(rs.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    runs = ("ppow2trail30e6-s0", "ppow2trail30e6-s1", "ppow2trail30e6h-s0", "ppow2trail30e6h-s1")
    aim, start = ra.aim_table(), rs.start_table()
    per, sums, rows = rs.family_report(runs, exp_rl_lag.errors(), "ppow2trail30e6h", aim, start)
    pd.testing.assert_frame_equal(per, rs.runs_table(runs, aim, start))
    assert list(sums.family) == ["ppow2trail30e6", "ppow2trail30e6h"]
    assert sums.test_below_paper.tolist() == [int(per.test_below_paper[:2].sum()), int(per.test_below_paper[2:].sum())]
    assert sorted(set(rows.controller)) == ["ppow2trail30e6h-s0", "ppow2trail30e6h-s1", "ppow2trail30e6h-s2",
                                            "ppow2trail30e6h-s3"] and len(rows) == 16
