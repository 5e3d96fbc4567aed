"""Plugin: beyond the RL tracking paper -> experiment "rl-mirror", table "rl-mirror". Notebook 05.

The robot, its ground and its start are mirror-symmetric about the x axis, and so are the training paths, yet
the -22.5 deg test path is where most chosen policies miss, and facing +x the first 13 policies of rl-unseen,
looked at while it ran, tracked its straight paths that turn right far worse than those that turn left (0-5 %
of rollouts under both bars against 3-35 %). [Written after rl-unseen had finished, the rule below unchanged:
over all 52 policies that gap is small (exp_rl_unseen.turn_side: 10.3 % against 11.8 %).] Two things break
the symmetry. Eq. 5's
wave starts at phase 0 every time, so that its first swing takes the head the same way whichever way the path
turns; and eq. 6's pass rule ends an episode on one side only (e_x < 0 and e_y < 0). Started half a period
later (phase pi) the wave's every command is the mirror image of the command of the mirrored parameters
(snake_tracking: wave_phase_rad). So a policy can drive a right turn as the mirror image of the left turn it
drives: it reads the mirror image of the state and its action is mirrored back (mirrored). The physics is the
same to rounding (1e-12 m; test_exp_rl_mirror). The pass rule is not mirrored: every rollout is judged under
eq. 6's own rule, so a mirrored rollout can be ended by a pass where its mirror image would not, and not
where it would.

This was designed after seeing that the test's misses fall on -22.5 deg and, on rl-unseen's paths, on right
turns: a second, better-informed procedure, not a blind one. And before the rule was fixed its effect was
estimated from rl-aim's committed test rollouts (each policy's +22.5 deg result under -22.5 deg's maxima),
which showed ppow2trail30e6-s2 reaching all four at the aim rl-aim chose: a 4 of 4 for it here was foreseen. Its rule is fixed by the geometry, not tuned:
Fixed before any of its validation or test rollouts was run (the symmetry was checked first on a -30 deg path):
- the controller (mirror_rule): on a path whose first piece off 0 deg turns right (exp_rl_unseen.first_turn),
  the policy mirrored with the wave started at phase pi; on every other path (left, or 0 deg throughout) the
  policy as it is, so that 0 deg, +22.5 deg and the combined path (0, then +22.5 deg) are driven as in rl-aim;
- the procedure: rl-aim's whole (exp_rl_aim.run_policy with for_path=mirror_rule: its 10 validation paths at
  every aim, choose_aim, the four test trajectories at every aim), for the same 52 policies, facing +x
  (rl-aim's start) and facing along the first piece (rl-start's);
- the question: is a policy under both of the paper's maxima on all four test trajectories at the aim chosen
  on the validation paths, and is the (policy, aim) pair that the rule takes over all 52 (choose_policy)?
A mirrored policy is the trained PPO policy behind a fixed change of frame; on -22.5 deg it does, to rounding,
what it does on +22.5 deg up to where eq. 6's one-sided pass rule ends it, and that is what a yes would rest on.
Tasks: one per policy and start; data/rl-mirror/<controller>-<start>-validation.parquet and -test.parquet,
rl-aim's columns. Reads models/rl-lag.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from . import exp_rl_aim, paths, registry
from .exp_rl_aim import STARTS
from .exp_rl_unseen import first_turn
from .registry import Experiment

NAME = "rl-mirror"
DATA = paths.DATA / NAME
QUICK_TRAJECTORY = "-22.5"             # --quick: the test trajectory the rule mirrors


class mirrored:
    """act(obs) driving the mirror image of what `act` drives: it reads the state mirrored about the path (e_y,
    e_theta, theta, vartheta, gamma, v_y, the corner's turn negated, and the wave's phase moved by pi), its
    d_gamma is negated back, and the wave starts at phase pi (wave_phase_rad) more than act's."""

    def __init__(self, act):
        from .rl_analysis import rollout_attrs
        from .serpenoid import N_JOINTS
        self.act = act
        vars(self).update(rollout_attrs(act))
        if getattr(act, "cpg_obs", False):
            raise ValueError("mirrored: a CPG-driven policy has no eq. 5 phase to move")
        self.wave_phase_rad = math.remainder(getattr(act, "wave_phase_rad", 0.0) + math.pi, 2 * math.pi)
        m = 2 * getattr(self, "n_joints", N_JOINTS) + 1              # the action's size; gamma is its last
        flip = [m - 1, m + 2, m + 3, m + 4, m + 5]                     # gamma, e_y, e_theta, theta, vartheta
        j = m + 6
        if getattr(self, "speed_obs", False):
            flip.append(j + 1)                                         # v_y
            j += 2
        if getattr(self, "phase_obs", False):
            flip += [j, j + 1]                                         # sin, cos of a phase moved by pi
            j += 2
        if getattr(self, "corner_obs", False):
            flip.append(j)                                             # the corner's turn
            j += 2
        self.obs_sign = np.ones(j, dtype=np.float32)
        self.obs_sign[flip] = -1.0
        self.act_sign = np.ones(m)
        self.act_sign[m - 1] = -1.0

    def __call__(self, obs):
        return self.act(np.asarray(obs, dtype=np.float32) * self.obs_sign) * self.act_sign


def mirror_rule(act, spec):
    """exp_rl_aim.run_policy's for_path: `act` mirrored on a path that first turns right, else `act`."""
    return mirrored(act) if first_turn(spec) == "right" else act


def mirror_spec(spec) -> list[tuple[float, float]]:
    """A path's mirror image about the x axis: every angle negated."""
    return [(-a, l) for a, l in spec]


tasks = exp_rl_aim.policy_start_tasks


