"""Analysis of the RL tracking runs: evaluation rollouts, Table 2 statistics, error table, benchmark.

Everything here reads committed files under data/rl/ and models/rl/ (the notebook calls only these).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paper, paths, serpenoid as sp
from .errors import DataMissing, LogError
from .rl_training import VARIANTS, algo_of
from .planar_snake import body_xy  # noqa: F401  (drawn bodies: re-exported here)
from .snake_tracking import TEST_TRAJECTORIES, SnakeTrackingEnv, dims, failure_kind, n_joints_of

DATA = paths.DATA / "rl"
MODELS = paths.MODELS / "rl"
ALGO_NAMES = {"ppo": "PPO", "sac": "SAC", "td3": "TD3", "ddpg": "DDPG"}
TABLE2_TASK = {"PPO": "ppo-s0", "SAC": "sac-s0", "TD3": "td3-s0", "DDPG": "ddpg-s0"}
TRAJ_FILE = {"0": "0", "+22.5": "p22.5", "-22.5": "m22.5", "combined": "combined"}
EVAL_MAX_STEPS = 1000


def eval_columns(n_joints: int = sp.N_JOINTS, effort: bool = False) -> list[str]:
    """Columns of an evaluation rollout of a snake of n_joints joints (2n + 1 actions and parameters); with
    effort, also the commanded joint angles u1..un (rad, paper numbering) and the actuators' power (W)."""
    m = 2 * n_joints + 1
    extra = [f"u{i}_rad" for i in range(1, n_joints + 1)] + ["power_w"] if effort else []
    return (["k", "t_s", "x_m", "y_m", "head_x_m", "head_y_m", "ref_x_m", "ref_y_m", "e_d_m", "e_x_m",
             "e_y_m", "e_theta_rad", "theta_rad", "vartheta_rad", "reward", "terminated"]
            + [f"a{i}" for i in range(m)] + [f"p{i}" for i in range(m)]
            + [f"q{i}_rad" for i in range(1, n_joints + 1)] + [f"qpos{i}" for i in range(7 + n_joints)] + extra)


EVAL_COLUMNS = eval_columns()


def _need(path: Path) -> Path:
    """`path`, else a DataMissing naming the experiment that writes it: the folder's under data/ or models/
    (data/rl-lag/... -> rl-lag), else rl."""
    p = Path(path)
    if not p.exists():
        exp = p.parent.name if p.parent.parent.name in ("data", "models") else "rl"
        raise DataMissing(f"{p} is missing: run `python -m locolab regenerate {exp}`")
    return path


# -- evaluation rollouts --------------------------------------------------------------------------------

def rollout(act, spec, max_steps: int = EVAL_MAX_STEPS, end_on_pass: bool = True,
            friction: tuple[float, float] = (1.0, 1.0), obstacles=None,
            slope: tuple[float, float] = (0.0, 0.0), drive: str = "eq5", effort: bool = False,
            start: str = "x") -> pd.DataFrame:
    """Run controller `act(obs) -> action` on trajectory `spec` from reset; one row per control step
    (row 0 = the reset state). Columns eval_columns(n) (EVAL_COLUMNS for the paper's 8 joints); q1..qn in
    the paper's numbering (1 = tail).
    end_on_pass=False: the rollout goes on past the reference point (a diagnosis, see whole_path_errors).
    friction: (along, across) factors on the ground friction (SnakeTrackingEnv.set_friction); (1, 1) is the
    MJCF's, where the policies trained. The state is the one `act` reads (its speed_obs, phase_obs and
    corner_obs, else the paper's), of the robot it drives (its n_joints, else the paper's 8). obstacles: posts on
    the ground (SnakeTrackingEnv(obstacles=...)); None: the open ground. slope: the ground's rise toward +x and
    +y, deg (SnakeTrackingEnv.set_slope); (0, 0) is the flat ground. drive: SnakeTrackingEnv(drive=...), "eq5"
    the paper's, "cpg" through locolab.cpg; the state is SnakeTrackingEnv(cpg_obs=True)'s where act.cpg_obs.
    effort: eval_columns(effort=True), the commands held over the step that ends on the row (row 0: the
    reset's) and the servos' mechanical power sum |force x joint velocity| (W) at its end. The wave's frequency
    is act.omega where it has one (rad per control step), else the default, and its phase at the start
    act.wave_phase_rad (SnakeTrackingEnv(wave_phase_rad=)), else 0. start: SnakeTrackingEnv(start=),
    "x" facing +x as in training, "path" along the first piece."""
    n = getattr(act, "n_joints", sp.N_JOINTS)
    env = SnakeTrackingEnv(trajectory=spec, end_on_pass=end_on_pass, speed_obs=getattr(act, "speed_obs", False),
                           phase_obs=getattr(act, "phase_obs", False), corner_obs=getattr(act, "corner_obs", False),
                           n_joints=n, obstacles=obstacles, drive=drive,
                           cpg_obs=getattr(act, "cpg_obs", False),
                           omega=getattr(act, "omega", sp.OMEGA_RAD_PER_STEP), start=start,
                           wave_phase_rad=getattr(act, "wave_phase_rad", 0.0))
    env.set_friction(*friction)
    env.set_slope(*slope)
    obs, _ = env.reset(seed=0)
    rows = []

    def row(k, obs, a, r, term):
        err = env.errors()
        q = env.data.qpos
        hx, hy = env.head_xy()
        cx, cy = env.com_xy()
        rows.append([k, k * env.dt, cx, cy, hx, hy, err[7][0], err[7][1], err[0], err[1], err[2], err[3],
                     err[4], err[5], r, float(term)] + list(a) + list(env.params)
                    + list(q[7:7 + n][::-1]) + list(q[:7 + n]))
        if effort:
            rows[-1] += list(env.data.ctrl[::-1]) + [float(np.abs(env.data.actuator_force
                                                                   * env.data.qvel[6:6 + n]).sum())]

    row(0, obs, np.zeros(env.act_dim), 0.0, False)
    for k in range(1, max_steps + 1):
        a = np.asarray(act(obs), dtype=np.float64)
        obs, r, term, trunc, _ = env.step(a)
        row(k, obs, np.clip(a, -1, 1), r, term)
        if term or trunc:
            break
    return pd.DataFrame(rows, columns=eval_columns(n, effort))


