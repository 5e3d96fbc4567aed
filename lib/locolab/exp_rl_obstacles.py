"""Plugin: beyond the RL tracking paper -> experiment "rl-obstacles", table "rl-obstacles". Notebook 05.

The paper's abstract and closing section: the method "can be evaluated under more complex conditions, such
as scenarios involving obstacles". Here experiment rl's committed policies (the paper's settings, ppo-s0..s2;
trained on random grounds, ppor-s0..s2; the numpy update, ppof-s0..s2) and the LOS baseline, none of which
saw an obstacle in training, run the four test trajectories among fixed vertical posts
(planar_snake.with_posts: radius 0.03 m, body-on-post friction 0.3). The posts stand at random, seeded, in a
corridor 0.4 m either side of the path, from 0.5 m ahead of the robot's start to 0.2 m past the path's end
(planar_snake.place_posts), at 0 (the open ground), 4, 8 and 16 posts per m², 10 fields per density and
path; every controller meets the same fields. Then the obvious next step: PPO trained among posts
(ppoo-s0, s1: ppof's settings, with posts at 8 per m² drawn anew around every training episode's path,
SnakeTrackingEnv(obstacle_density=8)), evaluated on the same fields; its state is still the paper's, so it
meets the posts only through its errors. Same evaluation as the error table: deterministic actions, eq. 6's
failure rule ends a rollout. `touch_frac`: the fraction of control steps at which the body touches a post (a
segment's axis within the two radii of a post's axis, 1 mm slack), from the logged poses.
Tasks: one per evaluated controller (data/rl-obstacles/<controller>.parquet, one row per density, field and
path, and eval-<controller>-d16-f0-<path>.parquet, the full rollouts drawn in the notebook); ppoo-s<seed>
trains (data/rl-obstacles/ppoo-s<seed>-{curve,episodes,run}.parquet, models/rl-obstacles/), and finalize
evaluates every ppoo model the same way.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paths, planar_snake, registry
from .planar_snake import N_JOINTS, body_xy, segment_distance
from .errors import DataMissing, UsageError
from .registry import Experiment

NAME = "rl-obstacles"
DATA = paths.DATA / NAME
# evaluated here: experiment rl's policies (the paper's settings; trained on random grounds; the numpy update) and
# LOS; TRAINED: this experiment's own PPO trained among posts (evaluated by finalize), read the same way
CONTROLLERS = ("ppo-s0", "ppo-s1", "ppo-s2", "ppor-s0", "ppor-s1", "ppor-s2", "ppof-s0", "ppof-s1", "ppof-s2", "los")
TRAIN_SEEDS = (0, 1)
TRAINED = tuple(f"ppoo-s{s}" for s in TRAIN_SEEDS)
TRAIN_DENSITY = 8.0                          # posts per m^2 around every training path
QUICK_STEPS = 4096
DENSITIES = (0.0, 4.0, 8.0, 16.0)          # posts per m^2 of the corridor
FIELDS = 10                                 # seeded fields per density (> 0) and path
FIELD_SEED = 2027
FULL = ((16.0, 0),)                         # (density, field) whose rollouts are kept whole, every path
QUICK_CASES = [[16.0, 0, "0"]]               # --quick: one dense field on the 0° path
COLUMNS = ["controller", "trajectory", "density_per_m2", "field", "posts", "steps", "cause", "max_err_x_m",
           "max_err_y_m", "mean_e_d_m", "speed_m_s", "touch_frac"]


@functools.lru_cache(maxsize=None)
def _start(trajectory: str):
    """The environment right after reset on a test trajectory: its path (from the robot's centre of mass)
    and the robot's initial body points (m). Built once per trajectory (every field of it starts there)."""
    from .snake_tracking import TEST_TRAJECTORIES, SnakeTrackingEnv
    env = SnakeTrackingEnv(trajectory=TEST_TRAJECTORIES[trajectory])
    env.reset(seed=0)
    return env.path, body_xy(env.data.qpos.copy())


@functools.lru_cache(maxsize=None)
def field(trajectory: str, density: float, index: int) -> tuple[tuple[float, float], ...]:
    """Post centres ((x, y), m) of field `index` at `density` posts per m^2 around a test trajectory, in the
    environment's frame; the same for every controller (seeded by the path, density and index)."""
    from .snake_tracking import TEST_TRAJECTORIES
    if trajectory not in TEST_TRAJECTORIES:
        raise UsageError(f"trajectory={trajectory!r}: expected one of {list(TEST_TRAJECTORIES)}")
    if not (np.isfinite(density) and density >= 0):
        raise UsageError(f"density={density!r}: expected posts per m^2 >= 0")
    if density == 0:
        return ()
    path, body = _start(trajectory)
    rng = np.random.default_rng([FIELD_SEED, int(round(density * 100)), int(index),
                                 list(TEST_TRAJECTORIES).index(trajectory)])
    return planar_snake.place_posts(path, body, density, rng, where=f"field {index} around {trajectory!r}")


def touch_frac(df: pd.DataFrame, posts) -> float:
    """Fraction of a rollout's control steps (rows after the reset) at which the body touches a post."""
    if not len(posts) or len(df) < 2:
        return 0.0
    q = df[[f"qpos{i}" for i in range(7 + N_JOINTS)]].to_numpy(np.float64)[1:]   # the paper's 8-joint robot
    p = np.asarray(posts, dtype=np.float64)
    reach = planar_snake.POST_RADIUS_M + planar_snake.BODY_RADIUS_M + 1e-3
    touched = [(segment_distance(p, b[:-1], b[1:]) <= reach).any() for b in (body_xy(x) for x in q)]
    return float(np.mean(touched))


def cases() -> list[tuple[float, int, str]]:
    """(density, field, trajectory) of every rollout of a controller: the open ground once per path, then
    FIELDS fields per density and path."""
    from .snake_tracking import TEST_TRAJECTORIES
    return [(d, f, t) for d in DENSITIES for f in (range(1) if d == 0 else range(FIELDS)) for t in TEST_TRAJECTORIES]


def train_hp() -> dict:
    """The overrides of ppo.yml for PPO trained among posts: the numpy update (as ppof), posts drawn anew
    around every training episode's path at TRAIN_DENSITY."""
    return {"update": "numpy", "env_kwargs": {"obstacle_density": TRAIN_DENSITY}}


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "ppo-s0", "controller": "ppo-s0", "cases": QUICK_CASES},
                {"id": "ppoo-s0", "algo": "ppo", "seed": 0, "hp": train_hp(), "steps": QUICK_STEPS}]
    return ([{"id": c, "controller": c, "cases": [list(x) for x in cases()]} for c in CONTROLLERS]
            + [{"id": f"ppoo-s{s}", "algo": "ppo", "seed": s, "hp": train_hp(), "steps": 1_000_000}
               for s in TRAIN_SEEDS])


