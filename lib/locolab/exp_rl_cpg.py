"""Plugin: beyond the RL tracking paper -> experiment "rl-cpg", table "rl-cpg". Notebook 05.

The paper's closing section: "future work will focus on integrating CPG-based controllers to enhance
locomotion/trajectory tracking and conducting a rigorous comparative study against these classical control
paradigms". Here the serpenoid parameters the policy sets pass through a central pattern generator
(locolab.cpg: phase oscillators and critically damped amplitudes whose fixed point is eq. 5;
SnakeTrackingEnv(drive="cpg")) instead of straight into eq. 5. The state and action are the paper's.
Controllers, each on the four test trajectories under both drives (eq. 5 and the CPG):
- the committed policies trained on eq. 5: ppo-s0..s2 (the paper's settings), ppof-s0..s2 (the same with
  the numpy update), and the LOS baseline (the classical paradigm);
- new, ppoc-s0..s2: ppof's settings and seeds trained through the CPG (10^6 steps each), the paper's state
  (which holds the CPG's targets); ppocs-s0..s2: the same with the wave the joints receive in the state
  instead (the CPG's amplitudes, phase differences and offset: SnakeTrackingEnv(cpg_obs=True)).
Per rollout: how it ended and its errors, as in the error table; the commands' smoothness (their rate of
change, rad/s, and second difference, rad/s^2) and the servos' mechanical power (W) and cost of transport
(`effort`).
Tasks: one per committed controller (data/rl-cpg/<controller>.parquet, one row per drive and trajectory);
ppoc-s<seed> and ppocs-s<seed> train (data/rl-cpg/<id>-{curve,episodes,run}.parquet, models/rl-cpg/), and
finalize evaluates every such model the same way.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paths, registry
from .registry import Experiment

NAME = "rl-cpg"
DATA = paths.DATA / NAME
CONTROLLERS = ("ppo-s0", "ppo-s1", "ppo-s2", "ppof-s0", "ppof-s1", "ppof-s2", "los")
DRIVES = ("eq5", "cpg")
TRAIN_SEEDS = (0, 1, 2)
TRAINED = (*(f"ppoc-s{s}" for s in TRAIN_SEEDS), *(f"ppocs-s{s}" for s in TRAIN_SEEDS))
QUICK_STEPS = 4096
QUICK_CASES = {"drives": ["cpg"], "trajectories": ["0"]}
COLUMNS = ["controller", "drive", "trajectory", "steps", "cause", "max_err_x_m", "max_err_y_m", "mean_e_d_m",
           "speed_m_s", "below_paper", "cmd_rate_rms_rad_s", "cmd_accel_rms_rad_s2", "cmd_accel_max_rad_s2",
           "power_w", "cost_of_transport", "whole_steps", "whole_cause", "whole_max_err_x_m", "whole_max_err_y_m", "whole_below_paper"]
GRAVITY_M_S2 = 9.81


def train_hp(prefix: str = "ppoc") -> dict:
    """The overrides of ppo.yml for PPO trained through the CPG: the numpy update (as ppof), drive="cpg"; for
    "ppocs" also the CPG's own state in the policy's (SnakeTrackingEnv(cpg_obs=True))."""
    kw = {"drive": "cpg", **({"cpg_obs": True} if prefix == "ppocs" else {})}
    return {"update": "numpy", "env_kwargs": kw}


def prefix_of(task_id: str) -> str:
    return task_id.split("-")[0]


def full_cases() -> dict:
    from .snake_tracking import TEST_TRAJECTORIES
    return {"drives": list(DRIVES), "trajectories": list(TEST_TRAJECTORIES)}


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "los", "controller": "los", **QUICK_CASES},
                {"id": "ppoc-s0", "algo": "ppo", "seed": 0, "hp": train_hp(), "steps": QUICK_STEPS}]
    return ([{"id": c, "controller": c, **full_cases()} for c in CONTROLLERS]
            + [{"id": t, "algo": "ppo", "seed": int(t.split("-s")[1]), "hp": train_hp(prefix_of(t)),
                "steps": 1_000_000} for t in TRAINED])


def run(task: dict, out) -> dict:
    if "algo" in task:              # PPO trained through the CPG; finalize evaluates it
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    from . import rl_analysis
    return evaluate(task["controller"], rl_analysis.controller(task["controller"]), task, out.data)


def finalize(summaries: list[dict], out) -> list:
    """Evaluate every policy trained through the CPG (models/rl-cpg/ppoc-s*.zip, ppocs-s*.zip) under both drives."""
    files = []
    for p in sorted(Path(out.models).glob("ppoc*-s*.zip")):
        files += evaluate(p.stem, controller(p.stem, out.models), QUICK_CASES if out.quick else full_cases(),
                          out.data)["files"]
    return files


def controller(name: str, models_dir: Path | None = None):
    """act(obs) -> action: a policy trained here (ppoc-*, ppocs-*: models_dir, default models/rl-cpg/; ppocs
    reads SnakeTrackingEnv(cpg_obs=True)'s state), else rl_analysis.controller(name) (experiment rl's, LOS)."""
    from . import rl_analysis
    if prefix_of(name) not in ("ppoc", "ppocs"):
        return rl_analysis.controller(name)
    act = rl_analysis.controller(name, paths.MODELS / NAME if models_dir is None else models_dir, algo="ppo")
    act.cpg_obs = prefix_of(name) == "ppocs"
    return act


def effort(df: pd.DataFrame) -> dict:
    """Of a rollout with effort columns (rl_analysis.rollout(effort=True)), over the commands the policy
    chose (row 0, the reset's, left out), steps and joints: the RMS rate of change of the commanded joint
    angles (rad/s), the RMS and the largest second difference of them over dt^2 (rad/s^2: how abruptly the
    commands change; a steady serpenoid wave of amplitude a: a (omega / dt)^2 / sqrt 2), the mean actuator
    power (W) and the cost of transport, mean power / (m g speed) (dimensionless; inf when the robot did not
    move)."""
    u = df[[c for c in df.columns if c.startswith("u") and c.endswith("_rad")]].to_numpy()[1:]
    dt = float(df["t_s"].iloc[1] - df["t_s"].iloc[0]) if len(df) > 1 else 1.0
    rate, accel = np.diff(u, axis=0) / dt, np.diff(u, 2, axis=0) / dt ** 2
    from .exp_rl_friction import mean_speed
    power = float(df["power_w"].iloc[1:].mean()) if len(df) > 1 else 0.0
    mass, speed = robot_mass_kg(), mean_speed(df)
    return {"cmd_rate_rms_rad_s": float(np.sqrt(np.mean(rate ** 2))) if rate.size else 0.0,
            "cmd_accel_rms_rad_s2": float(np.sqrt(np.mean(accel ** 2))) if accel.size else 0.0,
            "cmd_accel_max_rad_s2": float(np.abs(accel).max()) if accel.size else 0.0, "power_w": power,
            "cost_of_transport": power / (mass * GRAVITY_M_S2 * speed) if speed > 0 else float("inf")}


@functools.lru_cache(maxsize=1)
def robot_mass_kg() -> float:
    """The planar snake's total mass (kg; the MJCF's head body and all behind it: 0.5 + 8 x 0.1)."""
    from .snake_tracking import SnakeTrackingEnv
    return float(SnakeTrackingEnv().model.body_subtreemass[1])


def evaluate(name: str, act, cases: dict, data_dir: Path) -> dict:
    """Controller `act` (named `name`) under every drive of cases["drives"] on every path of
    cases["trajectories"]: data_dir/<name>.parquet."""
    import torch
    from .exp_rl_friction import first_and_whole
    torch.set_num_threads(1)
    rows = [{"controller": name, "drive": drive, "trajectory": traj,
             **first_and_whole(act, traj, metrics=effort, drive=drive, effort=True)}
            for drive in cases["drives"] for traj in cases["trajectories"]]
    path = Path(data_dir) / f"{name}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": name, "drives": cases["drives"], "trajectories": cases["trajectories"],
                      "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"})
    return {"files": [path], "below_paper": int(sum(r["below_paper"] for r in rows)), "rollouts": len(rows)}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: the serpenoid parameters through a CPG; committed policies and LOS under both "
    "drives, PPO trained through the CPG",
    tasks, run, finalize,
    config={"controllers": list(CONTROLLERS), "drives": list(DRIVES), "trained": list(TRAINED)},
    notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, controllers in CONTROLLERS then TRAINED order."""
    from .exp_rl_friction import load_rollouts
    return load_rollouts((paths.REPO if root is None else Path(root)) / "data" / NAME, (*CONTROLLERS, *TRAINED),
                         COLUMNS, NAME)


