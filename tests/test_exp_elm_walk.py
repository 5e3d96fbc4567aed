"""Experiment elm-walk: the paper's walk on fresh seeds (30 s and 10 s stages), the trot on the same seeds."""
import pytest

from locolab import errors, exp_elm, exp_elm_walk as ew, paper
from _close import check_elm_run, elm_seeds_used_elsewhere, need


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
    need(ew.DATA / "summary.parquet")
    metas = exp_elm.run_metadata(ew.DATA)
    assert len(metas) == len(ew.tasks(False))
    for m in metas:
        T = m["task"]["train_s"]
        assert (m["config"]["gait"], m["config"]["B"]) == (m["task"]["gait"], m["task"]["B"])
        assert m["config"]["train1_s"] == m["config"]["train2_s"] == T and m["N"] == (m["task"]["B"] + 1) * 50 + 1
        t = m["t_phases"]                       # [norm end, train1 end, train2 end, run end, cut end, end]
        assert t[1] - t[0] == pytest.approx(T) and t[2] - t[1] == pytest.approx(T)
        assert t[3] - t[2] == pytest.approx(30.0) and t[4] - t[3] == pytest.approx(exp_elm.CUT_S)


@pytest.mark.parametrize("task_id", ["walk-B12-T30-s1611", "trot-B12-T10-s1648"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, ew.NAME, task_id, ew.DATA)


def test_rates_and_table_are_the_runs():
    need(ew.DATA / "summary.parquet")
    s = ew.load_summary()
    assert sorted(s["id"]) == sorted(t["id"] for t in ew.tasks(False))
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