STATE_FLAGS = ("speed_obs", "phase_obs", "corner_obs")    # what a state holds beyond the paper's (SnakeTrackingEnv)
ROLLOUT_ATTRS = ("n_joints", *STATE_FLAGS, "omega", "cpg_obs", "wave_phase_rad")   # what rollout reads from a controller, if it has it


def rollout_attrs(act) -> dict:
    """The ROLLOUT_ATTRS that controller `act` has, by name: what a wrapper around it copies so that rollout
    builds the state it reads and the robot it drives."""
    return {k: getattr(act, k) for k in ROLLOUT_ATTRS if hasattr(act, k)}


class policy_controller:
    """act(obs) -> action of a trained policy (deterministic); n_joints: the robot it drives (from its
    action size); layout: {flag: bool} for STATE_FLAGS, which values beyond the paper's its state holds
    (missing flags: False), set as attributes for rollout to build that state. The state's size cannot tell
    them apart (25 values for 8 joints: the body's velocity or the wave's phase), so a policy whose size is
    not its layout's is refused, naming `source` (its file) and what it holds."""

    def __init__(self, model, layout: dict | None = None, source=None):
        layout = dict(layout or {})
        if set(layout) - set(STATE_FLAGS):
            raise ValueError(f"policy_controller: unknown layout flags {sorted(set(layout) - set(STATE_FLAGS))}; "
                             f"known: {', '.join(STATE_FLAGS)}")
        self.model = model
        self.n_joints = n_joints_of(model.action_space.shape[0])
        for k in STATE_FLAGS:
            setattr(self, k, bool(layout.get(k, False)))
        want = dims(self.n_joints, *(getattr(self, k) for k in STATE_FLAGS))[0]
        shape = tuple(model.observation_space.shape)
        if shape != (want,):
            held = ", ".join(k for k in STATE_FLAGS if getattr(self, k)) or "none of " + ", ".join(STATE_FLAGS)
            raise LogError(source or "policy", "observation_space",
                           f"shape {shape}, but a state for {self.n_joints} joints with {held} has {want} values; "
                           "name the layout it trained with (policy_controller(layout=...), or load it through "
                           "its experiment's controller(), e.g. exp_rl_lag.controller)")

    def __call__(self, obs):
        return self.model.predict(obs, deterministic=True)[0]


class zero_controller:
    """act(obs) -> the zero action: the serpenoid parameters stay at their reset values, so the robot runs
    the reset wave open loop (a diagnosis of what eq. 6 pays for, `reward_margin`)."""

    def __init__(self, n_joints: int = sp.N_JOINTS):
        self.n_joints = n_joints

    def __call__(self, obs):
        return np.zeros(dims(self.n_joints)[1])


def reward_margin(controller: str = "ppo-s0", data_dir: Path = DATA) -> pd.DataFrame:
    """What eq. 6 pays for tracking: per test trajectory, `controller`'s committed evaluation rollout beside
    the zero action's (simulated here, deterministic): steps, how it ended, return (sum of the rewards),
    mean speed (m/s), maximum x and y errors (m), and the return's gain over the zero action."""
    from .exp_rl_friction import summarize
    rows = []
    for traj, spec in TEST_TRAJECTORIES.items():
        for name, df in ((controller, load_eval(controller, traj, data_dir)),
                         ("zero action", rollout(zero_controller(), spec))):
            sm = summarize(df, traj)
            rows.append({"trajectory": traj, "controller": name, "steps": sm["steps"], "cause": sm["cause"],
                         "return": float(df["reward"].sum()), "speed_m_s": sm["speed_m_s"],
                         "max_err_x_m": sm["max_err_x_m"], "max_err_y_m": sm["max_err_y_m"]})
    out = pd.DataFrame(rows)
    zero = out[out["controller"] == "zero action"].set_index("trajectory")["return"]
    out["gain_over_zero"] = out["return"] - out["trajectory"].map(zero)
    return out


def controller(name: str, models_dir: Path = MODELS, algo: str | None = None, layout: dict | None = None):
    """act(obs) -> action: "los", or the trained policy models_dir/<name>.zip (algorithm `algo`, else from
    the name; layout: policy_controller's, else that of experiment rl's variant of the name,
    rl_training.layout_of)."""
    from . import los_guidance, rl_training
    if name == "los":
        return los_guidance.action
    path = _need(Path(models_dir) / f"{name}.zip")
    return policy_controller(rl_training.load_model(path, algo=algo),
                             rl_training.layout_of(name) if layout is None else layout, source=path)


def controllers(models_dir: Path) -> dict:
    """{name: act} for every trained policy in models_dir and the LOS baseline."""
    names = [p.stem for p in sorted(Path(models_dir).glob("*.zip"))] + ["los"]
    return {n: controller(n, models_dir) for n in names}


def evaluate_all(data_dir: Path, models_dir: Path) -> list[Path]:
    """Roll out every controller on the four test trajectories; data/rl/eval-<ctrl>-<traj>.parquet."""
    import torch
    torch.set_num_threads(1)
    files = []
    for name, act in controllers(models_dir).items():
        for traj, spec in TEST_TRAJECTORIES.items():
            df = rollout(act, spec)
            files.append(logs.write_table(df, Path(data_dir) / f"eval-{name}-{TRAJ_FILE[traj]}.parquet",
                                          {"controller": name, "trajectory": traj, "spec": spec}))
    return files


