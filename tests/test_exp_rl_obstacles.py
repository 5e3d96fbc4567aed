"""RL among posts: the posts in the model, the seeded fields, touch detection, a regenerated slice and the table."""
import numpy as np
import pandas as pd
import pytest

import locolab  # noqa: F401
import mujoco

from locolab import exp_rl_obstacles as eo, logs, planar_snake as ps, rl_analysis as ra, snake_tracking as st
from locolab.errors import DataMissing, UsageError
from locolab.runner import outputs_for
from locolab.snake_tracking import TEST_TRAJECTORIES, SnakeTrackingEnv
from _close import need, quick_regenerate


def _run(model, steps=150):
    d = mujoco.MjData(model)
    d.ctrl[:] = 0.4 * np.sin(np.arange(model.nu))
    mujoco.mj_step(model, d, steps)
    return d


def test_no_posts_is_the_committed_model_and_a_post_pushes_the_body():
    assert np.array_equal(_run(ps.model(8)).qpos, _run(ps.with_posts([], 8)).qpos)
    m = ps.with_posts([(-0.3, 0.045)], 8)             # overlapping the straight body's side by 5 mm
    assert m.npair == 9 + 9 and m.ngeom == ps.model(8).ngeom + 1
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    post = m.geom("post0").id
    assert any(post in (c.geom1, c.geom2) for c in d.contact[:d.ncon])
    mujoco.mj_step(m, d, 50)
    assert d.qpos[1] < -0.002                           # pushed away from the post (-y)
    free = mujoco.MjData(ps.model(8))
    mujoco.mj_step(ps.model(8), free, 50)
    assert abs(free.qpos[1]) < 1e-6                     # without it the body stays on its line


@pytest.mark.parametrize("bad, match", [([(0.0, float("nan"))], "finite"), ([(1.0, 2.0, 3.0)], "pairs"),
                                        ([(0.0, 0.0)] * (ps.MAX_POSTS + 1), "at most"), ("posts", "sequence")])
def test_bad_posts_are_refused_by_name(bad, match):
    with pytest.raises(UsageError, match=match):
        SnakeTrackingEnv(obstacles=bad)


def test_friction_scaling_leaves_the_post_pairs_alone():
    env = SnakeTrackingEnv(obstacles=[(1.0, 0.3)])
    before = env.model.pair_friction.copy()
    env.set_friction(0.5, 2.0)
    np.testing.assert_allclose(env.model.pair_friction[:9, :2], before[:9, :2] * [0.5, 2.0])
    np.testing.assert_array_equal(env.model.pair_friction[9:], before[9:])


def test_fields_are_seeded_and_keep_their_rules():
    for traj in TEST_TRAJECTORIES:
        posts = eo.field(traj, 8.0, 3)
        assert posts == eo.field(traj, 8.0, 3) and posts != eo.field(traj, 8.0, 4)
        path, body = eo._start(traj)
        p = np.array(posts)
        area = (path.total + ps.END_M - ps.START_CLEAR_M) * 2 * ps.CORRIDOR_M
        assert len(p) == round(8.0 * area)
        gaps = np.linalg.norm(p[:, None] - p[None], axis=-1) + np.eye(len(p)) * 9
        assert gaps.min() >= ps.SPACING_M
        near = ps.segment_distance(p, body[:-1], body[1:]).min()
        assert near >= ps.POST_RADIUS_M + ps.BODY_RADIUS_M + ps.BODY_CLEAR_M
        ref = np.array([path.point(s) for s in np.linspace(0, path.total, 400)])
        lateral = np.min(np.linalg.norm(p[:, None] - ref[None], axis=-1), axis=1)
        assert lateral.max() <= ps.CORRIDOR_M + ps.END_M + 1e-9
    assert eo.field("0", 0.0, 0) == ()
    with pytest.raises(UsageError, match="trajectory"):
        eo.field("+10", 8.0, 0)


def test_touch_is_the_body_within_the_two_radii_of_a_post():
    env = SnakeTrackingEnv(trajectory=TEST_TRAJECTORIES["0"])
    env.reset(seed=0)
    q = np.tile(env.data.qpos.copy(), (3, 1))           # the straight body along x at y = 0, three rows
    df = pd.DataFrame(q, columns=[f"qpos{i}" for i in range(15)])
    reach = ps.POST_RADIUS_M + ps.BODY_RADIUS_M
    assert eo.touch_frac(df, [(-0.3, reach + 0.0005)]) == 1.0
    assert eo.touch_frac(df, [(-0.3, reach + 0.002)]) == 0.0
    assert eo.touch_frac(df, []) == 0.0


def test_slice_regenerates_the_committed_rows(tmp_path):
    committed = logs.read_table(need(eo.DATA / "los.parquet"))
    out = outputs_for(eo.NAME, False, tmp_path)
    out.data.mkdir(parents=True)
    cases = [[4.0, 3, "combined"], [16.0, 0, "0"]]            # in the committed order
    eo.run({"id": "los", "controller": "los", "cases": cases}, out)
    fresh = logs.read_table(out.data / "los.parquet")
    key = committed.set_index(["density_per_m2", "field", "trajectory"]).index
    sel = committed[key.isin([tuple(c) for c in cases])]
    pd.testing.assert_frame_equal(fresh, sel.reset_index(drop=True))
    kept = tmp_path / "data" / eo.NAME / "eval-los-d16-f0-0.parquet"
    assert kept.read_bytes() == (eo.DATA / kept.name).read_bytes() or np.allclose(
        logs.read_table(kept)["x_m"], logs.read_table(eo.DATA / kept.name)["x_m"], atol=1e-4)


