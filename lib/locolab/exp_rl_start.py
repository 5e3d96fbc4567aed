"""Plugin: beyond the RL tracking paper -> experiment "rl-start", table "rl-start". Notebook 05.

Every policy trained, and every test so far ran, with the robot at rest facing +x (the world frame of
snake_tracking), so on the +/-22.5 deg test trajectories it must first turn onto the path. The paper does not
say which way its robot faced at the start of those trajectories. rl-start repeats rl-aim's whole procedure
(exp_rl_aim.run_policy: validation paths at every aim, choose_aim, the test trajectories at every aim) for the
same policies with the robot turned at rest to face along the first piece (SnakeTrackingEnv(start="path")):
a second reading of that unstated detail, judged the same way. Paths whose first piece lies along +x (0 deg,
the combined trajectory) start as before.
Tasks: one per policy (exp_rl_aim.TURN_POLICIES); data/rl-start/<controller>-validation.parquet and
<controller>-test.parquet, rl-aim's columns. Reads models/rl-lag.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import exp_rl_aim, paths, registry
from .registry import Experiment

NAME = "rl-start"
DATA = paths.DATA / NAME
START = "path"
QUICK_TRAJECTORY = "-22.5"          # --quick: one test trajectory where the start differs


def run(task: dict, out) -> dict:
    return exp_rl_aim.run_policy(task["controller"], out, START, QUICK_TRAJECTORY)


registry.experiment(Experiment(
    NAME, "beyond the RL paper: rl-aim's procedure (aim chosen on validation paths, then the test) with the "
    "robot starting turned along the first piece of its path instead of facing +x",
    exp_rl_aim.tasks, run, None,
    config={**exp_rl_aim.CONFIG, "start": START},
    notebook="05-rl-tracking"))


@registry.table(NAME, "Beyond the RL paper: rl-aim with the robot starting along its path's first piece; test "
                "trajectories under the paper's maxima at the aim chosen on validation paths and at the trained one",
                experiment=NAME)
def start_table(root: Path | None = None) -> pd.DataFrame:
    """exp_rl_aim.aim_table's columns for rl-start's rollouts, with beside them, per policy, rl-aim's chosen
    aim (m) and test trajectories under both maxima at it (the robot facing +x)."""
    t = exp_rl_aim.aim_table(root, experiment=NAME)
    x = exp_rl_aim.aim_table(root)[["controller", "chosen_aim_m", "test_below_paper"]].rename(
        columns={"chosen_aim_m": "facing_x_chosen_aim_m", "test_below_paper": "facing_x_test_below_paper"})
    return t.merge(x, on="controller", how="left", validate="one_to_one")


def runs_table(runs, aim: pd.DataFrame, start: pd.DataFrame) -> pd.DataFrame:
    """Per rl-lag run of `runs`: its mean logged training reward over the 10^5 steps up to 10^6 and up to
    2 x 10^6 (exp_rl_lag.reward_at), and of the four test trajectories those under both of the paper's maxima,
    at the aim chosen on the validation paths, at the aim it trained with and (choosing on the test) at the
    best aim: facing +x (`aim`, exp_rl_aim.aim_table()), then facing along the path (`start`, start_table();
    the columns *_path_start)."""
    from . import exp_rl_lag
    counts = ["chosen_aim_m", "test_below_paper", "trained_aim_below_paper", "best_aim_below_paper"]
    return (exp_rl_lag.reward_at(runs)
            .merge(aim[["controller", *counts]], on="controller", validate="one_to_one")
            .merge(start[["controller", *counts]], on="controller", suffixes=("", "_path_start"),
                   validate="one_to_one"))


def family_report(runs, errors: pd.DataFrame, family: str, aim: pd.DataFrame,
                  start: pd.DataFrame) -> list[pd.DataFrame]:
    """A notebook's three tables on rl-lag runs `runs`: runs_table(runs, aim, start); its counts under both
    maxima summed per run prefix (column family); and the rows of `errors` (exp_rl_lag.errors()) of every run
    of prefix `family`."""
    per = runs_table(runs, aim, start)
    counts = ["trained_aim_below_paper", "test_below_paper", "trained_aim_below_paper_path_start",
              "test_below_paper_path_start"]
    sums = per.groupby(per["controller"].str.split("-").str[0].rename("family"), sort=False)[counts].sum()
    rows = errors[errors["controller"].str.startswith(f"{family}-s")]
    return [per, sums.reset_index(), rows[["controller", "trajectory", "cause", "max_err_x_m", "max_err_y_m",
                                           "mean_e_x_m", "below_paper"]]]


def start_errors(controller: str = "ppow2trail30e6-s2", aim_m: float = 0.01, trajectory: str = "-22.5",
                 seconds: float = 6.0) -> pd.DataFrame:
    """The first `seconds` (s) of `controller` aimed aim_m (m) behind the reference on a test trajectory, from
    each start: columns start, t_s, e_x_m, e_y_m, theta_rad (rollouts run here, eq. 6's rule)."""
    import torch
    from . import rl_analysis
    from .snake_tracking import STARTS, TEST_TRAJECTORIES
    torch.set_num_threads(1)
    act = exp_rl_aim.aimed(exp_rl_aim.policy(controller), aim_m)
    frames = []
    for s in STARTS:
        df = rl_analysis.rollout(act, TEST_TRAJECTORIES[trajectory], start=s)
        df = df[df["t_s"] <= seconds][["t_s", "e_x_m", "e_y_m", "theta_rad"]]
        frames.append(df.assign(start=s))
    return pd.concat(frames, ignore_index=True)[["start", "t_s", "e_x_m", "e_y_m", "theta_rad"]]


def start_summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per start of a start_errors frame: the largest |e_x| and |e_y| (m) and the time (s) of the largest |e_y|."""
    rows = []
    for s, g in df.groupby("start", sort=False):
        ey = g["e_y_m"].abs().to_numpy()
        rows.append({"start": s, "max_abs_e_x_m": float(g["e_x_m"].abs().max()), "max_abs_e_y_m": float(ey.max()),
                     "t_of_max_e_y_s": float(g["t_s"].to_numpy()[ey.argmax()])})
    return pd.DataFrame(rows)


def plot_start_errors(df: pd.DataFrame, trajectory: str = "-22.5"):
    """e_x, e_y (m) and the heading (deg) against time (s) from each start (start_errors), with the paper's
    maxima on `trajectory`."""
    import matplotlib.pyplot as plt
    from . import paper
    from .snake_tracking import TEST_TRAJECTORIES
    px, py = paper.RL["max_errors_m"][trajectory]
    fig, axes = plt.subplots(1, 3, figsize=(9.5, 2.6))
    for s, g in df.groupby("start", sort=False):
        label = {"x": "facing +x", "path": "facing along the path"}[s]
        axes[0].plot(g["t_s"], g["e_x_m"], label=label)
        axes[1].plot(g["t_s"], g["e_y_m"], label=label)
        axes[2].plot(g["t_s"], np.degrees(g["theta_rad"]), label=label)
    for ax, lim, name in zip(axes[:2], (px, py), ("e_x (m)", "e_y (m)")):
        for v in (lim, -lim):
            ax.axhline(v, color="0.5", lw=0.8, ls="--")
        ax.set_ylabel(name)
    axes[2].axhline(TEST_TRAJECTORIES[trajectory][0][0], color="0.5", lw=0.8, ls="--")     # the first piece
    axes[2].set_ylabel("heading (deg)")
    for ax in axes:
        ax.set_xlabel("t (s)")
    axes[1].legend(fontsize=7)
    fig.suptitle(f"The start on {trajectory}°: errors and heading (dashed: the paper's maxima; the path's heading)",
                 fontsize=9)
    fig.tight_layout()
    return fig
