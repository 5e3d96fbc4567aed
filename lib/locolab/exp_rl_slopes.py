"""Plugin: beyond the RL tracking paper -> experiment "rl-slopes", table "rl-slopes". Notebook 05.

The paper's closing section names "uneven terrain" as a condition to evaluate the controller under. On a
heightfield MuJoCo's capsule contacts take a tangent frame that does not follow the segment's axis (a test
shows it), so the anisotropic friction that propels the snake (snake_tracking's ground pairs) would be
lost; what can be simulated faithfully is the simplest uneven ground, an incline. The ground rises toward
world +x by rise_x (uphill along the 0 deg path: -10, -5, -2.5, 0, 2.5, 5, 10 deg) and toward +y by rise_y
(a side slope: 0, 5, 10 deg), 21 grounds (SnakeTrackingEnv.set_slope: gravity turned in the ground's frame,
exactly a tilted plane for this robot). The committed PPO policies (the paper's settings, ppo; trained on
random grounds, ppor; the numpy update, ppof; three seeds each, all trained on the flat ground) and the LOS
baseline run on the four test trajectories, evaluated as in the error table, and, where eq. 6 ended a
rollout by a pass, again going on past the reference point (as in rl-friction). Then the next step: PPO
trained on random inclines (ppos-s0..s2: ppof's settings, every training episode on a ground whose rise
toward x and y are drawn uniformly from +-TRAIN_SLOPE_DEG, SnakeTrackingEnv(slope_range=...)), evaluated
the same way; its state is still the paper's, so it meets the slope only through its errors.
Tasks: one per evaluated controller (data/rl-slopes/<controller>.parquet, one row per ground and
trajectory); ppos-s<seed> trains (data/rl-slopes/ppos-s<seed>-{curve,episodes,run}.parquet,
models/rl-slopes/), and finalize evaluates every ppos model the same way.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paths, registry
from .registry import Experiment

NAME = "rl-slopes"
DATA = paths.DATA / NAME
CONTROLLERS = ("ppo-s0", "ppo-s1", "ppo-s2", "ppor-s0", "ppor-s1", "ppor-s2", "ppof-s0", "ppof-s1", "ppof-s2", "los")
RISE_X_DEG = (-10.0, -5.0, -2.5, 0.0, 2.5, 5.0, 10.0)    # uphill toward +x (the 0 deg path's direction) when positive
RISE_Y_DEG = (0.0, 5.0, 10.0)                 # side slope: the ground rises toward +y (to the left of 0 deg)
GROUNDS = tuple((x, y) for y in RISE_Y_DEG for x in RISE_X_DEG)
TRAIN_SEEDS = (0, 1, 2)
TRAINED = tuple(f"ppos-s{s}" for s in TRAIN_SEEDS)
TRAIN_SLOPE_DEG = (5.0, 10.0)                 # training inclines: rise toward x in +-5 deg, toward y in +-10 deg
QUICK_STEPS = 4096
COLUMNS = ["controller", "trajectory", "rise_x_deg", "rise_y_deg", "steps", "cause", "max_err_x_m", "max_err_y_m",
           "mean_e_d_m", "speed_m_s", "below_paper", "whole_steps", "whole_cause", "whole_max_err_x_m",
           "whole_max_err_y_m", "whole_below_paper"]


QUICK_CASES = {"grounds": [[10.0, 0.0]], "trajectories": ["0"]}


def train_hp() -> dict:
    """The overrides of ppo.yml for PPO trained on random inclines: the numpy update (as ppof), a ground drawn
    anew at every training episode within TRAIN_SLOPE_DEG."""
    return {"update": "numpy", "env_kwargs": {"slope_range": list(TRAIN_SLOPE_DEG)}}


def tasks(quick: bool) -> list[dict]:
    from .snake_tracking import TEST_TRAJECTORIES
    if quick:
        return [{"id": "los", "controller": "los", **QUICK_CASES},
                {"id": "ppos-s0", "algo": "ppo", "seed": 0, "hp": train_hp(), "steps": QUICK_STEPS}]
    return ([{"id": c, "controller": c, "grounds": [list(g) for g in GROUNDS], "trajectories": list(TEST_TRAJECTORIES)}
             for c in CONTROLLERS]
            + [{"id": f"ppos-s{s}", "algo": "ppo", "seed": s, "hp": train_hp(), "steps": 1_000_000}
               for s in TRAIN_SEEDS])


def run(task: dict, out) -> dict:
    if "algo" in task:              # PPO trained on random inclines; finalize evaluates it
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    from . import rl_analysis
    return evaluate(task["controller"], rl_analysis.controller(task["controller"]), task, out.data)


def finalize(summaries: list[dict], out) -> list:
    """Evaluate every policy trained on inclines (models/rl-slopes/ppos-*.zip) on every ground and path."""
    from . import rl_analysis, rl_training
    from .snake_tracking import TEST_TRAJECTORIES
    full = {"grounds": [list(g) for g in GROUNDS], "trajectories": list(TEST_TRAJECTORIES)}
    files = []
    for p in sorted(Path(out.models).glob("ppos-s*.zip")):
        act = rl_analysis.policy_controller(rl_training.load_model(p, algo="ppo"))
        files += evaluate(p.stem, act, QUICK_CASES if out.quick else full, out.data)["files"]
    return files


def evaluate(name: str, act, cases: dict, data_dir: Path) -> dict:
    """Controller `act` (named `name`) on every ground of cases["grounds"] and path of cases["trajectories"]:
    data_dir/<name>.parquet."""
    import torch
    from .exp_rl_friction import first_and_whole
    torch.set_num_threads(1)
    rows = [{"controller": name, "trajectory": traj, "rise_x_deg": float(rise_x), "rise_y_deg": float(rise_y),
             **first_and_whole(act, traj, slope=(rise_x, rise_y))}
            for rise_x, rise_y in cases["grounds"] for traj in cases["trajectories"]]
    path = Path(data_dir) / f"{name}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": name, "grounds_rise_x_y_deg": cases["grounds"],
                      "trajectories": cases["trajectories"],
                      "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"})
    return {"files": [path], "below_paper": int(sum(r["below_paper"] for r in rows)), "rollouts": len(rows)}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: the committed PPO policies and LOS on inclined ground (21 slopes); "
    "PPO trained on inclines",
    tasks, run, finalize,
    config={"controllers": list(CONTROLLERS), "grounds_rise_x_y_deg": [list(g) for g in GROUNDS],
            "trained": list(TRAINED), "train_slope_deg": list(TRAIN_SLOPE_DEG)},
    notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, controllers in CONTROLLERS order."""
    from .exp_rl_friction import load_rollouts
    return load_rollouts((paths.REPO if root is None else Path(root)) / "data" / NAME, (*CONTROLLERS, *TRAINED),
                         COLUMNS, NAME)


