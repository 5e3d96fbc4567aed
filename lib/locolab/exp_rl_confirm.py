"""Plugin: beyond the RL tracking paper -> experiment "rl-confirm", table "rl-confirm". Notebook 05.

rl-unseen's rule, choosing the (policy, aim) pair on 30 validation paths at angles the training never saw, took
ppow2trail30e6p-s0 at 1 cm facing +x, and that pair is under both of the paper's maxima on all four test
trajectories. But that pass is qualified: the procedure was the third one tried, designed after seeing where
the test misses fall, and the pair's 4 of 4 was already in rl-aim's committed test rollouts. This experiment
asks the same question of policies nobody has seen: fresh seeds of the same training, judged by the same rule.

Fixed and committed before any of its runs was trained:
- the policies: FRESH_SEEDS of ppow2trail30e6p (exp_rl_lag.VARIANTS: 10^6 steps, paths that turn, eq. 6's pass
  rule, a wave twice as fast, aiming 3 cm behind, the wave's phase in the state; the numpy update), seeds that
  no run of that training has used; trained as rl-lag trains it (exp_rl_lag.train_hp), into models/rl-confirm;
- the procedure: rl-unseen's whole, unchanged: each policy at every aim of exp_rl_aim.AIMS_M on
  exp_rl_unseen.unseen_paths(), facing +x and along the first piece (exp_rl_aim.STARTS); the test trajectories
  at every aim, as rl-aim runs them (exp_rl_friction.first_and_whole, eq. 6's rule ends a rollout);
- the question (primary: facing +x, where rl-unseen's pass was): is the pair that the rule
  (exp_rl_aim.choose_policy_of) takes over the fresh seeds under both maxima on all four test trajectories?
  Beside it, per start: the same pair along the path; how many fresh seeds are under all four at their own
  unseen-chosen aim, and the sum of their counts; and the same over the 8 committed seeds of that training
  (rl-unseen's rollouts, for comparison: not blind).
Whatever the answer, it is reported; no seed is added or dropped after the first result is seen.
[Written after it ran, the rule unchanged: no. Facing +x the rule takes ppow2trail30e6p-s11 at 3 cm, under both
maxima on 1 of 4; no fresh seed is under all four at its own aim (per_seed, plot_seeds: added afterwards, to
describe). Of the 14 seeds of the training only -s0 is, so rl-unseen's pass rests on that one seed.]
Tasks: one per fresh seed (training), then one per seed and start (evaluation: it reads the committed model,
models/rl-confirm/<seed id>.zip, and is refused until that exists); data/rl-confirm/<id>-curve, -episodes, -run
(training, as rl-lag's) and <id>-<start>-validation and -test (rl-aim's columns).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from . import exp_rl_aim, exp_rl_lag, exp_rl_unseen, paths, registry
from .registry import Experiment

NAME = "rl-confirm"
DATA = paths.DATA / NAME
MODELS = paths.MODELS / NAME
PREFIX = "ppow2trail30e6p"                    # the training rl-unseen's rule chose facing +x
FRESH_SEEDS = (8, 9, 10, 11, 12, 13)          # rl-lag trained this prefix with seeds 0-7
POLICIES = tuple(f"{PREFIX}-s{s}" for s in FRESH_SEEDS)
COMMITTED = tuple(c for c in exp_rl_aim.TURN_POLICIES if c.split("-")[0] == PREFIX)   # rl-lag's seeds 0-7
STARTS = exp_rl_aim.STARTS
CONFIG = {"prefix": PREFIX, "seeds": list(FRESH_SEEDS), "aims_m": list(exp_rl_aim.AIMS_M),
          "unseen_seed": exp_rl_unseen.UNSEEN_SEED, "starts": list(STARTS), "steps": exp_rl_lag.steps_of(PREFIX)}


def _train_task(seed: int, steps: int) -> dict:
    return {"id": f"{PREFIX}-s{seed}", "algo": "ppo", "seed": seed, "hp": exp_rl_lag.train_hp(PREFIX),
            "steps": steps}


def eval_tasks() -> list[dict]:
    """One evaluation task per fresh seed and start, id <policy>-<start>."""
    return [{"id": f"{c}-{s}", "controller": c, "start": s} for c in POLICIES for s in STARTS]


def tasks(quick: bool) -> list[dict]:
    """The trainings, then the evaluations; quick: the first evaluation (on the committed model)."""
    if quick:
        return eval_tasks()[:1]
    return [_train_task(s, exp_rl_lag.steps_of(PREFIX)) for s in FRESH_SEEDS] + eval_tasks()


def policy(name: str, models_dir: Path | None = None):
    """act(obs) of fresh seed `name` (models/rl-confirm) as trained, without the aim it trained with."""
    from .errors import DataMissing
    d = MODELS if models_dir is None else Path(models_dir)
    if not (d / f"{name}.zip").exists():
        raise DataMissing(f"{d / (name + '.zip')}: missing; train it first: "
                          f"`python -m locolab regenerate {NAME} --only {name}`")
    c = exp_rl_lag.controller(name, d)
    return c.act if isinstance(c, exp_rl_lag.trailing) else c


def run(task: dict, out) -> dict:
    """A training (rl-lag's), or one fresh seed and start: every unseen path and test trajectory at every aim;
    out.quick: the first two aims, two paths and one test trajectory."""
    if "algo" in task:
        from . import rl_training
        return rl_training.train_ppo_task(task, out)
    specs = exp_rl_unseen.unseen_paths()
    return exp_rl_aim.run_policy(task["controller"], out, task["start"], act=policy(task["controller"]),
                                 stem=task["id"], specs=specs[:2] if out.quick else specs,
                                 validation_seed=exp_rl_unseen.UNSEEN_SEED)


registry.experiment(Experiment(
    NAME, "beyond the RL paper: fresh seeds of the training rl-unseen chose, trained and judged by rl-unseen's "
    "rule fixed in advance (validation paths at unseen angles; the test after the choice)",
    tasks, run, None, config=CONFIG, notebook="05-rl-tracking"))


def _rollouts(start: str, root: Path | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The fresh seeds' (validation, test) rollouts from one start."""
    tl = [t for t in eval_tasks() if t["start"] == start]
    return exp_rl_aim.load_runs(NAME, tl, "validation", root), exp_rl_aim.load_runs(NAME, tl, "test", root)


def pairs(start: str, root: Path | None = None, rollouts: tuple | None = None) -> pd.DataFrame:
    """Per fresh seed and aim, one start: its unseen-path rollouts under both bars (under_bars), their mean
    worst_over_bar, and its test trajectories under both of the paper's maxima (test_below_paper). rollouts:
    _rollouts(start, root), if already read."""
    v, t = _rollouts(start, root) if rollouts is None else rollouts
    return exp_rl_aim.pair_counts(v).merge(exp_rl_aim.test_counts(t).reset_index(), on=["controller", "aim_m"],
                                           validate="one_to_one")


def committed_pairs(start: str, root: Path | None = None, rollouts: pd.DataFrame | None = None) -> pd.DataFrame:
    """rl-unseen's pairs of the committed seeds of the same training (COMMITTED), one start. rollouts:
    exp_rl_unseen.load(root), if already read."""
    p = exp_rl_unseen.pairs(start, root, rollouts)
    return p[p["controller"].isin(COMMITTED)].drop(columns=["old_under_bars", "old_worst_over_bar"]).reset_index(drop=True)


def _summary(p: pd.DataFrame) -> dict:
    ch, each = exp_rl_aim.choose_policy_of(p), exp_rl_unseen.best_of_each(p)
    return {"chosen": ch["controller"], "chosen_aim_m": float(ch["aim_m"]), "unseen_under_bars": int(ch["under_bars"]),
            "test_below_paper": int(ch["test_below_paper"]), "seeds": int(p["controller"].nunique()),
            "seeds_all_four": int((each["test_below_paper"] == 4).sum()),
            "seeds_sum": int(each["test_below_paper"].sum())}


@registry.table(NAME, "Beyond the RL paper: fresh seeds of ppow2trail30e6p judged by rl-unseen's rule fixed in "
                "advance, beside its committed seeds", experiment=NAME)
def confirm_table(root: Path | None = None) -> pd.DataFrame:
    """One row per start and set of seeds (fresh: this experiment's; committed: rl-lag's 8, from rl-unseen): the
    pair the rule takes over them, its unseen paths under both bars (of 30) and test trajectories under both
    maxima (of 4); the seeds under all four at their own unseen-chosen aim, and the sum of their counts."""
    rows, unseen = [], exp_rl_unseen.load(root)
    for s in STARTS:
        for seeds, p in (("fresh", pairs(s, root)), ("committed", committed_pairs(s, root, unseen))):
            rows.append({"start": s, "seeds_set": seeds, **_summary(p)})
    return pd.DataFrame(rows)


def per_seed(root: Path | None = None) -> pd.DataFrame:
    """Per start and fresh seed: whether it learned (rl-ensemble's rule: mean training reward over its last 10^5
    steps above exp_rl_ensemble.LEARNED_ABOVE), the aim its unseen paths choose, its count there, and its test
    maxima (m) and trajectories under both at that aim."""
    from .exp_rl_ensemble import LEARNED_ABOVE
    d = (paths.REPO if root is None else Path(root)) / "data" / NAME
    reward = exp_rl_lag.reward_at(POLICIES, steps=(1_000_000,), data_dir=d).set_index("controller")["reward_at_1e6"]
    out = []
    for s in STARTS:
        v, t = _rollouts(s, root)
        each = exp_rl_unseen.best_of_each(pairs(s, root, (v, t)))
        for r in each.itertuples():
            x = t[(t["controller"] == r.controller) & (t["aim_m"] == r.aim_m)]
            out.append({"start": s, "controller": r.controller, "reward_at_1e6": float(reward[r.controller]),
                        "learned": bool(reward[r.controller] > LEARNED_ABOVE), "aim_m": r.aim_m,
                        "unseen_under_bars": r.under_bars,
                        "test_below_paper": r.test_below_paper,
                        **{f"max_err_{k}_m_{tr}": float(v) for tr, row in zip(x["trajectory"], x.itertuples())
                           for k, v in (("x", row.max_err_x_m), ("y", row.max_err_y_m))}})
    return pd.DataFrame(out)


def plot_seeds(root: Path | None = None):
    """Per start, each seed of the training at its own unseen-chosen aim: unseen paths under both bars (of 30)
    against test trajectories under both maxima (of 4), the committed seeds beside the fresh ones."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(STARTS), figsize=(8, 3.2), sharey=True)
    unseen = exp_rl_unseen.load(root)
    for ax, s in zip(axes, STARTS):
        for label, p, style in (("committed (seeds 0-7)", committed_pairs(s, root, unseen), dict(marker="o", color="0.5")),
                                ("fresh (seeds 8-13)", pairs(s, root), dict(marker="s", color="tab:red"))):
            b = exp_rl_unseen.best_of_each(p)
            ax.plot(b["under_bars"], b["test_below_paper"], ls="none", mfc="none", ms=8, label=label, **style)
            for r in b.itertuples():
                ax.annotate(r.controller.split("-")[1], (r.under_bars, r.test_below_paper), fontsize=6,
                            xytext=(3, 3), textcoords="offset points")
        ax.set_title(f"start: {'facing +x' if s == 'x' else 'along the path'}", fontsize=9)
        ax.set_xlabel("unseen paths under both bars (of 30)")
        ax.set_yticks(range(5))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("test paths under both maxima")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig
