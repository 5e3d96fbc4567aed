"""RL on other grounds: friction scaling, a regenerated slice, and the committed nominal ground matching
the committed evaluation rollouts."""
import numpy as np
import pandas as pd
import pytest

from locolab import exp_rl_friction as fr, logs, paths, rl_analysis as ra
from locolab.errors import DataMissing, UsageError
from locolab.runner import outputs_for
from locolab.snake_tracking import TEST_TRAJECTORIES, SnakeTrackingEnv


def test_set_friction_scales_the_two_sliding_coefficients_only():
    env = SnakeTrackingEnv()
    m = env.model
    before = m.pair_friction.copy()
    env.set_friction(0.5, 2.0)
    np.testing.assert_allclose(m.pair_friction[:, 0], 0.5 * before[:, 0])
    np.testing.assert_allclose(m.pair_friction[:, 1], 2.0 * before[:, 1])
    np.testing.assert_array_equal(m.pair_friction[:, 2:], before[:, 2:])
    env.set_friction(1.0, 1.0)                  # factors act on the MJCF's values, not on the last ones
    np.testing.assert_array_equal(m.pair_friction, before)
    assert before[0, 0] < before[0, 1]          # lower along the segment than across it


@pytest.mark.parametrize("along,across,field", [(0.0, 1.0, "along"), (1.0, float("nan"), "across"),
                                                (1.0, 50.0, "across"), ("x", 1.0, "along")])
def test_bad_friction_factor_is_refused_by_name(along, across, field):
    with pytest.raises(UsageError, match=f"friction scale {field}="):
        SnakeTrackingEnv().set_friction(along, across)


def test_friction_changes_the_rollout():
    """The same LOS controller on the same path: less friction along the body, a faster robot."""
    spec = TEST_TRAJECTORIES["0"]
    slow = fr.summarize(ra.rollout(ra.controller("los"), spec, max_steps=60, friction=(2.0, 1.0)), "0")
    fast = fr.summarize(ra.rollout(ra.controller("los"), spec, max_steps=60, friction=(0.5, 1.0)), "0")
    assert fast["speed_m_s"] > slow["speed_m_s"] + 0.01


def test_slice_regenerates_the_committed_rows(tmp_path):
    out = outputs_for(fr.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    task = {"id": "ppo-s1", "controller": "ppo-s1", "grounds": [[0.5, 2.0], [1.0, 0.5]], "trajectories": ["+22.5"]}
    fr.run(task, out)
    fresh = logs.read_table(out.data / "ppo-s1.parquet")
    committed = logs.read_table(paths.DATA / fr.NAME / "ppo-s1.parquet")
    sel = committed[(committed.trajectory == "+22.5")
                    & committed.set_index(["scale_along", "scale_across"]).index.isin([(0.5, 2.0), (1.0, 0.5)])]
    pd.testing.assert_frame_equal(fresh, sel.reset_index(drop=True))


def test_nominal_ground_is_the_committed_evaluation():
    """At factors (1, 1) every controller's rollouts are the error table's: same maxima, same ending."""
    df = fr.load()
    nominal = df[(df.scale_along == 1.0) & (df.scale_across == 1.0)]
    done = ra.completion_table().set_index(["controller", "trajectory"])
    assert len(nominal) == len(fr.CONTROLLERS) * len(TEST_TRAJECTORIES)
    for r in nominal.itertuples():
        ex, ey = ra.max_errors(ra.load_eval(r.controller, r.trajectory))
        assert (np.float32(r.max_err_x_m), np.float32(r.max_err_y_m)) == (np.float32(ex), np.float32(ey))
        assert r.cause == done.loc[(r.controller, r.trajectory), "cause"]
        assert r.steps == done.loc[(r.controller, r.trajectory), "steps"]


def test_table_counts_every_committed_rollout():
    df, t = fr.load(), fr.friction_table()
    assert len(t) == len(fr.CONTROLLERS) * len(fr.GROUNDS)
    assert (t.trajectories == len(TEST_TRAJECTORIES)).all()
    assert (t.reached_end + t.passed + t.lost == t.trajectories).all()
    assert t.passed.sum() == (df.cause == "passed").sum()
    # a rollout that did not pass is its own whole-path rollout; one that passed is run on past the point
    kept = df[df.cause != "passed"]
    assert (kept.whole_cause == kept.cause).all() and (kept.whole_steps == kept.steps).all()
    assert (df.whole_steps >= df.steps).all()
    assert (t.whole_reached_end >= t.reached_end).all()
    assert (t.below_paper <= t.reached_end).all()
    s = fr.summary().set_index("controller")
    for c, g in t.groupby("controller"):
        assert s.loc[c, "rollouts"] == 36 and s.loc[c, "reached_end"] == g.reached_end.sum()
        assert s.loc[c, "grounds_all_four"] == (g.reached_end == 4).sum()
        own = df[(df.controller == c) & (df.scale_along == 1.0) & (df.scale_across == 1.0)]
        assert s.loc[c, "own_ground_worst_err_x_m"] == pytest.approx(own.max_err_x_m.max())


def test_missing_data_names_the_command(tmp_path):
    with pytest.raises(DataMissing, match="regenerate rl-friction"):
        fr.load(tmp_path)


def test_quick_task_is_a_slice_of_the_full_experiment():
    (q,) = fr.tasks(True)
    full = {t["id"]: t for t in fr.tasks(False)}
    assert q["id"] in full
    assert set(map(tuple, q["grounds"])) <= set(map(tuple, full[q["id"]]["grounds"]))
    assert set(q["trajectories"]) <= set(full[q["id"]]["trajectories"])


def test_joint_swing_compares_measured_with_eq5():
    """LOS keeps alpha at its reset value 0.4 rad on 0°: the commanded SD is that of a sine of amplitude
    0.4 (0.4 / sqrt 2 over whole periods); the measured swing is close below it."""
    sw = fr.joint_swing(grounds=((1.0, 1.0),))
    (r,) = sw.itertuples()
    assert abs(r.commanded_sd_rad - 0.4 / np.sqrt(2)) < 0.01
    assert 0.8 < r.ratio < 1.0
    assert r.ratio == pytest.approx(r.measured_sd_rad / r.commanded_sd_rad)


def test_every_committed_ppo_run_is_a_controller_once():
    """CONTROLLERS comes from experiment rl's task list: a new PPO variant cannot be left out."""
    from locolab import exp_rl
    ppo = {t["id"] for t in exp_rl.tasks(False) if t["algo"] == "ppo"}
    assert set(fr.CONTROLLERS) == ppo | {"los"} and len(fr.CONTROLLERS) == len(ppo) + 1
    assert fr.CONTROLLERS[:4] == ("ppo-s0", "ppo-s1", "ppo-s2", "los")      # grouped by fr.ORDER
