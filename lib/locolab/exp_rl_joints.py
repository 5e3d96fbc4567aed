"""Plugin: beyond the RL tracking paper -> experiment "rl-joints", table "rl-joints". Notebook 05.

The paper's closing section: "examining its performance on robots with different numbers of joints and
constraints could be an important research topic". Here PPO learns the same task (the same reward, the
same 7 training trajectories, the same hyperparameters, 10^6 steps) on modular snakes of 4, 6 and 12
joints (locolab.planar_snake: the paper's module repeated behind the same head), with PPO's update in
numpy, so that the paper's 8 joints are experiment rl's `ppof` runs (the same update, seeds 0-2). Its
state and action grow with the robot (2n + 7 and 2n + 1 values). Each trained policy and the LOS
baseline (its gains tuned on 8 joints, untouched) run on the four test trajectories, as in the error table.
Tasks: ppoj<n>-s<seed>; data/rl-joints/ppoj<n>-s<seed>-{curve,episodes,run}.parquet and
eval-<controller>-<trajectory>.parquet (controllers ppoj<n>-s<seed> and los-j<n>); models/rl-joints/.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import paths, registry
from .errors import DataMissing
from .registry import Experiment

NAME = "rl-joints"
JOINTS = (4, 6, 12)
SEEDS = (0, 1, 2)
REFERENCE = ("ppof-s0", "ppof-s1", "ppof-s2")   # experiment rl's runs of the paper's 8 joints, same update
QUICK_STEPS = 4096
DATA = paths.DATA / NAME
MODELS = paths.MODELS / NAME
ROLLOUT_COLUMNS = ["joints", "controller", "trajectory", "steps", "cause", "max_err_x_m", "max_err_y_m",
                   "mean_e_d_m", "speed_m_s", "below_paper"]


def hp(n_joints: int) -> dict:
    """The overrides of ppo.yml for a snake of n_joints joints."""
    return {"update": "numpy", "env_kwargs": {"n_joints": int(n_joints)}}


def task_id(n_joints: int, seed: int) -> str:
    return f"ppoj{n_joints}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": task_id(4, 0), "algo": "ppo", "seed": 0, "joints": 4, "hp": hp(4), "steps": QUICK_STEPS}]
    return [{"id": task_id(n, s), "algo": "ppo", "seed": s, "joints": n, "hp": hp(n), "steps": 1_000_000}
            for s in SEEDS for n in JOINTS]


def run(task: dict, out) -> dict:
    from . import rl_training
    return rl_training.train_ppo_task(task, out)


def controller(name: str, models_dir: Path):
    """act(obs) -> action: "los-j<n>" (LOS for n joints) or the policy models_dir/<name>.zip."""
    from . import los_guidance, planar_snake, rl_analysis, rl_training
    if name.startswith("los-j"):
        n = name[len("los-j"):]
        return los_guidance.Controller(planar_snake.check_n_joints(int(n) if n.isdigit() else n))
    path = Path(models_dir) / f"{name}.zip"
    if not path.exists():
        raise DataMissing(f"{path} is missing: run `python -m locolab regenerate {NAME}`")
    return rl_analysis.policy_controller(rl_training.load_model(path, algo="ppo"))


def evaluate(models_dir: Path, data_dir: Path, joints=JOINTS) -> list[Path]:
    """Every trained policy in models_dir and LOS for each number of joints on the four test trajectories:
    data_dir/eval-<controller>-<trajectory>.parquet (rl_analysis.rollout's columns for its joints)."""
    import torch
    from . import logs, rl_analysis
    from .snake_tracking import TEST_TRAJECTORIES
    torch.set_num_threads(1)
    names = [p.stem for p in sorted(Path(models_dir).glob("ppoj*.zip"))] + [f"los-j{n}" for n in joints]
    files = []
    for name in names:
        act = controller(name, models_dir)
        for traj, spec in TEST_TRAJECTORIES.items():
            df = rl_analysis.rollout(act, spec)
            files.append(logs.write_table(df, Path(data_dir) / f"eval-{name}-{rl_analysis.TRAJ_FILE[traj]}.parquet",
                                          {"controller": name, "trajectory": traj, "spec": spec,
                                           "n_joints": act.n_joints}))
    return files


def finalize(summaries: list[dict], out) -> list:
    joints = [4] if out.quick else JOINTS
    return evaluate(out.models, out.data, joints)


# -- analysis (notebook 05, table rl-joints) ------------------------------------------------------------

def controllers(joints: int) -> list[str]:
    """The controllers evaluated on a snake of `joints` joints: its PPO runs and LOS (8: experiment rl's
    REFERENCE runs and its `los`)."""
    if joints == 8:
        return [*REFERENCE, "los"]
    return [task_id(joints, s) for s in SEEDS] + [f"los-j{joints}"]


def _eval_dir(joints: int, data_dir: Path) -> Path:
    """Where the files of a snake of `joints` joints are (8: experiment rl's), checked to be there: a
    DataMissing names the command that writes them."""
    from . import rl_analysis
    d, exp = (rl_analysis.DATA, "rl") if joints == 8 else (Path(data_dir), NAME)
    for c in controllers(joints):
        if not c.startswith("los") and not (d / f"{c}-curve.parquet").exists():
            raise DataMissing(f"{d / f'{c}-curve.parquet'} is missing: run `python -m locolab regenerate {exp}"
                              f" --only {c}`")
        if not (d / f"eval-{c}-0.parquet").exists():
            raise DataMissing(f"{d / f'eval-{c}-0.parquet'} is missing: run `python -m locolab regenerate {exp}`")
    return d


def rollouts(data_dir: Path = DATA) -> pd.DataFrame:
    """One row per number of joints (JOINTS and the paper's 8), controller and test trajectory: how the
    committed evaluation rollout ended, its maximum |e_x| and |e_y| (m), mean e_d (m), mean speed of the
    centre of mass (m/s) and whether both maxima are below the paper's on a rollout that reached the end."""
    from . import rl_analysis as ra
    from .exp_rl_friction import summarize
    from .snake_tracking import TEST_TRAJECTORIES
    rows = []
    for n in sorted((*JOINTS, 8)):
        src = _eval_dir(n, data_dir)
        for c in controllers(n):
            for traj in TEST_TRAJECTORIES:
                df = ra.load_eval(c, traj, src, n_joints=n)
                rows.append({"joints": n, "controller": c, "trajectory": traj, **summarize(df, traj)})
    return pd.DataFrame(rows, columns=ROLLOUT_COLUMNS)


def summary(data_dir: Path = DATA) -> pd.DataFrame:
    """Table rl-joints: one row per number of joints and controller kind (ppo: its runs together; los).
    reward_mean / reward_sd: mean and SD over the runs of each run's mean logged training reward (Table 2's
    statistic); reward_final: mean over the runs of the last logged value; reached_end: test rollouts that
    reach the end of the path, of `rollouts`; below_paper: of them, those with both maxima under the paper's;
    best_run_below: the most test paths under the paper's for one run (the target is 4); max_err_x_m /
    max_err_y_m: mean over the rollouts; speed_m_s: mean speed of the centre of mass over the rollouts;
    train_min: mean training minutes per run (on whichever machine trained it)."""
    from . import rl_analysis as ra
    roll = rollouts(data_dir)
    rows = []
    for n in sorted((*JOINTS, 8)):
        for kind in ("ppo", "los"):
            r = roll[(roll.joints == n) & (roll.controller.str.startswith(kind))]
            runs = sorted(r.controller.unique())
            row = {"joints": n, "controller": kind, "runs": len(runs), "reward_mean": np.nan, "reward_sd": np.nan,
                   "reward_final": np.nan, "train_min": np.nan}
            if kind == "ppo":
                src = _eval_dir(n, data_dir)
                rewards = [ra.load_curve(c, src)["ep_rew_mean"] for c in runs]
                means = [x.mean() for x in rewards]
                row.update(reward_mean=float(np.mean(means)), reward_sd=float(np.std(means, ddof=1)),
                           reward_final=float(np.mean([x.iloc[-1] for x in rewards])),
                           train_min=float(np.mean([ra.load_run(c, src)["wall_s"] for c in runs])) / 60.0)
            end = r[r.cause == "end"]
            row.update(rollouts=len(r), reached_end=len(end), below_paper=int(r.below_paper.sum()),
                       best_run_below=int(r.groupby("controller").below_paper.sum().max()),
                       max_err_x_m=float(r.max_err_x_m.mean()), max_err_y_m=float(r.max_err_y_m.mean()),
                       speed_m_s=float(r.speed_m_s.mean()))
            rows.append(row)
    return pd.DataFrame(rows, columns=["joints", "controller", "runs", "reward_mean", "reward_sd", "reward_final",
                                       "rollouts", "reached_end", "below_paper", "best_run_below", "max_err_x_m",
                                       "max_err_y_m", "speed_m_s", "train_min"])


def plot(data_dir: Path = DATA):
    """(a) every run's logged training reward, coloured by its number of joints; (b) how PPO's test
    rollouts end, per number of joints (LOS's count of rollouts reaching the end written above each bar);
    (c) the maximum |e_x| and |e_y| of the PPO and LOS rollouts that reach the end of the path, with the
    paper's range."""
    import matplotlib.pyplot as plt
    from . import paper, rl_analysis as ra
    roll = rollouts(data_dir)
    sizes = sorted((*JOINTS, 8))
    colors = dict(zip(sizes, plt.cm.viridis(np.linspace(0.0, 0.85, len(sizes)))))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), gridspec_kw={"width_ratios": [1.4, 1, 1]})
    ax = axes[0]
    for n in sizes:
        for i, c in enumerate(controllers(n)[:-1]):
            cur = ra.load_curve(c, _eval_dir(n, data_dir))
            ax.plot(cur["step"], cur["ep_rew_mean"], color=colors[n], lw=0.9, label=f"{n} joints" if i == 0 else None)
    ax.set_title("(a) training reward (8 joints: ppof-s0..s2)", fontsize=9)
    ra._reward_axes(ax)
    ax = axes[1]
    x = np.arange(len(sizes))
    bottom = np.zeros(len(sizes))
    for cause, col in (("end", "tab:green"), ("passed", "tab:orange"), ("lost", "tab:red")):
        cnt = np.array([((roll.joints == n) & roll.controller.str.startswith("ppo") & (roll.cause == cause)).sum()
                        for n in sizes])
        ax.bar(x, cnt, bottom=bottom, color=col, label=f"PPO: {cause}")
        bottom += cnt
    for i, n in enumerate(sizes):
        los = roll[(roll.joints == n) & roll.controller.str.startswith("los")]
        ax.annotate(f"LOS: {int((los.cause == 'end').sum())}/{len(los)}\nreach the end", (i, bottom[i]),
                    xytext=(0, 3), textcoords="offset points", ha="center", fontsize=7)
    ax.set_ylim(0, bottom.max() * 1.45)
    ax.set_xticks(x, [str(n) for n in sizes])
    ax.set_xlabel("joints")
    ax.set_ylabel("PPO test rollouts (runs x 4 paths)")
    ax.set_title("(b) how the test rollouts end", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", ncol=3)
    ax = axes[2]
    end = roll[roll.cause == "end"]
    for kind, mk in (("ppo", "o"), ("los", "D")):
        e = end[end.controller.str.startswith(kind)]
        jit = 0.12 if kind == "ppo" else -0.12
        ax.plot(e.joints.map(sizes.index) + jit, e.max_err_x_m, mk, mfc="none", color="tab:blue",
                label="max |e_x|" if kind == "ppo" else None)
        ax.plot(e.joints.map(sizes.index) + jit, e.max_err_y_m, mk, mfc="none", color="tab:purple",
                label="max |e_y|" if kind == "ppo" else None)
    px = [v[0] for v in paper.RL["max_errors_m"].values()]
    py = [v[1] for v in paper.RL["max_errors_m"].values()]
    ax.axhspan(min(px), max(px), color="tab:blue", alpha=0.15, label="paper: max |e_x| (4 paths)")
    ax.axhspan(min(py), max(py), color="tab:purple", alpha=0.15, label="paper: max |e_y|")
    ax.set_xticks(x, [str(n) for n in sizes])
    ax.set_xlim(-0.5, len(sizes) - 0.5)
    ax.set_xlabel("joints (circles: PPO runs, diamonds: LOS)")
    ax.set_ylabel("maximum error, m")
    ax.set_title("(c) rollouts that reach the end", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_bodies(trajectory: str = "0", seed: int = 0, every: int = 20, data_dir: Path = DATA):
    """Fig 4 for every size: the body of PPO seed `seed` (8 joints: ppof-s<seed>) every `every` control steps
    of its committed rollout on `trajectory`, drawn from the logged qpos, one panel per number of joints,
    with the reference point's path."""
    import matplotlib.pyplot as plt
    from . import rl_analysis as ra
    sizes = sorted((*JOINTS, 8))
    fig, axes = plt.subplots(len(sizes), 1, figsize=(10, 1.9 * len(sizes)), sharex=True)
    for ax, n in zip(axes, sizes):
        c = REFERENCE[seed] if n == 8 else task_id(n, seed)
        df = ra.load_eval(c, trajectory, _eval_dir(n, data_dir), n_joints=n)
        q = df[[f"qpos{i}" for i in range(7 + n)]].to_numpy(np.float64)
        ks = list(range(0, len(df), every))
        for i, k in enumerate(ks):
            b = ra.body_xy(q[k])
            ax.plot(b[:, 0], b[:, 1], "-", color=plt.cm.viridis(i / max(1, len(ks) - 1)), lw=1.8)
            ax.plot(b[0, 0], b[0, 1], "o", color="tab:red", ms=2.5)
        ax.plot(df["ref_x_m"], df["ref_y_m"], "k--", lw=0.8)
        ax.set_aspect("equal")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{n} joints ({c}): {len(df) - 1} steps, every {every}", fontsize=9)
    axes[-1].set_xlabel("x (m)")
    fig.tight_layout()
    return fig


def open_loop_speed(joints: int, alpha: float | None = None, beta: float | None = None, steps: int = 250,
                    settle: int = 63) -> float:
    """Speed (m/s) of the centre of mass under a fixed serpenoid (no action; every joint's alpha and beta,
    rad, default the reset values) on a snake of `joints` joints, averaged after the first wave period
    (`settle` steps of 64 ms). Can it keep up with the reference at all? (A diagnosis, simulated anew.)"""
    from .snake_tracking import SnakeTrackingEnv
    env = SnakeTrackingEnv(trajectory=[(0.0, 5.0)], n_joints=joints, end_on_pass=False)
    env.reset(seed=0)
    if alpha is not None:
        env.params[:joints] = alpha
    if beta is not None:
        env.params[joints:2 * joints] = beta
    xy = []
    zero = np.zeros(env.act_dim)
    for _ in range(steps):
        env.step(zero)
        xy.append(env.com_xy())
    xy = np.asarray(xy)
    return float(np.hypot(*(xy[-1] - xy[settle - 1])) / ((steps - settle) * env.dt))


def fastest_wave(joints: int, alphas=np.linspace(0.2, 1.0, 9), betas=np.linspace(0.3, 1.2, 10)) -> dict:
    """The fastest of the uniform serpenoids (the same alpha and beta, rad, on every joint) on a grid over
    the parameter bounds: {"alpha", "beta", "speed_m_s"}. A policy may also make the joints differ, so this
    is the best wave of this family, not a bound on every gait."""
    best = {"alpha": np.nan, "beta": np.nan, "speed_m_s": -np.inf}
    for a in alphas:
        for b in betas:
            v = open_loop_speed(joints, float(a), float(b))
            if v > best["speed_m_s"]:
                best = {"alpha": float(a), "beta": float(b), "speed_m_s": v}
    return best


registry.experiment(Experiment(
    NAME, "RL tracking beyond the paper: PPO on snakes of 4, 6 and 12 joints; LOS on each",
    tasks, run, finalize,
    config={"env": "locolab/SnakeTracking-v0", "hyperparams": "lib/locolab/hyperparams/ppo.yml",
            "joints": list(JOINTS), "update": "numpy", "checkpoint_every": 50_000},
    notebook="05-rl-tracking"))


@registry.table("rl-joints", "PPO and LOS on snakes of 4, 6, 8 and 12 joints: training reward, test paths "
                "that reach the end and that are under the paper's maxima", experiment=NAME)
def rl_joints_table():
    return summary()
