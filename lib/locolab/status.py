"""Table "status": where the reproduction stands, one row per headline result of the three papers.

Every `ours` cell is computed here from the committed data, through the tables the notebooks print (the
paper's values come from locolab.paper); nothing is typed in. A row whose data is missing says which
experiment writes it. The notebooks give each result its context and what differs.
"""
from __future__ import annotations

import pandas as pd

from . import paper, registry
from .errors import DataMissing

COLUMNS = ["paper", "result", "paper_value", "ours", "notebook"]
APPROACHES_MIN = 4          # successes of 5 that the issue asks of every approach


def _frac(k: int, n: int) -> str:
    return f"{int(k)}/{int(n)}"


def table1_row() -> dict:
    from .exp_recording import table1
    t = table1()
    pv = paper.KINESTHETIC["table1"]
    ok = t[t["successes"] >= APPROACHES_MIN]
    bad = t[t["successes"] < APPROACHES_MIN]
    misses = ", ".join(f"{r.obstacle} {r.approach} {_frac(r.successes, r.trials)}" for r in bad.itertuples())
    return {"paper": "kinesthetic", "result": "Table I: the recorded trajectories replayed",
            "paper_value": f"{_frac(sum(k for k, _ in pv.values()), sum(n for _, n in pv.values()))}; every approach "
                           f"at least {min(k for k, _ in pv.values())} successes (of 4 or 5 trials)",
            "ours": f"{_frac(t['successes'].sum(), t['trials'].sum())}; {len(ok)} of {len(t)} approaches at least "
                    f"{APPROACHES_MIN}/5" + (f" (not: {misses})" if misses else ""),
            "notebook": "01-recording"}


def table2_row() -> dict:
    from .exp_reduced_trials import table2
    t = table2()
    pv = paper.KINESTHETIC["table2"]
    keys = list(pv)
    sub = t.set_index(["obstacle", "approach"]).loc[keys]
    cols = (("original", "original"), ("reduced", "reduced"), ("refined", "optimized"))
    paper_txt = ", ".join(f"{ours} {_frac(sum(pv[k][p][0] for k in keys), sum(pv[k][p][1] for k in keys))}"
                          for ours, p in cols)
    ours_txt = ", ".join(f"{c} {_frac(t[c + '_successes'].sum(), t[c + '_trials'].sum())}" for c, _ in cols)
    ours_paper3 = ", ".join(f"{c} {_frac(sub[c + '_successes'].sum(), sub[c + '_trials'].sum())}" for c, _ in cols)
    return {"paper": "kinesthetic", "result": "Table II: original, reduced and refined replays",
            "paper_value": f"its {len(keys)} approaches: {paper_txt}",
            "ours": f"all {len(t)}: {ours_txt}; the paper's {len(keys)}: {ours_paper3}",
            "notebook": "03-reduced-trials"}


def rewards_row() -> dict:
    from .rl_analysis import rewards_table
    t = rewards_table()
    pv = paper.RL["table2"]
    order = sorted(pv, key=lambda a: -pv[a]["mean"])
    ours = t.set_index("algorithm")["mean"]
    return {"paper": "RL tracking", "result": "Table 2: mean episodic training reward, highest first",
            "paper_value": ", ".join(f"{a} {pv[a]['mean']:.1f}" for a in order),
            "ours": ", ".join(f"{a} {ours[a]:.1f}" for a in sorted(ours.index, key=lambda a: -ours[a])),
            "notebook": "05-rl-tracking"}


def _side(start: str) -> str:
    return "facing +x" if start == "x" else "along the path"


def _rl_row(result: str, table, text) -> dict:
    """A row beside the paper's PPO maxima ("the same"): text(table()), or "no data: ..." naming what to run
    where the table's data is missing."""
    try:
        ours = text(table())
    except DataMissing as exc:
        ours = f"no data: {exc}"
    return {"paper": "RL tracking", "result": result, "paper_value": "the same", "ours": ours,
            "notebook": "05-rl-tracking"}


