"""Plugin: beyond the RL tracking paper -> experiment "rl-lag", table "rl-lag". Notebook 05.

Why are PPO's maximum x errors above the paper's? Eq. 6 ends an episode with -100 once the robot is past
the reference point (e_x < 0 and e_y < 0) but charges lagging behind it only through the squared distance,
(e_d C)^2 / B: 0.01 per 64 ms step at 0.1 m. The policies keep a margin of 4-9 cm behind the point, and
their maximum x error is that margin plus its swing. Here the tracking errors are charged more
(SnakeTrackingEnv(lag_weight=w, lead_weight=v, cross_weight=u), snake_tracking.lag_reward and cross_reward):
every step that does not fail also pays -w (max(e_x, 0) C)^2 / B behind the point and -v (max(-e_x, 0) C)^2 / B
ahead of it. At w = 10 a lag of 0.1 m costs 0.11 per step instead of 0.01. Three variants, everything else
ppof's (the paper's settings, PPO's update in numpy, 10^6 steps, seeds 0-2):
- ppolag10-s0..s2: the lag alone charged (w = 10, v = 0);
- ppoex10-s0..s2: the error along the path charged both ways (w = v = 10), so that running ahead of the
  point on the side eq. 6 does not end (e_x < 0, e_y > 0) is no way out;
- ppoexy10-s0..s2: the error across the path charged too, -u (e_y C)^2 / B with u = 10
  (snake_tracking.cross_reward): eq. 6's distance term 11 times as heavy, so that keeping to that side
  (e_y > 0, where a pass cannot happen) is no way out either;
- ppoalong10-s0..s2: ppoexy10's weights, trained under a pass rule that does not favour one side
  (SnakeTrackingEnv(pass_rule="along"): passed once e_x < 0, on either side of the path), since every
  variant above keeps to the point's right, where eq. 6's rule (e_x < 0 and e_y < 0) cannot end an episode;
- ppoalong30-s0..s2: the same rule with every weight 30 (eq. 6's distance term 31 times as heavy);
- ppow2-s0..s2: eq. 6 alone and its rule, with the serpenoid wave twice as fast (SnakeTrackingEnv(omega=0.2),
  a 2.0 s period against our 4.0 s; the paper gives no value): ppof's policies hold the wave's amplitudes and
  phase lags at their bounds (wave_at_bounds), where a faster wave could keep up with the point at smaller
  amplitudes and less sway (open_loop_waves). It is trained and judged with that wave;
- ppow2along30-s0..s2: that wave with ppoalong30's weights and pass rule (ppow2 keeps its y errors under
  the paper's on the straight paths, but a wider margin behind the point than ppof);
- ppow2turns30-s0..s2: ppow2along30, trained on paths that turn (SnakeTrackingEnv(train_paths="turns"):
  1-3 pieces at the paper's training angles, so corners of up to 90 deg), since every variant above trained on
  straight lines only and is furthest from the paper's maxima on the combined path, after its corners;
- ppow3turns30-s0..s2: the same with the wave three times as fast as ours (omega = 0.3, a 1.3 s period), where
  the open-loop wave reaches the reference speed at smaller amplitudes still (open_loop_waves);
- ppow2free30-s0..s2: ppow2turns30 trained with no pass at all (SnakeTrackingEnv(pass_rule="none"): only
  losing the point ends an episode), since under either pass rule the policies keep a margin of 5-8 cm behind
  the point, and being ahead of it is then charged by the lead weight alone; and seeds 3-5 (MORE_SEEDS), since
  one of the first three is under the paper's maxima on all four paths;
- ppow2trail30-s0..s2: ppow2free30 aiming 3 cm behind the reference (SnakeTrackingEnv(trail_m=0.03): its state
  and reward see the point moved 3 cm back along its piece; exp_rl_lag.trailing reads the test state the same
  way), since ppow2free30 tracks the point so closely that eq. 6's rule ends its test rollouts by a pass, and its
  e_x swings about 3 cm either side of the point;
- ppow2trail30e6-s0..s2: the same, trained under eq. 6's own pass rule (of the reference itself); and seeds 3-7
  (MORE_SEEDS), since aimed 1 cm behind after training (exp_rl_aim) -s2 is under the maxima on three paths;
- ppow2trail10e6-s0..s2: the same aiming 1 cm behind, the aim that validation paths chose for
  ppow2trail30e6-s2 after training (exp_rl_aim): is that aim as good trained in as set afterwards?
- ppow2trail30e6x2-s0..s4: ppow2trail30e6 trained twice as long, 2 x 10^6 steps (STEPS; the learning rate
  falls at the same fraction, 1.5 x 10^6), since its training reward is still rising at 10^6 steps and the
  seeds that end training with the highest reward (-s2, -s5) track best on the test paths;
- ppow2trail30e6v-s0..s3: ppow2trail30e6 with the body's measured velocity in its state
  (SnakeTrackingEnv(speed_obs=True): v_x, v_y over one period of its wave, 31 steps), since these policies'
  e_x swings a few cm about the aim and the paper's state gives e_x but not how fast it changes (v_x is
  the reference's speed less de_x/dt); a fourth seed so that both workers stay busy;
- ppow2trail30e6h-s0..s3: ppow2trail30e6 started at a random heading (SnakeTrackingEnv(start_turn_deg=45):
  facing +x turned by U(-45, 45) deg at every reset), since facing +x, -22.5 deg is the test path on which the
  fewest variants above are under both maxima, their x maxima there mostly coming during the turn onto the
  path at the start, and each of them only ever started facing +x, so that its first turn was always through
  one of the seven training angles;
- ppow2trail30e6p-s0..s7: ppow2trail30e6 with the wave's phase in its state (SnakeTrackingEnv(phase_obs=True):
  sin and cos of k omega), since the paper's state holds the wave's parameters but not where in its period
  the wave is: facing +x, -22.5 deg's x and y maxima come at the start, where the first undulation swings the
  heading away from the path before the policy's offset gamma has turned it, and the policy cannot see that
  swing coming; a fourth seed so that both workers stay busy; and seeds 4-7 (MORE_SEEDS), paired with
  ppow2trail30e6-s4..s7, fixed after seeds 0-3 had been judged and before any of 4-7 was looked at: do
  -22.5 deg and 3 of 4 recur?
- ppow2trail30e6px2-s0..s3: ppow2trail30e6p trained for 2 x 10^6 steps, as ppow2trail30e6x2 is ppow2trail30e6:
  decided before any ppow2trail30e6p run had finished, whatever they would show;
- ppow2trail30e6pc-s0..s3: ppow2trail30e6p with the next corner in its state too (SnakeTrackingEnv(
  corner_obs=True): the turn at the end of the reference point's piece and the point's distance to it), since
  facing +x the best phase policies' misses at their chosen aims are after corners (ppow2trail30e6p-s0: the
  combined path's x maximum, on its last piece) and the paper's state, all in the current piece's frame, shows
  a corner only once the point has turned it; decided, with its questions, before any of its runs had finished;
The policies are judged as every other one, on the four test trajectories under eq. 6's own rule (the
extra terms are a training reward only), and let go on past the reference point.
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
TRAIN_SEEDS = (0, 1, 2)
REFERENCE = ("ppof-s0", "ppof-s1", "ppof-s2")   # the same settings and seeds with eq. 6 alone (experiment rl)
QUICK_STEPS = 4096
# run prefix -> the weights on the tracking errors and the pass rule it trains under (SnakeTrackingEnv keywords)
_ALONG30 = {"lag_weight": 30.0, "lead_weight": 30.0, "cross_weight": 30.0, "pass_rule": "along"}
VARIANTS = {"ppolag10": {"lag_weight": 10.0}, "ppoex10": {"lag_weight": 10.0, "lead_weight": 10.0},
            "ppoexy10": {"lag_weight": 10.0, "lead_weight": 10.0, "cross_weight": 10.0},
            "ppoalong10": {"lag_weight": 10.0, "lead_weight": 10.0, "cross_weight": 10.0, "pass_rule": "along"},
            "ppoalong30": dict(_ALONG30),
            # eq. 6 alone, with the serpenoid's wave twice as fast (omega, rad per step; ours elsewhere 0.1)
            "ppow2": {"omega": 0.2},
            # ... and with ppoalong30's weights and pass rule
            "ppow2along30": {**_ALONG30, "omega": 0.2},
            # ... and trained on paths that turn (SnakeTrackingEnv(train_paths="turns"))
            "ppow2turns30": {**_ALONG30, "omega": 0.2, "train_paths": "turns"},
            # ... with the wave three times as fast as ours
            "ppow3turns30": {**_ALONG30, "omega": 0.3, "train_paths": "turns"},
            # ppow2turns30 trained without a pass: only losing the point (0.5 m) ends an episode
            "ppow2free30": {**_ALONG30, "pass_rule": "none", "omega": 0.2, "train_paths": "turns"},
            # ppow2free30 aiming 3 cm behind the reference (SnakeTrackingEnv(trail_m=...)) ...
            "ppow2trail30": {**_ALONG30, "pass_rule": "none", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03},
            # ... and trained under eq. 6's own pass rule (of the reference itself)
            "ppow2trail30e6": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03},
            # ... aiming 1 cm behind, where exp_rl_aim's validation paths put ppow2trail30e6-s2's aim
            "ppow2trail10e6": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.01},
            # ppow2trail30e6 trained for STEPS["ppow2trail30e6x2"]
            "ppow2trail30e6x2": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03},
            # ppow2trail30e6 reading the body's velocity too (SnakeTrackingEnv(speed_obs=True))
            "ppow2trail30e6v": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03,
                                "speed_obs": True},
            # ppow2trail30e6 started at a random heading (SnakeTrackingEnv(start_turn_deg=45))
            "ppow2trail30e6h": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03,
                                "start_turn_deg": 45.0},
            # ppow2trail30e6 reading the wave's phase too (SnakeTrackingEnv(phase_obs=True))
            "ppow2trail30e6p": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns", "trail_m": 0.03,
                                "phase_obs": True},
            # ... and trained for STEPS["ppow2trail30e6px2"]
            "ppow2trail30e6px2": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns",
                                  "trail_m": 0.03, "phase_obs": True},
            # ppow2trail30e6p reading the next corner too (SnakeTrackingEnv(corner_obs=True))
            "ppow2trail30e6pc": {**_ALONG30, "pass_rule": "eq6", "omega": 0.2, "train_paths": "turns",
                                 "trail_m": 0.03, "phase_obs": True, "corner_obs": True}}
# training steps of a VARIANTS prefix, where not the paper's 10^6 (the schedule's switch at the same fraction)
STEPS = {"ppow2trail30e6x2": 2_000_000, "ppow2trail30e6px2": 2_000_000}
# seeds beyond TRAIN_SEEDS: how often the one run under every maximum recurs (ppow2free30); how often the one
# run under three of four, aimed again after training (exp_rl_aim), recurs (ppow2trail30e6); five seeds of the
# longer runs, for a spread beside ppow2trail30e6's eight (ppow2trail30e6x2); a fourth, so that two workers
# train two at a time (ppow2trail30e6v, ppow2trail30e6h, ppow2trail30e6px2, ppow2trail30e6pc); and for
# ppow2trail30e6p seeds 4-7 as well, paired with ppow2trail30e6-s4..s7
MORE_SEEDS = {"ppow2free30": (3, 4, 5), "ppow2trail30e6": (3, 4, 5, 6, 7), "ppow2trail30e6x2": (3, 4),
              "ppow2trail30e6v": (3,), "ppow2trail30e6h": (3,), "ppow2trail30e6p": (3, 4, 5, 6, 7),
              "ppow2trail30e6px2": (3,), "ppow2trail30e6pc": (3,)}
TRAINED = tuple(f"{p}-s{s}" for p in VARIANTS for s in (*TRAIN_SEEDS, *MORE_SEEDS.get(p, ())))
COLUMNS = ["controller", "lag_weight", "lead_weight", "cross_weight", "trajectory", "steps", "cause", "max_err_x_m",
           "max_err_y_m", "mean_e_d_m", "mean_e_x_m", "mean_e_y_m", "speed_m_s", "below_paper", "whole_steps",
           "whole_cause", "whole_max_err_x_m", "whole_max_err_y_m", "whole_below_paper"]


def _setting(controller: str, key: str, default):
    """A controller's VARIANTS setting `key` (by its run prefix), else `default` (the reference runs: eq. 6's)."""
    return VARIANTS.get(controller.split("-")[0], {}).get(key, default)


def weights_of(controller: str) -> dict:
    """The weights a controller was trained with ({"lag_weight", "lead_weight", "cross_weight"}): all 0 for the
    reference runs (eq. 6 alone)."""
    return {k: float(_setting(controller, k, 0.0)) for k in ("lag_weight", "lead_weight", "cross_weight")}


def omega_of(controller: str) -> float:
    """The wave frequency (rad per control step) a controller was trained and is judged with: its variant's
    omega, else serpenoid.OMEGA_RAD_PER_STEP."""
    from .serpenoid import OMEGA_RAD_PER_STEP
    return float(_setting(controller, "omega", OMEGA_RAD_PER_STEP))


def pass_rule_of(controller: str) -> str:
    """The pass rule a controller was trained under (snake_tracking.PASS_RULES): "eq6" unless its variant says."""
    return _setting(controller, "pass_rule", "eq6")


def trail_of(controller: str) -> float:
    """How far behind the reference (m) a controller aims (SnakeTrackingEnv(trail_m=...)): 0 unless its variant says."""
    return float(_setting(controller, "trail_m", 0.0))


def train_paths_of(controller: str) -> str:
    """The paths a controller was trained on (snake_tracking.TRAIN_PATHS): "straight" unless its variant says."""
    return _setting(controller, "train_paths", "straight")


def steps_of(controller: str) -> int:
    """The environment steps a trained controller ran: STEPS for its prefix, else the paper's 10^6."""
    return int(STEPS.get(controller.split("-")[0], 1_000_000))


