"""Experiment elm-stop: the training-MSE stopping rule in the ELM episode, its sweep and its table."""
import numpy as np
import pytest

from locolab import errors, exp_elm_stop as es
from locolab.elm import EpisodeConfig, run_episode
from _close import check_elm_run, elm_summary

SHORT = dict(run_s=0.3, cut_s=0.1, recover_s=0.1, qpos_every=0)


def test_rule_ends_stage_one_at_the_first_period_whose_mean_error_is_below_tau():
    tau = 1e-4
    log, _, info = run_episode(EpisodeConfig(H=50, B=5, seed=600, stop_mse=tau, **SHORT))
    t1, t2, t3 = info["t_phases"][:3]
    ph, t = log["phase"].to_numpy(), log["time_s"].to_numpy(np.float64)
    m = log["mse"].to_numpy(np.float64)[ph == 1]
    means = np.convolve(m, np.ones(72) / 72, "valid")   # means[j]: the 72 updates ending at phase-1 step j + 71
    assert len(means) >= 1 and means[-1] < tau and np.all(means[:-1] >= tau)
    assert 0.59 < t2 - t1 < 9.0                          # ended early, after at least one gait period
    assert t3 - t2 == pytest.approx(t2 - t1)             # stage 2 as long as stage 1
    assert t[ph == 2][0] == pytest.approx(t2) and t[ph == 2][-1] < t3 <= t[ph == 3][0]


def test_rule_never_met_trains_for_the_cap_and_no_rule_is_the_papers_episode():
    _, _, capped = run_episode(EpisodeConfig(H=12, B=0, seed=1, train1_s=1.0, train2_s=1.0, stop_mse=1e-12, **SHORT))
    assert capped["t_phases"][1:3] == [6.0, 7.0]
    a, _, ia = run_episode(EpisodeConfig(H=12, B=0, seed=1, train1_s=1.0, train2_s=1.0, **SHORT))
    b, _, ib = run_episode(EpisodeConfig(H=12, B=0, seed=1, train1_s=1.0, train2_s=1.0, stop_mse=1e-12, **SHORT))
    assert ia["t_phases"] == ib["t_phases"] and a.equals(b)   # a rule that never fires changes nothing
    assert "stop_mse" not in EpisodeConfig().to_dict()         # elm's committed configs stay as they were
    assert EpisodeConfig(stop_mse=1e-4).to_dict()["stop_mse"] == 1e-4


@pytest.mark.parametrize("bad", [0.0, -1e-4, float("nan"), float("inf"), "1e-4", True])
def test_bad_threshold_is_a_clear_error(bad):
    with pytest.raises(errors.UsageError, match="stop_mse"):
        run_episode(EpisodeConfig(H=12, B=0, stop_mse=bad, **SHORT))


def test_task_list():
    full = es.tasks(False)
    ids = [t["id"] for t in full]
    assert len(ids) == len(set(ids)) == len(es.CONTROLLERS) * len(es.SEEDS) * (len(es.FIXED_S) + len(es.TAUS))
    assert {t["seed"] for t in full} == set(es.SEEDS) and min(es.SEEDS) >= 600   # seeds no other sweep uses
    rule = [t for t in full if "stop_mse" in t]
    assert all(t["train_s"] == es.CAP_S for t in rule) and len(rule) == len(es.CONTROLLERS) * len(es.SEEDS) * len(es.TAUS)
    quick = es.tasks(True)
    assert len(quick) == len(es.CONTROLLERS) and all(t["run_s"] < 30 for t in quick)


@pytest.mark.parametrize("task_id", ["H50-B5-mse5e-05-s601", "H250-B0-T2.36-s602"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, es.NAME, task_id, es.DATA)


def test_summary_and_rates_are_the_runs():
    s = elm_summary(es)
    fixed, rule = s[s["stop_mse"].isna()], s[s["stop_mse"].notna()]
    assert np.allclose(fixed["stage_s"], [float(r.split()[1]) for r in fixed["rule"]])
    assert (rule["stage_s"] > 0.59).all() and (rule["stage_s"] <= es.CAP_S + 1e-9).all()
    # a lower threshold never stops earlier on the same seed and controller
    piv = rule.pivot_table(index=["H", "B", "seed"], columns="stop_mse", values="stage_s")
    assert (np.diff(piv[sorted(piv.columns, reverse=True)].to_numpy(), axis=1) >= -1e-9).all()
    r = es.rates(s)
    assert len(r) == len(es.CONTROLLERS) * (len(es.FIXED_S) + len(es.TAUS))
    for row in r.itertuples():
        g = s[(s["H"] == row.H) & (s["B"] == row.B) & (s["rule"] == row.rule)]
        assert row.seeds == len(g) and row.stable == int(g["stable"].sum())
        assert row.stage_s_mean == pytest.approx(g["stage_s"].mean(), abs=0.005)
    t = es.elm_stop_table()
    assert list(t.columns) == es.TABLE_COLS and len(t) == len(r)


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-stop"):
        es.load_summary(tmp_path)
