"""Replay on the slave: any command source, 20 Hz log, seeded variation, success from the physics."""
import math

import locolab  # noqa: F401
import numpy as np
import pytest

from locolab import kinesthetic_log as kl, replay, snake_worlds as sw


def test_replay_accepts_a_callable_and_logs_at_20_hz():
    calls = []

    def cmd(t):
        calls.append(t)
        th = np.zeros(16)
        th[6] = 0.4 * math.sin(t)
        return th
    df, ok, info = replay.replay_trial("beam", cmd, 3.0, seed=1)
    assert list(df.columns[:1 + 32 + 48]) == kl.TRIAL_COLS
    assert len(df) == 60 and np.allclose(np.diff(df.time_s), 0.05, atol=1e-4)
    assert np.allclose(df.cmd_06, 0.4 * np.sin(df.time_s), atol=1e-6)
    assert abs(df.fb_06.iloc[-1] - df.cmd_06.iloc[-1]) < 0.2     # the servo follows
    # accelerometers measure gravity (+9.81 along the IMU's up axis when lying flat at rest)
    g = np.linalg.norm(df[["acc_10_x", "acc_10_y", "acc_10_z"]].to_numpy()[5:], axis=1)
    assert np.all(np.abs(g - 9.81) < 2.0)
    assert not ok    # a snake that only wiggles its middle does not cross the beam


def test_first_logged_accelerometer_row_is_a_real_reading():
    # the first row has no 50 ms period before it: it holds the mean over the first period, not the
    # (free-fall, ~0) sensor value of the start state
    df, _, _ = replay.replay_trial("beam", lambda t: np.zeros(16), 0.5, seed=2)
    acc = df[kl.ACC_COLS].to_numpy().reshape(len(df), 16, 3)
    g0 = np.linalg.norm(acc[0], axis=1)
    assert np.all(np.abs(g0 - 9.81) < 3.0), g0
    assert np.allclose(acc[0], acc[1])      # the same period, the first one


def test_replay_is_deterministic_and_variation_is_seeded():
    fn = replay.from_samples(np.arange(40) / 20, np.tile(np.linspace(-0.3, 0.3, 16), (40, 1)))
    a, _, ia = replay.replay_trial("ledge", fn, 2.0, seed=7)
    b, _, ib = replay.replay_trial("ledge", fn, 2.0, seed=7)
    c, _, ic = replay.replay_trial("ledge", fn, 2.0, seed=8)
    assert a.equals(b) and not a.equals(c)
    assert ia["variation"] == ib["variation"] != ic["variation"]
    v = ia["variation"]
    assert abs(v["dx_m"]) <= 0.01 and abs(v["yaw_deg"]) <= 3 and 0.85 <= v["friction_scale"] <= 1.15
    assert 0 <= v["latency_s"] <= 0.05 and replay.variation(None)["kp_scale"] == 1.0


def test_from_samples_holds_the_last_sample():
    fn = replay.from_samples([0.0, 0.05, 0.1], np.array([[0.0] * 16, [1.0] * 16, [2.0] * 16]))
    assert fn(0.0)[0] == 0 and fn(0.049)[0] == 0 and fn(0.05)[0] == 1 and fn(5.0)[0] == 2


def _placed(obstacle, x, z):
    s = replay.Slave(obstacle)
    s.data.qpos[0] = x
    s.data.qpos[2] = z
    s.mj.mj_forward(s.model, s.data)
    for i in range(40):
        s.step_tick(np.zeros(16), log=False, judge_window=i >= 20)
    return s.judge()


@pytest.mark.parametrize("obstacle,x,z,want", [
    ("beam", sw.beam_far_face_x() + 0.06, 0.03, True),      # wholly beyond the far face
    ("beam", sw.beam_far_face_x() - 0.01, 0.15, False),     # lying on top of the beam
    ("beam", -0.2, 0.03, False),                              # still before it
    ("ledge", 0.3, sw.LEDGE_HEIGHT_M + 0.03, True),          # on the ledge alone
    ("ledge", -0.2, 0.03, False),                             # on the floor
])
def test_success_is_judged_from_the_physics(obstacle, x, z, want):
    ok, info = _placed(obstacle, x, z)
    assert ok is want, info


