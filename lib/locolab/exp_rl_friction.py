"""Plugin: beyond the RL tracking paper -> experiment "rl-friction", table "rl-friction". Notebook 05.

The paper's closing section names "environments with variable friction coefficients" as future work, and
its introduction argues that LOS guidance is "insufficient for snake-like robots moving in complex
environments" while a learned policy adapts. Here the committed PPO policies (every layout trained on one
ground; the paper's settings trained on random grounds, ppor; with the measured velocity in the state,
on random grounds, ppovr, or on the MJCF's ground, ppov; every PPO run of experiment rl's task list) and
the LOS baseline are run on the four test trajectories with the ground friction changed: the sliding
coefficient along each segment (0.1 in the MJCF) and across it (1.0) are each multiplied by 0.5, 1 or 2,
nine grounds in all (the anisotropy ratio across/along goes from 2.5 to 40; it is 10 where they trained).
Same evaluation as the error table: deterministic actions, eq. 6's failure rule ends a rollout. Each
rollout is run a second time going on past the reference point (end_on_pass=False, as in
rl_analysis.whole_path_errors; e_d >= 0.5 m still ends it): a robot faster than the reference passes it,
which eq. 6 counts as a failure, and the second run shows whether it still tracks the path.
One task per controller; data/rl-friction/<controller>.parquet, one row per ground and trajectory.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paths, registry
from .errors import DataMissing
from .registry import Experiment

NAME = "rl-friction"
# Every committed PPO run of experiment "rl" (exp_rl.tasks) and LOS, grouped in this order of run prefixes:
# the paper's settings, LOS, trained on random grounds ("ppor"), so with the measured velocity in the state
# ("ppovr"), that state on the MJCF's ground ("ppov"), the other layouts on the MJCF's ground (ppo4, ppo4n,
# ppon), the numpy update (ppof, ppofl) and the original PPO code's settings (ppo1, ppo1u); a PPO run of
# another prefix comes last, so none is left out.
ORDER = ("ppo", "los", "ppor", "ppovr", "ppov", "ppo4", "ppo4n", "ppon", "ppof", "ppofl", "ppo1", "ppo1u")


def _controllers() -> tuple[str, ...]:
    from .exp_rl import tasks as rl_tasks
    ppo = [t["id"] for t in rl_tasks(False) if t["algo"] == "ppo"]
    rank = {p: i for i, p in enumerate(ORDER)}
    return tuple(sorted(ppo + ["los"], key=lambda c: rank.get(c.split("-")[0], len(ORDER))))   # stable


CONTROLLERS = _controllers()
SCALES = (0.5, 1.0, 2.0)
GROUNDS = tuple((a, c) for a in SCALES for c in SCALES)   # (along, across) friction factors
COLUMNS = ["controller", "trajectory", "scale_along", "scale_across", "mu_along", "mu_across", "steps",
           "cause", "max_err_x_m", "max_err_y_m", "mean_e_d_m", "speed_m_s", "below_paper",
           "whole_steps", "whole_cause", "whole_max_err_x_m", "whole_max_err_y_m", "whole_below_paper"]


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "ppo-s0", "controller": "ppo-s0", "grounds": [[0.5, 1.0]], "trajectories": ["0"]}]
    from .snake_tracking import TEST_TRAJECTORIES
    return [{"id": c, "controller": c, "grounds": [list(g) for g in GROUNDS],
             "trajectories": list(TEST_TRAJECTORIES)} for c in CONTROLLERS]


def mean_speed(df: pd.DataFrame) -> float:
    """Of an evaluation rollout (rl_analysis.rollout frame): the centre of mass's straight-line distance from
    the first row to the last over the time between them (m/s; 0 for a rollout of one row)."""
    t = float(df["t_s"].iloc[-1])
    dist = float(np.hypot(df["x_m"].iloc[-1] - df["x_m"].iloc[0], df["y_m"].iloc[-1] - df["y_m"].iloc[0]))
    return dist / t if t > 0 else 0.0


def summarize(df: pd.DataFrame, trajectory: str) -> dict:
    """One evaluation rollout (rl_analysis.rollout frame) -> how it ended and its errors (m, m/s)."""
    from .rl_analysis import below_paper, ending, max_errors
    cause = ending(df)
    ex, ey = max_errors(df)
    return {"steps": int(df["k"].iloc[-1]), "cause": cause, "max_err_x_m": ex, "max_err_y_m": ey,
            "mean_e_d_m": float(df["e_d_m"].mean()), "speed_m_s": mean_speed(df),
            "below_paper": below_paper(trajectory, ex, ey, cause == "end")}


def first_and_whole(act, trajectory: str, metrics=None, **ground) -> dict:
    """`summarize` of `act`'s rollout on a test trajectory under eq. 6, and as whole_* the same let go on past
    the reference point where eq. 6 ended it by a pass (else the same rollout's); `ground`: rollout's
    friction=, slope=, drive=, effort= or start=; metrics(frame) -> dict: more values of the eq. 6 rollout."""
    from . import rl_analysis
    from .snake_tracking import TEST_TRAJECTORIES
    spec = TEST_TRAJECTORIES[trajectory]
    df = rl_analysis.rollout(act, spec, **ground)
    first = {**summarize(df, trajectory), **(metrics(df) if metrics is not None else {})}
    whole = first
    if first["cause"] == "passed":
        whole = summarize(rl_analysis.rollout(act, spec, end_on_pass=False, **ground), trajectory)
    return {**first, **{f"whole_{k}": whole[k]
                        for k in ("steps", "cause", "max_err_x_m", "max_err_y_m", "below_paper")}}


def outcome_counts(g) -> pd.DataFrame:
    """Per group of rollout rows (a groupby of first_and_whole rows): of its test trajectories, those that
    reached the end, that eq. 6 ended by a pass and by losing the reference point, that reached the end
    under the paper's maxima; the same two counts let past the reference point; the worst maximum |e_x|,
    |e_y| (m) of the eq. 6 rollouts and of the whole ones; the mean speed (m/s); how many."""
    t = g.agg(reached_end=("cause", lambda c: int((c == "end").sum())),
              passed=("cause", lambda c: int((c == "passed").sum())),
              lost=("cause", lambda c: int((c == "lost").sum())),
              below_paper=("below_paper", "sum"),
              whole_reached_end=("whole_cause", lambda c: int((c == "end").sum())),
              whole_below_paper=("whole_below_paper", "sum"), worst_err_x_m=("max_err_x_m", "max"),
              worst_err_y_m=("max_err_y_m", "max"), whole_worst_err_x_m=("whole_max_err_x_m", "max"),
              whole_worst_err_y_m=("whole_max_err_y_m", "max"), speed_m_s=("speed_m_s", "mean"),
              trajectories=("trajectory", "count")).reset_index()
    for c in ("below_paper", "whole_below_paper"):
        t[c] = t[c].astype(int)
    return t


def run(task: dict, out) -> dict:
    import torch
    from . import rl_analysis
    from .snake_tracking import SnakeTrackingEnv
    torch.set_num_threads(1)
    act = rl_analysis.controller(task["controller"])
    base = SnakeTrackingEnv().model.pair_friction[0, :2].copy()
    rows = []
    for along, across in task["grounds"]:
        for traj in task["trajectories"]:
            rows.append({"controller": task["controller"], "trajectory": traj, "scale_along": along,
                         "scale_across": across, "mu_along": base[0] * along, "mu_across": base[1] * across,
                         **first_and_whole(act, traj, friction=(along, across))})
    path = out.data / f"{task['controller']}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": task["controller"], "grounds": task["grounds"],
                      "trajectories": task["trajectories"],
                      "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"})
    return {"files": [path], "below_paper": int(sum(r["below_paper"] for r in rows)), "rollouts": len(rows)}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: the committed PPO policies (one ground, random grounds) and LOS on nine grounds",
    tasks, run, config={"controllers": list(CONTROLLERS), "grounds": [list(g) for g in GROUNDS]},
    notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, controllers in CONTROLLERS order."""
    return load_rollouts((paths.REPO if root is None else Path(root)) / "data" / NAME, CONTROLLERS, COLUMNS, NAME)


def load_rollouts(folder: Path, controllers, columns: list, experiment: str) -> pd.DataFrame:
    """Every folder/<controller>.parquet there is, in `controllers` order, stacked (checked for `columns`);
    DataMissing naming the command that writes them where there is none."""
    files = [Path(folder) / f"{c}.parquet" for c in controllers if (Path(folder) / f"{c}.parquet").exists()]
    if not files:
        raise DataMissing(f"{folder} has no rollouts: run `python -m locolab regenerate {experiment}`")
    return pd.concat([logs.read_table(f, columns) for f in files], ignore_index=True)


@registry.table(NAME, "Beyond the RL paper: per controller and ground, test trajectories completed and "
                "under the paper's maximum errors", experiment=NAME)
def friction_table(root: Path | None = None) -> pd.DataFrame:
    """One row per controller and ground, of the four test trajectories: how many reached the end of the
    path (eq. 6 did not end them), how many it ended by a pass and how many by losing the reference point
    (e_d >= 0.5 m), how many reached the end under the paper's PPO maximum errors; the same two counts
    for the rollouts let go on past the reference point (whole_*); the worst maximum |e_x| and |e_y| (m)
    over the four, of the eq. 6 rollouts and of the whole-path ones; the eq. 6 rollouts' mean speed (m/s;
    the reference point moves at 0.10)."""
    df = load(root)
    keys = ["controller", "scale_along", "scale_across"]
    mu = df.groupby(keys, sort=False).agg(mu_along=("mu_along", "first"),
                                          mu_across=("mu_across", "first")).reset_index()
    t = outcome_counts(df.groupby(keys, sort=False))
    return pd.concat([t[keys], mu[["mu_along", "mu_across"]], t.drop(columns=keys)], axis=1)


def summary(root: Path | None = None) -> pd.DataFrame:
    """One row per controller over the nine grounds: rollouts that reached the end of their path (of 36)
    under eq. 6 and let go on past the reference point, grounds on which all four paths did, and the worst
    maximum |e_x|, |e_y| (m) over the four paths on the MJCF's own ground (factors 1, 1)."""
    t = friction_table(root)
    rows = []
    for c in [c for c in CONTROLLERS if c in set(t["controller"])]:
        s = t[t.controller == c]
        own = s[(s.scale_along == 1.0) & (s.scale_across == 1.0)].iloc[0]
        rows.append({"controller": c, "rollouts": int(s.trajectories.sum()), "reached_end": int(s.reached_end.sum()),
                     "whole_reached_end": int(s.whole_reached_end.sum()),
                     "grounds_all_four": int((s.reached_end == s.trajectories).sum()),
                     "whole_grounds_all_four": int((s.whole_reached_end == s.trajectories).sum()),
                     "own_ground_worst_err_x_m": float(own.worst_err_x_m),
                     "own_ground_worst_err_y_m": float(own.worst_err_y_m)})
    return pd.DataFrame(rows)


def joint_swing(controller_name: str = "los", trajectory: str = "0", grounds=((1.0, 1.0), (2.0, 2.0)),
                skip_steps: int = 60, steps: int = 150) -> pd.DataFrame:
    """How far the joints follow their commanded serpenoid on each ground: SD of the 8 measured joint
    angles over control steps skip_steps..steps of a fresh rollout, against the SD of the angles eq. 5
    commanded on those steps (rad; mean over the joints), and their ratio."""
    from . import rl_analysis, serpenoid as sp
    from .snake_tracking import TEST_TRAJECTORIES
    act = rl_analysis.controller(controller_name)
    rows = []
    for along, across in grounds:
        df = rl_analysis.rollout(act, TEST_TRAJECTORIES[trajectory], max_steps=steps, friction=(along, across))
        if len(df) <= skip_steps + 2:
            raise DataMissing(f"{controller_name} on {trajectory} at ({along}, {across}) ended at step "
                              f"{len(df) - 1}, before step {skip_steps}")
        q = df[[f"q{i}_rad" for i in range(1, 9)]].to_numpy()[skip_steps:]
        p = df[[f"p{i}" for i in range(17)]].to_numpy()
        # the command held during step k was set from the parameters after action k, at wave index k - 1
        cmd = np.array([sp.joint_angles(p[k], k - 1) for k in range(skip_steps, len(df))])
        measured, commanded = float(q.std(axis=0).mean()), float(cmd.std(axis=0).mean())
        rows.append({"scale_along": along, "scale_across": across, "measured_sd_rad": measured,
                     "commanded_sd_rad": commanded, "ratio": measured / commanded})
    return pd.DataFrame(rows)


def plot(controllers: tuple | None = None, root: Path | None = None):
    """Per controller (default: every one with data), a 3 x 3 map over the (along, across) friction
    factors: the test trajectories (of 4) that reached the end under eq. 6 and when let go on past the
    reference point, and, in colour, the worst maximum tracking error max(|e_x|, |e_y|) of the latter over
    the four (m). Four maps per row."""
    import matplotlib.pyplot as plt
    t = friction_table(root)
    ctrls = [c for c in (controllers or CONTROLLERS) if c in set(t["controller"])]
    if not ctrls:
        raise DataMissing(f"no rl-friction rollouts of {controllers}: run `python -m locolab regenerate {NAME}`")
    ncols = min(4, len(ctrls))
    nrows = -(-len(ctrls) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 3.4 * nrows + 0.4), squeeze=False)
    for ax in axes.flat[len(ctrls):]:
        ax.axis("off")
    n = len(SCALES)
    for ax, c in zip(axes.flat, ctrls):
        err, label = np.full((n, n), np.nan), {}
        for r in t[t.controller == c].itertuples():
            i, j = SCALES.index(r.scale_across), SCALES.index(r.scale_along)
            err[i, j] = max(r.whole_worst_err_x_m, r.whole_worst_err_y_m)
            label[i, j] = f"{r.reached_end} | {r.whole_reached_end}\n{err[i, j]:.2f} m"
        im = ax.imshow(err, origin="lower", cmap="viridis_r", vmin=0.0, vmax=0.5)
        for (i, j), text in label.items():
            ax.text(j, i, text, ha="center", va="center", fontsize=8,
                    color="white" if err[i, j] > 0.3 else "black")
        ax.set_xticks(range(n), [f"{x:g}" for x in SCALES])
        ax.set_yticks(range(n), [f"{x:g}" for x in SCALES])
        ax.set_xlabel("friction factor along the body")
        ax.set_title(c)
    for row in axes:
        row[0].set_ylabel("friction factor across the body")
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="worst max error, whole path (m)")
    fig.suptitle("test trajectories reaching the end, of 4: eq. 6 | let past the reference point", fontsize=10)
    return fig
