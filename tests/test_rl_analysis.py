"""Evaluation rollouts, the LOS baseline, Table 2 statistics and the error table, on committed data."""
import numpy as np
import pandas as pd
import pytest

from locolab import exp_rl, logs, los_guidance as los, paper, paths, rl_analysis as ra, snake_tracking as st
from _close import assert_close, need, sha
from locolab.errors import DataMissing, LogError

DATA = paths.DATA / "rl"



def test_body_points_match_the_environment():
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)])
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(17))
    b = ra.body_xy(env.data.qpos.copy())
    assert b[0] == pytest.approx(env.head_xy())
    assert np.linalg.norm(np.diff(b, axis=0), axis=1) == pytest.approx([0.1] * 9)
    # centre of mass: 0.5 kg head, 0.1 kg others, from the segment centres
    centres = (b[:-1] + b[1:]) / 2
    w = np.array([0.5] + [0.1] * 8)
    assert (w @ centres) / w.sum() == pytest.approx(env.com_xy())


@pytest.mark.parametrize("n", [4, 12])
def test_body_points_of_other_snakes_match_the_environment(n):
    env = st.SnakeTrackingEnv(trajectory=[(0.0, 2.0)], n_joints=n)
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(2 * n + 1))
    b = ra.body_xy(env.data.qpos.copy())
    assert len(b) == n + 2 and b[0] == pytest.approx(env.head_xy())
    assert np.linalg.norm(np.diff(b, axis=0), axis=1) == pytest.approx([0.1] * (n + 1))
    w = np.array([0.5] + [0.1] * n)
    assert (w @ ((b[:-1] + b[1:]) / 2)) / w.sum() == pytest.approx(env.com_xy())


def test_los_controller_follows_the_straight_trajectory():
    df = ra.rollout(los.action, st.TEST_TRAJECTORIES["0"])
    assert df["terminated"].iloc[-1] == 0                  # reached the end, no failure
    ex, ey = ra.max_errors(df)
    assert ey < 0.1 and ex < 0.2
    # the reference really moved 0.1 m/s along +x
    assert df["ref_x_m"].iloc[-1] - df["ref_x_m"].iloc[0] == pytest.approx(2.0 - st.LEAD_M, abs=0.01)


def test_los_steers_toward_the_path():
    # heading error positive (path to the left) -> negative gamma target (gamma > 0 turns clockwise)
    obs = np.zeros(23, dtype=np.float32)
    obs[:17] = st.sp.PARAMS0
    obs[20] = 0.5
    assert los.action(obs)[16] < 0


@pytest.mark.parametrize("controller", ["los", "ppo-s0", "ppo4-s0", "ppo4n-s0", "ppon-s0"])
def test_evaluation_rollout_regenerates_committed_file(tmp_path, controller):
    committed = need(DATA / f"eval-{controller}-0.parquet")
    if controller == "los":
        act = los.action
    else:
        from locolab import rl_training
        act = ra.policy_controller(rl_training.load_model(need(paths.MODELS / "rl" / f"{controller}.zip")))
    df = ra.rollout(act, st.TEST_TRAJECTORIES["0"])
    p = logs.write_table(df, tmp_path / committed.name, logs.read_metadata(committed))
    if sha(p) != sha(committed):          # another CPU's float kernels: the same rollout to ~1e-6
        assert_close(logs.read_table(p, finite=False), logs.read_table(committed, finite=False))


def test_rewards_table_is_the_statistics_of_the_logged_values():
    need(DATA / "ppo-s0-curve.parquet")
    t = ra.rewards_table()
    assert list(t.columns) == ["algorithm", "n", "mean", "sd", "median", "iqr", "min", "max", "paper_mean", "paper_sd"]
    for _, row in t.iterrows():
        x = ra.load_curve(ra.TABLE2_TASK[row.algorithm])["ep_rew_mean"].to_numpy(np.float64)
        assert row.n == len(x)                              # never padded
        assert row["mean"] == pytest.approx(x.mean()) and row["median"] == pytest.approx(np.median(x))
        assert row["min"] == x.min() and row["max"] == x.max()
        assert row.iqr == pytest.approx(np.subtract(*np.percentile(x, [75, 25])))
        assert row.paper_mean == paper.RL["table2"][row.algorithm]["mean"]


