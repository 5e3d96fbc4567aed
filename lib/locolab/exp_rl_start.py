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
    config={"policies": list(exp_rl_aim.TURN_POLICIES), "aims_m": list(exp_rl_aim.AIMS_M),
            "validation_seed": exp_rl_aim.VALIDATION_SEED, "straight": exp_rl_aim.N_STRAIGHT,
            "turns": exp_rl_aim.N_TURNS, "worst_cap": exp_rl_aim.WORST_CAP, "start": START},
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
