"""Table status: each headline row is the committed tables' own numbers; missing data is named, not invented."""
import pandas as pd
import pytest

from locolab import errors, exp_elm, exp_recording, exp_reduced_trials, exp_rl_aim, paper, paths, rl_analysis, status
from _close import need


def _row(t: pd.DataFrame, start: str) -> pd.Series:
    r = t[t["result"].str.startswith(start)]
    assert len(r) == 1, start
    return r.iloc[0]


def test_rows_are_the_tables_numbers():
    need(paths.DATA / "recording" / "trials.parquet")
    t = status.status_table()
    assert list(t.columns) == status.COLUMNS and not t["ours"].str.startswith("no data").any()
    t1 = exp_recording.table1()
    r = _row(t, "Table I:")
    assert r["ours"].startswith(f"{t1['successes'].sum()}/{t1['trials'].sum()}; "
                                f"{int((t1['successes'] >= 4).sum())} of {len(t1)} approaches")
    for row in t1[t1["successes"] < 4].itertuples():
        assert f"{row.obstacle} {row.approach} {row.successes}/{row.trials}" in r["ours"]
    assert r["paper_value"].startswith("46/49")          # the rows of paper.py's Table I
    t2 = exp_reduced_trials.table2()
    assert f"refined {t2['refined_successes'].sum()}/{t2['refined_trials'].sum()}" in _row(t, "Table II")["ours"]
    rw = rl_analysis.rewards_table().sort_values("mean", ascending=False)
    assert _row(t, "Table 2")["ours"] == ", ".join(f"{a} {m:.1f}" for a, m in zip(rw["algorithm"], rw["mean"]))
    from locolab.snake_tracking import TEST_TRAJECTORIES
    n = 0
    for traj in TEST_TRAJECTORIES:                 # from the rollouts themselves, not rl_analysis.under_paper
        df = rl_analysis.load_eval("ppo-s0", traj)
        n += rl_analysis.below_paper(traj, *rl_analysis.max_errors(df), rl_analysis.ending(df) == "end")
    assert _row(t, "PPO's maximum")["ours"].endswith(f"under both on {n} of 4")
    test = exp_rl_aim.load_test(chosen_only=False)
    best = int(test.groupby(["controller", "aim_m"])["below_paper"].sum().max())
    chosen = int(test[test["chosen"]].groupby("controller")["below_paper"].sum().max())
    aim_row = _row(t, f"... the {len(exp_rl_aim.TURN_POLICIES)} policies of rl-aim")["ours"]
    assert f"at most {chosen} of 4; at the test's own best aim: {best} of 4" in aim_row
    pick = exp_rl_aim.choose_policy()
    n_pick = test.set_index(["controller", "aim_m"]).loc[(pick.controller, pick.aim_m), "below_paper"].sum()
    assert _row(t, "... the one policy and aim that")["ours"].startswith(
        f"facing +x: {pick.controller} at {pick.aim_m * 100:.0f} cm, {n_pick} of 4")
    from locolab import exp_rl_ensemble
    ens = exp_rl_ensemble.ensemble_table()
    assert _row(t, "... the mean action")["ours"].count(" of 4") == len(ens)
    assert f"ensp ({len(exp_rl_ensemble.members('ensp'))} seeds) x: {ens.test_below_paper.iloc[2]} of 4" in \
        _row(t, "... the mean action")["ours"]
    from locolab import exp_rl_unseen
    un = exp_rl_unseen.unseen_table().set_index("start")
    assert _row(t, "... the one policy and aim chosen on validation paths at angles")["ours"] == (
        f"facing +x: {un.loc['x', 'chosen']} at {un.loc['x', 'chosen_aim_m'] * 100:.0f} cm, "
        f"{un.loc['x', 'test_below_paper']} of 4; along the path: {un.loc['path', 'chosen']} at "
        f"{un.loc['path', 'chosen_aim_m'] * 100:.0f} cm, {un.loc['path', 'test_below_paper']} of 4")
    from locolab import exp_rl_mirror
    mi = exp_rl_mirror.mirror_table().set_index("start")
    mrow = _row(t, "... each policy mirrored")["ours"]
    assert mrow.startswith(f"facing +x: {mi.loc['x', 'policies_all_four']} of 52 policies on all 4; ")
    assert mrow.endswith(f"the pair chosen among all, {mi.loc['path', 'chosen']} at "
                         f"{mi.loc['path', 'chosen_aim_m'] * 100:.0f} cm, {mi.loc['path', 'chosen_test_below_paper']} of 4")
    from locolab import exp_rl_confirm
    co = exp_rl_confirm.confirm_table().set_index(["start", "seeds_set"]).loc["x", "fresh"]
    assert _row(t, "... fresh seeds of that policy's training")["ours"].startswith(
        f"facing +x: {co['chosen']} at {co['chosen_aim_m'] * 100:.0f} cm, {co['test_below_paper']} of 4 "
        f"({co['seeds_all_four']} of 6 seeds on all 4); along the path: ")
    e = exp_elm.elm_table().set_index("experiment")
    trot = e.loc[["trot"]].iloc[0]
    assert _row(t, "trot")["ours"].startswith(f"{trot['stable_seeds']}/{trot['seeds']}")
    from locolab import exp_elm_walk
    w = exp_elm_walk.rates().iloc[0]
    assert _row(t, "walk")["ours"].endswith(f"(fresh seeds, elm-walk: {w['stable']}/{w['seeds']})")
    assert _row(t, "minimal H")["ours"].startswith(str(e.loc[["minH"], "H"].iloc[0]))
    assert _row(t, "minimal H")["paper_value"] == f"H = {paper.ELM['min_H_at_B0'][0]} +- {paper.ELM['min_H_at_B0'][1]}"


def test_missing_data_is_named_not_invented(monkeypatch):
    def missing():
        raise errors.DataMissing("data/recording is missing: run `python -m locolab regenerate recording`")
    monkeypatch.setattr(exp_recording, "table1", missing)
    r = _row(status.status_table(), "Table I:")
    assert r["ours"] == "no data: data/recording is missing: run `python -m locolab regenerate recording`"
    assert r["paper_value"] == ""