@registry.table(NAME, "Beyond the RL paper: per controller and ground slope, test trajectories completed and "
                "under the paper's maximum errors", experiment=NAME)
def slopes_table(root: Path | None = None) -> pd.DataFrame:
    """One row per controller and ground, of the four test trajectories: how many reached the end of the
    path, how many eq. 6 ended by a pass and by losing the reference point, how many reached the end under
    the paper's PPO maximum errors; the same two counts let go on past the reference point (whole_*); the
    worst maximum |e_x|, |e_y| over the four (m), of the eq. 6 rollouts and of the whole ones; the eq. 6
    rollouts' mean speed (m/s; the reference: 0.10) (exp_rl_friction.outcome_counts)."""
    from .exp_rl_friction import outcome_counts
    return outcome_counts(load(root).groupby(["controller", "rise_x_deg", "rise_y_deg"], sort=False))


def kind(controller: str) -> str:
    """The controller's group: its run prefix ("ppo", "ppor", "ppof") or "los"."""
    return controller.split("-")[0]


def by_kind(root: Path | None = None) -> pd.DataFrame:
    """Per controller group (its seeds together) and ground: test rollouts that reached the end under eq. 6
    and let go on past the reference point, of 4 per seed; the group's mean speed (m/s)."""
    t = slopes_table(root)
    t["kind"] = t["controller"].map(kind)
    g = t.groupby(["kind", "rise_x_deg", "rise_y_deg"], sort=False)
    return g.agg(runs=("controller", "nunique"), rollouts=("trajectories", "sum"), reached_end=("reached_end", "sum"),
                 whole_reached_end=("whole_reached_end", "sum"), below_paper=("below_paper", "sum"),
                 speed_m_s=("speed_m_s", "mean")).reset_index()


