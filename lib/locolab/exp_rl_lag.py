"""Plugin: beyond the RL tracking paper -> experiment "rl-lag", table "rl-lag". Notebook 05.

Why are PPO's maximum x errors above the paper's? Eq. 6 ends an episode with -100 once the robot is past
the reference point (e_x < 0 and e_y < 0) but charges lagging behind it only through the squared distance,
(e_d C)^2 / B: 0.01 per 64 ms step at 0.1 m. The policies keep a margin of 4-9 cm behind the point, and
their maximum x error is that margin plus its swing. Here the lag itself is charged more:
SnakeTrackingEnv(lag_weight=w) adds -w (max(e_x, 0) C)^2 / B to every step that does not fail, so at w = 10
a lag of 0.1 m costs 0.11 per step instead of 0.01 (snake_tracking.lag_reward). Everything else is ppof's
(the paper's settings, PPO's update in numpy, 10^6 steps, seeds 0-2): ppolag10-s0..s2 (w = 10) and
ppolag100-s0..s2 (w = 100). The policies are judged as every other one, on the four test trajectories under
eq. 6's own rule (the lag term is a training reward only), and let go on past the reference point.
Tasks: ppof-s0..s2 (experiment rl's, the reference; evaluated only) and the trained runs
(data/rl-lag/<id>-{curve,episodes,run}.parquet, models/rl-lag/<id>.zip); finalize evaluates every trained
model: data/rl-lag/<controller>.parquet, one row per test trajectory (exp_rl_friction.first_and_whole).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from . import logs, paths, registry
from .registry import Experiment

NAME = "rl-lag"
DATA = paths.DATA / NAME
WEIGHTS = (10.0, 100.0)                  # lag_weight w of the trained runs
TRAIN_SEEDS = (0, 1, 2)
REFERENCE = ("ppof-s0", "ppof-s1", "ppof-s2")   # the same settings and seeds with eq. 6 alone (experiment rl)
QUICK_STEPS = 4096
COLUMNS = ["controller", "lag_weight", "trajectory", "steps", "cause", "max_err_x_m", "max_err_y_m", "mean_e_d_m",
           "mean_e_x_m", "speed_m_s", "below_paper", "whole_steps", "whole_cause", "whole_max_err_x_m",
           "whole_max_err_y_m", "whole_below_paper"]


def prefix(w: float) -> str:
    """The run prefix of lag weight w: 10 -> "ppolag10"."""
    return f"ppolag{w:g}"


TRAINED = tuple(f"{prefix(w)}-s{s}" for w in WEIGHTS for s in TRAIN_SEEDS)


def weight_of(controller: str) -> float:
    """The lag weight a controller was trained with: 0 for the reference runs (eq. 6 alone)."""
    p = controller.split("-")[0]
    for w in WEIGHTS:
        if p == prefix(w):
            return w
    return 0.0


def train_hp(w: float) -> dict:
    """The overrides of ppo.yml: ppof's numpy update and SnakeTrackingEnv(lag_weight=w)."""
    return {"update": "numpy", "env_kwargs": {"lag_weight": float(w)}}


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": f"{prefix(WEIGHTS[0])}-s0", "algo": "ppo", "seed": 0, "hp": train_hp(WEIGHTS[0]),
                 "steps": QUICK_STEPS}]
    return ([{"id": c, "controller": c} for c in REFERENCE]
            + [{"id": t, "algo": "ppo", "seed": int(t.split("-s")[1]), "hp": train_hp(weight_of(t)),
                "steps": 1_000_000} for t in TRAINED])


def run(task: dict, out) -> dict:
    if "algo" in task:              # a run with the lag term; finalize evaluates it
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    from . import rl_analysis
    return evaluate(task["controller"], rl_analysis.controller(task["controller"]), out.data)


def finalize(summaries: list[dict], out) -> list:
    """Evaluate every model trained with the lag term (models/rl-lag/ppolag*-s*.zip)."""
    files = []
    for p in sorted(Path(out.models).glob("ppolag*-s*.zip")):
        files += evaluate(p.stem, controller(p.stem, out.models), out.data,
                          ["0"] if out.quick else None)["files"]
    return files