def errors_rows() -> list[dict]:
    from . import exp_rl_aim
    from .rl_analysis import under_paper
    from .snake_tracking import TEST_TRAJECTORIES
    mx = paper.RL["max_errors_m"]
    pv = "; ".join(f"{t}: {x:.3f} / {y:.3f} m" for t, (x, y) in mx.items())
    under = int(under_paper(["ppo-s0"])["of_4"].iloc[0])
    rows = [{"paper": "RL tracking", "result": "PPO's maximum x / y errors on the 4 test paths",
             "paper_value": pv, "ours": f"PPO with the paper's settings (seed 0): under both on {under} of "
                                        f"{len(TEST_TRAJECTORIES)}", "notebook": "05-rl-tracking"}]
    picks = []
    for start, experiment in exp_rl_aim.STARTS.items():
        label = "facing +x" if start == "x" else "facing along the first piece"
        pairs = exp_rl_aim.validation_against_test(experiment=experiment)   # per policy and aim: one read of each file
        chosen = int(pairs.loc[pairs["chosen"], "test_below_paper"].max())
        best = pairs.sort_values("test_below_paper", ascending=False, kind="mergesort")
        top = best.iloc[0]
        n_top = int((best["test_below_paper"] == top["test_below_paper"]).sum())
        rows.append({"paper": "RL tracking",
                     "result": f"... the {pairs['controller'].nunique()} policies of {experiment}, robot {label}",
                     "paper_value": "the same",
                     "ours": f"at the aim chosen on validation paths: at most {chosen} of 4; at the test's own best "
                             f"aim: {int(top['test_below_paper'])} of 4 ("
                             + (f"{n_top} policy and aim pairs, e.g. " if n_top > 1 else "")
                             + f"{top['controller']} at {top['aim_m'] * 100:.0f} cm)",
                     "notebook": "05-rl-tracking"})
        picks.append((_side(start), exp_rl_aim.choose_policy_of(pairs)))
    rows.append({"paper": "RL tracking", "result": f"... the one policy and aim that the validation paths choose "
                 f"among all {len(exp_rl_aim.TURN_POLICIES)}",
                 "paper_value": "the same",
                 "ours": "; ".join(f"{label}: {c['controller']} at {c['aim_m'] * 100:.0f} cm, "
                                   f"{int(c['test_below_paper'])} of 4" for label, c in picks),
                 "notebook": "05-rl-tracking"})
    from . import exp_rl_confirm, exp_rl_ensemble, exp_rl_mirror, exp_rl_unseen
    rows.append(_rl_row("... the mean action of one training's seeds that learned (rl-ensemble), aim chosen on the "
                        "validation paths", exp_rl_ensemble.ensemble_table,
                        lambda t: "; ".join(f"{r.ensemble} ({r.n_members} seeds) {r.start}: {r.test_below_paper} of 4"
                                            for r in t.itertuples())))
    rows.append(_rl_row("... the one policy and aim chosen on validation paths at angles the training never saw "
                        "(rl-unseen)", exp_rl_unseen.unseen_table,
                        lambda t: "; ".join(f"{_side(r.start)}: {r.chosen} at {r.chosen_aim_m * 100:.0f} cm, "
                                            f"{r.test_below_paper} of 4" for r in t.itertuples())))
    rows.append(_rl_row("... each policy mirrored on paths that first turn right (rl-mirror), aim chosen on the "
                        "validation paths", exp_rl_mirror.mirror_table,
                        lambda t: "; ".join(f"{_side(r.start)}: {r.policies_all_four} of {len(exp_rl_aim.TURN_POLICIES)} "
                                            f"policies on all 4; the pair chosen among all, {r.chosen} at "
                                            f"{r.chosen_aim_m * 100:.0f} cm, {r.chosen_test_below_paper} of 4"
                                            for r in t.itertuples())))
    rows.append(_rl_row("... fresh seeds of that policy's training, judged by rl-unseen's rule fixed before they "
                        "were trained (rl-confirm)", exp_rl_confirm.confirm_table,
                        lambda t: "; ".join(f"{_side(r.start)}: {r.chosen} at {r.chosen_aim_m * 100:.0f} cm, "
                                            f"{r.test_below_paper} of 4 ({r.seeds_all_four} of {r.seeds} seeds on "
                                            f"all 4)" for r in t[t.seeds_set == "fresh"].itertuples())))
    return rows


def elm_rows() -> list[dict]:
    from .exp_elm import elm_table
    t = elm_table().set_index("experiment")
    out = []
    for exp, result in (("trot", "trot, H = 50, B = 5: stable 30 s and back after the power cut"),
                        ("walk", "walk, H = 50, B = 12: the same")):
        r = t.loc[[exp]].iloc[0]
        out.append({"paper": "ELM gait", "result": result, "paper_value": str(r["paper_value"]),
                    "ours": f"{_frac(r['stable_seeds'], r['seeds'])} seeds", "notebook": "06-elm-gait"})
    held = t.loc[["heldout"]]
    h10 = held[held["train_s_per_stage"].astype(str) == "10"]
    if len(h10):
        out[0]["ours"] += f" (held-out seeds: {_frac(h10['stable_seeds'].iloc[0], h10['seeds'].iloc[0])})"
    from .exp_elm_walk import rates as walk_rates
    try:
        w = walk_rates()
    except DataMissing as exc:
        out[1]["ours"] += f" (fresh seeds: no data: {exc})"
    else:
        r = w.iloc[0]                                   # exp_elm_walk.CONDITIONS[0]: the paper's walk
        out[1]["ours"] += f" (fresh seeds, elm-walk: {_frac(r['stable'], r['seeds'])})"
    for exp, result, col in (("minB", "minimal B at H = 12", "B"), ("minH", "minimal H at B = 0", "H"),
                             ("minT", "minimal training time at H = 250, B = 0 (s per stage)", "train_s_per_stage")):
        r = t.loc[[exp]].iloc[0]
        out.append({"paper": "ELM gait", "result": result, "paper_value": str(r["paper_value"]),
                    "ours": f"{r[col]} (found for {_frac(r['stable_seeds'], r['seeds'])} seeds)",
                    "notebook": "06-elm-gait"})
    return out


def _guarded(fn, result: str) -> list[dict]:
    try:
        out = fn()
    except DataMissing as exc:
        return [{"paper": "", "result": result, "paper_value": "", "ours": f"no data: {exc}", "notebook": ""}]
    return out if isinstance(out, list) else [out]


@registry.table("status", "where the reproduction stands: each paper's headline results, ours beside them")
def status_table() -> pd.DataFrame:
    rows = []
    for fn, result in ((table1_row, "Table I: the recorded trajectories replayed"),
                       (table2_row, "Table II: original, reduced and refined replays"),
                       (rewards_row, "Table 2: mean episodic training reward, highest first"),
                       (errors_rows, "PPO's maximum x / y errors on the 4 test paths"),
                       (elm_rows, "ELM gait: trot, walk and the minimal values")):
        rows += _guarded(fn, result)
    return pd.DataFrame(rows, columns=COLUMNS)
