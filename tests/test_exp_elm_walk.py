"""Experiment elm-walk: the paper's walk on fresh seeds (30 s and 10 s stages), the trot on the same seeds."""
import pytest

from locolab import errors, exp_elm, exp_elm_walk as ew, paper
from _close import assert_phase_lengths, check_elm_run, elm_metas, elm_seeds_used_elsewhere, elm_summary


def test_task_list():
    full = ew.tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids)) == len(ew.CONDITIONS) * len(ew.FRESH_SEEDS)
    assert (ew.H, ew.B, ew.PAPER_STAGE_S) == (50, 12, 30.0) == (paper.ELM["walk_H"], paper.ELM["walk_B"],
                                                                  paper.ELM["walk_train_s_per_stage"])
    assert ew.CONDITIONS[0] == ("walk", 12, 30.0) and ("trot", paper.ELM["trot_B"], 10.0) in ew.CONDITIONS
    assert all(t["H"] == 50 and "variant" not in t and "p0" not in t for t in full)
    assert {(t["gait"], t["B"], t["train_s"]) for t in full} == set(ew.CONDITIONS)
    assert not elm_seeds_used_elsewhere("elm-walk") & set(ew.FRESH_SEEDS)
    quick = ew.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


def test_each_run_trained_its_stage_length():
    metas = elm_metas(ew)
    for m in metas:
        T = m["task"]["train_s"]
        assert (m["config"]["gait"], m["config"]["B"]) == (m["task"]["gait"], m["task"]["B"])
        assert m["config"]["train1_s"] == m["config"]["train2_s"] == T and m["N"] == (m["task"]["B"] + 1) * 50 + 1
        assert_phase_lengths(m, exp_elm.CUT_S, train_s=T)


@pytest.mark.parametrize("task_id", ["walk-B12-T30-s1611", "trot-B12-T10-s1648"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, ew.NAME, task_id, ew.DATA)


def test_rates_and_table_are_the_runs():
    s = elm_summary(ew)
    r = ew.rates(s)
    assert list(zip(r["gait"], r["B"], r["train_s_per_stage"])) == list(ew.CONDITIONS)
    base = s[s["condition"] == ew.PAPER_WALK]
    for row in r.itertuples():
        g = s[(s["gait"] == row.gait) & (s["B"] == row.B) & (s["train_s"] == row.train_s_per_stage)]
        assert row.seeds == len(g) == len(ew.FRESH_SEEDS) and row.stable == int(g["stable"].sum())
        assert row.N == (row.B + 1) * ew.H + 1
        assert row.only_this - row.only_paper_walk == row.stable - int(base["stable"].sum())
        assert row.run_speed_m_s == pytest.approx(g.loc[g["stable"], "run_speed_m_s"].median(), abs=1e-3)
    tab = ew.elm_walk_table()
    assert list(tab.columns) == ew.TABLE_COLS and list(tab["stable_seeds"]) == list(r["stable"])
    assert [v != "not tried" for v in tab["paper_value"]] == [True, False, False, True]


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-walk"):
        ew.load_summary(tmp_path)
