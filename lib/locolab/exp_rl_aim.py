"""Plugin: beyond the RL tracking paper -> experiment "rl-aim", table "rl-aim". Notebook 05.

A policy trained to aim trail_m behind the reference (SnakeTrackingEnv(trail_m=...)) reads only the state's
e_x less that distance (snake_tracking.trail_obs), so the aim can be set again after training, as a look-ahead
distance is in line-of-sight guidance. Is there an aim at which a trained policy meets the paper's maxima
under eq. 6's rule? Choosing it on the four test trajectories would tune on the test, so it is chosen on
validation paths drawn from the training distributions instead (VALIDATION_SEED; 5 straight paths as the
paper's training draws them and 5 that turn, snake_tracking.sample_path), and only then tested:
- every policy of rl-lag trained on paths that turn (TURN_POLICIES: trained under a pass rule or without one,
  aiming at the point, 3 cm or 1 cm behind it) is run on the 10 validation paths at each aim of AIMS_M;
- choose_aim takes the aim with the most validation rollouts that reach the end under both bars (the paper's
  maxima averaged over its four test trajectories, BAR_X_M and BAR_Y_M), then the smaller mean of each
  rollout's worse error over its bar (WORST_CAP for a rollout that does not reach the end), then the smaller aim;
- the policy at that aim is judged on the four test trajectories as every other one (exp_rl_friction.first_and_whole);
- so is the policy at every other aim (column chosen False): not to choose by, but to show what choosing on
  the test itself would have given, and whether any aim of the grid meets the paper's maxima at all.
Tasks: one per policy; data/rl-aim/<controller>-validation.parquet (one row per aim and path) and
<controller>-test.parquet (one row per aim and test trajectory). Reads models/rl-lag.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import exp_rl_lag, logs, paper, paths, registry
from .registry import Experiment

NAME = "rl-aim"
DATA = paths.DATA / NAME
AIMS_M = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05)       # aims tried, m behind the reference
VALIDATION_SEED = 20261222
N_STRAIGHT, N_TURNS = 5, 5
WORST_CAP = 10.0                                   # a validation rollout that does not reach the end
_MAXIMA = paper.RL["max_errors_m"]
BAR_X_M = float(np.mean([v[0] for v in _MAXIMA.values()]))   # 0.087 m
BAR_Y_M = float(np.mean([v[1] for v in _MAXIMA.values()]))   # 0.051 m
TURN_POLICIES = tuple(f"{p}-s{s}" for p in ("ppow2turns30", "ppow2free30", "ppow2trail30", "ppow2trail30e6",
                                            "ppow2trail10e6", "ppow2trail30e6x2", "ppow2trail30e6v",
                                            "ppow2trail30e6h", "ppow2trail30e6p", "ppow2trail30e6px2",
                                            "ppow2trail30e6pc")
                      for s in (*exp_rl_lag.TRAIN_SEEDS, *exp_rl_lag.MORE_SEEDS.get(p, ())))
VALIDATION_COLUMNS = ["controller", "aim_m", "path", "spec", "steps", "cause", "max_err_x_m", "max_err_y_m",
                      "worst_over_bar", "under_bars"]
TEST_COLUMNS = ["controller", "aim_m", "chosen", "trajectory", "steps", "cause", "max_err_x_m", "max_err_y_m",
                "mean_e_x_m", "mean_e_y_m", "below_paper", "whole_cause", "whole_max_err_x_m",
                "whole_max_err_y_m", "whole_below_paper"]


CONFIG = {"policies": list(TURN_POLICIES), "aims_m": list(AIMS_M), "validation_seed": VALIDATION_SEED,
          "straight": N_STRAIGHT, "turns": N_TURNS, "worst_cap": WORST_CAP}     # the experiment's, and rl-start's


STARTS = {"x": NAME, "path": "rl-start"}     # start -> the experiment whose rollouts start that way (rl-start's START)


def policy_start_tasks(quick: bool) -> list[dict]:
    """One task per policy of TURN_POLICIES and start of STARTS, id <controller>-<start>; quick: the first."""
    t = [{"id": f"{c}-{s}", "controller": c, "start": s} for c in TURN_POLICIES for s in STARTS]
    return t[:1] if quick else t


def validation_paths() -> list[list[tuple[float, float]]]:
    """The validation paths [(angle_deg, length_m), ...]: N_STRAIGHT straight, then N_TURNS that turn, drawn
    from VALIDATION_SEED as training draws its paths (never the test trajectories)."""
    from .snake_tracking import sample_path
    rng = np.random.default_rng(VALIDATION_SEED)
    return [sample_path(rng, "straight") for _ in range(N_STRAIGHT)] + [sample_path(rng, "turns")
                                                                       for _ in range(N_TURNS)]


def spec_text(spec) -> str:
    """A path as text: 'angle_deg@length_m' per piece, ' / ' between."""
    return " / ".join(f"{a:+g}@{l:g}" for a, l in spec)


def policy(name: str):
    """act(obs) of rl-lag policy `name` as trained, without the aim it trained with (exp_rl_lag.trailing)."""
    c = exp_rl_lag.controller(name)
    return c.act if isinstance(c, exp_rl_lag.trailing) else c


def aimed(act, aim_m: float):
    """`act` aiming aim_m (m) behind the reference (snake_tracking.check_trail's range)."""
    from .snake_tracking import check_trail
    return exp_rl_lag.trailing(act, check_trail(aim_m))


def worst_over_bar(max_err_x_m: float, max_err_y_m: float, reached_end: bool) -> float:
    """A validation rollout's worse maximum error over its bar (BAR_X_M, BAR_Y_M); WORST_CAP if it did not
    reach the end (or is worse than that)."""
    return min(max(max_err_x_m / BAR_X_M, max_err_y_m / BAR_Y_M), WORST_CAP) if reached_end else WORST_CAP


def as_is(act, spec):
    """for_path's default: the same controller on every path."""
    return act


def validate(name: str, act=None, aims=AIMS_M, start: str = "x", specs=None, for_path=as_is) -> pd.DataFrame:
    """Policy `name` on every validation path (specs, default validation_paths()) at every aim:
    VALIDATION_COLUMNS, eq. 6's rule ends a rollout; start: SnakeTrackingEnv(start=), the way the robot faces
    at the start; for_path(act, spec): the controller run on path spec (exp_rl_mirror.mirror_rule)."""
    import torch
    from . import rl_analysis
    torch.set_num_threads(1)
    act = policy(name) if act is None else act
    rows, specs = [], validation_paths() if specs is None else specs
    for aim in aims:
        for i, spec in enumerate(specs):
            df = rl_analysis.rollout(aimed(for_path(act, spec), aim), spec, start=start)
            cause = rl_analysis.ending(df)
            ex, ey = rl_analysis.max_errors(df)
            end = cause == "end"
            rows.append([name, float(aim), i, spec_text(spec), int(df["k"].iloc[-1]), cause, ex, ey,
                         worst_over_bar(ex, ey, end), bool(end and ex <= BAR_X_M and ey <= BAR_Y_M)])
    return pd.DataFrame(rows, columns=VALIDATION_COLUMNS)


def _ranked(g: pd.DataFrame) -> pd.DataFrame:
    """Rows of (policy and) aim, each with its validation rollouts under both bars (under_bars) and their mean
    worst_over_bar, best first: the most under both, then the smallest mean worst, then the smallest aim; a
    stable sort, so ties beyond that keep their order."""
    return g.sort_values(["under_bars", "worst_over_bar", "aim_m"], ascending=[False, True, True], kind="mergesort")


def pair_counts(val: pd.DataFrame) -> pd.DataFrame:
    """Per (policy, aim) of a validation frame, in its order: the rollouts under both bars (under_bars), their
    mean worst_over_bar, and the paths."""
    g = val.groupby(["controller", "aim_m"], sort=False).agg(
        under_bars=("under_bars", "sum"), worst_over_bar=("worst_over_bar", "mean"),
        paths=("path", "count")).reset_index()
    g["under_bars"] = g["under_bars"].astype(int)
    return g


def test_counts(test: pd.DataFrame) -> pd.Series:
    """Per (policy, aim) of a test frame, in its order: the trajectories under both of the paper's maxima
    (test_below_paper), indexed by controller and aim_m."""
    return test.groupby(["controller", "aim_m"], sort=False)["below_paper"].sum().astype(int).rename("test_below_paper")


def choose_aim(val: pd.DataFrame) -> float:
    """The aim (m) of a validation frame with the most rollouts under both bars, then the smallest mean
    worst_over_bar, then the smallest aim (_ranked)."""
    g = val.groupby("aim_m").agg(under_bars=("under_bars", "sum"), worst_over_bar=("worst_over_bar", "mean"))
    if g.empty:
        raise ValueError("choose_aim: the validation frame has no rows")
    return float(_ranked(g.reset_index())["aim_m"].iloc[0])


def tasks(quick: bool) -> list[dict]:
    return [{"id": c, "controller": c} for c in (TURN_POLICIES[:1] if quick else TURN_POLICIES)]


def run(task: dict, out) -> dict:
    return run_policy(task["controller"], out)


def run_policy(name: str, out, start: str = "x", quick_trajectory: str = "0", act=None,
               trained_trail_m: float | None = None, stem: str | None = None, for_path=as_is,
               specs=None, validation_seed: int = VALIDATION_SEED) -> dict:
    """Policy `name`'s task: validation at every aim, the choice, the test at every aim, the robot starting
    as `start` (SnakeTrackingEnv(start=)) throughout; out.quick: the first two aims, one test trajectory.
    act: the controller (default policy(name)), trained_trail_m: the aim (m) it trained with (default
    exp_rl_lag.trail_of(name)), stem: the files' name before -validation/-test (default name); for_path(act,
    spec): the controller run on each path, validation and test (default act itself); specs: the validation
    paths (default validation_paths()), drawn from validation_seed (recorded in the files)."""
    from .exp_rl_friction import first_and_whole
    from .snake_tracking import TEST_TRAJECTORIES
    act = policy(name) if act is None else act
    aims = AIMS_M[:2] if out.quick else AIMS_M
    val = validate(name, act, aims, start, specs=specs, for_path=for_path)
    aim = choose_aim(val)
    trajs = [quick_trajectory] if out.quick else list(TEST_TRAJECTORIES)
    test = pd.DataFrame([{"controller": name, "aim_m": float(x), "chosen": bool(x == aim), "trajectory": t,
                          **first_and_whole(aimed(for_path(act, TEST_TRAJECTORIES[t]), x), t,
                                            metrics=exp_rl_lag.mean_offset, start=start)}
                         for x in aims for t in trajs])[TEST_COLUMNS]
    trained = exp_rl_lag.trail_of(name) if trained_trail_m is None else float(trained_trail_m)
    meta = {"controller": name, "trained_trail_m": trained, "aims_m": list(aims),
            "validation_seed": validation_seed, "bars_m": [BAR_X_M, BAR_Y_M], "chosen_aim_m": aim,
            "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions",
            **({"start": start} if start != "x" else {})}
    stem = name if stem is None else stem
    files = [Path(out.data) / f"{stem}-validation.parquet", Path(out.data) / f"{stem}-test.parquet"]
    logs.write_table(val, files[0], meta)
    logs.write_table(test, files[1], meta)
    return {"files": files, "aim_m": aim, "below_paper": int(test["below_paper"].sum())}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: rl-lag's policies trained on paths that turn, their aim behind the reference "
    "set again after training, chosen on validation paths, then judged on the test trajectories",
    tasks, run, None,
    config=CONFIG, notebook="05-rl-tracking"))