def run(task: dict, out) -> dict:
    return exp_rl_aim.run_policy(task["controller"], out, task["start"], QUICK_TRAJECTORY, stem=task["id"],
                                 for_path=mirror_rule)


registry.experiment(Experiment(
    NAME, "beyond the RL paper: rl-aim's procedure with each policy mirrored (its wave started half a period "
    "later) on paths that first turn right, facing +x and along the path",
    tasks, run, None,
    config={**exp_rl_aim.CONFIG, "starts": STARTS, "rule": "mirrored where the first piece off 0 deg turns right"},
    notebook="05-rl-tracking"))


def load(kind: str = "test", root: Path | None = None) -> pd.DataFrame:
    """Every rollout of `kind` ("validation" or "test", every aim), with a column start."""
    return exp_rl_aim.load_runs(NAME, tasks(False), kind, root)


def pairs(start: str, root: Path | None = None, rollouts: tuple | None = None,
          plain: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per policy and aim, one start: validation rollouts under both bars and their mean worst_over_bar, the
    aim choose_aim takes (chosen), and test trajectories under both maxima (test_below_paper), under the
    mirror rule; beside them the test count without it (rl-aim's or rl-start's, plain_test_below_paper).
    rollouts: (load("validation", root), load("test", root)), plain: that start's
    exp_rl_aim.validation_against_test, if already read."""
    v, t = (load("validation", root), load("test", root)) if rollouts is None else rollouts
    v, t = v[v["start"] == start], t[t["start"] == start]
    g = exp_rl_aim.pair_counts(v).drop(columns="paths")
    chosen = t[t["chosen"]].groupby("controller", sort=False)["aim_m"].first()
    g["chosen"] = g["aim_m"] == g["controller"].map(chosen)
    tb = exp_rl_aim.test_counts(t)
    if plain is None:
        plain = exp_rl_aim.validation_against_test(root, experiment=STARTS[start])
    plain = plain.set_index(["controller", "aim_m"])["test_below_paper"].rename("plain_test_below_paper")
    return g.join(tb, on=["controller", "aim_m"]).join(plain, on=["controller", "aim_m"])


@registry.table(NAME, "Beyond the RL paper: rl-aim with each policy mirrored on paths that first turn right; test "
                "trajectories under the paper's maxima at the aim chosen on validation paths, beside rl-aim's",
                experiment=NAME)
def mirror_table(root: Path | None = None) -> pd.DataFrame:
    """One row per start: under the mirror rule, at each policy's chosen aim, the policies under both maxima on
    all four test trajectories, the most any is under both on and the sum (of 4 x 52), beside the same
    without the rule (rl-aim or rl-start); the (policy, aim) pair the rule takes over all policies
    (exp_rl_aim.choose_policy_of) and its test count; and the most at any aim (choosing on the test)."""
    rows, rollouts = [], (load("validation", root), load("test", root))
    for s, x in STARTS.items():
        vt = exp_rl_aim.validation_against_test(root, experiment=x)       # without the rule: rl-aim's or rl-start's
        p = pairs(s, root, rollouts, vt)
        at = p[p["chosen"]]
        plain = vt.loc[vt["chosen"], "test_below_paper"]
        pick = exp_rl_aim.choose_policy_of(p)
        rows.append({"start": s, "policies_all_four": int((at["test_below_paper"] == 4).sum()),
                     "policies_best": int(at["test_below_paper"].max()), "policies_sum": int(at["test_below_paper"].sum()),
                     "plain_all_four": int((plain == 4).sum()), "plain_best": int(plain.max()),
                     "plain_sum": int(plain.sum()), "chosen": pick["controller"], "chosen_aim_m": float(pick["aim_m"]),
                     "chosen_under_bars": int(pick["under_bars"]), "chosen_test_below_paper": int(pick["test_below_paper"]),
                     "best_any_aim": int(p["test_below_paper"].max())})
    return pd.DataFrame(rows)


def errors(root: Path | None = None) -> pd.DataFrame:
    """The test rollouts at each policy's chosen aim under the mirror rule, of the policies under both maxima on
    at least three: maxima (m) beside the paper's."""
    from . import paper
    t = load("test", root)
    t = t[t["chosen"]]
    n = t.groupby(["controller", "start"])["below_paper"].transform("sum")
    out = t[n >= 3][["controller", "start", "aim_m", "trajectory", "cause", "max_err_x_m", "max_err_y_m",
                     "below_paper"]].reset_index(drop=True)
    mx = paper.RL["max_errors_m"]
    out.insert(6, "paper_max_err_x_m", out["trajectory"].map(lambda tr: mx[tr][0]))
    out.insert(8, "paper_max_err_y_m", out["trajectory"].map(lambda tr: mx[tr][1]))
    return out


def symmetry_check(name: str, spec, aim_m: float = 0.0, start: str = "x") -> dict:
    """Policy `name` mirrored on `spec` beside the policy as it is on mirror_spec(spec), simulated here: their
    steps, and the largest differences of the centre of mass's x and of its y negated (m) over the shorter."""
    from . import rl_analysis
    act = exp_rl_aim.policy(name)
    a = rl_analysis.rollout(exp_rl_aim.aimed(mirrored(act), aim_m), spec, start=start)
    b = rl_analysis.rollout(exp_rl_aim.aimed(act, aim_m), mirror_spec(spec), start=start)
    k = min(len(a), len(b))
    return {"steps": len(a) - 1, "mirror_steps": len(b) - 1,
            "max_dx_m": float(np.abs(a["x_m"].to_numpy()[:k] - b["x_m"].to_numpy()[:k]).max()),
            "max_dy_m": float(np.abs(a["y_m"].to_numpy()[:k] + b["y_m"].to_numpy()[:k]).max()),
            "max_err": rl_analysis.max_errors(a), "mirror_max_err": rl_analysis.max_errors(b)}