def train_hp(prefix: str) -> dict:
    """The overrides of ppo.yml for a VARIANTS prefix: ppof's numpy update and that variant's weights."""
    return {"update": "numpy", "env_kwargs": dict(VARIANTS[prefix])}


def tasks(quick: bool) -> list[dict]:
    if quick:
        return [{"id": "ppoex10-s0", "algo": "ppo", "seed": 0, "hp": train_hp("ppoex10"), "steps": QUICK_STEPS}]
    return ([{"id": c, "controller": c} for c in REFERENCE]
            + [{"id": t, "algo": "ppo", "seed": int(t.split("-s")[1]), "hp": train_hp(t.split("-")[0]),
                "steps": steps_of(t)} for t in TRAINED])


def run(task: dict, out) -> dict:
    if "algo" in task:              # a run with the extra terms; finalize evaluates it
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    from . import rl_analysis
    return evaluate(task["controller"], rl_analysis.controller(task["controller"]), out.data)


def finalize(summaries: list[dict], out) -> list:
    """Evaluate every model trained here (models/rl-lag/<VARIANTS prefix>-s*.zip)."""
    files = []
    for p in sorted(q for v in VARIANTS for q in Path(out.models).glob(f"{v}-s*.zip")):
        files += evaluate(p.stem, controller(p.stem, out.models), out.data,
                          ["0"] if out.quick else None)["files"]
    return files


