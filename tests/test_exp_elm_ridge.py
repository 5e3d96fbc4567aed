"""Experiment elm-ridge: the trot controller trained from P = p0 I (elm.EpisodeConfig.p0), the sweep and its table."""
import numpy as np
import pytest

from locolab import errors, paths, exp_elm, exp_elm_cut, exp_elm_ridge as er
from locolab.elm import EpisodeConfig, run_episode
from _close import check_elm_run, elm_seeds_used_elsewhere, elm_summary, need

SHORT = dict(H=12, B=0, seed=3, train1_s=1.0, train2_s=1.0, run_s=0.3, cut_s=0.2, recover_s=0.1, qpos_every=0)


def test_p0_one_is_the_papers_episode_and_another_p0_changes_the_readout():
    a, _, _ = run_episode(EpisodeConfig(**SHORT))
    b, _, _ = run_episode(EpisodeConfig(p0=1.0, **SHORT))
    c, _, _ = run_episode(EpisodeConfig(p0=10.0, **SHORT))
    assert a.equals(b) and not a.equals(c)
    # the teacher drives phase 1 alone, so the encoders agree there; the learned commands of phase 2 do not
    p1 = (a["phase"] == 1).to_numpy()
    assert np.array_equal(a.loc[p1, "enc_RH_hip"], c.loc[p1, "enc_RH_hip"])
    assert not np.array_equal(a.loc[~p1, "cmd_RH_hip"], c.loc[~p1, "cmd_RH_hip"])
    for bad in (0.0, -1.0, float("nan"), None):
        with pytest.raises(errors.UsageError, match="p0"):
            run_episode(EpisodeConfig(p0=bad, **SHORT))


def test_task_list():
    full = er.tasks(False)
    ids = [t["id"] for t in full]
    n_min = sum(len(exp_elm.SWEEPS[s]["grid"]) * len(exp_elm.SWEEPS[s]["seeds"]) for s in er.MIN_SWEEPS)
    n_late = len(exp_elm_cut.LATE_S) * len(exp_elm_cut.LATE_SEEDS)
    assert len(ids) == len(set(ids)) == (len(er.P0S) * len(er.SEEDS) + len(er.REPORTED_P0S) * len(er.REPORTED_SEEDS)
                                         + len(er.MIN_P0S) * n_min + n_late
                                         + len(er.CONFIRM_P0S) * len(er.CONFIRM_SEEDS))
    conf = [t for t in full if t["part"] == "confirm"]
    assert {t["p0"] for t in conf} == set(er.CONFIRM_P0S) == {er.PAPER_P0, er.WEAKEST_P0}
    assert not set(er.CONFIRM_SEEDS) & (set(er.SEEDS) | set(range(1000, 1090)))
    late = [t for t in full if t["part"] == "late"]
    assert len(late) == n_late and all(t["p0"] == er.LATE_P0 and t["run_s"] == 30.0 + t["late_s"] for t in late)
    assert {(t["seed"], t["late_s"]) for t in late} == {(s, x) for s in exp_elm_cut.LATE_SEEDS
                                                        for x in exp_elm_cut.LATE_S}
    assert er.PAPER_P0 == 1.0 and er.CHOSEN_P0 in er.P0S
    fresh = [t for t in full if t["part"] == "fresh"]
    assert {(t["H"], t["B"], t["train_s"]) for t in fresh} == {(50, 5, 10.0)}
    rep = [t for t in full if t["part"] == "reported"]
    assert {t["p0"] for t in rep} == set(er.REPORTED_P0S) >= {er.PAPER_P0, er.CHOSEN_P0}
    assert {t["seed"] for t in rep} == set(exp_elm.SWEEPS["trot"]["seeds"])
    mins = [t for t in full if t["part"] == "minimal"]
    assert {t["p0"] for t in mins} == set(er.MIN_P0S) and er.CHOSEN_P0 in er.MIN_P0S
    for s in er.MIN_SWEEPS:      # the paper experiment's grids and seeds, one for one, for each p0
        sw = exp_elm.SWEEPS[s]
        for p0 in er.MIN_P0S:
            assert sorted((t["H"], t["B"], t["train_s"], t["seed"]) for t in mins
                          if t["sweep"] == s and t["p0"] == p0) == sorted(
                (h, b, x, seed) for h, b, x in sw["grid"] for seed in sw["seeds"])
    used = elm_seeds_used_elsewhere("elm-ridge", "elm-ridge confirm")   # its exploration 1000-1089 included
    assert not used & set(er.SEEDS) and not used & set(er.CONFIRM_SEEDS) and not set(er.SEEDS) & set(er.CONFIRM_SEEDS)
    quick = er.tasks(True)
    assert len(quick) == 2 and all(t["run_s"] < 30 for t in quick)


@pytest.mark.parametrize("task_id", ["p10-s1101", "p1-s1102", "p10-s3", "p1000-s7", "minT-H250-B0-T1.18-s2-p10",
                                     "minH-H128-B0-T10-s3-p1000", "late235ms-p1000-s6"])
def test_regenerated_task_matches_committed(tmp_path, task_id):
    check_elm_run(tmp_path, er.NAME, task_id, er.DATA)