def load_eval(controller: str, traj: str, data_dir: Path = DATA, n_joints: int = sp.N_JOINTS) -> pd.DataFrame:
    return logs.read_table(_need(Path(data_dir) / f"eval-{controller}-{TRAJ_FILE[traj]}.parquet"),
                           eval_columns(n_joints), increasing="k")


# -- training curves and Table 2 --------------------------------------------------------------------------

def load_curve(task_id: str, data_dir: Path = DATA) -> pd.DataFrame:
    return logs.read_table(_need(Path(data_dir) / f"{task_id}-curve.parquet"),
                           ["step", "ep_rew_mean", "ep_len_mean", "episodes"], increasing="step")


def load_run(task_id: str, data_dir: Path = DATA) -> dict:
    df = logs.read_table(_need(Path(data_dir) / f"{task_id}-run.parquet"), ["steps", "complete", "wall_s"])
    return {k: df[k].iloc[0].item() for k in df.columns}


def available_tasks(data_dir: Path = DATA) -> list[str]:
    return sorted(p.name[:-len("-curve.parquet")] for p in Path(data_dir).glob("*-curve.parquet"))


def describe(x: np.ndarray) -> dict:
    q1, q3 = np.percentile(x, [25, 75])
    return {"n": int(len(x)), "mean": float(np.mean(x)), "sd": float(np.std(x, ddof=1)) if len(x) > 1 else float("nan"),
            "median": float(np.median(x)), "iqr": float(q3 - q1), "min": float(np.min(x)), "max": float(np.max(x))}


def rewards_table(data_dir: Path = DATA, max_step: int | None = None) -> pd.DataFrame:
    """Table 2: one row per algorithm whose curve is logged (seed 0), n = values logged (never padded).
    max_step: only the values logged up to this training step (to compare runs over the same steps)."""
    rows = []
    for algo, task in TABLE2_TASK.items():
        p = Path(data_dir) / f"{task}-curve.parquet"
        if not p.exists():
            continue
        c = load_curve(task, data_dir)
        if max_step is not None:
            c = c[c["step"] <= max_step]
        if len(c) == 0:
            continue
        d = describe(c["ep_rew_mean"].to_numpy(np.float64))
        pp = paper.RL["table2"][algo]
        rows.append({"algorithm": algo, **d, "paper_mean": pp["mean"], "paper_sd": pp["sd"]})
    if not rows:
        raise DataMissing(f"no training curves in {data_dir}: run `python -m locolab regenerate rl`")
    return pd.DataFrame(rows, columns=["algorithm", "n", "mean", "sd", "median", "iqr", "min", "max",
                                       "paper_mean", "paper_sd"])


def common_steps(data_dir: Path = DATA) -> int:
    """The fewest steps reached by the Table 2 runs (seed 0 of each algorithm)."""
    return min(int(load_run(t, data_dir)["steps"]) for t in TABLE2_TASK.values()
               if (Path(data_dir) / f"{t}-run.parquet").exists())


def stats_tests(data_dir: Path = DATA) -> dict:
    """Kolmogorov-Smirnov normality per algorithm (against a normal with the sample's mean and SD),
    Kruskal-Wallis across algorithms, pairwise Dunn tests with Bonferroni correction (scikit-posthocs)."""
    import scikit_posthocs as skp
    from scipy import stats
    groups = {}
    for algo, task in TABLE2_TASK.items():
        if (Path(data_dir) / f"{task}-curve.parquet").exists():
            groups[algo] = load_curve(task, data_dir)["ep_rew_mean"].to_numpy(np.float64)
    ks = {}
    for a, x in groups.items():
        r = stats.kstest(x, "norm", args=(x.mean(), x.std(ddof=1)))
        ks[a] = {"D": float(r.statistic), "p": float(r.pvalue)}
    out = {"ks": ks, "kruskal": None, "dunn": None}
    if len(groups) >= 2:
        h = stats.kruskal(*groups.values())
        out["kruskal"] = {"H": float(h.statistic), "p": float(h.pvalue)}
        long = pd.DataFrame([(a, v) for a, x in groups.items() for v in x], columns=["algorithm", "reward"])
        out["dunn"] = skp.posthoc_dunn(long, val_col="reward", group_col="algorithm", p_adjust="bonferroni")
    return out


def hours_table(data_dir: Path = DATA) -> pd.DataFrame:
    """Training wall time per run beside the paper's hours (ours on 2 shared CPU cores; steps reached)."""
    rows = []
    for task in available_tasks(data_dir):
        if not (Path(data_dir) / f"{task}-run.parquet").exists():
            continue
        r = load_run(task, data_dir)
        algo = ALGO_NAMES[algo_of(task)]
        hours = r["wall_s"] / 3600.0
        per_1e6 = hours * 1e6 / r["steps"] if r["steps"] else float("nan")
        rows.append({"run": task, "algorithm": algo, "steps": int(r["steps"]), "complete": bool(r["complete"]),
                     "hours": hours, "hours_per_1e6_steps": per_1e6, "steps_per_s": r["steps"] / r["wall_s"],
                     "paper_hours": paper.RL["training_hours"][algo]})
    return pd.DataFrame(rows)


def seed_spread(data_dir: Path = DATA, prefix: str = "ppo") -> pd.DataFrame:
    """PPO over its seeds, each over the steps all PPO seeds have reached (column upto_step): the
    Table 2 statistics per seed, the last logged value, then one row 'across seeds' with the mean and
    SD over seeds of each column. prefix "ppo4": the four-environment runs."""
    curves = {t: load_curve(t, data_dir) for t in available_tasks(data_dir) if t.startswith(prefix + "-")}
    if not curves:
        raise DataMissing(f"no PPO curves in {data_dir}: run `python -m locolab regenerate rl`")
    upto = min(int(c["step"].iloc[-1]) for c in curves.values())
    rows = []
    for task, c in curves.items():
        c = c[c["step"] <= upto]
        rows.append({"run": task, "upto_step": upto, **describe(c["ep_rew_mean"].to_numpy(np.float64)),
                     "last": float(c["ep_rew_mean"].iloc[-1])})
    df = pd.DataFrame(rows)
    if len(df) > 1:
        num = df.drop(columns=["run", "upto_step", "n"])
        df = pd.concat([df, pd.DataFrame([{"run": "mean over seeds", "upto_step": upto, "n": int(df["n"].iloc[0]),
                                           **num.mean().to_dict()},
                                          {"run": "SD over seeds", "upto_step": upto, "n": int(df["n"].iloc[0]),
                                           **num.std(ddof=1).to_dict()}])], ignore_index=True)
    return df