def controller(name: str, models_dir: Path | None = None):
    """act(obs) -> action: a policy trained here (models_dir, default models/rl-lag/), else
    rl_analysis.controller(name) (experiment rl's)."""
    from . import rl_analysis
    if name.split("-")[0] not in VARIANTS:
        return rl_analysis.controller(name)
    layout = {k: bool(_setting(name, k, False)) for k in rl_analysis.STATE_FLAGS}   # the state it trained with
    act = rl_analysis.controller(name, paths.MODELS / NAME if models_dir is None else models_dir, algo="ppo",
                                 layout=layout)
    if "omega" in VARIANTS[name.split("-")[0]]:
        act.omega = omega_of(name)          # rl_analysis.rollout drives the robot with the wave it trained with
    return trailing(act, trail_of(name)) if trail_of(name) else act


class trailing:
    """act(obs) of a policy trained to aim trail_m (m) behind the reference: it reads the paper's state through
    snake_tracking.trail_obs, as in training; the rollout and every error keep the reference itself."""

    def __init__(self, act, trail_m: float):
        from .rl_analysis import rollout_attrs
        from .serpenoid import N_JOINTS
        from .snake_tracking import dims, trail_obs
        self.act, self.trail_m, self._trail_obs = act, float(trail_m), trail_obs
        vars(self).update(rollout_attrs(act))
        self._act_dim = dims(getattr(self, "n_joints", N_JOINTS))[1]

    def __call__(self, obs):
        return self.act(self._trail_obs(obs, self.trail_m, self._act_dim))


