"""Plugin: the RL tracking paper (../shared/papers/rl-snake-tracking.txt) -> experiment "rl",
tables "rl-rewards" and "rl-errors", benchmark "rl". Notebook 05-rl-tracking.

Tasks: one per algorithm and seed (PPO with seeds 0, 1, 2; SAC, TD3, DDPG with seed 0), 10^6 steps each;
and, beyond the paper, PPO with four environments x 512 steps per rollout (ppo4-s0..s2), and that layout with
observations standardised by their running statistics (ppo4n-s0..s3), and the paper's layout with them
(ppon-s0..s2), and the paper's settings on a ground of random friction per episode (ppor-s0..s2), and
so with the measured velocity of the body in the state (ppovr-s0..s2), and that state on the MJCF's
ground (ppov-s0..s2), and the paper's settings with PPO's update in numpy (ppof-s0..s2, locolab.numpy_ppo),
trained three times as long too (ppofl-s0..s1, 3 x 10^6 steps), and with the original PPO code's settings
where SB3's differ (ppo1-s0..s2: advantages standardised over the rollout, no gradient clipping, the
observation filter, value loss weight 1), and that update without the filter (ppo1u-s0..s5)
(rl_training.VARIANTS).
A task resumes from its latest checkpoint in .scratch/work/rl/<id>/ckpt/ when there is one (set
LOCOLAB_RL_FRESH=1 to start over); LOCOLAB_RL_WALL_BUDGET_S=<seconds> stops a run at the first 50k-step
checkpoint after that much wall time, so a long off-policy run spreads over several sessions:
    python -m locolab regenerate rl --only sac-s0      # continues where the last session stopped
The finalize step evaluates every trained policy and the classical LOS controller on the four test
trajectories (data/rl/eval-<controller>-<trajectory>.parquet).
"""
from __future__ import annotations

import os

from . import registry
from .registry import BenchResult, Experiment

PPO_SEEDS = (0, 1, 2)
VARIANT_SEEDS = {"ppo4": PPO_SEEDS, "ppo4n": (0, 1, 2, 3), "ppon": (0, 1, 2), "ppor": (0, 1, 2),
                 "ppovr": (0, 1, 2), "ppov": (0, 1, 2), "ppof": (0, 1, 2),
                 "ppofl": (0, 1), "ppo1": (0, 1, 2), "ppo1u": (0, 1, 2, 3, 4, 5)}
OFF_POLICY = ("sac", "td3", "ddpg")
QUICK_STEPS = {"ppo": 4096, "sac": 1000, "td3": 1000, "ddpg": 1000}


def tasks(quick: bool) -> list[dict]:
    from .rl_training import VARIANTS
    out = [{"id": f"ppo-s{s}", "algo": "ppo", "seed": s} for s in PPO_SEEDS]
    out += [{"id": f"{a}-s0", "algo": a, "seed": 0} for a in OFF_POLICY]
    # beyond the paper: PPO with four environments x 512 steps (faster; does it learn as well?)
    for v, (algo, hp) in VARIANTS.items():
        out += [{"id": f"{v}-s{s}", "algo": algo, "seed": s, "hp": hp} for s in VARIANT_SEEDS.get(v, PPO_SEEDS)]
    for t in out:
        t["steps"] = QUICK_STEPS[t["algo"]] if quick else int(t.get("hp", {}).get("total_timesteps", 1_000_000))
    return out


def run(task: dict, out) -> dict:
    from . import rl_training
    budget = os.environ.get("LOCOLAB_RL_WALL_BUDGET_S")
    quick = task["steps"] < 1_000_000       # QUICK_STEPS
    return rl_training.train(
        task["algo"], task["seed"], task_id=task["id"], data_dir=out.data, models_dir=out.models,
        scratch=out.scratch, total_timesteps=task["steps"] if quick else None,
        checkpoint_every=1000 if quick else 50_000,
        wall_budget_s=float(budget) if budget else None, hp_overrides=task.get("hp"),
        resume=os.environ.get("LOCOLAB_RL_FRESH") != "1")


def finalize(summaries: list[dict], out) -> list:
    from . import rl_analysis
    return rl_analysis.evaluate_all(out.data, out.models)


registry.experiment(Experiment(
    "rl", "RL tracking: PPO (3 seeds), SAC, TD3, DDPG on the planar snake; LOS baseline",
    tasks, run, finalize,
    config={"env": "locolab/SnakeTracking-v0", "hyperparams": "lib/locolab/hyperparams/*.yml",
            "checkpoint_every": 50_000},
    notebook="05-rl-tracking"))


@registry.table("rl-rewards", "Table 2: mean episodic training reward per algorithm, ours beside the paper's",
                experiment="rl")
def rl_rewards():
    from . import rl_analysis
    return rl_analysis.rewards_table()


@registry.table("rl-errors", "Maximum x / y tracking errors per test trajectory and controller, beside the paper's",
                experiment="rl")
def rl_errors():
    from . import rl_analysis
    return rl_analysis.errors_table()


@registry.bench("rl", "env.step cost over the bare mj_step it contains; PPO and off-policy steps/s")
def bench_rl() -> list[BenchResult]:
    from . import rl_analysis
    return rl_analysis.bench()