def load_runs(experiment: str, task_list: list[dict], kind: str, root: Path | None = None) -> pd.DataFrame:
    """The `kind` files ("validation" or "test": data/<experiment>/<task id>-<kind>.parquet, this module's
    columns) of an experiment's tasks, in their order; with a column start where the tasks have one. A missing
    file is named with the command that writes it."""
    from .errors import DataMissing
    d = (paths.REPO if root is None else Path(root)) / "data" / experiment
    columns = VALIDATION_COLUMNS if kind == "validation" else TEST_COLUMNS
    frames = []
    for t in task_list:
        p = d / f"{t['id']}-{kind}.parquet"
        if not p.exists():
            raise DataMissing(f"{p}: missing; run `python -m locolab regenerate {experiment} --only {t['id']}`")
        df = read(p, columns)
        frames.append(df.assign(start=t["start"]) if "start" in t else df)
    return pd.concat(frames, ignore_index=True)


def _load(kind: str, root: Path | None, experiment: str = NAME) -> pd.DataFrame:
    return load_runs(experiment, tasks(False), kind, root)


def read(path: Path, columns: list) -> pd.DataFrame:
    """One rl-aim file, checked for `columns`; its aims (stored as float32) back on AIMS_M's whole millimetres."""
    df = logs.read_table(path, columns)
    df["aim_m"] = df["aim_m"].astype(float).round(4)
    return df