def test_statistical_tests_on_committed_curves():
    need(DATA / "ppo-s0-curve.parquet")
    from scipy import stats
    r = ra.stats_tests()
    groups = [ra.load_curve(ra.TABLE2_TASK[a])["ep_rew_mean"].to_numpy(np.float64) for a in r["ks"]]
    if len(groups) >= 2:
        assert r["kruskal"]["p"] == pytest.approx(stats.kruskal(*groups).pvalue)
        d = r["dunn"]
        assert np.allclose(d.values, d.values.T) and np.allclose(np.diag(d.values), 1.0)
        assert ((d.values >= 0) & (d.values <= 1)).all()


def test_stats_distinguish_different_samples(tmp_path):
    rng = np.random.default_rng(0)
    for task, loc in (("ppo-s0", -10.0), ("sac-s0", -60.0), ("td3-s0", -60.0)):
        n = 489 if task.startswith("ppo") else 1000
        c = pd.DataFrame({"step": np.arange(1, n + 1) * 1000, "ep_rew_mean": rng.normal(loc, 5.0, n),
                          "ep_len_mean": np.full(n, 100.0), "episodes": np.arange(n)})
        logs.write_table(c, tmp_path / f"{task}-curve.parquet")
    r = ra.stats_tests(tmp_path)
    d = r["dunn"]
    assert d.loc["PPO", "SAC"] < 0.001 and d.loc["SAC", "TD3"] > 0.01
    assert r["ks"]["PPO"]["p"] > 0.01                       # normal data: normality not rejected
    t = ra.rewards_table(tmp_path)
    assert list(t.algorithm) == ["PPO", "SAC", "TD3"] and list(t.n) == [489, 1000, 1000]


def test_errors_table_matches_the_rollouts():
    need(DATA / "eval-los-0.parquet")
    t = ra.errors_table()
    assert list(t.columns) == ["trajectory", "controller", "max_err_x_m", "max_err_y_m",
                               "paper_max_err_x_m", "paper_max_err_y_m"]
    assert set(t.trajectory) == set(st.TEST_TRAJECTORIES)
    row = t[(t.trajectory == "+22.5") & (t.controller == "los")].iloc[0]
    df = ra.load_eval("los", "+22.5")
    assert row.max_err_x_m == pytest.approx(df.e_x_m.abs().max())
    assert row.max_err_y_m == pytest.approx(df.e_y_m.abs().max())
    assert np.isnan(row.paper_max_err_x_m)
    ppo = t[(t.trajectory == "0") & (t.controller == "ppo")]
    if len(ppo):
        assert ppo.iloc[0].paper_max_err_x_m == paper.RL["max_errors_m"]["0"][0]


def test_missing_data_is_reported(tmp_path):
    with pytest.raises(DataMissing, match="regenerate rl"):
        ra.rewards_table(tmp_path)
    with pytest.raises(DataMissing, match="regenerate rl"):
        ra.errors_table(tmp_path)
    with pytest.raises(DataMissing, match="regenerate rl-lag`"):       # the experiment whose folder it is
        ra.controller("nothing-s0", tmp_path / "models" / "rl-lag")


