"""Plugin: beyond the RL tracking paper -> experiment "rl-ensemble", table "rl-ensemble". Notebook 05.

Seed to seed, the same PPO training gives policies whose misses fall on different test paths (rl-aim: of
`ppow2trail30e6`'s eight seeds, each is under both of the paper's maxima on 0 to 3 of the four). Averaging
the actions of several independently trained policies is the usual way to spend that spread: does the mean
action of one training's seeds track better than its members?

Fixed before any ensemble was run (and before any of its rollouts was seen):
- the members: every seed of a run prefix whose mean logged training reward over the last 10^5 of its 10^6
  steps is above LEARNED_ABOVE (-100; exp_rl_lag.reward_at), read from the committed training curves only;
  ENSEMBLES names the two prefixes, `ppow2trail30e6` (eight seeds, all learned) and `ppow2trail30e6p` (its
  wave's phase in the state; eight seeds, six learned);
- the controller: the plain mean of the members' deterministic actions (each in [-1, 1]) at every step,
  every member reading the same state (mean_policy);
- the procedure: rl-aim's whole (exp_rl_aim.run_policy: the 10 validation paths at every aim of AIMS_M,
  choose_aim, the four test trajectories at every aim), once facing +x (rl-aim's start) and once facing
  along the first piece (rl-start's);
- the question: is an ensemble under both of the paper's maxima on all four test trajectories at the aim
  chosen on the validation paths? Beside it: how many of its members are, and their counts at their own
  chosen aims.
An ensemble of PPO policies is not one PPO policy: a yes here would not meet the issue's target for PPO as the
paper trains it, and is reported as what it is.
Tasks: one per ensemble and start; data/rl-ensemble/<ensemble>-<start>-validation.parquet and -test.parquet,
rl-aim's columns. Reads models/rl-lag and data/rl-lag's curves.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import exp_rl_aim, exp_rl_lag, exp_rl_start, paths, registry
from .registry import Experiment

NAME = "rl-ensemble"
DATA = paths.DATA / NAME
LEARNED_ABOVE = -100.0                 # mean training reward over the last 10^5 of 10^6 steps
ENSEMBLES = {"ensw": "ppow2trail30e6", "ensp": "ppow2trail30e6p"}     # ensemble -> the run prefix of its members
STARTS = exp_rl_aim.STARTS                                         # start -> the experiment its members ran in


def candidates(ensemble: str) -> list[str]:
    """Every trained seed of the ensemble's run prefix (exp_rl_lag.TRAIN_SEEDS and MORE_SEEDS)."""
    if ensemble not in ENSEMBLES:
        raise KeyError(f"rl-ensemble: no ensemble {ensemble!r}; known: {', '.join(ENSEMBLES)}")
    p = ENSEMBLES[ensemble]
    return [f"{p}-s{s}" for s in (*exp_rl_lag.TRAIN_SEEDS, *exp_rl_lag.MORE_SEEDS.get(p, ()))]


def members(ensemble: str) -> list[str]:
    """The seeds of candidates(ensemble) that learned: mean training reward over the last 10^5 of 10^6 steps
    above LEARNED_ABOVE, from the committed curves (exp_rl_lag.reward_at)."""
    r = exp_rl_lag.reward_at(candidates(ensemble), steps=(1_000_000,))
    return list(r.loc[r["reward_at_1e6"] > LEARNED_ABOVE, "controller"])


class mean_policy:
    """act(obs) -> the mean of `acts`' actions on obs; every act must read the same state and drive the same
    robot (their rl_analysis.ROLLOUT_ATTRS agree), which this one then reads and drives."""

    def __init__(self, acts):
        acts = list(acts)
        if not acts:
            raise ValueError("mean_policy: no members")
        from .rl_analysis import rollout_attrs
        flags = [rollout_attrs(a) for a in acts]
        if any(f != flags[0] for f in flags[1:]):
            raise ValueError(f"mean_policy: the members read different states or drive different robots: {flags}")
        self.acts = acts
        vars(self).update(flags[0])

    def __call__(self, obs):
        return np.mean([np.asarray(a(obs), dtype=np.float64) for a in self.acts], axis=0)


def ensemble_policy(ensemble: str) -> mean_policy:
    """The ensemble's controller, its members as trained but without their trained aim (exp_rl_aim.policy)."""
    return mean_policy(exp_rl_aim.policy(m) for m in members(ensemble))


def tasks(quick: bool) -> list[dict]:
    t = [{"id": f"{e}-{s}", "ensemble": e, "start": s} for e in ENSEMBLES for s in STARTS]
    return t[:1] if quick else t


def run(task: dict, out) -> dict:
    e, start = task["ensemble"], task["start"]
    trails = {exp_rl_lag.trail_of(m) for m in members(e)}
    if len(trails) != 1:
        raise ValueError(f"rl-ensemble {e}: members trained at different aims {sorted(trails)}")
    quick = "0" if start == "x" else exp_rl_start.QUICK_TRAJECTORY       # as rl-aim's and rl-start's --quick
    return exp_rl_aim.run_policy(e, out, start, quick, act=ensemble_policy(e), trained_trail_m=trails.pop(),
                                 stem=task["id"])


