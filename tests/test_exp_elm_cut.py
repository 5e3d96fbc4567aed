"""Experiment elm-cut: power cuts during ELM training (elm.EpisodeConfig.train_cuts), the sweep and its table."""
import numpy as np
import pytest

from locolab import errors, exp_elm, exp_elm_cut as ec
from locolab.elm import PHASES, EpisodeConfig, run_episode
from _close import check_elm_run, elm_seeds_used_elsewhere, elm_summary, need

SHORT = dict(H=12, B=0, seed=3, train1_s=1.0, train2_s=2.0, run_s=0.3, cut_s=0.5, recover_s=0.1, qpos_every=0)


def test_a_training_cut_goes_limp_pauses_learning_and_training_goes_on():
    log, _, info = run_episode(EpisodeConfig(train_cuts=(1.5,), **SHORT))
    t1 = info["t_phases"][0]
    t = log["time_s"].to_numpy(np.float64) - t1
    ph = log["phase"].to_numpy()
    cut = ph == PHASES["train_cut"]
    assert t[cut].min() == pytest.approx(1.5, abs=0.011) and t[cut].max() == pytest.approx(2.0, abs=0.011)
    assert set(ph[(t >= 1.0) & (t < 3.0)]) == {PHASES["train2"], PHASES["train_cut"]}   # phase 2 around the cut
    mse = log["mse"].to_numpy(np.float64)
    assert np.isnan(mse[cut]).all() and np.isfinite(mse[ph == PHASES["train2"]]).all()  # RLS paused, then on
    z = log["trunk_z_m"].to_numpy(np.float64)
    assert z[cut][-1] < z[cut][0] - 0.005          # limp servos: the trunk sinks during the cut


def test_no_cut_is_the_papers_episode():
    a, _, _ = run_episode(EpisodeConfig(**SHORT))
    b, _, _ = run_episode(EpisodeConfig(train_cuts=(), **SHORT))
    c, _, _ = run_episode(EpisodeConfig(train_cuts=(1.5,), **SHORT))
    assert a.equals(b) and not a.equals(c)
    assert "train_cuts" not in EpisodeConfig().to_dict()          # elm's committed configs stay as they were
    assert EpisodeConfig(train_cuts=(12,)).to_dict()["train_cuts"] == [12.0]


@pytest.mark.parametrize("cuts,match", [
    ([1.5], "tuple"), ((-0.1,), "does not fit"), ((2.8,), "does not fit"), (("1",), "finite number"),
    ((float("nan"),), "finite number"), ((True,), "finite number"), ((1.5, 1.7), "overlap"),
])
def test_bad_cuts_are_a_clear_error(cuts, match):
    with pytest.raises(errors.UsageError, match=match):
        run_episode(EpisodeConfig(train_cuts=cuts, **SHORT))


def test_a_cut_in_the_reference_window_or_with_the_stopping_rule_is_refused():
    with pytest.raises(errors.UsageError, match="reference cycle"):
        run_episode(EpisodeConfig(H=12, B=0, train_cuts=(5.0,)))       # phase 1's last 5 s: the teacher's cycle
    with pytest.raises(errors.UsageError, match="stop_mse"):
        run_episode(EpisodeConfig(H=12, B=0, train_cuts=(2.0,), stop_mse=1e-4))


def test_teacher_share_at_the_cut():
    assert np.isnan(ec.teacher_share_at(None))
    assert ec.teacher_share_at(2.0) == 1.0
    assert [round(ec.teacher_share_at(c), 6) for c in (11.0, 12.0, 17.0)] == [0.9, 0.8, 0.3]