def test_variant_comparison_is_the_logged_runs():
    need(DATA / "ppo4-s0-curve.parquet")
    c = ra.variant_comparison().set_index("run")
    # one row per committed PPO run of every layout (the tasks of exp_rl)
    ppo_tasks = [t["id"] for t in exp_rl.tasks(False) if t["algo"] == "ppo"]
    from locolab.rl_training import VARIANTS
    assert set(c["layout"]) == {"ppo", "ppo4", "ppo4n", "ppon", "ppor", "ppovr", "ppov", "ppof", "ppofl", "ppo1",
                                "ppo1u"} == {"ppo", *VARIANTS}
    assert sorted(c.index) == sorted(ppo_tasks)
    done = ra.completion_table()
    for run, r in c.iterrows():
        curve = ra.load_curve(run)["ep_rew_mean"].to_numpy(np.float64)
        assert r["mean_reward"] == pytest.approx(curve.mean()) and r["last_reward"] == pytest.approx(curve[-1])
        assert r["rollouts_completed"] == int((~done[done.controller == run]["failed"]).sum())
        xs = [ra.max_errors(ra.load_eval(run, t))[0] for t in st.TEST_TRAJECTORIES]
        assert r["mean_max_err_x_m"] == pytest.approx(np.mean(xs))
    # the ppo4 runs are four-environment runs: four Monitor streams in their episode logs
    eps = logs.read_table(DATA / "ppo4-s1-episodes.parquet")
    assert sorted(eps["env"].unique()) == [0, 1, 2, 3]
    assert sorted(logs.read_table(DATA / "ppo-s1-episodes.parquet")["env"].unique()) == [0, 1]


def test_layout_summary_aggregates_every_run_of_each_layout():
    need(DATA / "ppo4-s0-curve.parquet")
    from locolab import exp_rl_friction
    from locolab.rl_training import VARIANTS
    assert set(ra.LAYOUTS) == {"ppo", *VARIANTS}          # a new layout must say what it changes
    t = ra.layout_summary().set_index("layout")
    runs = ra.variant_comparison()
    under = ra.under_paper(list(runs["run"]))["of_4"]
    fric = exp_rl_friction.summary().set_index("controller")
    assert list(t.index) == [k for k in ra.LAYOUTS if k in set(runs["layout"])]
    assert t["runs"].sum() == len(runs)
    for layout, r in t.iterrows():
        g = runs[runs["layout"] == layout]
        ids = list(g["run"])
        assert r["runs"] == len(ids) and r["test_rollouts"] == 4 * len(ids)
        assert r["mean_reward"] == pytest.approx(g["mean_reward"].mean())
        assert r["sd_reward"] == pytest.approx(g["mean_reward"].std(ddof=1), nan_ok=True)
        assert r["mean_max_err_x_m"] == pytest.approx(g["mean_max_err_x_m"].mean())
        assert r["test_completed"] == g["rollouts_completed"].sum()
        assert r["paths_under_paper"] == under.loc[ids].sum() and r["best_run_paths_under"] == under.loc[ids].max()
        assert r["min_per_1e6_lo"] <= r["min_per_1e6_hi"]
        assert r["grounds_reached_end"] == fric.loc[ids, "reached_end"].sum()
        assert r["grounds_rollouts"] == 36 * len(ids) == fric.loc[ids, "rollouts"].sum()
    assert t.loc["ppo1u", "paths_under_paper"] >= 1 and t.loc["ppo", "paths_under_paper"] == 0


def test_physics_floor_threads_each_replay_the_whole_control_sequence():
    """Every thread of the physics-floor bench steps its own data through all the controls and resets:
    its final state is that of a plain serial replay."""
    import mujoco
    rng = np.random.default_rng(3)
    ctrls = rng.uniform(-0.5, 0.5, (40, 8))
    resets = {25}
    per_step, finals = ra._physics_floor(ctrls, resets, 2)
    env = st.SnakeTrackingEnv()
    m, d = env.model, mujoco.MjData(env.model)
    for i in range(len(ctrls)):
        d.ctrl[:] = ctrls[i]
        mujoco.mj_step(m, d, env.frame_skip)
        if i in resets:
            mujoco.mj_resetData(m, d)
    assert per_step > 0
    assert len(finals) == 2
    for q in finals:
        np.testing.assert_array_equal(q, d.qpos)
    assert not np.allclose(finals[0], m.qpos0)      # the last 14 steps after the reset moved it