def run(task: dict, out) -> dict:
    if "algo" in task:              # PPO trained among posts; finalize evaluates it
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    from . import rl_analysis
    return evaluate(task["controller"], rl_analysis.controller(task["controller"]), task["cases"], out.data)


def finalize(summaries: list[dict], out) -> list:
    """Evaluate every policy trained among posts (models/rl-obstacles/ppoo-*.zip) on every case."""
    from . import rl_analysis, rl_training
    files = []
    for p in sorted(Path(out.models).glob("ppoo-s*.zip")):
        act = rl_analysis.policy_controller(rl_training.load_model(p, algo="ppo"))
        files += evaluate(p.stem, act, QUICK_CASES if out.quick else [list(x) for x in cases()], out.data)["files"]
    return files


def evaluate(c: str, act, cases_: list, data_dir: Path) -> dict:
    """Controller `act` (named `c`) on every (density, field, trajectory) case: data_dir/<c>.parquet and the
    kept full rollouts (FULL)."""
    import torch
    from . import rl_analysis
    from .exp_rl_friction import summarize
    from .snake_tracking import TEST_TRAJECTORIES
    torch.set_num_threads(1)
    out_data = Path(data_dir)
    rows, files = [], []
    for density, index, traj in cases_:
        posts = field(traj, density, index)
        df = rl_analysis.rollout(act, TEST_TRAJECTORIES[traj], obstacles=posts or None)   # 0: the open ground
        sm = summarize(df, traj)
        rows.append({"controller": c, "trajectory": traj, "density_per_m2": float(density), "field": int(index),
                     "posts": len(posts), "steps": sm["steps"], "cause": sm["cause"],
                     "max_err_x_m": sm["max_err_x_m"], "max_err_y_m": sm["max_err_y_m"],
                     "mean_e_d_m": sm["mean_e_d_m"], "speed_m_s": sm["speed_m_s"], "touch_frac": touch_frac(df, posts)})
        if (float(density), int(index)) in FULL:
            p = out_data / f"eval-{c}-d{density:g}-f{index}-{traj}.parquet"
            logs.write_table(df, p, {"controller": c, "trajectory": traj, "density_per_m2": float(density),
                                     "field": int(index), "posts": [list(x) for x in posts]})
            files.append(p)
    path = out_data / f"{c}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": c, "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions",
                      "post_radius_m": planar_snake.POST_RADIUS_M, "post_friction": planar_snake.POST_FRICTION})
    return {"files": [path, *files], "rollouts": len(rows), "reached_end": int(sum(r["cause"] == "end" for r in rows))}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: the committed PPO policies and LOS among posts they never saw; PPO trained among posts",
    tasks, run, finalize,
    config={"controllers": list(CONTROLLERS), "trained": list(TRAINED), "train_density_per_m2": TRAIN_DENSITY,
            "densities_per_m2": list(DENSITIES), "fields": FIELDS,
            "corridor_m": planar_snake.CORRIDOR_M, "start_clear_m": planar_snake.START_CLEAR_M,
            "end_m": planar_snake.END_M, "seed": FIELD_SEED,
            "post_radius_m": planar_snake.POST_RADIUS_M, "post_friction": planar_snake.POST_FRICTION},
    notebook="05-rl-tracking"))