def mean_offset(df: pd.DataFrame) -> dict:
    """The mean e_x and e_y (m) of a rollout: where, on average, the reference point is from the robot
    (e_x > 0: ahead of it; e_y > 0: to its left)."""
    return {"mean_e_x_m": float(df["e_x_m"].mean()), "mean_e_y_m": float(df["e_y_m"].mean())}


def evaluate(name: str, act, data_dir: Path, trajectories=None) -> dict:
    """Controller `act` (named `name`) on every test trajectory (or those listed): data_dir/<name>.parquet."""
    import torch
    from .exp_rl_friction import first_and_whole
    from .snake_tracking import TEST_TRAJECTORIES
    torch.set_num_threads(1)
    trajs = list(TEST_TRAJECTORIES) if trajectories is None else list(trajectories)
    rows = [{"controller": name, **weights_of(name), "trajectory": t,
             **first_and_whole(act, t, metrics=mean_offset)} for t in trajs]
    path = Path(data_dir) / f"{name}.parquet"
    logs.write_table(pd.DataFrame(rows, columns=COLUMNS), path,
                     {"controller": name, **weights_of(name), "trajectories": trajs,
                      "rule": "eq. 6 ends a rollout (passed / lost); deterministic actions"})
    return {"files": [path], "below_paper": int(sum(r["below_paper"] for r in rows)), "rollouts": len(rows)}