def test_task_list():
    full = ec.tasks(False)
    ids = [t["id"] for t in full]
    n_late = len(ec.LATE_S) * len(ec.LATE_SEEDS)
    assert len(ids) == len(set(ids)) == len(ec.CUTS) * len(ec.SEEDS) + len(ec.REPORTED_SEEDS) + n_late
    assert sum("train_cuts" not in t for t in full) == len(ec.SEEDS) + n_late  # the paper's training
    late = [t for t in full if t["id"].startswith("late")]
    assert len(late) == n_late and all(t["cut"] == "none" and t["run_s"] == 30.0 + t["late_s"] for t in late)
    assert ec.LATE_S[0] == 0.0 and max(ec.LATE_S) < 1 / exp_elm.FREQ_HZ       # within one gait period
    full = [t for t in full if not t["id"].startswith("late")]
    rep = [t for t in full if t["seed"] in ec.REPORTED_SEEDS]
    assert {t["cut"] for t in rep} == {ec.CHOSEN} and {t["seed"] for t in rep} == set(exp_elm.SWEEPS["trot"]["seeds"])
    assert not elm_seeds_used_elsewhere("elm-cut") & set(ec.SEEDS)     # its exploration 800-919 included
    assert not set(ec.REPORTED_SEEDS) & set(ec.SEEDS)
    for t in full:
        at = ec.CUTS[t["cut"]]
        assert t.get("train_cuts") == (None if at is None else [at])
        EpisodeConfig(train1_s=t["train_s"], train2_s=t["train_s"], train_cuts=tuple(t.get("train_cuts", ())))
    quick = ec.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


@pytest.mark.parametrize("task_id", ["p2+2s-s921", "none-s922", "p2+2s-s4", "late235ms-s306"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, ec.NAME, task_id, ec.DATA)


def test_summary_rates_and_table_are_the_runs():
    s = elm_summary(ec)
    r = ec.rates(s)
    assert list(r["cut"]) == list(ec.CUTS)
    fresh = ec.training_runs(s)
    fresh = fresh[fresh["seed"].isin(ec.SEEDS)]
    base = r.set_index("cut").loc["none"]
    for row in r.itertuples():
        g = fresh[fresh["cut"] == row.cut]
        assert row.seeds == len(g) == len(ec.SEEDS) and row.stable == int(g["stable"].sum())
        assert row.only_cut - row.only_none == row.stable - base["stable"]      # paired seeds: the counts agree
        assert 0.0 <= row.p_mcnemar <= 1.0
    assert base["only_cut"] == base["only_none"] == 0
    rep = ec.reported(s)
    trot = exp_elm.load_summary().query("experiment == 'trot'").set_index("seed")["kind"]
    assert list(rep["paper_training_data_elm"]) == list(trot.reindex(rep["seed"]))
    here = s[s["id"].isin([f"late0ms-s{i}" for i in ec.REPORTED_SEEDS])].set_index("seed")["kind"]
    assert list(rep["paper_training"]) == list(here.reindex(rep["seed"]))
    cut = s[(s["cut"] == ec.CHOSEN) & s["seed"].isin(ec.REPORTED_SEEDS)].set_index("seed")["kind"]
    assert list(rep[f"with_cut_{ec.CHOSEN}"]) == list(cut.reindex(rep["seed"])) and rep.notna().all().all()
    t = ec.elm_cut_table()
    assert list(t.columns) == ec.TABLE_COLS and len(t) == len(r) + 2
    assert list(t["stable_seeds"])[:len(r)] == list(r["stable"])
    assert list(t["stable_seeds"])[len(r):] == [int((rep[c] == "stable").sum()) for c in rep.columns[2:]]


def test_late_cuts_classify_each_seed_by_its_five_outcomes():
    need(ec.DATA / "summary.parquet")
    s = ec.load_summary()
    late = ec.late_runs(s)
    cols = [f"late_{round(x * 1000)}ms" for x in ec.LATE_S]
    assert list(late["seed"]) == list(ec.LATE_SEEDS) and late[cols].notna().all().all()
    k = late[cols].to_numpy()
    assert (late["stable"] == (k == "stable").sum(axis=1)).all()
    for row, kinds in zip(late.itertuples(), k):
        ran = set(kinds) <= {"stable", "no_return"}
        expect = ("no 30 s gait" if not ran else "always" if row.stable == len(cols)
                  else "never" if row.stable == 0 else "sometimes")
        assert row.returns == expect
    per_moment, classes = ec.late_summary(late)
    assert classes.sum() == len(ec.LATE_SEEDS)
    ran = late[late["returns"] != "no 30 s gait"]
    assert (per_moment["seeds"] == len(ran)).all()
    assert per_moment["returned"].sum() == ran["stable"].sum()
    # a late cut changes nothing before it: the 30 s run's own outcome (fixed point, erratic) is the same
    assert all(len(set(kinds) - {"stable", "no_return"}) <= 1 and (set(kinds) <= {"stable", "no_return"}
               or len(set(kinds)) == 1) for kinds in k)


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-cut"):
        ec.load_summary(tmp_path)