# -- tracking errors ----------------------------------------------------------------------------------------

def max_errors(df: pd.DataFrame) -> tuple[float, float]:
    return float(df["e_x_m"].abs().max()), float(df["e_y_m"].abs().max())


def errors_table(data_dir: Path = DATA, controllers_: tuple | None = None) -> pd.DataFrame:
    """Max |e_x|, |e_y| over each evaluation rollout, per trajectory and controller; the paper's
    numbers on the PPO row (it reports PPO only). 'ppo' is seed 0; the other seeds and algorithms follow."""
    found = sorted({p.name[len("eval-"):].rsplit("-", 1)[0] for p in Path(data_dir).glob("eval-*.parquet")})
    if not found:
        raise DataMissing(f"no evaluation rollouts in {data_dir}: run `python -m locolab regenerate rl`")
    order = ["ppo-s0", "los"] + [c for c in found if c not in ("ppo-s0", "los")]
    names = [c for c in (controllers_ or order) if c in found]
    rows = []
    for traj in TEST_TRAJECTORIES:
        px, py = paper.RL["max_errors_m"][traj]
        for c in names:
            ex, ey = max_errors(load_eval(c, traj, data_dir))
            is_ppo = c == "ppo-s0"
            rows.append({"trajectory": traj, "controller": "ppo" if is_ppo else c, "max_err_x_m": ex,
                         "max_err_y_m": ey, "paper_max_err_x_m": px if is_ppo else float("nan"),
                         "paper_max_err_y_m": py if is_ppo else float("nan")})
    return pd.DataFrame(rows, columns=["trajectory", "controller", "max_err_x_m", "max_err_y_m",
                                       "paper_max_err_x_m", "paper_max_err_y_m"])


def below_paper(trajectory: str, max_err_x_m: float, max_err_y_m: float, reached_end: bool) -> bool:
    """The target of the issue for one rollout: both maximum errors below the paper's PPO ones, on a
    rollout that reached the end of the trajectory."""
    px, py = paper.RL["max_errors_m"][trajectory]
    return bool(max_err_x_m < px and max_err_y_m < py and reached_end)