registry.experiment(Experiment(
    NAME, "beyond the RL paper: PPO trained with the error along the path charged (the lag alone, both "
    "ways, the error across it too, and that under a pass rule for either side), with eq. 6 alone and a "
    "wave twice as fast, and on paths that turn (waves twice and three times as fast; without a pass; aiming 3 cm "
    "or 1 cm behind the point; the 3 cm aim trained for 2 x 10^6 steps, with the body's velocity, the wave's phase "
    "or the phase and the next corner in the state, from random headings); 3 seeds each (6 without a pass, 5 trained "
    "longer, 8 with the phase for 10^6 steps, 4 for the other later variants); beside the same settings without",
    tasks, run, finalize,
    config={"variants": VARIANTS, "steps": STEPS, "reference": list(REFERENCE), "trained": list(TRAINED),
            "more_seeds": {k: list(v) for k, v in MORE_SEEDS.items()}},
    notebook="05-rl-tracking"))


def load(root: Path | None = None) -> pd.DataFrame:
    """Every committed rollout summary of the experiment, REFERENCE then TRAINED order."""
    from .exp_rl_friction import load_rollouts
    return load_rollouts((paths.REPO if root is None else Path(root)) / "data" / NAME, (*REFERENCE, *TRAINED),
                         COLUMNS, NAME)


@registry.table(NAME, "Beyond the RL paper: PPO trained with the error along the path charged, per run, test "
                "trajectories completed and under the paper's maxima, worst errors and mean offsets", experiment=NAME)
