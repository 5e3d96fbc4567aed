"""Experiment rl-cpg: the serpenoid parameters through a CPG."""
import pytest

from locolab import exp_rl_cpg as rc, rl_analysis
from _close import check_regenerated_rollouts, need, quick_regenerate


def test_task_list():
    full = rc.tasks(False)
    evals = [t for t in full if "algo" not in t]
    assert [t["controller"] for t in evals] == list(rc.CONTROLLERS)
    assert all(t["drives"] == ["eq5", "cpg"] and len(t["trajectories"]) == 4 for t in evals)
    train = [t for t in full if "algo" in t]
    assert [t["id"] for t in train] == list(rc.TRAINED) and all(t["steps"] == 1_000_000 for t in train)
    assert [t["hp"]["env_kwargs"] for t in train] == [{"drive": "cpg"}] * 3 + [{"drive": "cpg", "cpg_obs": True}] * 3
    assert all(t["hp"]["update"] == "numpy" for t in train)


def test_regenerated_task_matches_committed(tmp_path):
    check_regenerated_rollouts(tmp_path, rc.NAME, "los", rc.DATA, rc.COLUMNS)


def test_eq5_rows_are_the_error_tables():
    need(rc.DATA / "los.parquet")
    df = rc.load()
    eq5 = df[(df.drive == "eq5") & df.controller.isin(rc.CONTROLLERS)]          # experiment rl's rollouts
    assert len(eq5) == 4 * len(rc.CONTROLLERS)
    for r in eq5.itertuples():
        ex, ey = rl_analysis.max_errors(rl_analysis.load_eval(r.controller, r.trajectory))
        assert r.max_err_x_m == pytest.approx(ex, abs=1e-6) and r.max_err_y_m == pytest.approx(ey, abs=1e-6)
    t = rc.cpg_table()
    assert len(t) == 2 * len(set(df.controller)) and (t["trajectories"] == 4).all()
    k = rc.by_kind()
    assert {"ppo", "ppof", "los"} <= set(k["kind"]) <= {"ppo", "ppof", "los", "ppoc", "ppocs"}
    assert (k.groupby("kind")["rollouts"].first() == 4 * k.groupby("kind")["runs"].first()).all()


@pytest.mark.parametrize("task", list(rc.TRAINED))
def test_trained_slice_matches_committed_run(tmp_path, task):
    """The first 4096 steps of a committed run through the CPG, regenerated: the same logged values."""
    from _close import check_trained_slice
    check_trained_slice(tmp_path, task, rc.train_hp(rc.prefix_of(task)), rc.DATA, seed=int(task.split("-s")[1]))


def test_quick_run_through_the_runner(tmp_path):
    _, out = quick_regenerate(tmp_path, rc.NAME)
    rows = rc.load(out.data.parent.parent)
    assert set(rows.controller) == {"los", "ppoc-s0"} and len(rows) == 2
    assert (rows.drive == "cpg").all() and (rows.trajectory == "0").all()
    los = rows[rows.controller == "los"].iloc[0]
    assert los.cause == "end" and 0.05 < los.speed_m_s < 0.15 and los.cmd_rate_rms_rad_s > 0
    assert (out.models / "ppoc-s0.zip").exists()