def controller(name: str, models_dir: Path | None = None):
    """act(obs) -> action: a policy trained here (models_dir, default models/rl-lag/), else
    rl_analysis.controller(name) (experiment rl's)."""
    from . import rl_analysis, rl_training
    if weight_of(name) == 0.0:
        return rl_analysis.controller(name)
    path = Path(paths.MODELS / NAME if models_dir is None else models_dir) / f"{name}.zip"
    return rl_analysis.policy_controller(rl_training.load_model(rl_analysis._need(path), algo="ppo"))


def mean_lag(df: pd.DataFrame) -> dict:
    """The mean e_x (m) of a rollout: how far, on average, the reference point is ahead of the robot."""
    return {"mean_e_x_m": float(df["e_x_m"].mean())}


def evaluate(name: str, act, data_dir: Path, trajectories=None) -> dict:
    """Controller `act` (named `name`) on every test trajectory (or those listed): data_dir/<name>.parquet."""
    import torch
    from .exp_rl_friction import first_and_whole
    from .snake_tracking import TEST_TRAJECTORIES
    torch.set_num_threads(1)
    trajs = list(TEST_TRAJECTORIES) if trajectories is None else list(trajectories)
    rows = [{"controller": name, "lag_weight": weight_of(name), "trajectory": t,
             **first_and_whole(act, t, metrics=mean_lag)} for t in trajs]
    path = Path(data_dir) / f"{name}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": name, "lag_weight": weight_of(name), "trajectories": trajs,
                      "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"})
    return {"files": [path], "below_paper": int(sum(r["below_paper"] for r in rows)), "rollouts": len(rows)}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: PPO trained with the lag behind the reference point charged (two weights, "
    "3 seeds each) beside the same settings without",
    tasks, run, finalize,
    config={"weights": list(WEIGHTS), "reference": list(REFERENCE), "trained": list(TRAINED)},
    notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, REFERENCE then TRAINED order."""
    from .exp_rl_friction import load_rollouts
    return load_rollouts((paths.REPO if root is None else Path(root)) / "data" / NAME, (*REFERENCE, *TRAINED),
                         COLUMNS, NAME)


@registry.table(NAME, "Beyond the RL paper: PPO trained with the lag charged, per run, test trajectories "
                "completed and under the paper's maxima, worst errors and mean lag", experiment=NAME)
def lag_table(root: Path | None = None) -> pd.DataFrame:
    """One row per controller, of the four test trajectories: outcome counts and worst errors
    (exp_rl_friction.outcome_counts), the lag weight it was trained with and the mean lag e_x (m) over the four."""
    from .exp_rl_friction import outcome_counts
    df = load(root)
    g = df.groupby(["controller"], sort=False)
    t = outcome_counts(g)
    e = g.agg(lag_weight=("lag_weight", "first"), mean_e_x_m=("mean_e_x_m", "mean")).reset_index()
    return e.merge(t, on="controller", how="left", validate="one_to_one")


def errors(root: Path | None = None) -> pd.DataFrame:
    """Per controller and trajectory: how the rollout ended, the maximum x and y errors (m), the mean lag
    (m) and the paper's PPO maxima beside them."""
    from . import paper
    df = load(root)
    out = df[["controller", "lag_weight", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "mean_e_x_m",
              "below_paper", "whole_cause", "whole_below_paper"]].copy()
    out["paper_max_err_x_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][0])
    out["paper_max_err_y_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][1])
    return out


def plot_training(data_dir: Path = DATA):
    """The logged mean episodic training reward of the lag runs beside ppof's (experiment rl's), against
    training steps. The lag runs' rewards include the lag term, so they lie lower by construction."""
    from . import rl_analysis as ra
    return ra.plot_training_beside(TRAINED, data_dir, "lag charged", REFERENCE, "eq. 6")