def lag_table(root: Path | None = None) -> pd.DataFrame:
    """One row per controller, of the four test trajectories: outcome counts and worst errors
    (exp_rl_friction.outcome_counts), the weights and pass rule it was trained with and the mean e_x, e_y (m)
    over the four (every rollout is judged under eq. 6's rule), its wave frequency, training paths and trail (m),
    and the environment steps it trained (the reference runs: 10^6, in experiment rl)."""
    from .exp_rl_friction import outcome_counts
    df = load(root)
    g = df.groupby(["controller"], sort=False)
    t = outcome_counts(g)
    e = g.agg(lag_weight=("lag_weight", "first"), lead_weight=("lead_weight", "first"),
              cross_weight=("cross_weight", "first"),
              mean_e_x_m=("mean_e_x_m", "mean"), mean_e_y_m=("mean_e_y_m", "mean")).reset_index()
    e.insert(4, "train_pass_rule", e["controller"].map(pass_rule_of))
    e.insert(5, "omega_rad_per_step", e["controller"].map(omega_of))
    e.insert(6, "train_paths", e["controller"].map(train_paths_of))
    e.insert(7, "trail_m", e["controller"].map(trail_of))
    e.insert(8, "train_steps", e["controller"].map(steps_of))
    return e.merge(t, on="controller", how="left", validate="one_to_one")


def errors(root: Path | None = None) -> pd.DataFrame:
    """Per controller and trajectory: the weights, pass rule, wave frequency, paths and trail (m) it was trained with, how
    the rollout ended (under eq. 6's rule), the maximum x and y errors (m), the mean e_x and e_y (m), the same
    rollout's ending and maxima let go on past the reference point (whole_*) and the paper's PPO maxima beside
    them."""
    from . import paper
    df = load(root)
    out = df[["controller", "lag_weight", "lead_weight", "cross_weight", "trajectory", "cause", "max_err_x_m",
              "max_err_y_m", "mean_e_x_m", "mean_e_y_m", "below_paper", "whole_cause", "whole_max_err_x_m",
              "whole_max_err_y_m", "whole_below_paper"]].copy()
    out.insert(4, "train_pass_rule", out["controller"].map(pass_rule_of))
    out.insert(5, "omega_rad_per_step", out["controller"].map(omega_of))
    out.insert(6, "train_paths", out["controller"].map(train_paths_of))
    out.insert(7, "trail_m", out["controller"].map(trail_of))
    out["paper_max_err_x_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][0])
    out["paper_max_err_y_m"] = out["trajectory"].map(lambda t: paper.RL["max_errors_m"][t][1])
    return out


def plot_training(data_dir: Path = DATA):
    """The logged mean episodic training reward of the runs trained here beside ppof's (experiment rl's),
    against training steps. Their rewards include the extra terms, so they lie lower by construction."""
    from . import rl_analysis as ra
    return ra.plot_training_beside(TRAINED, data_dir, "e_x charged", REFERENCE, "eq. 6")


def reward_at(runs, steps=(1_000_000, 2_000_000), window: int = 100_000, data_dir: Path = DATA) -> pd.DataFrame:
    """Per run trained here (or in data_dir, by a VARIANTS prefix): its training steps and the mean of its
    logged mean episodic training reward over the `window` steps up to each of `steps` (NaN where the run
    stopped before), from its committed curve."""
    import numpy as np
    rows = []
    for run in runs:
        c = logs.read_table(Path(data_dir) / f"{run}-curve.parquet")
        row = {"controller": run, "train_steps": steps_of(run)}
        for s in steps:
            sel = c[(c["step"] > s - window) & (c["step"] <= s)]
            row[f"reward_at_{s:.0e}".replace("+0", "")] = (float(sel["ep_rew_mean"].mean())
                                                          if s <= int(c["step"].max()) else np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def plot_offsets(controllers=("ppof-s0", "ppolag10-s0", "ppoexy10-s0", "ppoalong10-s0", "ppoalong30-s0"),
                 trajectory: str = "0", end_on_pass: bool = True):
    """e_x and e_y (m) of each controller's rollout on `trajectory` against time (simulated here,
    deterministic), with the paper's maxima as bands: where each keeps the reference point. end_on_pass=False:
    let go on past the reference point (rl_analysis.rollout)."""
    import matplotlib.pyplot as plt
    from . import paper, rl_analysis as ra
    from .snake_tracking import TEST_TRAJECTORIES
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.6), sharex=True)
    for name in controllers:
        df = ra.rollout(controller(name), TEST_TRAJECTORIES[trajectory], end_on_pass=end_on_pass)
        for ax, col in zip(axes, ("e_x_m", "e_y_m")):
            ax.plot(df["t_s"], df[col], lw=1, label=name)
    for ax, lim, lab in zip(axes, paper.RL["max_errors_m"][trajectory], ("e_x (m)", "e_y (m)")):
        ax.axhspan(-lim, lim, color="0.9", zorder=0, label="paper's maximum")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(lab)
    axes[0].set_title(f"{trajectory}: the reference point seen from the robot (e_x > 0 ahead, e_y > 0 left)"
                      + ("" if end_on_pass else ", let go on past it"), fontsize=9)
    axes[0].legend(fontsize=7, loc="lower left", ncol=3)
    axes[1].set_xlabel("t (s)")
    return fig