def test_obs_norm_stats_are_the_models_filter():
    from locolab import rl_training
    z = need(paths.MODELS / "rl" / "ppo4n-s0.zip")
    t = ra.obs_norm_stats("ppo4n-s0")
    fe = rl_training.load_model(z).policy.features_extractor
    assert list(t["state"]) == ra.STATE_NAMES and len(t) == st.OBS_DIM
    assert np.allclose(t["sd"] ** 2, fe.var.numpy()) and np.allclose(t["mean"], fe.mean.numpy())
    # every rollout but the last is in the statistics (the last one is trained on with the filter before it)
    assert t["observations"].iloc[0] == ra.load_run("ppo4n-s0")["steps"] - 2048
    with pytest.raises(DataMissing, match="no observation filter"):
        ra.obs_norm_stats("ppo4-s0")


def test_completion_cause_is_eq6_on_the_last_row(tmp_path):
    need(DATA / "eval-ppon-s0-0.parquet")
    done = ra.completion_table().set_index(["controller", "trajectory"])
    for (run, traj), r in done.iterrows():
        last = ra.load_eval(run, traj).iloc[-1]
        if r["failed"]:
            assert r["cause"] == st.failure_kind(last["e_d_m"], last["e_x_m"], last["e_y_m"]) != "end"
        else:
            assert r["cause"] == "end" and st.failure_kind(last["e_d_m"], last["e_x_m"], last["e_y_m"]) is None
    # ppon-s0 passes the reference point on 0 deg at step 114 (e_x -0.020 m, e_y -0.001 m)
    assert tuple(done.loc[("ppon-s0", "0"), ["steps", "cause"]]) == (114, "passed")
    assert done.loc[("ppon-s0", "0"), "end_e_d_m"] == pytest.approx(0.020, abs=5e-4)
    # a row marked terminated whose errors meet neither rule is refused, naming the file and the field
    src = DATA / "eval-los-0.parquet"
    df = ra.load_eval("los", "0")
    df.loc[df.index[-1], "terminated"] = 1.0
    logs.write_table(df, tmp_path / src.name, logs.read_metadata(src))
    with pytest.raises(LogError, match=r"eval-los-0.parquet: field 'terminated': the last row is marked terminated"):
        ra.completion_table(tmp_path)


def test_whole_path_errors_continue_the_committed_rollout():
    need(DATA / "eval-ppon-s0-0.parquet")
    from locolab import rl_training
    t = ra.whole_path_errors(["ppon-s0"]).set_index("trajectory")
    assert list(t["cause"]) == ["passed", "passed", "end", "passed"]
    # -22.5 deg reached the end: the committed maxima
    assert tuple(t.loc["-22.5", ["max_err_x_m", "max_err_y_m"]]) == pytest.approx(
        ra.max_errors(ra.load_eval("ppon-s0", "-22.5")), abs=1e-4)
    # 0 deg passed at step 114: the same rollout up to there, then on to the end of the path
    committed = ra.load_eval("ppon-s0", "0")
    act = ra.policy_controller(rl_training.load_model(paths.MODELS / "rl" / "ppon-s0.zip"))
    whole = ra.rollout(act, st.TEST_TRAJECTORIES["0"], end_on_pass=False)
    same = [c for c in ra.EVAL_COLUMNS if c not in ("reward", "terminated")]
    assert_close(whole[same].iloc[:len(committed)].astype(np.float32), committed[same].astype(np.float32))
    assert len(whole) > len(committed) and not whole["terminated"].any()
    assert tuple(t.loc["0", ["max_err_x_m", "max_err_y_m"]]) == ra.max_errors(whole)
    assert t.loc["0", "steps_past"] == int(((whole.e_x_m < 0) & (whole.e_y_m < 0)).sum()) > 0
    u = ra.under_paper(["ppon-s0"], whole_path=t.reset_index())
    for traj, r in t.iterrows():
        px, py = paper.RL["max_errors_m"][traj]
        assert bool(u.loc["ppon-s0", traj]) == (r.max_err_x_m < px and r.max_err_y_m < py and r.whole_path_end == "end")