def kind(controller: str) -> str:
    """The controller's group: its run prefix ("ppo", "ppof", "ppoc", "ppocs") or "los"."""
    return controller.split("-")[0]


@registry.table(NAME, "Beyond the RL paper: per controller and drive (eq. 5 or the CPG), test trajectories "
                "completed, under the paper's maxima, command smoothness and power", experiment=NAME)
def cpg_table(root: Path | None = None) -> pd.DataFrame:
    """One row per controller and drive, of the four test trajectories: outcome counts and worst errors
    (exp_rl_friction.outcome_counts), and over the four (`effort`): the mean RMS command rate (rad/s), the
    mean RMS and the largest command second difference (rad/s^2), the mean actuator power (W) and the mean
    cost of transport of the rollouts that moved."""
    from .exp_rl_friction import outcome_counts
    df = load(root)
    g = df.groupby(["controller", "drive"], sort=False)
    t = outcome_counts(g)
    e = g.agg(cmd_rate_rms_rad_s=("cmd_rate_rms_rad_s", "mean"), cmd_accel_rms_rad_s2=("cmd_accel_rms_rad_s2", "mean"),
              cmd_accel_max_rad_s2=("cmd_accel_max_rad_s2", "max"), power_w=("power_w", "mean"),
              cost_of_transport=("cost_of_transport", lambda c: float(c[np.isfinite(c)].mean()))).reset_index()
    return t.merge(e, on=["controller", "drive"], how="left", validate="one_to_one")


