"""Plugin: beyond the RL tracking paper -> experiment "rl-unseen", table "rl-unseen". Notebook 05.

rl-aim and rl-start choose a policy's aim (and, with exp_rl_aim.choose_policy, the policy) on 10 validation
paths drawn as training draws its paths: every piece at one of the seven training angles. The test has
unseen angles (+/-22.5 deg, alone and in the combined trajectory), and that is where the chosen policies
miss: of the test trajectories that the 15 best-ranked (policy, aim) pairs miss, most are -22.5 deg and the
combined one (facing +x 22 of 30, facing along the path 23 of 31), and the pairs with 9 or 10 of 10 on the
validation paths are under both maxima on 1 to 3 of the 4. A validation set that cannot see unseen angles
cannot choose for them. This experiment was designed after seeing that, so it is another, better-informed
choice, not a blind one.

Fixed before any of its rollouts was run:
- the paths (unseen_paths, UNSEEN_SEED): N_STRAIGHT straight paths at an angle drawn uniformly from
  [-45, 45] deg, and N_TURNS polylines of 2 or 3 equal pieces each at such an angle; every length from the
  training lengths (snake_tracking.TRAIN_LENGTHS_M); an angle within EXCLUDE_DEG of a test angle (+/-22.5 deg)
  is drawn again, so no validation piece is a test piece; angles rounded to 0.1 deg;
- the policies, aims, bars and rule: rl-aim's (exp_rl_aim.TURN_POLICIES, AIMS_M, BAR_X_M / BAR_Y_M, _ranked),
  facing +x (rl-aim's start) and facing along the first piece (rl-start's);
- the test: not run again; every policy's test rollouts at every aim are already in data/rl-aim and
  data/rl-start, and are only read here, after the choice;
- the question: is the (policy, aim) pair that the rule takes over all 52 policies on these paths under both of
  the paper's maxima on all four test trajectories (per start)? Beside it: each policy at the aim chosen on
  these paths, and how well these paths' counts rank the pairs' test counts (Spearman) beside rl-aim's 10 paths.
Tasks: one per policy and start; data/rl-unseen/<controller>-<start>-validation.parquet (rl-aim's validation
columns). Reads models/rl-lag, and data/rl-aim and data/rl-start for the test.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import exp_rl_aim, logs, paths, registry
from .registry import Experiment

NAME = "rl-unseen"
DATA = paths.DATA / NAME
UNSEEN_SEED = 20261225
N_STRAIGHT, N_TURNS = 15, 15
ANGLE_LIMIT_DEG = 45.0                 # angles drawn from [-45, 45] deg, the training range
EXCLUDE_DEG = 2.5                      # ... but not within this of a test angle
TEST_ANGLES_DEG = (22.5, -22.5)
PIECES = (2, 3)                        # pieces of a turning path
STARTS = exp_rl_aim.STARTS                       # start -> the experiment that holds the test rollouts
CONFIG = {"policies": list(exp_rl_aim.TURN_POLICIES), "aims_m": list(exp_rl_aim.AIMS_M), "seed": UNSEEN_SEED,
          "straight": N_STRAIGHT, "turns": N_TURNS, "angle_limit_deg": ANGLE_LIMIT_DEG,
          "exclude_deg": EXCLUDE_DEG, "pieces": list(PIECES), "starts": STARTS}


def _angle(rng: np.random.Generator) -> float:
    """An angle (deg) uniform on [-ANGLE_LIMIT_DEG, ANGLE_LIMIT_DEG], drawn again within EXCLUDE_DEG of a
    test angle, rounded to 0.1 deg."""
    while True:
        a = round(float(rng.uniform(-ANGLE_LIMIT_DEG, ANGLE_LIMIT_DEG)), 1)
        if all(abs(a - t) >= EXCLUDE_DEG for t in TEST_ANGLES_DEG):
            return a


def unseen_paths() -> list[list[tuple[float, float]]]:
    """The validation paths [(angle_deg, length_m), ...]: N_STRAIGHT straight, then N_TURNS of 2 or 3 pieces,
    at angles off the training grid (_angle), drawn from UNSEEN_SEED."""
    from .snake_tracking import TRAIN_LENGTHS_M
    rng = np.random.default_rng(UNSEEN_SEED)
    out = []
    for _ in range(N_STRAIGHT):
        a = _angle(rng)
        out.append([(a, TRAIN_LENGTHS_M[int(rng.integers(len(TRAIN_LENGTHS_M)))])])
    for _ in range(N_TURNS):
        n = PIECES[int(rng.integers(len(PIECES)))]
        length = TRAIN_LENGTHS_M[int(rng.integers(len(TRAIN_LENGTHS_M)))]
        out.append([(_angle(rng), length / n) for _ in range(n)])
    return out


tasks = exp_rl_aim.policy_start_tasks


def run(task: dict, out) -> dict:
    """One policy and start on every unseen path at every aim; out.quick: the first two aims and paths."""
    specs = unseen_paths()
    aims = exp_rl_aim.AIMS_M[:2] if out.quick else exp_rl_aim.AIMS_M
    val = exp_rl_aim.validate(task["controller"], None, aims, task["start"], specs=specs[:2] if out.quick else specs)
    meta = {"controller": task["controller"], "start": task["start"], "aims_m": list(aims), "seed": UNSEEN_SEED,
            "bars_m": [exp_rl_aim.BAR_X_M, exp_rl_aim.BAR_Y_M],
            "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"}
    f = Path(out.data) / f"{task['id']}-validation.parquet"
    logs.write_table(val, f, meta)
    return {"files": [f], "under_bars": int(val["under_bars"].sum())}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: rl-aim's 52 policies at every aim on validation paths at unseen angles, the "
    "policy and aim chosen on them, judged by their committed test rollouts",
    tasks, run, None, config=CONFIG, notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every unseen-path rollout, with a column start; TURN_POLICIES order, x before path."""
    return exp_rl_aim.load_runs(NAME, tasks(False), "validation", root)