def load_validation(root: Path | None = None, experiment: str = NAME) -> pd.DataFrame:
    """Every validation rollout, TURN_POLICIES order; experiment: rl-aim, or rl-start (its robot facing along
    the first piece)."""
    return _load("validation", root, experiment)


def load_test(root: Path | None = None, chosen_only: bool = True, experiment: str = NAME) -> pd.DataFrame:
    """Every test rollout at its policy's chosen aim (chosen_only=False: at every aim), TURN_POLICIES order."""
    df = _load("test", root, experiment)
    return df[df["chosen"]].reset_index(drop=True) if chosen_only else df


def by_aim(root: Path | None = None, experiment: str = NAME) -> pd.DataFrame:
    """Per policy and aim: validation rollouts under both bars and reaching the end, the mean worst_over_bar,
    and whether choose_aim took that aim."""
    val = load_validation(root, experiment)
    g = val.groupby(["controller", "aim_m"], sort=False).agg(
        under_bars=("under_bars", "sum"), reached_end=("cause", lambda c: int((c == "end").sum())),
        worst_over_bar=("worst_over_bar", "mean"), paths=("path", "count")).reset_index()
    chosen = {c: choose_aim(v) for c, v in val.groupby("controller", sort=False)}
    g["chosen"] = g["aim_m"] == g["controller"].map(chosen)
    g["under_bars"] = g["under_bars"].astype(int)
    return g


