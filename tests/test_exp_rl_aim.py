"""Experiment rl-aim: rl-lag's policies aimed again after training, the aim chosen on validation paths."""
import math

import pandas as pd
import pytest

from locolab import exp_rl_aim as ra, exp_rl_lag, paper, snake_tracking as st
from locolab.errors import UsageError
from _close import assert_close, check_regenerated_rollouts, need, quick_validation


def test_validation_paths_come_from_the_training_draws_not_the_test():
    v = ra.validation_paths()
    assert v == ra.validation_paths() and len(v) == ra.N_STRAIGHT + ra.N_TURNS
    assert all(len(p) == 1 for p in v[:ra.N_STRAIGHT])                  # straight: one piece
    assert all(a in st.TRAIN_ANGLES_DEG for p in v for a, _ in p)
    assert all(any(math.isclose(sum(l for _, l in p), t) for t in st.TRAIN_LENGTHS_M) for p in v)
    assert not any(p == list(t) for p in v for t in st.TEST_TRAJECTORIES.values())
    assert ra.spec_text([(-15.0, 0.625), (15.0, 0.625)]) == "-15@0.625 / +15@0.625"


def test_bars_are_the_papers_maxima_averaged():
    xs, ys = zip(*paper.RL["max_errors_m"].values())
    assert ra.BAR_X_M == pytest.approx(sum(xs) / 4) and ra.BAR_Y_M == pytest.approx(sum(ys) / 4)
    assert ra.worst_over_bar(ra.BAR_X_M / 2, ra.BAR_Y_M, True) == pytest.approx(1.0)
    assert ra.worst_over_bar(0.0, 0.0, False) == ra.WORST_CAP
    assert ra.worst_over_bar(100.0, 0.0, True) == ra.WORST_CAP


def _val(rows):
    return pd.DataFrame(rows, columns=["aim_m", "under_bars", "worst_over_bar"])


def test_choose_aim_most_under_then_least_worst_then_smallest():
    # 0.02 has the most rollouts under both bars, though its worst errors are larger
    assert ra.choose_aim(_val([(0.0, True, 0.9), (0.0, False, 1.2), (0.02, True, 1.0), (0.02, True, 3.0)])) == 0.02
    # a tie in count: the smaller mean worst error
    assert ra.choose_aim(_val([(0.0, True, 1.0), (0.0, False, 2.0), (0.01, True, 1.0), (0.01, False, 1.5)])) == 0.01
    # a tie in both: the smaller aim
    assert ra.choose_aim(_val([(0.03, True, 1.0), (0.01, True, 1.0)])) == 0.01
    with pytest.raises(ValueError, match="no rows"):
        ra.choose_aim(_val([]))


@pytest.mark.parametrize("bad", [-0.01, float("nan"), 0.5, "far"])
def test_aimed_refuses_an_aim_outside_the_range(bad):
    with pytest.raises(UsageError, match="trail_m"):
        ra.aimed(lambda o: o, bad)


def test_policy_drops_the_trained_aim_and_aimed_sets_another():
    need(exp_rl_lag.paths.MODELS / exp_rl_lag.NAME / "ppow2trail30e6-s2.zip")
    p = ra.policy("ppow2trail30e6-s2")
    assert not isinstance(p, exp_rl_lag.trailing) and p.omega == 0.2
    a = ra.aimed(p, 0.01)
    assert a.trail_m == 0.01 and a.act is p and a.omega == 0.2


def test_regenerated_policy_matches_committed(tmp_path):
    """One policy's whole task (60 validation rollouts, the choice, 24 test rollouts) regenerated."""
    check_regenerated_rollouts(tmp_path, ra.NAME, "ppow2trail30e6-s2", ra.DATA,
                               (ra.VALIDATION_COLUMNS, ra.TEST_COLUMNS), kinds=("-validation", "-test"))