registry.experiment(Experiment(
    NAME, "beyond the RL paper: the mean action of one rl-lag training's seeds that learned, aimed and judged "
    "as rl-aim's and rl-start's policies are",
    tasks, run, None,
    config={"ensembles": ENSEMBLES, "learned_above": LEARNED_ABOVE, "starts": STARTS, **exp_rl_aim.CONFIG},
    notebook="05-rl-tracking"))


def load(kind: str = "test", root: Path | None = None) -> pd.DataFrame:
    """Every ensemble's rollouts of `kind` ("validation" or "test", every aim), with a column start."""
    return exp_rl_aim.load_runs(NAME, tasks(False), kind, root)


@registry.table(NAME, "Beyond the RL paper: the mean action of a training's seeds that learned; test trajectories "
                "under the paper's maxima at the aim chosen on validation paths, beside its members'",
                experiment=NAME)
def ensemble_table(root: Path | None = None) -> pd.DataFrame:
    """One row per ensemble and start: its members, the aim choose_aim took and the validation rollouts under
    both bars at it (of 10), the test trajectories under both of the paper's maxima at that aim (of 4), at
    the members' trained aim and at the best aim of the grid (choosing on the test: a diagnosis); beside them,
    from rl-aim (start x) or rl-start (path), the members under both on all four at their own chosen aims,
    the most any member is under both on, and the members' sum."""
    val, test = load("validation", root), load("test", root)
    member_runs = {e: members(e) for e in ENSEMBLES}
    counts = {s: exp_rl_aim.aim_table(root, experiment=x).set_index("controller")["test_below_paper"]
              for s, x in STARTS.items()}
    rows = []
    for t in tasks(False):
        e, s = t["ensemble"], t["start"]
        v = val[(val["controller"] == e) & (val["start"] == s)]
        every = test[(test["controller"] == e) & (test["start"] == s)]
        aim = exp_rl_aim.choose_aim(v)
        ms = member_runs[e]
        trail = exp_rl_lag.trail_of(ms[0])
        mine = counts[s].loc[ms]
        per_aim = every.groupby("aim_m")["below_paper"].sum()
        rows.append({"ensemble": e, "start": s, "members": " ".join(m.split("-")[1] for m in ms),
                     "n_members": len(ms), "chosen_aim_m": aim,
                     "validation_under_bars": int(v.loc[v["aim_m"] == aim, "under_bars"].sum()),
                     "test_below_paper": int(every.loc[every["aim_m"] == aim, "below_paper"].sum()),
                     "trained_aim_below_paper": int(per_aim.get(trail, 0)),
                     "best_aim_below_paper": int(per_aim.max()),
                     "members_all_four": int((mine == 4).sum()), "members_best": int(mine.max()),
                     "members_sum": int(mine.sum())})
    return pd.DataFrame(rows)


def errors(root: Path | None = None) -> pd.DataFrame:
    """Each ensemble's test rollouts at its chosen aim, per start: maxima (m) beside the paper's, and the mean
    e_x (m; > 0: the robot behind the reference point)."""
    from . import paper
    test = load("test", root)
    out = test[test["chosen"]][["controller", "start", "aim_m", "trajectory", "cause", "max_err_x_m",
                                "max_err_y_m", "below_paper", "mean_e_x_m"]].reset_index(drop=True)
    mx = paper.RL["max_errors_m"]
    out.insert(6, "paper_max_err_x_m", out["trajectory"].map(lambda t: mx[t][0]))
    out.insert(8, "paper_max_err_y_m", out["trajectory"].map(lambda t: mx[t][1]))
    return out


def speed_table(ensemble: str, trajectory: str = "0", aim_m: float | None = None) -> pd.DataFrame:
    """The ensemble and each of its members on one test trajectory at one aim (default: the aim they trained
    with), simulated here: steps, how it ended, the mean speed of the centre of mass (straight-line distance
    from start to end over the time, m/s), the mean |amplitude| alpha_1..n after the first 40 steps (rad), and
    e_x at the end and at its largest (m)."""
    from . import rl_analysis
    from .snake_tracking import TEST_TRAJECTORIES
    import torch
    torch.set_num_threads(1)
    ens = ensemble_policy(ensemble)
    aim = exp_rl_lag.trail_of(members(ensemble)[0]) if aim_m is None else aim_m
    rows = []
    for name, act in ((ensemble, ens), *zip(members(ensemble), ens.acts)):
        df = rl_analysis.rollout(exp_rl_aim.aimed(act, aim), TEST_TRAJECTORIES[trajectory])
        rows.append({"controller": name, "aim_m": aim, "steps": int(df["k"].iloc[-1]),
                     "cause": rl_analysis.ending(df),
                     "speed_m_s": float(np.hypot(df["x_m"].iloc[-1] - df["x_m"].iloc[0],
                                                 df["y_m"].iloc[-1] - df["y_m"].iloc[0]) / df["t_s"].iloc[-1]),
                     "mean_abs_alpha_rad": float(df[[f"p{i}" for i in range(ens.n_joints)]].iloc[40:].abs().to_numpy().mean()),
                     "end_e_x_m": float(df["e_x_m"].iloc[-1]), "max_e_x_m": float(df["e_x_m"].max())})
    return pd.DataFrame(rows)