@registry.table(NAME, "Beyond the RL paper: rl-lag's policies aimed again after training, the aim chosen on "
                "validation paths; test trajectories under the paper's maxima at that aim and at the trained one",
                experiment=NAME)
def aim_table(root: Path | None = None, experiment: str = NAME) -> pd.DataFrame:
    """One row per policy: the pass rule and aim (m) it trained with, the aim choose_aim took and its validation
    rollouts under both bars (of 10), and of the four test trajectories under eq. 6's rule at that aim: those
    that reach the end, those under both of the paper's maxima, the worst maxima (m); beside them the most
    test trajectories under both at any one aim of the grid and the smallest aim with that many (NaN where
    none is under both at any aim; choosing on the test: a diagnosis, not a result), and the count under both
    maxima at the aim it trained with (in the grid; for rl-aim these are rl-lag's own test rollouts)."""
    a = by_aim(root, experiment)
    ch = a[a["chosen"]][["controller", "aim_m", "under_bars"]].rename(
        columns={"aim_m": "chosen_aim_m", "under_bars": "validation_under_bars"})
    every = load_test(root, chosen_only=False, experiment=experiment)
    t = every[every["chosen"]].groupby("controller", sort=False).agg(
        test_reached_end=("cause", lambda c: int((c == "end").sum())), test_below_paper=("below_paper", "sum"),
        worst_err_x_m=("max_err_x_m", "max"), worst_err_y_m=("max_err_y_m", "max")).reset_index()
    t["test_below_paper"] = t["test_below_paper"].astype(int)
    per_aim = every.groupby(["controller", "aim_m"], sort=False)["below_paper"].sum()
    best = per_aim.groupby(level=0, sort=False).agg(["max", "idxmax"])
    t["best_aim_below_paper"] = t["controller"].map(best["max"]).astype(int)
    t["best_aim_m"] = t["controller"].map(best["idxmax"].str[1]).where(t["best_aim_below_paper"] > 0)   # NaN: none
    at_trained = every[every["aim_m"] == every["controller"].map(exp_rl_lag.trail_of)]
    trained = at_trained.groupby("controller", sort=False)["below_paper"].sum().astype(int).rename("trained_aim_below_paper")
    out = ch.merge(t, on="controller", validate="one_to_one")
    out.insert(1, "train_pass_rule", out["controller"].map(exp_rl_lag.pass_rule_of))
    out.insert(2, "trained_trail_m", out["controller"].map(exp_rl_lag.trail_of))
    return out.merge(trained, left_on="controller", right_index=True, how="left", validate="one_to_one")