def test_table_is_the_committed_choices():
    need(ra.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    val, test, t = ra.load_validation(), ra.load_test(), ra.aim_table()
    everywhere = ra.load_test(chosen_only=False)
    assert test.equals(everywhere[everywhere.chosen].reset_index(drop=True))
    assert list(t.controller) == list(ra.TURN_POLICIES)
    assert len(val) == len(ra.TURN_POLICIES) * len(ra.AIMS_M) * (ra.N_STRAIGHT + ra.N_TURNS)
    for r in t.itertuples():
        v = val[val.controller == r.controller]
        assert r.chosen_aim_m == ra.choose_aim(v) and r.chosen_aim_m in ra.AIMS_M
        assert r.validation_under_bars == int(v[v.aim_m == r.chosen_aim_m].under_bars.sum())
        tt = test[test.controller == r.controller]
        assert list(tt.trajectory) == list(st.TEST_TRAJECTORIES) and (tt.aim_m == r.chosen_aim_m).all()
        assert r.test_below_paper == int(tt.below_paper.sum()) <= r.test_reached_end
        assert r.trained_trail_m == exp_rl_lag.trail_of(r.controller)
        every = everywhere[everywhere.controller == r.controller]
        assert sorted(every.aim_m.unique()) == list(ra.AIMS_M) and len(every) == 4 * len(ra.AIMS_M)
        per_aim = every.groupby("aim_m").below_paper.sum()
        assert r.best_aim_below_paper == per_aim.max() >= r.test_below_paper
        if per_aim.max() == 0:
            assert math.isnan(r.best_aim_m)
        else:
            assert per_aim[r.best_aim_m] == per_aim.max()
            assert (per_aim[per_aim.index < r.best_aim_m] < per_aim.max()).all()      # the smallest such aim
    # a rollout under both bars reached the end with both maxima within them
    u = val[val.under_bars]
    assert (u.cause == "end").all() and (u.max_err_x_m <= ra.BAR_X_M).all() and (u.max_err_y_m <= ra.BAR_Y_M).all()
    # at the aim it trained with (in the grid for every policy), a policy's test rollouts are rl-lag's own
    lag = exp_rl_lag.load().set_index(["controller", "trajectory"])
    at_trained = everywhere[everywhere.aim_m == everywhere.controller.map(exp_rl_lag.trail_of)]
    assert len(at_trained) == 4 * len(ra.TURN_POLICIES)
    for r in at_trained.itertuples():
        assert (r.cause, r.steps) == tuple(lag.loc[(r.controller, r.trajectory), ["cause", "steps"]])
        assert r.max_err_x_m == pytest.approx(lag.loc[(r.controller, r.trajectory), "max_err_x_m"], abs=1e-6)
        assert r.max_err_y_m == pytest.approx(lag.loc[(r.controller, r.trajectory), "max_err_y_m"], abs=1e-6)
    assert (t.trained_aim_below_paper == [int(lag.loc[c].below_paper.sum()) for c in t.controller]).all()


def test_quick_run_is_a_slice_of_the_committed_one(tmp_path):
    """--quick: the first policy at the first two aims, into the scratch folder; its validation rows are the
    committed ones at those aims, and the committed files are untouched."""
    task = ra.TURN_POLICIES[0]
    new, old, out = quick_validation(tmp_path, ra.NAME, ra.DATA, task)
    assert_close(new, old)
    quick = ra.read(out.data / f"{task}-test.parquet", ra.TEST_COLUMNS)
    assert list(quick.trajectory) == ["0", "0"] and list(quick.aim_m) == list(ra.AIMS_M[:2])
    assert quick.chosen.sum() == 1 and quick[quick.chosen].aim_m.item() == ra.choose_aim(new)


def test_choose_policy_takes_the_best_validation_pair_of_every_policy_and_aim():
    need(ra.DATA / f"{ra.TURN_POLICIES[-1]}-test.parquet")
    m = ra.validation_against_test()
    assert len(m) == len(ra.TURN_POLICIES) * len(ra.AIMS_M)
    every = ra.load_test(chosen_only=False)
    r = m.iloc[7]
    assert r.test_below_paper == every[(every.controller == r.controller) & (every.aim_m == r.aim_m)].below_paper.sum()
    c = ra.choose_policy()
    assert c.under_bars == m.under_bars.max()
    tied = m[m.under_bars == c.under_bars]
    assert c.worst_over_bar == tied.worst_over_bar.min()
    # the same rule as choose_aim's: on that policy's own rows it takes the same aim
    assert c.aim_m == ra.choose_aim(ra.load_validation().query(f"controller == '{c.controller}'"))
