"""Experiment rl-unseen: rl-aim's policies chosen on validation paths at angles off the training grid."""
import numpy as np
import pytest

from locolab import exp_rl_aim as ra, exp_rl_unseen as ru, snake_tracking as st
from _close import assert_close, check_regenerated_rollouts, need, quick_validation


def test_unseen_paths_are_off_the_test_angles_and_drawn_as_declared():
    ps = ru.unseen_paths()
    assert ps == ru.unseen_paths()                                   # seeded
    assert len(ps) == ru.N_STRAIGHT + ru.N_TURNS
    assert all(len(p) == 1 for p in ps[:ru.N_STRAIGHT])
    assert all(len(p) in ru.PIECES for p in ps[ru.N_STRAIGHT:])
    angles = np.array([a for p in ps for a, _ in p])
    assert np.abs(angles).max() <= ru.ANGLE_LIMIT_DEG
    assert np.min(np.abs(np.abs(angles) - 22.5)) >= ru.EXCLUDE_DEG
    assert np.mean(np.isin(angles, st.TRAIN_ANGLES_DEG)) < 0.1        # mostly off the training grid
    assert {round(sum(l for _, l in p), 6) for p in ps} <= {round(l, 6) for l in st.TRAIN_LENGTHS_M}
    for p in ps:
        st.check_trajectory(p)
    assert not any(p == t for p in ps for t in st.TEST_TRAJECTORIES.values())


def test_angle_is_drawn_again_near_a_test_angle():
    class _rng:
        def __init__(self, values):
            self.values = iter(values)

        def uniform(self, lo, hi):
            return next(self.values)
    assert ru._angle(_rng([22.4, -20.1, 19.9])) == 19.9             # 0.1 and 2.4 deg from +-22.5: drawn again
    assert ru._angle(_rng([-25.04])) == -25.0


def test_regenerated_task_matches_committed(tmp_path):
    """One policy facing along the path: 30 paths at 6 aims."""
    check_regenerated_rollouts(tmp_path, ru.NAME, "ppow2trail30e6-s2-path", ru.DATA, ra.VALIDATION_COLUMNS,
                               kinds=("-validation",))


def test_quick_run_is_a_slice_of_the_committed_one(tmp_path):
    """--quick: the first policy facing +x at the first two aims on the first two paths, into the scratch folder."""
    new, old, _ = quick_validation(tmp_path, ru.NAME, ru.DATA, ru.tasks(True)[0]["id"])
    assert sorted(new.path.unique()) == [0, 1]
    assert_close(new, old[old.path.isin([0, 1])].reset_index(drop=True))


def test_table_is_the_rule_over_the_committed_rollouts():
    need(ru.DATA / f"{ru.tasks(False)[-1]['id']}-validation.parquet")
    v = ru.load()
    assert len(v) == len(ra.TURN_POLICIES) * len(ru.STARTS) * len(ra.AIMS_M) * (ru.N_STRAIGHT + ru.N_TURNS)
    assert set(v.spec) == {ra.spec_text(p) for p in ru.unseen_paths()}
    t = ru.unseen_table().set_index("start")
    for s, x in ru.STARTS.items():
        p = ru.pairs(s)
        assert len(p) == len(ra.TURN_POLICIES) * len(ra.AIMS_M) and (p.paths == ru.N_STRAIGHT + ru.N_TURNS).all()
        mine = v[v.start == s]
        best = mine.groupby(["controller", "aim_m"]).under_bars.sum().max()
        r = t.loc[s]
        assert r.unseen_under_bars == best
        test = ra.load_test(chosen_only=False, experiment=x)
        chosen = test[(test.controller == r.chosen) & (test.aim_m == r.chosen_aim_m)]
        assert len(chosen) == 4 and r.test_below_paper == chosen.below_paper.sum()
        old = ra.choose_policy(experiment=x)
        assert (r.old_chosen, r.old_chosen_aim_m, r.old_test_below_paper) == (
            old.controller, old.aim_m, old.test_below_paper)
        each = ru.per_policy(s)
        assert len(each) == len(ra.TURN_POLICIES)
        for c, g in mine.groupby("controller"):
            assert each.set_index("controller").loc[c, "aim_m"] == ra.choose_aim(g)
        assert r.policies_sum == each.test_below_paper.sum() and -1 <= r.rho_unseen <= 1


def test_off_grid_gap_is_the_share_of_each_kind_of_path():
    need(ru.DATA / f"{ru.tasks(False)[-1]['id']}-validation.parquet")
    g = ru.off_grid_gap("x")
    assert list(g.kind) == ["straight", "turns"] * 2
    assert (g.n_pairs.iloc[:2] == len(ra.TURN_POLICIES) * len(ra.AIMS_M)).all() and (g.n_pairs.iloc[2:] < g.n_pairs.iloc[0]).all()
    v = ru.load()
    straight = v[(v.start == "x") & (v.path < ru.N_STRAIGHT)]
    assert g.unseen_angles_under_bars.iloc[0] == pytest.approx(straight.under_bars.mean())
    old = ra.load_validation()
    assert g.training_angles_end.iloc[1] == pytest.approx((old[old.path >= ra.N_STRAIGHT].cause == "end").mean())
    shares = g.filter(like="_angles_").to_numpy()
    assert ((0 <= shares) & (shares <= 1)).all()


def test_first_turn_is_the_side_of_the_first_piece_off_zero():
    assert ru.first_turn([(0.0, 1.0), (-15.0, 1.0), (30.0, 1.0)]) == "right"
    assert ru.first_turn([(12.5, 1.0)]) == "left" and ru.first_turn([(0.0, 2.0)]) == "none"


def test_turn_side_counts_every_unseen_path_once_per_start():
    need(ru.DATA / f"{ru.tasks(False)[-1]['id']}-validation.parquet")
    s = ru.turn_side()
    sides = [ru.first_turn(p) for p in ru.unseen_paths()]
    for start in ru.STARTS:
        g = s[s.start == start].set_index("first_turn")
        assert g.paths.sum() == len(sides) and g.loc["right", "paths"] == sides.count("right")
    v = ru.load()
    right = v[(v.start == "x") & v.path.isin([i for i, x in enumerate(sides) if x == "right"])]
    assert s[(s.start == "x") & (s.first_turn == "right")].under_bars.item() == pytest.approx(right.under_bars.mean())