def load(data_dir: Path = DATA) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, controllers in CONTROLLERS order."""
    from .exp_rl_friction import load_rollouts
    return load_rollouts(data_dir, (*CONTROLLERS, *TRAINED), COLUMNS, NAME)


def load_full(controller: str, trajectory: str, density: float = 16.0, index: int = 0, data_dir: Path = DATA):
    """A kept rollout (rl_analysis.rollout frame) and its posts ((x, y) m)."""
    p = Path(data_dir) / f"eval-{controller}-d{density:g}-f{index}-{trajectory}.parquet"
    if not p.exists():
        raise DataMissing(f"{p} is missing: run `python -m locolab regenerate {NAME} --only {controller}`")
    from .rl_analysis import EVAL_COLUMNS
    return logs.read_table(p, EVAL_COLUMNS), [tuple(x) for x in logs.read_metadata(p)["posts"]]


@registry.table(NAME, "Beyond the RL paper: per controller and post density, test rollouts reaching the end, "
                "touching a post, and their errors", experiment=NAME)
def obstacles_table(data_dir: Path = DATA) -> pd.DataFrame:
    """One row per controller and density (posts per m^2): rollouts (fields x 4 paths), how many reached the
    end of the path, were ended by a pass or lost the reference (e_d >= 0.5 m), how many touched a post;
    the median maximum |e_x|, |e_y| (m) of those reaching the end, and the mean speed (m/s)."""
    df = load(data_dir)
    rows = []
    for (c, d), g in df.groupby(["controller", "density_per_m2"], sort=False):
        end = g[g["cause"] == "end"]
        rows.append({"controller": c, "density_per_m2": d, "rollouts": len(g), "reached_end": len(end),
                     "passed": int((g["cause"] == "passed").sum()), "lost": int((g["cause"] == "lost").sum()),
                     "touched": int((g["touch_frac"] > 0).sum()),
                     "median_max_err_x_m": float(end["max_err_x_m"].median()) if len(end) else np.nan,
                     "median_max_err_y_m": float(end["max_err_y_m"].median()) if len(end) else np.nan,
                     "speed_m_s": float(g["speed_m_s"].mean())})
    return pd.DataFrame(rows)


def plot(data_dir: Path = DATA, controllers=("ppo-s0", "ppoo-s0", "los")):
    """(a, b) the kept rollouts of `controllers` on the 0° and combined paths among the 16 per m^2 posts of
    field 0 (centre-of-mass paths, x where a rollout ended, the reference path dashed); (c) the fraction
    of rollouts reaching the end against the post density, per controller."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), gridspec_kw={"width_ratios": [1.3, 1.3, 1]})
    colors = dict(zip(controllers, ("tab:blue", "tab:orange", "tab:green")))
    for ax, traj in zip(axes[:2], ("0", "combined")):
        posts = None
        for c in controllers:
            df, posts = load_full(c, traj, data_dir=data_dir)
            ax.plot(df["x_m"], df["y_m"], color=colors[c], lw=1.2, label=f"{c}: {len(df) - 1} steps")
            ax.plot(df["x_m"].iloc[-1], df["y_m"].iloc[-1], "x", color=colors[c])
        ref = _start(traj)[0].as_xy()
        ax.plot(ref[:, 0], ref[:, 1], "k--", lw=0.8, label="reference path")
        for x, y in posts:
            ax.add_patch(Circle((x, y), planar_snake.POST_RADIUS_M, color="0.4"))
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{traj} path, 16 posts per m², field 0", fontsize=9)
        ax.legend(fontsize=7, loc="best")
    ax = axes[2]
    t = obstacles_table(data_dir)
    for c, g in t.groupby("controller", sort=False):
        prefix = c.split("-")[0]
        style = {"los": dict(ls="-", marker="o", lw=1.2), "ppoo": dict(ls="-", marker="s", lw=1.8),
                 "ppor": dict(ls="--", marker=".", lw=1), "ppof": dict(ls="-.", marker=".", lw=1)}.get(
            prefix, dict(ls=":", marker=".", lw=1))
        ax.plot(g["density_per_m2"], g["reached_end"] / g["rollouts"], label=c, **style)
    ax.set_xlabel("posts per m²")
    ax.set_ylabel("fraction of test rollouts reaching the end")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    return fig


def plot_training(data_dir: Path = DATA, reference=("ppof-s0", "ppof-s1")):
    """The logged mean episodic training reward of the runs trained among posts (TRAINED) beside the same
    settings' runs on the open ground (`reference`, experiment rl's), against training steps."""
    from . import rl_analysis as ra
    return ra.plot_training_beside(TRAINED, data_dir, "among posts", reference, "open ground")