def under_paper(controllers_: list[str], data_dir: Path = DATA, whole_path: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per PPO run and test trajectory: whether its maximum x and y errors are both below the paper's (PPO)
    ones on a rollout that reached the end of the trajectory; and, per run, on how many of the four.
    whole_path: a whole_path_errors frame; the same on its rollouts (a diagnosis, not the target)."""
    if whole_path is not None:
        rows = [{"run": r.run, "trajectory": r.trajectory,
                 "below_paper": below_paper(r.trajectory, r.max_err_x_m, r.max_err_y_m, r.whole_path_end == "end")}
                for r in whole_path.itertuples()]
    else:
        err = errors_table(data_dir, tuple(controllers_))
        done = completion_table(data_dir).set_index(["controller", "trajectory"])
        rows = []
        for r in err.itertuples():
            run = "ppo-s0" if r.controller == "ppo" else r.controller
            reached = not bool(done.loc[(run, r.trajectory), "failed"])
            rows.append({"run": run, "trajectory": r.trajectory,
                         "below_paper": below_paper(r.trajectory, r.max_err_x_m, r.max_err_y_m, reached)})
    t = pd.DataFrame(rows).pivot(index="run", columns="trajectory", values="below_paper")
    t = t.loc[[c for c in controllers_ if c in t.index], list(TEST_TRAJECTORIES)]
    t["of_4"] = t.sum(axis=1).astype(int)
    return t


def whole_path_errors(runs: list[str], data_dir: Path = DATA, models_dir: Path = MODELS) -> pd.DataFrame:
    """A diagnosis beyond eq. 6: each committed evaluation that eq. 6 ended by passing the reference point
    is run again with the same policy, letting it go on past that point (end_on_pass=False), to the end
    of the path or until e_d reaches 0.5 m. One row per run and test trajectory: the cause of the
    committed rollout, the maximum |e_x|, |e_y| (m) over the whole path (the committed values where it did
    not pass), how the whole-path rollout ended ("end" or "lost") and on how many of its steps the robot
    was past the reference point (e_x < 0 and e_y < 0)."""
    done = completion_table(data_dir).set_index(["controller", "trajectory"])
    rows = []
    for run in runs:
        act = None
        for traj, spec in TEST_TRAJECTORIES.items():
            cause = done.loc[(run, traj), "cause"]
            if cause == "passed":
                if act is None:
                    act = controller(run, models_dir)
                df = rollout(act, spec, end_on_pass=False)
            else:
                df = load_eval(run, traj, data_dir)
            ex, ey = max_errors(df)
            end = "lost" if bool(df["terminated"].iloc[-1] > 0) else "end"
            passes = int(((df["e_x_m"] < 0) & (df["e_y_m"] < 0)).sum())
            rows.append({"run": run, "trajectory": traj, "cause": cause, "max_err_x_m": ex, "max_err_y_m": ey,
                         "whole_path_end": end, "steps_past": passes})
    return pd.DataFrame(rows)


def ending(df: pd.DataFrame, source="rollout") -> str:
    """How an evaluation rollout (rollout() frame) ended: "end", or eq. 6's "lost" / "passed" from its last
    row. A row marked terminated whose errors meet neither rule is refused, naming `source`."""
    last = df.iloc[-1]
    if not last["terminated"] > 0:
        return "end"
    cause = failure_kind(last["e_d_m"], last["e_x_m"], last["e_y_m"])
    if cause is None:
        raise LogError(source, "terminated", "the last row is marked terminated but its errors "
                       f"(e_d {last['e_d_m']:.3f} m, e_x {last['e_x_m']:.3f} m, e_y {last['e_y_m']:.3f} m) "
                       "meet neither failure rule of eq. 6")
    return cause


def completion_table(data_dir: Path = DATA) -> pd.DataFrame:
    """Whether each evaluation reached the end of its trajectory or was ended by eq. 6's failure rule, and
    how it ended (cause): "end", "lost" (e_d reached 0.5 m) or "passed" (past the reference point), with the
    distance to the reference point at its last step (end_e_d_m, m)."""
    rows = []
    for p in sorted(Path(data_dir).glob("eval-*.parquet")):
        meta = logs.read_metadata(p)
        df = logs.read_table(p, EVAL_COLUMNS)
        last = df.iloc[-1]
        cause = ending(df, p)
        rows.append({"controller": meta["controller"], "trajectory": meta["trajectory"], "steps": int(df["k"].iloc[-1]),
                     "failed": cause != "end", "cause": cause, "end_e_d_m": float(last["e_d_m"]),
                     "return": float(df["reward"].sum())})
    return pd.DataFrame(rows)


# -- benchmark ----------------------------------------------------------------------------------------------

def _time_env(n_steps: int = 3000):
    """Time env.step on a fixed random action sequence, then replay the same controls (and resets) with
    the bare mj_step(model, data, FRAME_SKIP) each step contains. Returns (step_s, bare_s) per step, and
    the controls and reset steps for _physics_floor."""
    import mujoco
    env = SnakeTrackingEnv()
    acts = np.random.default_rng(0).uniform(-1, 1, (n_steps, 17)).astype(np.float32)
    env.reset(seed=0)
    ctrls, resets, t_env = np.empty((n_steps, 8)), set(), 0.0
    clock = time.perf_counter
    for i in range(n_steps):
        t0 = clock()
        _, _, te, tr, _ = env.step(acts[i])
        t_env += clock() - t0
        ctrls[i] = env.data.ctrl
        if te or tr:
            env.reset()
            resets.add(i)
    m, d = env.model, env.data
    mujoco.mj_resetData(m, d)
    t_bare = 0.0
    for i in range(n_steps):
        t0 = clock()
        d.ctrl[:] = ctrls[i]
        mujoco.mj_step(m, d, env.frame_skip)
        t_bare += clock() - t0
        if i in resets:
            mujoco.mj_resetData(m, d)
    return t_env / n_steps, t_bare / n_steps, ctrls, resets


def _physics_floor(ctrls, resets, n_threads: int) -> tuple[float, list]:
    """Seconds per environment step when n_threads environments replay `ctrls` (with `resets`) through the
    bare mj_step at the same time, one thread each, as PPO's vector env steps them: the physics alone, the
    least a PPO step can cost on this machine. Returns (s per step, each thread's final qpos)."""
    import threading
    import mujoco
    env = SnakeTrackingEnv()
    pairs = [(env.model, mujoco.MjData(env.model)) for _ in range(n_threads)]
    start = threading.Barrier(n_threads + 1)

    def work(m, d):
        start.wait()
        for i in range(len(ctrls)):
            d.ctrl[:] = ctrls[i]
            mujoco.mj_step(m, d, env.frame_skip)
            if i in resets:
                mujoco.mj_resetData(m, d)
    threads = [threading.Thread(target=work, args=p) for p in pairs]
    for t in threads:
        t.start()
    start.wait()
    t0 = time.perf_counter()
    for t in threads:
        t.join()
    dt = time.perf_counter() - t0
    return dt / (n_threads * len(ctrls)), [d.qpos.copy() for _, d in pairs]


def _training_rate(algo: str, warm: int, n: int, hp_overrides: dict | None = None, sb3_train: bool = False) -> float:
    """Training steps per second of `algo` with its YAML settings (updated by hp_overrides), steady state:
    the model is built and trained `warm` steps (imports, first rollout, replay warm-up) before `n` more
    steps are timed. sb3_train: PPO's update through SB3's own PPO.train instead of locolab.lean_update's
    copy of it (the same numbers; for timing the copy against it)."""
    import tempfile
    import torch
    from stable_baselines3.common.utils import set_random_seed
    from . import rl_training
    torch.set_num_threads(1)
    hp = rl_training.load_hparams(algo)
    hp.update(hp_overrides or {})
    with tempfile.TemporaryDirectory() as tmp:
        set_random_seed(0)
        venv = rl_training.make_vec_env(hp.get("n_envs", 1), Path(tmp) / "monitor")
        try:
            model = rl_training.build_model(hp, venv, 0, None)
            if sb3_train:
                import types
                from stable_baselines3 import PPO
                model.train = types.MethodType(PPO.train, model)
            model.learn(warm)
            t0 = time.perf_counter()
            model.learn(n, reset_num_timesteps=False)
            dt = time.perf_counter() - t0
        finally:
            venv.close()
    return n / dt


BENCH_REPEATS = 3


def bench() -> list:
    from .registry import BenchResult
    from .rl_training import STEP_THREADS
    best = min((_time_env() for _ in range(3)), key=lambda r: r[0] / r[1])
    ratio = best[0] / best[1]
    floor_s = min(_physics_floor(best[2], best[3], STEP_THREADS)[0] for _ in range(3))
    out = [BenchResult("env_step", ratio, "<= 1.3x bare mj_step", ratio <= 1.3,
                       f"{ratio:.2f}x bare mj_step ({best[0] * 1e6:.0f} us vs {best[1] * 1e6:.0f} us per 64 ms step)",
                       {"env_step_us": best[0] * 1e6, "bare_us": best[1] * 1e6})]
    # SB3's torch update (through lean_update's copy of PPO.train, and through SB3's own) and the numpy one,
    # timed in turn three times each, the best of each: this shared machine's speed drifts by tens of
    # percent within minutes, and a 16k-step run lasts about 15 s
    best_rates: dict[str, float] = {"ppo": 0.0, "ppof": 0.0, "ppo_sb3_train": 0.0}
    for _ in range(BENCH_REPEATS):
        best_rates["ppo"] = max(best_rates["ppo"], _training_rate("ppo", 2048, 16384))
        best_rates["ppof"] = max(best_rates["ppof"], _training_rate("ppo", 2048, 16384, VARIANTS["ppof"][1]))
        best_rates["ppo_sb3_train"] = max(best_rates["ppo_sb3_train"], _training_rate("ppo", 2048, 16384,
                                                                                     sb3_train=True))
    rates = {"ppo": best_rates["ppo"],
             **{algo: _training_rate(algo, warm, n)
                for algo, warm, n in (("sac", 1000, 2000), ("td3", 1000, 2000), ("ddpg", 1000, 2000))}}
    ppo_min = 1e6 / rates["ppo"] / 60.0
    floor_min = 1e6 * floor_s / 60.0
    out.append(BenchResult("ppo_1e6_minutes", ppo_min, "<= 15 min for 1e6 PPO steps", ppo_min <= 15.0,
                           f"{ppo_min:.1f} min per 1e6 PPO steps with SB3's torch update ({rates['ppo']:.0f} "
                           f"steps/s, best of {BENCH_REPEATS})",
                           {**{f"{a}_steps_per_s": r for a, r in rates.items()},
                            "physics_floor_min": floor_min, "ppo_over_floor": ppo_min / floor_min}))
    out.append(BenchResult("ppo_physics_floor_minutes", floor_min, "reported (the physics alone, 1e6 steps)", True,
                           f"{floor_min:.1f} min for the bare mj_step of 1e6 steps in {STEP_THREADS} threads "
                           f"(PPO takes {ppo_min / floor_min:.2f}x that)"))
    rs = best_rates["ppo_sb3_train"]
    out.append(BenchResult("ppo_sb3_train_1e6_minutes", 1e6 / rs / 60.0,
                           "reported (SB3's own PPO.train in place of locolab.lean_update's copy)", True,
                           f"{1e6 / rs / 60.0:.1f} min per 1e6 PPO steps through SB3's own PPO.train ({rs:.0f} steps/s, "
                           f"best of {BENCH_REPEATS}); its line-for-line copy makes the whole run "
                           f"{rates['ppo'] / rs:.2f}x as fast"))
    rf = best_rates["ppof"]
    ppof_min = 1e6 / rf / 60.0
    out.append(BenchResult("ppof_1e6_minutes", ppof_min, "<= 15 min for 1e6 PPO steps (numpy update)",
                           ppof_min <= 15.0,
                           f"{ppof_min:.1f} min per 1e6 PPO steps with the numpy update, the paper's layout "
                           f"({rf:.0f} steps/s, best of {BENCH_REPEATS}; {rf / rates['ppo']:.2f}x SB3's torch update; "
                           f"{ppof_min / floor_min:.2f}x the physics floor)",
                           {"ppof_steps_per_s": rf, "ppof_over_ppo": rf / rates["ppo"]}))
    r4 = _training_rate("ppo", 2048, 16384, VARIANTS["ppo4"][1])
    out.append(BenchResult("ppo4_1e6_minutes", 1e6 / r4 / 60.0, "reported (beyond the paper: 4 envs x 512)", True,
                           f"{1e6 / r4 / 60.0:.1f} min per 1e6 PPO steps with 4 x 512 ({r4:.0f} steps/s; "
                           f"{r4 / rates['ppo']:.2f}x the 2 x 1024 rate)"))
    for a in ("sac", "td3", "ddpg"):
        h = 1e6 / rates[a] / 3600
        out.append(BenchResult(f"{a}_steps_per_s", rates[a], "reported (no target)", True,
                               f"{rates[a]:.0f} steps/s ({h:.1f} h per 1e6 steps)"))
    return out


# -- figures ------------------------------------------------------------------------------------------------

COLORS = {"PPO": "tab:blue", "SAC": "tab:orange", "TD3": "tab:green", "DDPG": "tab:red"}


def _reward_axes(ax, ncol: int = 1) -> None:
    """Labels, legend and grid of a training-reward plot."""
    ax.set_xlabel("training step")
    ax.set_ylabel("mean episodic reward (last 100 episodes)")
    ax.legend(fontsize=8, ncol=ncol)
    ax.grid(alpha=0.3)


def plot_curves(data_dir: Path = DATA):
    """Fig 3: the logged mean episodic training reward of every run against training steps."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for task in available_tasks(data_dir):
        if task.split("-")[0] in VARIANTS:
            continue            # variants (ppo4, ppo4n, ppon) are shown on their own, not in Fig 3
        algo = ALGO_NAMES[task.split("-")[0]]
        c = load_curve(task, data_dir)
        seed0 = task.endswith("-s0")
        ax.plot(c["step"], c["ep_rew_mean"], color=COLORS[algo], lw=1.2 if seed0 else 0.7,
                alpha=1.0 if seed0 else 0.5, label=algo if seed0 else f"{algo} ({task[-2:]})")
    ax.set_xlim(0, 1_000_000)
    _reward_axes(ax, ncol=2)
    return fig


def plot_run_curves(runs: tuple[str, ...], data_dir: Path = DATA, paper_median: bool = True,
                    by_family: bool = False):
    """The logged mean episodic training reward of the named runs against training steps, each as far as
    it went; with paper_median, the median of the paper's logged PPO rewards (Table 2) as a line. by_family:
    one colour and one legend entry per run prefix (the part before "-s<seed>"), for many seeds."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    from collections import Counter
    family = {t: t.split("-")[0] for t in runs}
    colour = {f: f"C{i}" for i, f in enumerate(dict.fromkeys(family.values()))}
    seeds, labelled = Counter(family.values()), set()
    for task in runs:
        c = load_curve(task, data_dir)
        if by_family:
            f = family[task]
            label = None if f in labelled else f"{f} ({seeds[f]} seed{'' if seeds[f] == 1 else 's'})"
            labelled.add(f)
            ax.plot(c["step"], c["ep_rew_mean"], lw=1.0, color=colour[f], label=label)
        else:
            ax.plot(c["step"], c["ep_rew_mean"], lw=1.0, label=task)
    if paper_median:
        ax.axhline(paper.RL["table2"]["PPO"]["median"], color="k", ls="--", lw=0.8, label="paper: PPO median")
    _reward_axes(ax)
    return fig


def plot_training_beside(runs: tuple, data_dir: Path, where: str, reference: tuple, reference_where: str):
    """The logged mean episodic training reward of `runs` (data_dir's, trained `where`) beside `reference`
    (experiment rl's runs, trained `reference_where`), against training steps."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for run, folder, ls in [*((r, DATA, ":") for r in reference), *((r, Path(data_dir), "-") for r in runs)]:
        c = load_curve(run, folder)
        ax.plot(c["step"], c["ep_rew_mean"], ls=ls, lw=1.0,
                label=f"{run} ({reference_where if folder == DATA else where})")
    _reward_axes(ax)
    return fig


def plot_snapshots(controller: str = "ppo-s0", traj: str = "0", every: int = 10, data_dir: Path = DATA):
    """Fig 4: the robot's body every `every` control steps (drawn from the logged qpos), with the path."""
    import matplotlib.pyplot as plt
    df = load_eval(controller, traj, data_dir)
    q = df[[f"qpos{i}" for i in range(15)]].to_numpy(np.float64)
    fig, ax = plt.subplots(figsize=(9, 3))
    ks = list(range(0, len(df), every))
    for n, k in enumerate(ks):
        b = body_xy(q[k])
        ax.plot(b[:, 0], b[:, 1], "-", color=plt.cm.viridis(n / max(1, len(ks) - 1)), lw=2)
        ax.plot(b[0, 0], b[0, 1], "o", color="tab:red", ms=2.5)
    ax.plot(df["ref_x_m"], df["ref_y_m"], "k--", lw=0.8, label="reference point")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{controller} on the {traj} deg trajectory: body every {every} steps ({every * 0.064:.2f} s)")
    return fig


def plot_paths(controllers_: list[str], data_dir: Path = DATA):
    """Figs 5, 7, 9, 10: reference against the robot's path (centre of mass) and its head, per trajectory."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8))
    for ax, traj in zip(axes, TEST_TRAJECTORIES):
        from .snake_tracking import Polyline
        first = load_eval(controllers_[0], traj, data_dir)
        xy = Polyline(TEST_TRAJECTORIES[traj], origin=(first["x_m"].iloc[0], first["y_m"].iloc[0])).as_xy()
        ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=2, label="trajectory")
        for c, color in zip(controllers_, ["tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:gray"]):
            df = load_eval(c, traj, data_dir)
            ax.plot(df["x_m"], df["y_m"], color=color, lw=1.2, label=f"{c} (centre of mass)")
            ax.plot(df["head_x_m"], df["head_y_m"], color=color, lw=0.5, alpha=0.6, label=f"{c} (head)")
        ax.set_title(f"{traj}" + (" deg" if traj != "combined" else ""))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("y (m)")
    axes[0].legend(fontsize=7)
    return fig


def plot_outcomes(controller: str, traj: str, data_dir: Path = DATA):
    """Figs 6 and 8: (a) errors, (b) actions, (c) joint angles, (d) serpenoid coefficients."""
    import matplotlib.pyplot as plt
    df = load_eval(controller, traj, data_dir)
    t = df["t_s"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 6.5), sharex=True)
    ax[0, 0].plot(t, df["e_x_m"], label="$e_x$ (m)")
    ax[0, 0].plot(t, df["e_y_m"], label="$e_y$ (m)")
    ax[0, 0].plot(t, df["e_theta_rad"], label=r"$e_\theta$ (rad)")
    ax[0, 0].set_title("(a) errors")
    ax[0, 0].legend(fontsize=8)
    for i in range(17):
        ax[0, 1].plot(t, df[f"a{i}"] * sp.DELTA_MAX[i], lw=0.6)
    ax[0, 1].set_title(r"(b) actions $\Delta\alpha_{1..8}, \Delta\beta_{1..8}, \Delta\gamma$ (rad/step)")
    for i in range(1, 9):
        ax[1, 0].plot(t, df[f"q{i}_rad"], lw=0.7, label=str(i))
    ax[1, 0].set_title("(c) joint angles (rad), 1 = tail")
    ax[1, 0].legend(fontsize=6, ncol=4)
    for i in range(8):
        ax[1, 1].plot(t, df[f"p{i}"], color="tab:blue", lw=0.6)
        ax[1, 1].plot(t, df[f"p{8 + i}"], color="tab:orange", lw=0.6)
    ax[1, 1].plot(t, df["p16"], color="k", lw=1.0)
    ax[1, 1].set_title(r"(d) coefficients: $\alpha$ blue, $\beta$ orange, $\gamma$ black (rad)")
    for a in ax[1]:
        a.set_xlabel("time (s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle(f"{controller} on the {traj} trajectory")
    fig.tight_layout()
    return fig


def render_final_pose(controller: str = "ppo-s0", traj: str = "0", data_dir: Path = DATA):
    """A MuJoCo render of the logged pose at the end of the rollout (None without a GL backend)."""
    import mujoco
    from . import render
    df = load_eval(controller, traj, data_dir)
    env = SnakeTrackingEnv()
    env.data.qpos[:] = df[[f"qpos{i}" for i in range(15)]].to_numpy(np.float64)[-1]
    mujoco.mj_forward(env.model, env.data)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [env.data.qpos[0] - 0.3, env.data.qpos[1], 0.0]
    cam.distance, cam.elevation, cam.azimuth = 1.6, -60.0, 90.0
    return render.still(env.model, env.data, camera=cam)


# What each PPO layout (task-id prefix, rl_training.VARIANTS) changes from the paper's settings
LAYOUTS = {"ppo": "the paper's settings, SB3's PPO (the reported runs)",
           "ppo4": "4 environments x 512 steps",
           "ppo4n": "4 x 512, observation filter",
           "ppon": "observation filter",
           "ppor": "random grounds",
           "ppovr": "random grounds, body velocity in the state",
           "ppov": "body velocity in the state",
           "ppof": "PPO's update in numpy",
           "ppofl": "numpy update, 3 x 10^6 steps",
           "ppo1": "original PPO code's settings",
           "ppo1u": "original PPO code's update, no filter"}


def variant_comparison(data_dir: Path = DATA, prefixes=("ppo", *VARIANTS)) -> pd.DataFrame:
    """PPO runs of each layout (LAYOUTS), one row per run: the mean and last logged training reward, the
    mean over the four test trajectories of the maximum |e_x| and |e_y| (m), how many of those rollouts
    reached the end, and the training hours per 10^6 steps."""
    rows = []
    for task in available_tasks(data_dir):
        if task.split("-")[0] not in prefixes:
            continue
        c = load_curve(task, data_dir)["ep_rew_mean"].to_numpy(np.float64)
        evals = [load_eval(task, t, data_dir) for t in TEST_TRAJECTORIES]
        errs = [max_errors(e) for e in evals]
        ok = [not bool(e["terminated"].iloc[-1] > 0) for e in evals]
        r = load_run(task, data_dir)
        rows.append({"run": task, "layout": task.split("-")[0], "mean_reward": float(c.mean()), "last_reward": float(c[-1]),
                     "mean_max_err_x_m": float(np.mean([e[0] for e in errs])),
                     "mean_max_err_y_m": float(np.mean([e[1] for e in errs])),
                     "rollouts_completed": int(sum(ok)), "hours_per_1e6_steps": r["wall_s"] / 3600 * 1e6 / r["steps"]})
    if not rows:
        raise DataMissing(f"no PPO runs in {data_dir}: run `python -m locolab regenerate rl`")
    return pd.DataFrame(rows)


def layout_summary(data_dir: Path = DATA, friction_root: Path | None = None) -> pd.DataFrame:
    """Every PPO layout at a glance, one row per layout (LAYOUTS, in that order): its runs (seeds), the mean
    and SD over seeds of the mean logged training reward, the mean over runs of the mean maximum |e_x| and
    |e_y| on the four test paths (m), test rollouts that reached the end and test paths under the paper's
    maxima (under_paper), of 4 per run, the most paths any one run has under them, the training minutes per
    10^6 steps (min and max over runs) and, from experiment rl-friction, the rollouts on the nine grounds
    that reached the end and their number (NaN where rl-friction has no data for a run of the layout)."""
    from . import exp_rl_friction
    runs = variant_comparison(data_dir)
    under = under_paper(list(runs["run"]), data_dir)["of_4"]
    try:
        fric = exp_rl_friction.summary(friction_root).set_index("controller")[["reached_end", "rollouts"]]
    except DataMissing:
        fric = pd.DataFrame(columns=["reached_end", "rollouts"])
    rows = []
    for layout in [k for k in LAYOUTS if k in set(runs["layout"])]:
        g = runs[runs["layout"] == layout]
        ids = list(g["run"])
        has_fric = all(i in fric.index for i in ids)
        rows.append({"layout": layout, "what": LAYOUTS[layout], "runs": len(g),
                     "mean_reward": float(g["mean_reward"].mean()),
                     "sd_reward": float(g["mean_reward"].std(ddof=1)) if len(g) > 1 else float("nan"),
                     "mean_max_err_x_m": float(g["mean_max_err_x_m"].mean()),
                     "mean_max_err_y_m": float(g["mean_max_err_y_m"].mean()),
                     "test_completed": int(g["rollouts_completed"].sum()), "test_rollouts": 4 * len(g),
                     "paths_under_paper": int(under.loc[ids].sum()), "best_run_paths_under": int(under.loc[ids].max()),
                     "min_per_1e6_lo": float(g["hours_per_1e6_steps"].min() * 60),
                     "min_per_1e6_hi": float(g["hours_per_1e6_steps"].max() * 60),
                     "grounds_reached_end": int(fric.loc[ids, "reached_end"].sum()) if has_fric else float("nan"),
                     "grounds_rollouts": int(fric.loc[ids, "rollouts"].sum()) if has_fric else float("nan")})
    return pd.DataFrame(rows)


STATE_NAMES = ([f"alpha_{i}" for i in range(1, 9)] + [f"beta_{i}" for i in range(1, 9)]
               + ["gamma", "e_d", "e_x", "e_y", "e_theta", "theta", "vartheta"])


def obs_norm_stats(run: str, models_dir: Path = MODELS) -> pd.DataFrame:
    """The observation filter of a normalised run (ppo4n, ppon) at the end of its training: per state entry the
    running mean and SD it divides by (m for e_d, e_x, e_y; rad for the others), and the number of
    observations they cover."""
    from .rl_training import load_model
    fe = load_model(_need(Path(models_dir) / f"{run}.zip")).policy.features_extractor
    if not hasattr(fe, "var"):
        raise DataMissing(f"{run}: its policy has no observation filter (only the ppo4n and ppon runs have one)")
    return pd.DataFrame({"state": STATE_NAMES, "mean": fe.mean.numpy(), "sd": np.sqrt(fe.var.numpy()),
                         "observations": int(round(fe.count.item()))})