def test_under_paper_is_the_error_table_against_the_paper():
    need(DATA / "eval-ppo4n-s1-0.parquet")
    runs = ["ppo-s0", "ppo4n-s1"]
    t = ra.under_paper(runs)
    assert t.index.tolist() == runs and list(t.columns) == list(ra.TEST_TRAJECTORIES) + ["of_4"]
    done = ra.completion_table().set_index(["controller", "trajectory"])
    for run in runs:
        for traj in ra.TEST_TRAJECTORIES:
            ex, ey = ra.max_errors(ra.load_eval(run, traj))
            px, py = paper.RL["max_errors_m"][traj]
            want = ex < px and ey < py and not done.loc[(run, traj), "failed"]
            assert bool(t.loc[run, traj]) == want
        assert t.loc[run, "of_4"] == int(t.loc[run, list(ra.TEST_TRAJECTORIES)].sum())
    # ppo4n-s1 is under the paper's maximum errors on 0 deg (0.076 / 0.033 against 0.093 / 0.040)
    assert bool(t.loc["ppo4n-s1", "0"])


def test_run_curves_draw_each_run_as_logged():
    need(DATA / "ppof-s0-curve.parquet")
    fig = ra.plot_run_curves(("ppo-s0", "ppof-s0"))
    lines = fig.axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == ["ppo-s0", "ppof-s0", "paper: PPO median"]
    c = ra.load_curve("ppof-s0")
    np.testing.assert_array_equal(lines[1].get_ydata(), c["ep_rew_mean"].to_numpy())
    assert lines[2].get_ydata()[0] == paper.RL["table2"]["PPO"]["median"]


def test_reward_margin_sets_the_policy_beside_the_zero_action():
    need(DATA / "eval-ppo-s0-0.parquet")
    m = ra.reward_margin("ppo-s0")
    assert sorted(set(m["trajectory"])) == sorted(st.TEST_TRAJECTORIES)
    for traj, g in m.groupby("trajectory"):
        pol = g[g["controller"] == "ppo-s0"].iloc[0]
        zero = g[g["controller"] == "zero action"].iloc[0]
        committed = ra.load_eval("ppo-s0", traj)
        assert pol["return"] == pytest.approx(float(committed["reward"].sum()))
        assert pol["gain_over_zero"] == pytest.approx(pol["return"] - zero["return"]) and zero["gain_over_zero"] == 0
    # the zero action leaves the serpenoid parameters at their reset values for the whole rollout
    z = ra.rollout(ra.zero_controller(), st.TEST_TRAJECTORIES["0"], max_steps=40)
    params = z[[f"p{i}" for i in range(17)]].to_numpy()
    assert len(z) == 41 and np.all(params == params[0])
    assert np.all(z[[f"a{i}" for i in range(17)]].to_numpy() == 0)


def test_run_curves_by_family_share_a_colour_and_a_legend_entry_per_prefix():
    need(DATA / "ppo-s2-curve.parquet")
    fig = ra.plot_run_curves(("ppo-s0", "ppo-s1", "ppof-s0", "ppo-s2"), paper_median=False, by_family=True)
    lines = fig.axes[0].get_lines()
    assert [ln.get_color() for ln in lines] == ["C0", "C0", "C1", "C0"]
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["ppo (3 seeds)", "ppof (1 seed)"]
    np.testing.assert_array_equal(lines[3].get_ydata(), ra.load_curve("ppo-s2")["ep_rew_mean"].to_numpy())