def test_summary_rates_table_and_minimal_values_are_the_runs():
    s = elm_summary(er)
    r = er.rates(s)
    assert list(r["p0"]) == [f"{p:g}" for p in er.P0S]
    fresh = s[s["part"] == "fresh"]
    base = r.set_index("p0").loc["1"]
    for row, p0 in zip(r.itertuples(), er.P0S):
        g = fresh[fresh["p0"] == p0]
        assert row.seeds == len(g) == len(er.SEEDS) and row.stable == int(g["stable"].sum())
        assert row.only_this - row.only_paper == row.stable - base["stable"]      # paired seeds
    assert base["only_this"] == base["only_paper"] == 0
    rep = er.reported(s)
    trot = exp_elm.load_summary().query("experiment == 'trot'").set_index("seed")["kind"]
    assert list(rep["p0_1_data_elm"]) == list(trot.reindex(rep["seed"])) and rep.notna().all().all()
    for p0 in er.REPORTED_P0S:
        here = s[(s["part"] == "reported") & (s["p0"] == p0)].set_index("seed")["kind"]
        assert list(rep[f"p0_{p0:g}"]) == list(here.reindex(rep["seed"]))
    c = er.rates(s, part="confirm")
    assert list(c["p0"]) == [f"{p:g}" for p in er.CONFIRM_P0S]
    conf = s[s["part"] == "confirm"]
    for row, p0 in zip(c.itertuples(), er.CONFIRM_P0S):
        g = conf[conf["p0"] == p0]
        assert row.seeds == len(g) == len(er.CONFIRM_SEEDS) and row.stable == int(g["stable"].sum())
    t = er.elm_ridge_table()
    n = len(r) + len(c)
    assert list(t.columns) == er.TABLE_COLS and len(t) == n + len(er.REPORTED_P0S)
    assert list(t["part"]) == ["fresh"] * len(r) + ["confirm"] * len(c) + ["reported"] * len(er.REPORTED_P0S)
    assert list(t["stable_seeds"])[len(r):n] == list(c["stable"])
    assert list(t["stable_seeds"])[n:] == [int((rep[f"p0_{p:g}"] == "stable").sum()) for p in er.REPORTED_P0S]
    m = er.minimal_values(s)
    assert list(m["sweep"]) == list(er.MIN_SWEEPS)
    trot = exp_elm.load_summary()
    for row in m.to_dict("records"):
        runs = s[(s["part"] == "minimal") & (s["sweep"] == row["sweep"])]
        for p0 in er.MIN_P0S:
            per = exp_elm.minimal_per_seed(runs[runs["p0"] == p0], row["parameter"]).dropna()
            assert row[f"p0_{p0:g}_per_seed"] == " ".join(f"{v:g}" for v in per)
        per = exp_elm.minimal_per_seed(trot[trot["experiment"] == row["sweep"]], row["parameter"]).dropna()
        assert row["p0_1_data_elm_per_seed"] == " ".join(f"{v:g}" for v in per)


def test_late_cuts_with_the_weak_ridge():
    need(er.DATA / "summary.parquet")
    s = er.load_summary()
    late = er.late_runs(s)
    cols = [f"late_{round(x * 1000)}ms" for x in exp_elm_cut.LATE_S]
    assert list(late["seed"]) == list(exp_elm_cut.LATE_SEEDS) and late[cols].notna().all().all()
    # the cut 0 s later is the reported part's run on the reported seeds: the same configuration, the same outcome
    rep = s[(s["part"] == "reported") & (s["p0"] == er.LATE_P0)].set_index("seed")["kind"]
    first = late.set_index("seed")[cols[0]]
    assert all(first[seed] == rep[seed] for seed in er.REPORTED_SEEDS)
    pm, c = er.late_compared(s)
    assert list(c["returns"]) == ["always", "sometimes", "never", "no 30 s gait"]
    ran = late[late["returns"] != "no 30 s gait"]
    assert list(pm[f"returned_p0_{er.LATE_P0:g}"]) == [f"{int((ran[col] == 'stable').sum())} of {len(ran)}"
                                                        for col in cols]
    assert c[f"p0_{er.LATE_P0:g}"].sum() == c["p0_1_data_elm_cut"].sum() == len(exp_elm_cut.LATE_SEEDS)
    assert c.set_index("returns")[f"p0_{er.LATE_P0:g}"]["always"] == int((late["returns"] == "always").sum())


def test_the_papers_ridge_hides_many_directions_of_x_rls():
    need(paths.DATA / "elm" / "runs" / "trot-H50-B5-T10-s0.parquet")
    sp = er.ridge_spectrum()
    assert list(sp["input_noise_sd"]) == [0.0, 0.01] and (sp["N"] == 301).all()
    assert (sp["below_ridge_1"] > sp["below_ridge_0.1"]).all()       # a weaker ridge hides fewer
    assert (sp["largest"] > 1e4).all()                               # the cycle itself is far above any ridge


def test_missing_data_is_a_clear_error(tmp_path):
    with pytest.raises(errors.DataMissing, match="regenerate elm-ridge"):
        er.load_summary(tmp_path)