def test_open_ground_rows_are_the_committed_evaluation():
    """With no posts every controller's rollouts are the error table's: same maxima, same ending."""
    need(eo.DATA / "los.parquet")
    df = eo.load()
    done = ra.completion_table().set_index(["controller", "trajectory"])
    open_ = df[(df.density_per_m2 == 0) & df.controller.isin(eo.CONTROLLERS)]      # experiment rl's policies, LOS
    assert len(open_) == len(eo.CONTROLLERS) * len(TEST_TRAJECTORIES) and (open_.posts == 0).all()
    for r in open_.itertuples():
        ex, ey = ra.max_errors(ra.load_eval(r.controller, r.trajectory))
        # the same rollout, up to another CPU's last bits (tests/_close.py): data/rl was written elsewhere
        assert (r.max_err_x_m, r.max_err_y_m) == pytest.approx((ex, ey), abs=1e-4)
        assert r.cause == done.loc[(r.controller, r.trajectory), "cause"] and r.touch_frac == 0


def test_table_counts_every_committed_rollout():
    need(eo.DATA / "los.parquet")
    df = eo.load()
    names = (*eo.CONTROLLERS, *eo.TRAINED)
    assert list(dict.fromkeys(df.controller)) == list(names) and len(df) == len(names) * len(eo.cases())
    t = eo.obstacles_table()
    assert len(t) == len(names) * len(eo.DENSITIES)
    for r in t.itertuples():
        g = df[(df.controller == r.controller) & (df.density_per_m2 == r.density_per_m2)]
        assert r.rollouts == len(g) == r.reached_end + r.passed + r.lost
        assert r.touched == int((g.touch_frac > 0).sum())
    assert (t[t.density_per_m2 == 0].touched == 0).all()


def test_missing_data_names_the_command(tmp_path):
    with pytest.raises(DataMissing, match="regenerate rl-obstacles"):
        eo.load(tmp_path)
    with pytest.raises(DataMissing, match="--only los"):
        eo.load_full("los", "0", data_dir=tmp_path)


def test_training_posts_are_drawn_anew_each_episode_by_the_fields_rules():
    env = SnakeTrackingEnv(obstacle_density=eo.TRAIN_DENSITY)
    seen = []
    env.reset(seed=11)
    for _ in range(3):
        posts, path = env.posts, env.path
        assert len(posts) == ps.n_posts(path, eo.TRAIN_DENSITY) <= len(env._post_ids)
        gid = env._post_ids
        placed = env.model.geom_pos[gid[:len(posts)], :2]
        assert np.array_equal(placed, np.array(posts))
        assert (env.model.geom_pos[gid[len(posts):], :2] >= st.POST_PARK_M).all()   # the rest parked far off
        body = ps.body_xy(env.data.qpos.copy())
        assert ps.segment_distance(np.array(posts), body[:-1], body[1:]).min() >= (
            ps.POST_RADIUS_M + ps.BODY_RADIUS_M + ps.BODY_CLEAR_M)
        seen.append(posts)
        env.reset()
    assert seen[0] != seen[1] != seen[2]
    again = SnakeTrackingEnv(obstacle_density=eo.TRAIN_DENSITY)
    again.reset(seed=11)
    assert again.posts == seen[0]                                   # seeded by the environment's np_random


def test_training_posts_state_round_trip_is_exact():
    acts = np.random.default_rng(2).uniform(-1, 1, (70, 17))
    a = SnakeTrackingEnv(obstacle_density=eo.TRAIN_DENSITY)
    a.reset(seed=4)
    for x in acts[:30]:
        a.step(x)
    state = a.get_state()
    ya = [a.step(x)[0] for x in acts[30:]]
    b = SnakeTrackingEnv(obstacle_density=eo.TRAIN_DENSITY)
    b.reset(seed=99)                                                 # other posts, until set_state
    b.set_state(state)
    assert b.posts == a.posts
    yb = [b.step(x)[0] for x in acts[30:]]
    assert np.array_equal(np.array(ya), np.array(yb))


@pytest.mark.parametrize("kw, match", [({"obstacle_density": 0.0}, "obstacle_density"),
                                       ({"obstacle_density": "8"}, "obstacle_density"),
                                       ({"obstacle_density": 1e3}, "at most"),
                                       ({"obstacle_density": 8.0, "obstacles": [(1.0, 0.0)]}, "not both")])
def test_bad_training_density_is_refused_by_name(kw, match):
    with pytest.raises(UsageError, match=match):
        SnakeTrackingEnv(**kw)
    with pytest.raises(UsageError, match="set_posts"):
        SnakeTrackingEnv().set_posts([(1.0, 0.0)])


def test_fingerprint_covers_the_post_builder_for_training_among_posts():
    from locolab import rl_training as rt
    assert rt.fingerprint("ppo", eo.train_hp()) != rt.fingerprint("ppo", {"update": "numpy"})


@pytest.mark.parametrize("task", list(eo.TRAINED))
def test_trained_slice_matches_committed_run(tmp_path, task):
    """The first 4096 steps of a committed run among posts, regenerated: the same logged values and episodes."""
    from _close import check_trained_slice
    check_trained_slice(tmp_path, task, eo.train_hp(), eo.DATA, seed=int(task.split("-s")[1]))


def test_quick_run_through_the_runner(tmp_path):
    _, out = quick_regenerate(tmp_path, eo.NAME)
    assert sorted(p.name for p in out.data.glob("*.parquet") if not p.name.startswith("ppoo-s0-")) == [
        "eval-ppo-s0-d16-f0-0.parquet", "eval-ppoo-s0-d16-f0-0.parquet", "ppo-s0.parquet", "ppoo-s0.parquet"]
    rows = eo.load(out.data)
    assert set(rows.controller) == {"ppo-s0", "ppoo-s0"} and (rows.posts == 22).all()