def pairs(start: str, root: Path | None = None, rollouts: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per policy and aim, one start: rollouts under both bars on the unseen paths (under_bars) and their mean
    worst_over_bar, beside rl-aim's (or rl-start's) 10 validation paths (old_under_bars, old_worst_over_bar)
    and the test trajectories under both of the paper's maxima (test_below_paper). rollouts: load(root), if
    already read."""
    v = load(root) if rollouts is None else rollouts
    v = v[v["start"] == start]
    g = exp_rl_aim.pair_counts(v)
    old = exp_rl_aim.validation_against_test(root, experiment=STARTS[start])[
        ["controller", "aim_m", "under_bars", "worst_over_bar", "test_below_paper"]].rename(
        columns={"under_bars": "old_under_bars", "worst_over_bar": "old_worst_over_bar"})
    return g.merge(old, on=["controller", "aim_m"], validate="one_to_one")


def per_policy(start: str, root: Path | None = None) -> pd.DataFrame:
    """Per policy, one start: the aim choose_aim's rule takes on the unseen paths, its count under both bars
    there, and its test trajectories under both maxima at that aim."""
    return best_of_each(pairs(start, root))


def best_of_each(p: pd.DataFrame) -> pd.DataFrame:
    """Per policy of a pairs() frame, in its order: its row the rule ranks first."""
    first = exp_rl_aim._ranked(p).drop_duplicates("controller").set_index("controller")
    return first.loc[p["controller"].unique()].reset_index()


def _spearman(a, b) -> float:
    from scipy.stats import spearmanr
    return float(spearmanr(a, b).statistic)


@registry.table(NAME, "Beyond the RL paper: the policy and aim chosen on validation paths at unseen angles, its "
                "test trajectories under the paper's maxima, beside rl-aim's choice on the training angles",
                experiment=NAME)
def unseen_table(root: Path | None = None) -> pd.DataFrame:
    """One row per start: the (policy, aim) pair the rule takes over all policies on the unseen paths, its count
    under both bars there (of N_STRAIGHT + N_TURNS) and on the test (of 4); the pair rl-aim's 10 paths take and
    its test count; each policy at its own unseen-chosen aim: how many are under both maxima on all four test
    trajectories and the sum of their counts; and Spearman's rho over the 312 pairs between each validation
    count and the test count."""
    rows, rollouts = [], load(root)
    for s in STARTS:
        p = pairs(s, root, rollouts)
        new = exp_rl_aim.choose_policy_of(p)
        old = exp_rl_aim.choose_policy_of(p.drop(columns=["under_bars", "worst_over_bar"]).rename(
            columns={"old_under_bars": "under_bars", "old_worst_over_bar": "worst_over_bar"}))
        each = best_of_each(p)
        rows.append({"start": s, "chosen": new["controller"], "chosen_aim_m": float(new["aim_m"]),
                     "unseen_under_bars": int(new["under_bars"]), "paths": int(new["paths"]),
                     "test_below_paper": int(new["test_below_paper"]),
                     "old_chosen": old["controller"], "old_chosen_aim_m": float(old["aim_m"]),
                     "old_test_below_paper": int(old["test_below_paper"]),
                     "policies_all_four": int((each["test_below_paper"] == 4).sum()),
                     "policies_sum": int(each["test_below_paper"].sum()),
                     "rho_unseen": _spearman(p["under_bars"], p["test_below_paper"]),
                     "rho_old": _spearman(p["old_under_bars"], p["test_below_paper"])})
    return pd.DataFrame(rows)


def off_grid_gap(start: str, root: Path | None = None) -> pd.DataFrame:
    """Do the policies track as well off the training angles as on them? Per kind of path (straight, turns)
    and group of (policy, aim) pairs (all 312; those with at least half of rl-aim's (or rl-start's) validation
    paths under both bars), one start: the share of rollouts under both bars on rl-aim's validation paths (the
    training angles) and on the unseen paths, and the share that reach the end on each."""
    old = exp_rl_aim.load_validation(root, experiment=STARTS[start])
    new = load(root)
    new = new[new["start"] == start]
    old["kind"] = np.where(old["path"] < exp_rl_aim.N_STRAIGHT, "straight", "turns")
    new["kind"] = np.where(new["path"] < N_STRAIGHT, "straight", "turns")
    count = old.groupby(["controller", "aim_m"])["under_bars"].sum()
    good = set(count[count >= (exp_rl_aim.N_STRAIGHT + exp_rl_aim.N_TURNS) / 2].index)
    rows = []
    for group, keep in (("all pairs", None), ("pairs with >= half of the old paths under both", good)):
        for kind in ("straight", "turns"):
            o, n = old[old["kind"] == kind], new[new["kind"] == kind]
            if keep is not None:
                o = o[[k in keep for k in zip(o["controller"], o["aim_m"])]]
                n = n[[k in keep for k in zip(n["controller"], n["aim_m"])]]
            rows.append({"pairs": group, "n_pairs": len(o.groupby(["controller", "aim_m"])), "kind": kind,
                         "training_angles_under_bars": float(o["under_bars"].mean()),
                         "unseen_angles_under_bars": float(n["under_bars"].mean()),
                         "training_angles_end": float((o["cause"] == "end").mean()),
                         "unseen_angles_end": float((n["cause"] == "end").mean())})
    return pd.DataFrame(rows)


def first_turn(spec) -> str:
    """'left' or 'right': the side of a path's first piece off 0 deg (+: left of +x), 'none' if all are 0."""
    for a, _ in spec:
        if a:
            return "left" if a > 0 else "right"
    return "none"


def turn_side(root: Path | None = None) -> pd.DataFrame:
    """Per start and side of the first turn (first_turn) of the unseen paths: the paths, and the share of the
    312 pairs' rollouts on them under both bars and reaching the end, with the median x and y maxima (m)."""
    v = load(root)
    side = {exp_rl_aim.spec_text(p): first_turn(p) for p in unseen_paths()}
    v["first_turn"] = v["spec"].map(side)
    return v.groupby(["start", "first_turn"], sort=False).agg(
        paths=("path", "nunique"), under_bars=("under_bars", "mean"), end=("cause", lambda c: float((c == "end").mean())),
        median_max_err_x_m=("max_err_x_m", "median"), median_max_err_y_m=("max_err_y_m", "median")).reset_index()