def summary(root: Path | None = None) -> pd.DataFrame:
    """One row per controller over the 21 grounds: rollouts that reached the end (of 84) under eq. 6 and let
    go on past the reference point, those on the flat ground (of 4), on the uphill and downhill grounds
    without a side slope, and on the 10 deg side slopes."""
    df = load(root)
    rows = []
    for c in [c for c in (*CONTROLLERS, *TRAINED) if c in set(df["controller"])]:
        s = df[df["controller"] == c]
        end = s["cause"] == "end"
        flat = (s.rise_x_deg == 0) & (s.rise_y_deg == 0)
        rows.append({"controller": c, "rollouts": len(s), "reached_end": int(end.sum()),
                     "whole_reached_end": int((s["whole_cause"] == "end").sum()),
                     "flat": int(end[flat].sum()),
                     "uphill_10": int(end[(s.rise_x_deg == 10) & (s.rise_y_deg == 0)].sum()),
                     "downhill_10": int(end[(s.rise_x_deg == -10) & (s.rise_y_deg == 0)].sum()),
                     "side_10": int(end[s.rise_y_deg == 10].sum()), "side_10_of": int((s.rise_y_deg == 10).sum())})
    return pd.DataFrame(rows)


def plot(root: Path | None = None):
    """Per controller group, a map over (rise_x, rise_y): test rollouts that reached the end under eq. 6 |
    let go on past the reference point, over its seeds; colour: the first as a fraction."""
    import matplotlib.pyplot as plt
    k = by_kind(root)
    kinds = list(dict.fromkeys(k["kind"]))
    ncols = min(2, len(kinds))
    nrows = -(-len(kinds) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.4 * ncols, 2.5 * nrows + 0.6), squeeze=False)
    for ax in axes.flat[len(kinds):]:
        ax.axis("off")
    for ax, name in zip(axes.flat, kinds):
        frac = np.full((len(RISE_Y_DEG), len(RISE_X_DEG)), np.nan)
        for r in k[k["kind"] == name].itertuples():
            i, j = RISE_Y_DEG.index(r.rise_y_deg), RISE_X_DEG.index(r.rise_x_deg)
            frac[i, j] = r.reached_end / r.rollouts
            ax.text(j, i, f"{r.reached_end} | {r.whole_reached_end}\nof {r.rollouts}", ha="center", va="center",
                    fontsize=7, color="white" if frac[i, j] < 0.4 else "black")
        im = ax.imshow(frac, origin="lower", cmap="viridis", vmin=0, vmax=1)
        ax.set_xticks(range(len(RISE_X_DEG)), [f"{x:+g}" if x else "0" for x in RISE_X_DEG])
        ax.set_yticks(range(len(RISE_Y_DEG)), [f"{y:g}" for y in RISE_Y_DEG])
        ax.set_xlabel("rise toward +x, deg (uphill > 0)")
        runs = int(k.loc[k["kind"] == name, "runs"].iloc[0])
        ax.set_title(f"{name} ({runs} run{'s' if runs > 1 else ''})", fontsize=9)
    for row in axes:
        row[0].set_ylabel("side slope:\nrise toward +y, deg")
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="fraction reaching the end (eq. 6)")
    fig.suptitle("test trajectories reaching the end: eq. 6 | let past the reference point", fontsize=10)
    return fig


def plot_training(data_dir: Path = DATA, reference=("ppof-s0", "ppof-s1", "ppof-s2")):
    """The logged mean episodic training reward of the runs trained on inclines (TRAINED) beside the same
    settings' runs on the flat ground (`reference`, experiment rl's), against training steps."""
    from . import rl_analysis as ra
    return ra.plot_training_beside(TRAINED, data_dir, "on inclines", reference, "flat ground")
