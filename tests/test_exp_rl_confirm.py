"""Experiment rl-confirm: fresh seeds of ppow2trail30e6p judged by rl-unseen's rule fixed in advance."""
import pytest

from locolab import exp_rl_aim as ra, exp_rl_confirm as rc, exp_rl_lag, exp_rl_unseen as ru, logs
from locolab.errors import DataMissing
from _close import assert_close, check_regenerated_rollouts, check_trained_slice, need, quick_validation


def test_fresh_seeds_are_new_and_trained_as_rl_lag_trains_them():
    used = {int(c.split("-s")[1]) for c in exp_rl_lag.TRAINED if c.split("-")[0] == rc.PREFIX}
    assert used == set(range(8)) and not used & set(rc.FRESH_SEEDS)
    assert rc.COMMITTED == tuple(f"{rc.PREFIX}-s{s}" for s in range(8))
    train = [t for t in rc.tasks(False) if "algo" in t]
    assert [t["id"] for t in train] == list(rc.POLICIES)
    assert all(t["hp"] == exp_rl_lag.train_hp(rc.PREFIX) and t["steps"] == 1_000_000 for t in train)
    ev = [t for t in rc.tasks(False) if "algo" not in t]
    assert [t["id"] for t in ev] == [f"{c}-{s}" for c in rc.POLICIES for s in ("x", "path")]
    assert rc.tasks(True) == ev[:1]


def test_an_evaluation_before_its_training_names_the_missing_model(tmp_path):
    with pytest.raises(DataMissing, match=r"ppow2trail30e6p-s8\.zip: missing; train it first"):
        rc.policy("ppow2trail30e6p-s8", tmp_path)


@pytest.mark.parametrize("task", [rc.POLICIES[0], rc.POLICIES[-1]])
def test_trained_slice_matches_committed_run(tmp_path, task):
    check_trained_slice(tmp_path, task, exp_rl_lag.train_hp(rc.PREFIX), rc.DATA, seed=int(task.split("-s")[1]))


def test_fresh_runs_are_complete_and_their_models_read_the_phase():
    for c in rc.POLICIES:
        run = logs.read_table(need(rc.DATA / f"{c}-run.parquet"))
        assert bool(run.complete.iloc[0]) and 1_000_000 <= int(run.steps.iloc[0]) < 1_000_000 + 2048
    act = rc.policy(rc.POLICIES[0])
    assert act.phase_obs and not act.speed_obs and not act.corner_obs and act.omega == 0.2


def test_regenerated_task_matches_committed(tmp_path):
    """One fresh seed facing +x: 30 unseen paths and 4 test trajectories at 6 aims."""
    check_regenerated_rollouts(tmp_path, rc.NAME, rc.eval_tasks()[-2]["id"], rc.DATA,
                               (ra.VALIDATION_COLUMNS, ra.TEST_COLUMNS), kinds=("-validation", "-test"))


def test_quick_run_is_a_slice_of_the_committed_one(tmp_path):
    """--quick: the first fresh seed facing +x at the first two aims on the first two paths."""
    new, old, out = quick_validation(tmp_path, rc.NAME, rc.DATA, rc.tasks(True)[0]["id"])
    assert sorted(new.path.unique()) == [0, 1]
    assert_close(new, old[old.path.isin([0, 1])].reset_index(drop=True))
    test = ra.read(out.data / f"{rc.tasks(True)[0]['id']}-test.parquet", ra.TEST_COLUMNS)
    committed = ra.read(rc.DATA / f"{rc.tasks(True)[0]['id']}-test.parquet", ra.TEST_COLUMNS)
    keep = committed[(committed.trajectory == "0") & committed.aim_m.isin(ra.AIMS_M[:2])]
    assert_close(test.drop(columns="chosen"), keep.drop(columns="chosen").reset_index(drop=True))


def test_table_is_the_rule_over_the_committed_rollouts():
    need(rc.DATA / f"{rc.eval_tasks()[-1]['id']}-test.parquet")
    t = rc.confirm_table()
    assert list(zip(t.start, t.seeds_set)) == [("x", "fresh"), ("x", "committed"), ("path", "fresh"),
                                               ("path", "committed")]
    for r in t.itertuples():
        p = rc.pairs(r.start) if r.seeds_set == "fresh" else rc.committed_pairs(r.start)
        assert len(p) == r.seeds * len(ra.AIMS_M) and r.seeds == (6 if r.seeds_set == "fresh" else 8)
        assert r.unseen_under_bars == p.under_bars.max()
        row = p[(p.controller == r.chosen) & (p.aim_m == r.chosen_aim_m)]
        assert len(row) == 1 and row.test_below_paper.item() == r.test_below_paper
        assert 0 <= r.seeds_all_four <= r.seeds and r.seeds_sum <= 4 * r.seeds
    x = rc.pairs("x")
    v = ra.load_runs(rc.NAME, [t for t in rc.eval_tasks() if t["start"] == "x"], "validation")
    assert set(v.spec) == {ra.spec_text(s) for s in ru.unseen_paths()}
    for c, g in v.groupby("controller"):
        assert ra.read(rc.DATA / f"{c}-x-test.parquet", ra.TEST_COLUMNS).query("chosen").aim_m.unique() == [ra.choose_aim(g)]
    committed = ru.pairs("x")
    assert rc.committed_pairs("x").under_bars.sum() == committed[committed.controller.isin(rc.COMMITTED)].under_bars.sum()
    s = rc.per_seed()
    assert len(s) == 2 * len(rc.POLICIES) and (s[s.start == "x"].test_below_paper.sum()
                                               == t[(t.start == "x") & (t.seeds_set == "fresh")].seeds_sum.item())
    assert x.test_below_paper.between(0, 4).all()
    curve = logs.read_table(rc.DATA / f"{rc.POLICIES[1]}-curve.parquet")
    last = curve[(curve.step > 900_000) & (curve.step <= 1_000_000)].ep_rew_mean.mean()      # of 10^6 steps
    r = s[(s.start == "x") & (s.controller == rc.POLICIES[1])].iloc[0]
    assert r.reward_at_1e6 == pytest.approx(last) and r.learned == (last > -100.0)


def test_seed_plot_shows_every_seed_at_its_own_aim():
    need(rc.DATA / f"{rc.eval_tasks()[-1]['id']}-test.parquet")
    fig = rc.plot_seeds()
    for ax, s in zip(fig.axes, rc.STARTS):
        committed, fresh = (line.get_xydata() for line in ax.get_lines())
        assert len(committed) == 8 and len(fresh) == 6
        each = ru.best_of_each(rc.pairs(s))
        assert sorted(map(tuple, fresh)) == sorted(zip(each.under_bars, each.test_below_paper))
