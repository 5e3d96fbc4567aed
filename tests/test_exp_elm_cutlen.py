"""Experiment elm-cutlen: the evaluation's power cut of several lengths (exp_elm task cut_s), the sweep and its table."""
import pytest

from locolab import errors, exp_elm, exp_elm_cut, exp_elm_cutlen as ecl
from _close import assert_phase_lengths, check_elm_run, elm_metas, elm_seeds_used_elsewhere, elm_summary


def test_task_list():
    full = ecl.tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids)) == (len(ecl.CUT_LENGTHS_S) * len(ecl.SEEDS)
                                         + len(ecl.COMBINED_P0S) * len(ecl.COMBINED_SEEDS))
    assert exp_elm.CUT_S in ecl.CUT_LENGTHS_S and ecl.SEEDS == exp_elm_cut.LATE_SEEDS
    assert all((t["H"], t["B"], t["train_s"]) == (50, 5, 10.0) and "variant" not in t for t in full)
    assert all(t["p0"] == 1.0 for t in full if t["part"] == "lengths")
    comb = [t for t in full if t["part"] == "combined"]
    assert {t["cut_s"] for t in comb} == {ecl.SHORT_CUT_S} and {t["p0"] for t in comb} == {1.0, 1000.0}
    assert not elm_seeds_used_elsewhere("elm-cutlen combined") & set(ecl.COMBINED_SEEDS)
    quick = ecl.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


def test_each_run_cut_the_power_for_its_tasks_length():
    metas = elm_metas(ecl)
    for m in metas:
        c = m["task"]["cut_s"]
        assert m["config"]["cut_s"] == c
        assert_phase_lengths(m, c)


@pytest.mark.parametrize("task_id", ["cut250ms-s301", "cut2000ms-s4", "short-p1000-s1401"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, ecl.NAME, task_id, ecl.DATA)


def test_summary_table_and_classes_are_the_runs():
    s = elm_summary(ecl)
    c = ecl.combined(s)
    comb = s[s["part"] == "combined"]
    assert list(c["p0"]) == ["1", "1000"]
    for row, p0 in zip(c.itertuples(), ecl.COMBINED_P0S):
        g = comb[comb["p0"] == p0]
        assert row.seeds == len(g) == len(ecl.COMBINED_SEEDS) and row.stable == int(g["stable"].sum())
    assert c["only_this"][1] - c["only_paper"][1] == c["stable"][1] - c["stable"][0]
    t = ecl.by_seed(s)
    cols = [f"cut_{round(c * 1000)}ms" for c in ecl.CUT_LENGTHS_S]
    assert list(t["seed"]) == list(ecl.SEEDS) and t[cols].notna().all().all()
    k = t[cols].to_numpy()
    assert (t["stable"] == (k == "stable").sum(axis=1)).all()
    for row, kinds in zip(t.itertuples(), k):
        ran = set(kinds) <= {"stable", "no_return"}
        assert row.returns == ("no 30 s gait" if not ran else "always" if row.stable == len(cols)
                               else "never" if row.stable == 0 else "sometimes")
        # the runs of a seed are one run up to the cut: a fixed point or an erratic run is one for every length
        assert ran or len(set(kinds)) == 1
    p = ecl.per_length(t)
    ran = t[t["returns"] != "no 30 s gait"]
    assert list(p["returned"]) == [int((ran[c] == "stable").sum()) for c in cols]
    ours = p.set_index("cut_s").loc[exp_elm.CUT_S]
    assert ours["returned_not_after_1s"] == ours["not_returned_after_1s_only"] == 0
    tab = ecl.elm_cutlen_table()
    assert list(tab.columns) == ecl.TABLE_COLS and list(tab["returned"]) == list(p["returned"])


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-cutlen"):
        ecl.load_summary(tmp_path)