def wave_at_bounds(controllers=("ppo-s0", "ppof-s0", "ppof-s2"), trajectory: str = "0", skip: int = 50) -> pd.DataFrame:
    """How a controller sets the wave on a test path (simulated here, deterministic, under eq. 6's rule), over
    its control steps from `skip` on: the mean amplitude alpha and phase lag beta (rad, over the 8 joints), and
    the share of alpha values at a bound (within 0.01 rad of 0 or 1) and of beta values at their bound
    (|beta| within 0.01 of 1.2; serpenoid's ranges); the steps counted."""
    import numpy as np
    from . import rl_analysis as ra, serpenoid as sp
    from .snake_tracking import TEST_TRAJECTORIES
    rows = []
    for name in controllers:
        df = ra.rollout(controller(name), TEST_TRAJECTORIES[trajectory])
        p = df[[f"p{i}" for i in range(2 * sp.N_JOINTS + 1)]].to_numpy()[skip:]
        a, b = p[:, :sp.N_JOINTS], p[:, sp.N_JOINTS:2 * sp.N_JOINTS]
        lo, hi = sp.ALPHA_RANGE_RAD
        rows.append({"controller": name, "trajectory": trajectory, "steps": len(p),
                     "omega_rad_per_step": omega_of(name), "mean_alpha_rad": float(a.mean()) if len(p) else np.nan,
                     "alpha_at_bound": float(((a <= lo + 0.01) | (a >= hi - 0.01)).mean()) if len(p) else np.nan,
                     "mean_beta_rad": float(b.mean()) if len(p) else np.nan,
                     "beta_at_bound": float((np.abs(b) >= sp.BETA_RANGE_RAD[1] - 0.01).mean()) if len(p) else np.nan})
    return pd.DataFrame(rows)


def open_loop_waves(omegas=(0.1, 0.2), alphas=(0.3, 0.5, 1.0), betas=(0.6, 0.9, 1.2), steps: int = 250,
                    skip: int = 100) -> pd.DataFrame:
    """The serpenoid wave open loop (every alpha_i = alpha, beta_i = beta, gamma = 0, held by the zero action)
    on the 0 deg path, per wave frequency omega (rad per control step): the centre of mass's mean speed (m/s)
    over control steps skip..steps, and its largest sway across and along the path about a straight-line
    fit over those steps (m). Simulated here."""
    import numpy as np
    from .snake_tracking import FRAME_SKIP, SnakeTrackingEnv
    rows = []
    for omega in omegas:
        env = SnakeTrackingEnv(trajectory=[(0.0, 5.0)], omega=omega)
        for alpha in alphas:
            for beta in betas:
                env.reset(seed=0)
                env.params = np.array([alpha] * 8 + [beta] * 8 + [0.0])
                xy = []
                for _ in range(steps):
                    env.step(np.zeros(17))
                    xy.append(env.com_xy())
                xy = np.array(xy[skip:])
                k = np.arange(len(xy))
                sway = [float(np.abs(c - np.polyval(np.polyfit(k, c, 1), k)).max()) for c in (xy[:, 1], xy[:, 0])]
                dt = FRAME_SKIP * float(env.model.opt.timestep)
                rows.append({"omega_rad_per_step": omega, "period_s": round(2 * np.pi / omega * dt, 2),
                             "alpha_rad": alpha, "beta_rad": beta,
                             "speed_m_s": float((xy[-1, 0] - xy[0, 0]) / ((len(xy) - 1) * dt)),
                             "sway_y_m": sway[0], "sway_x_m": sway[1]})
    return pd.DataFrame(rows)