@pytest.mark.parametrize("x,want", [(0.16, True), (0.05, False), (-0.2, False)])
def test_success_over_a_gap_is_judged_at_its_far_edge(x, want):
    """Over a 10 cm gap: wholly beyond the far edge; down in the trench; still on the near platform."""
    s = replay.Slave("beam", model=sw.gap_model(0.10))
    s.data.qpos[0], s.data.qpos[2] = x, sw.RADIUS_M + 0.005
    s.mj.mj_forward(s.model, s.data)
    for _ in range(40):
        s.step_tick(np.zeros(16), log=False)
    ok, info = s.judge()
    assert ok is want, info


def test_a_snake_past_the_far_edge_but_down_in_the_trench_is_no_success():
    """The judge wants the far platform: every module beyond the far edge and none below its top."""
    s = replay.Slave("beam", model=sw.gap_model(0.1))
    s.mj.mj_forward(s.model, s.data)
    lo, _ = sw.snake_extent_x(s.model, s.data, s.ids)
    s.data.qpos[0] += 0.12 - lo                   # the start pose moved on, its tail 2 cm past the far edge
    s.mj.mj_forward(s.model, s.data)
    ok, info = s.judge()
    assert ok and info["fell_in"] is False
    s.data.qpos[2] -= 0.2                         # the same pose 20 cm lower: below the platforms' top
    s.mj.mj_forward(s.model, s.data)
    ok, info = s.judge()
    assert sw.snake_extent_x(s.model, s.data, s.ids)[0] > 0.1 and not ok and info["fell_in"] is True


def test_axial_turns_counts_turns_of_gravity_in_the_cross_section():
    import pandas as pd

    from locolab import kinesthetic_log as kl
    t = np.arange(0, 10, 0.05)
    cols = {"time_s": t}
    for k in range(16):
        ang = 2 * np.pi * (2.0 if k < 8 else -0.5) * t / t[-1]      # front half 2 turns, rear half -0.5
        cols[f"acc_{k:02d}_x"] = np.zeros_like(t)
        cols[f"acc_{k:02d}_y"] = 9.81 * np.sin(ang)
        cols[f"acc_{k:02d}_z"] = 9.81 * np.cos(ang)
    turns = replay.axial_turns(pd.DataFrame(cols))
    assert np.allclose(turns[:8], 2.0) and np.allclose(turns[8:], -0.5)
    # a snake lying still does not turn
    still = {c: (np.full_like(t, 9.81) if c.endswith("_z") else np.zeros_like(t)) for c in kl.ACC_COLS}
    assert np.allclose(replay.axial_turns(pd.DataFrame(still)), 0.0)


@pytest.mark.parametrize("obstacle", ["beam", "ledge"])
def test_no_trial_starts_inside_or_touching_the_obstacle(obstacle):
    # the heading turns about the body's middle: turned about the head, the tail swung up to 5.4 cm,
    # more than the 3 cm gap, and six of Table I's trials started with the tail inside the obstacle
    from locolab import exp_recording
    for a in kl.APPROACHES:
        for k in range(1, 6):
            v = replay.variation(exp_recording.trial_seed(obstacle, a, k))
            s = replay.Slave(obstacle, v)
            gap = sw.obstacle_gap_m(s.model, s.data)
            assert gap == pytest.approx(sw.START_GAP_M - v["dx_m"], abs=1e-6), (a, k, v)
            assert gap > 0.019


@pytest.mark.parametrize("yaw_deg", [-3.0, 0.0, 3.0, 20.0])
def test_start_pose_turns_about_the_middle_and_keeps_the_gap(yaw_deg):
    v = dict(replay.variation(None), yaw_deg=yaw_deg, dx_m=0.005, dy_m=0.01)
    s = replay.Slave("beam", v)
    assert sw.obstacle_gap_m(s.model, s.data) == pytest.approx(sw.START_GAP_M - 0.005, abs=1e-6)
    # the middle (halfway between link_08 and link_09 on the straight body) is where the common pose
    # has it, moved by dy along the face and back by half the body's length times |sin(yaw)|
    xm, ym, _ = 0.5 * (s.data.xpos[s.model.body("link_08").id] + s.data.xpos[s.model.body("link_09").id])
    x0, y0, _ = sw.start_head_pos("beam")
    half = 16 * 0.064 / 2
    assert ym == pytest.approx(y0 + half + 0.01, abs=1e-9)
    assert xm == pytest.approx(x0 + 0.005 - half * abs(math.sin(math.radians(yaw_deg))), abs=1e-9)
