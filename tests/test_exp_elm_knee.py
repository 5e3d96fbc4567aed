"""Experiment elm-knee: the paper's trot controller on softer knee springs, two cut lengths, fresh seeds."""
import pytest

from locolab import errors, exp_elm, exp_elm_body, exp_elm_knee as ek
from _close import assert_phase_lengths, check_elm_run, elm_metas, elm_seeds_used_elsewhere, elm_summary


def test_task_list():
    full = ek.tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids)) == len(ek.KNEE_SPRINGS_NM_RAD) * len(ek.CUTS_S) * len(ek.FRESH_SEEDS)
    assert ek.KNEE_SPRINGS_NM_RAD[0] == exp_elm_body.KNEE_SPRING_NM_RAD and exp_elm.CUT_S in ek.CUTS_S
    assert all((t["H"], t["B"], t["train_s"]) == (50, 5, 10.0) and "variant" not in t and "p0" not in t
               for t in full)
    assert not elm_seeds_used_elsewhere("elm-knee") & set(ek.FRESH_SEEDS)
    assert ek.body_config(exp_elm_body.KNEE_SPRING_NM_RAD) == {}
    assert ek.body_config(12.5) == {"knee_spring": (exp_elm_body.KNEE_REST_RAD, 12.5)}
    quick = ek.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


def test_each_run_has_its_tasks_knee_and_cut():
    metas = elm_metas(ek)
    for m in metas:
        k, c = m["task"]["knee_spring_nm_rad"], m["task"]["cut_s"]
        assert m["config"]["cut_s"] == c and m["config"].get("p0", 1.0) == 1.0      # p0 recorded only when not 1
        spring = m["config"].get("knee_spring")
        assert (spring is None) == (k == exp_elm_body.KNEE_SPRING_NM_RAD)
        assert spring is None or list(spring) == [exp_elm_body.KNEE_REST_RAD, k]
        assert_phase_lengths(m, c)


@pytest.mark.parametrize("task_id", ["k625-cut250ms-s1503", "k1250-cut1000ms-s1547"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, ek.NAME, task_id, ek.DATA)


def test_rates_by_seed_and_table_are_the_runs():
    s = elm_summary(ek)
    r = ek.rates(s)
    assert len(r) == len(ek.KNEE_SPRINGS_NM_RAD) * len(ek.CUTS_S)
    for row in r.itertuples():
        g = s[(s["cut_s"] == row.cut_s) & (s["knee_spring_nm_rad"] == row.knee_spring_nm_rad)]
        base = s[(s["cut_s"] == row.cut_s) & (s["knee_spring_nm_rad"] == exp_elm_body.KNEE_SPRING_NM_RAD)]
        assert row.seeds == len(g) == len(ek.FRESH_SEEDS) and row.stable == int(g["stable"].sum())
        assert row.only_this - row.only_mjcf == row.stable - int(base["stable"].sum())
        assert row.teacher_speed_m_s == pytest.approx(g["teacher_speed_m_s"].mean(), abs=1e-3)
    t = ek.by_seed(s)
    cols = [c for c in t.columns if c.startswith("k")]
    assert list(t["seed"]) == list(ek.FRESH_SEEDS) and len(cols) == len(r) and t[cols].notna().all().all()
    assert (t["stable_in"] == (t[cols] == "stable").sum(axis=1)).all()
    for k in ek.KNEE_SPRINGS_NM_RAD:
        # the runs of a body and seed are one run up to the cut: a fixed point or erratic run is one at both cuts
        a, b = (t[f"k{round(k * 100)}-cut{round(c * 1000)}ms"] for c in ek.CUTS_S)
        before = ~a.isin(["stable", "no_return"]) | ~b.isin(["stable", "no_return"])
        assert (a[before] == b[before]).all()
    tab = ek.elm_knee_table()
    assert list(tab.columns) == ek.TABLE_COLS and list(tab["stable_seeds"]) == list(r["stable"])


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-knee"):
        ek.load_summary(tmp_path)