def by_kind(root: Path | None = None) -> pd.DataFrame:
    """Per controller group (seeds together) and drive: rollouts, those reaching the end (eq. 6 and let past
    the reference point), those under the paper's maxima, the mean of the per-run worst x and y errors (m),
    mean speed (m/s), RMS command rate (rad/s), RMS command second difference (rad/s^2) and cost of
    transport."""
    t = cpg_table(root)
    t["kind"] = t["controller"].map(kind)
    g = t.groupby(["kind", "drive"], sort=False)
    return g.agg(runs=("controller", "nunique"), rollouts=("trajectories", "sum"), reached_end=("reached_end", "sum"),
                 whole_reached_end=("whole_reached_end", "sum"), below_paper=("below_paper", "sum"),
                 worst_err_x_m=("worst_err_x_m", "mean"), worst_err_y_m=("worst_err_y_m", "mean"),
                 speed_m_s=("speed_m_s", "mean"), cmd_rate_rms_rad_s=("cmd_rate_rms_rad_s", "mean"),
                 cmd_accel_rms_rad_s2=("cmd_accel_rms_rad_s2", "mean"), cost_of_transport=("cost_of_transport", "mean")).reset_index()


def errors(root: Path | None = None) -> pd.DataFrame:
    """Per trajectory, controller and drive: the maximum x and y errors (m), how the rollout ended, and the
    paper's PPO maxima beside them (the error table's layout)."""
    from . import paper
    df = load(root)
    out = df[["trajectory", "controller", "drive", "cause", "max_err_x_m", "max_err_y_m", "below_paper"]].copy()
    out["paper_max_err_x_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][0])
    out["paper_max_err_y_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][1])
    return out


def plot_training(data_dir: Path = DATA, reference=("ppof-s0", "ppof-s1", "ppof-s2")):
    """The logged mean episodic training reward of the runs trained through the CPG (TRAINED) beside the same
    settings' runs on eq. 5 (`reference`, experiment rl's), against training steps."""
    from . import rl_analysis as ra
    return ra.plot_training_beside(TRAINED, data_dir, "through the CPG", reference, "eq. 5")


def plot_commands(controllers=("los", "ppoc-s0"), trajectory: str = "combined", joint: int = 8,
                  seconds: float = 12.0):
    """Per controller a panel: joint `joint`'s commanded angle (rad) over the first `seconds` of its rollout
    on `trajectory`, under eq. 5 and through the CPG (simulated here, deterministic). Where eq. 5 jumps
    because the controller changed beta, the CPG's phase runs on."""
    import matplotlib.pyplot as plt
    from . import rl_analysis as ra
    from .snake_tracking import TEST_TRAJECTORIES
    fig, axes = plt.subplots(len(controllers), 1, figsize=(8, 2.3 * len(controllers)), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], controllers):
        act = controller(name)
        for drive, style in zip(DRIVES, ("-", "--")):
            df = ra.rollout(act, TEST_TRAJECTORIES[trajectory], drive=drive, effort=True)
            df = df[df["t_s"] <= seconds]
            ax.step(df["t_s"], df[f"u{joint}_rad"], style, where="pre", lw=1, label=drive)
        ax.set_ylabel(f"joint {joint} (rad)")
        ax.set_title(f"{name} on {trajectory}: joint {joint}'s command, eq. 5 against the CPG", fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("t (s)")
    return fig