def centred_average(x, n: int):
    """Centred moving average of x over n samples (fewer near the ends, where the window is cut off)."""
    import numpy as np
    x = np.asarray(x, dtype=np.float64)
    c = np.concatenate(([0.0], np.cumsum(x)))
    i = np.arange(len(x))
    lo, hi = np.maximum(0, i - n // 2), np.minimum(len(x), i + n - n // 2)
    return (c[hi] - c[lo]) / (hi - lo)


def sway_split(controllers=("ppo-s0", "ppoexy10-s1", "ppoalong10-s1"), trajectories=("0", "+22.5", "-22.5"),
               end_on_pass: bool = True):
    """Where each maximum error comes from (simulated here, deterministic, under eq. 6's rule, or let go on past
    the reference point with end_on_pass=False): per controller, trajectory and axis, the maximum |e| (m), that
    of its slow part (the centred average over snake_tracking.SPEED_WINDOW_STEPS, 4.03 s: one period of our
    wave, two or three of the faster ones; drift and margin) and that of the sway about it (the undulation),
    beside the paper's maximum."""
    from . import paper, rl_analysis as ra
    from .snake_tracking import SPEED_WINDOW_STEPS, TEST_TRAJECTORIES
    rows = []
    for name in controllers:
        act = controller(name)
        for t in trajectories:
            df = ra.rollout(act, TEST_TRAJECTORIES[t], end_on_pass=end_on_pass)
            for axis, col in enumerate(("e_x_m", "e_y_m")):
                e = df[col].to_numpy()
                slow = centred_average(e, SPEED_WINDOW_STEPS)
                rows.append({"controller": name, "trajectory": t, "error": col[:3], "max_abs_m": float(abs(e).max()),
                             "max_abs_slow_m": float(abs(slow).max()), "max_abs_sway_m": float(abs(e - slow).max()),
                             "paper_max_m": paper.RL["max_errors_m"][t][axis]})
    return pd.DataFrame(rows)


def piece_errors(controllers=("ppow2along30-s2", "ppow2turns30-s0"), trajectory: str = "combined",
                 end_on_pass: bool = True) -> pd.DataFrame:
    """Where on a path of several pieces each maximum error falls (simulated here, deterministic, under eq. 6's
    rule, or let go on past the reference point with end_on_pass=False): per controller and piece of
    `trajectory` (the piece that holds the reference point, told apart by its angle, vartheta), its angle (deg),
    the control steps it held the point, the maximum |e_x| and |e_y| (m) and the mean e_x (m, the margin behind
    the point) over them."""
    import numpy as np
    from . import rl_analysis as ra
    from .errors import UsageError
    from .snake_tracking import TEST_TRAJECTORIES
    spec = TEST_TRAJECTORIES[trajectory]
    if any(a == b for (a, _), (b, _) in zip(spec, spec[1:])):
        raise UsageError(f"piece_errors: trajectory {trajectory!r} has two pieces in a row at one angle")
    rows = []
    for name in controllers:
        df = ra.rollout(controller(name), spec, end_on_pass=end_on_pass)
        piece = np.concatenate([[0], np.cumsum(np.diff(df["vartheta_rad"].to_numpy()) != 0)])
        for i, (angle, _) in enumerate(spec):
            sel = df[piece == i]
            if len(sel):
                rows.append({"controller": name, "trajectory": trajectory, "piece": i, "angle_deg": angle,
                             "steps": len(sel), "max_abs_e_x_m": float(sel["e_x_m"].abs().max()),
                             "max_abs_e_y_m": float(sel["e_y_m"].abs().max()),
                             "mean_e_x_m": float(sel["e_x_m"].mean())})
    return pd.DataFrame(rows)