def validation_against_test(root: Path | None = None, experiment: str = NAME) -> pd.DataFrame:
    """Per policy and aim (by_aim's rows): its validation rollouts under both bars beside its test trajectories
    under both of the paper's maxima (column test_below_paper; choosing on it would be tuning on the test)."""
    t = test_counts(load_test(root, chosen_only=False, experiment=experiment)).reset_index()
    return by_aim(root, experiment).merge(t, on=["controller", "aim_m"], validate="one_to_one")


def choose_policy(root: Path | None = None, experiment: str = NAME) -> pd.Series:
    """The policy and aim that choose_aim's rule takes over every policy at once (the most validation rollouts
    under both bars, then the smallest mean worst_over_bar, then the smallest aim, then TURN_POLICIES order):
    the seed chosen on the validation paths as well as the aim. A row of validation_against_test."""
    return choose_policy_of(validation_against_test(root, experiment))


def choose_policy_of(pairs: pd.DataFrame) -> pd.Series:
    """choose_policy's row of a frame of (policy, aim) rows with columns under_bars, worst_over_bar, aim_m."""
    if pairs.empty:
        raise ValueError("choose_policy: no (policy, aim) rows")
    return _ranked(pairs).iloc[0]


def plot_by_aim(root: Path | None = None):
    """Validation rollouts under both bars (of 10) against the aim (cm behind the reference), one line per
    policy, one panel per training (by_aim); the chosen aims marked."""
    import matplotlib.pyplot as plt
    a = by_aim(root)
    a["variant"] = a["controller"].str.split("-").str[0]
    variants = list(dict.fromkeys(a["variant"]))
    fig, axes = plt.subplots(1, len(variants), figsize=(2.3 * len(variants), 2.8), sharey=True)
    for ax, v in zip(np.atleast_1d(axes), variants):
        for c, g in a[a["variant"] == v].groupby("controller", sort=False):
            line, = ax.plot(100 * g["aim_m"], g["under_bars"], lw=1, marker=".", label=c.split("-")[1])
            ch = g[g["chosen"]]
            ax.plot(100 * ch["aim_m"], ch["under_bars"], "o", mfc="none", ms=8, color=line.get_color())
        ax.axvline(100 * exp_rl_lag.trail_of(f"{v}-s0"), color="0.6", lw=0.8, ls="--")
        ax.set_title(f"{v}\n(trained: {exp_rl_lag.pass_rule_of(v + '-s0')})", fontsize=8)
        ax.set_xlabel("aim (cm behind)")
        ax.legend(fontsize=6, loc="upper right")
    np.atleast_1d(axes)[0].set_ylabel("validation rollouts under both bars")
    fig.suptitle("The aim set after training, on the validation paths (circle: chosen; dashed: trained)", fontsize=9)
    fig.tight_layout()
    return fig
