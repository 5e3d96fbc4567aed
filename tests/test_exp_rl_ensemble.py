"""Experiment rl-ensemble: the mean action of one training's seeds that learned, aimed and judged as rl-aim's."""
import numpy as np
import pytest

from locolab import exp_rl_aim as ra, exp_rl_ensemble as re_, exp_rl_lag, snake_tracking as st
from _close import assert_close, check_regenerated_rollouts, need, quick_validation


def test_members_are_the_seeds_whose_training_reward_says_they_learned():
    need(exp_rl_lag.DATA / "ppow2trail30e6p-s7-curve.parquet")
    assert re_.candidates("ensp") == [f"ppow2trail30e6p-s{s}" for s in range(8)]
    r = exp_rl_lag.reward_at(re_.candidates("ensp"), steps=(1_000_000,)).set_index("controller")["reward_at_1e6"]
    assert re_.members("ensp") == [c for c in r.index if r[c] > re_.LEARNED_ABOVE]
    assert [m.split("-")[1] for m in re_.members("ensp")] == ["s0", "s3", "s4", "s5", "s6", "s7"]
    assert r["ppow2trail30e6p-s1"] < re_.LEARNED_ABOVE and r["ppow2trail30e6p-s2"] < re_.LEARNED_ABOVE
    assert re_.members("ensw") == re_.candidates("ensw") and len(re_.members("ensw")) == 8
    with pytest.raises(KeyError, match="no ensemble 'ens'"):
        re_.candidates("ens")


class _const:
    def __init__(self, value, **flags):
        self.value = np.asarray(value, dtype=np.float32)
        for k, v in flags.items():
            setattr(self, k, v)

    def __call__(self, obs):
        return self.value


def test_mean_policy_averages_its_members_and_reads_their_state():
    m = re_.mean_policy([_const([1.0, -1.0], phase_obs=True, omega=0.2), _const([0.0, 0.5], phase_obs=True, omega=0.2)])
    assert m(None) == pytest.approx([0.5, -0.25]) and m.phase_obs and m.omega == 0.2
    assert not hasattr(m, "speed_obs")
    with pytest.raises(ValueError, match="different states"):
        re_.mean_policy([_const([0.0], phase_obs=True), _const([0.0], phase_obs=False)])
    with pytest.raises(ValueError, match="no members"):
        re_.mean_policy([])


def test_ensemble_policy_is_the_mean_of_its_members_on_a_real_state():
    need(exp_rl_lag.paths.MODELS / exp_rl_lag.NAME / "ppow2trail30e6p-s7.zip")
    e = re_.ensemble_policy("ensp")
    assert len(e.acts) == 6 and e.phase_obs and not e.corner_obs and e.omega == 0.2
    env = st.SnakeTrackingEnv(trajectory=st.TEST_TRAJECTORIES["0"], phase_obs=True, omega=0.2)
    obs, _ = env.reset(seed=0)
    each = np.array([a(obs) for a in e.acts])
    assert e(obs) == pytest.approx(each.mean(axis=0)) and np.ptp(each, axis=0).max() > 0.01   # they differ


def test_regenerated_ensemble_matches_committed(tmp_path):
    """The six-member ensemble's task facing +x (60 validation rollouts, the choice, 24 test rollouts)."""
    check_regenerated_rollouts(tmp_path, re_.NAME, "ensp-x", re_.DATA, (ra.VALIDATION_COLUMNS, ra.TEST_COLUMNS),
                               kinds=("-validation", "-test"))


def test_table_is_the_committed_choices_beside_the_members():
    need(re_.DATA / "ensp-path-test.parquet")
    t, val, test = re_.ensemble_table(), re_.load("validation"), re_.load("test")
    assert [(r.ensemble, r.start) for r in t.itertuples()] == [(e, s) for e in re_.ENSEMBLES for s in re_.STARTS]
    assert len(val) == len(t) * len(ra.AIMS_M) * (ra.N_STRAIGHT + ra.N_TURNS)
    assert len(test) == len(t) * 4 * len(ra.AIMS_M)
    for r in t.itertuples():
        v = val[(val.controller == r.ensemble) & (val.start == r.start)]
        e = test[(test.controller == r.ensemble) & (test.start == r.start)]
        assert r.chosen_aim_m == ra.choose_aim(v) and (e[e.chosen].aim_m == r.chosen_aim_m).all()
        assert r.test_below_paper == int(e[e.chosen].below_paper.sum())
        assert r.best_aim_below_paper == e.groupby("aim_m").below_paper.sum().max() >= r.test_below_paper
        assert r.n_members == len(re_.members(r.ensemble)) == len(r.members.split())
        mine = ra.aim_table(experiment=re_.STARTS[r.start]).set_index("controller").loc[re_.members(r.ensemble)]
        assert r.members_sum == mine.test_below_paper.sum() and r.members_best == mine.test_below_paper.max()
    err = re_.errors()
    under = (err.cause == "end") & (err.max_err_x_m < err.paper_max_err_x_m) & (err.max_err_y_m < err.paper_max_err_y_m)
    assert len(err) == 4 * len(t) and (err.below_paper == under).all()


def test_quick_run_is_a_slice_of_the_committed_one(tmp_path):
    """--quick: the first ensemble facing +x at the first two aims, one test trajectory, into the scratch folder."""
    task = re_.tasks(True)[0]["id"]
    new, old, out = quick_validation(tmp_path, re_.NAME, re_.DATA, task)
    assert_close(new, old)
    quick = ra.read(out.data / f"{task}-test.parquet", ra.TEST_COLUMNS)
    assert list(quick.trajectory) == ["0", "0"] and quick.chosen.sum() == 1


def test_speed_table_rolls_out_the_committed_test_rollouts():
    """speed_table's rollouts (0 deg, the trained 3 cm) are the committed ones: the ensemble's of rl-ensemble, each
    member's of rl-aim, both facing +x; its speed is the distance covered over the time."""
    need(re_.DATA / "ensp-x-test.parquet")
    s = re_.speed_table("ensp").set_index("controller")
    assert list(s.index) == ["ensp", *re_.members("ensp")] and (s.aim_m == 0.03).all()
    ens = re_.load("test").query("controller == 'ensp' and start == 'x' and aim_m == 0.03 and trajectory == '0'")
    mine = ra.load_test(chosen_only=False).query("aim_m == 0.03 and trajectory == '0'").set_index("controller")
    assert (s.loc["ensp", "steps"], s.loc["ensp", "cause"]) == (ens.steps.item(), ens.cause.item())
    for m in re_.members("ensp"):
        assert (s.loc[m, "steps"], s.loc[m, "cause"]) == (mine.loc[m, "steps"], mine.loc[m, "cause"])
    assert s.loc["ensp", "max_e_x_m"] <= ens.max_err_x_m.item() + 1e-6
    full = s[s.steps == s.steps.max()]
    assert (full.speed_m_s * full.steps * st.SnakeTrackingEnv().dt > 1.5).all()   # ~2 m covered on the 2 m path
