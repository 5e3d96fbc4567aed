"""The scripted operator's hands shape the master by external wrench pairs (its servos exert nothing)."""
import locolab  # noqa: F401
import numpy as np

from locolab import kinesthetic, operator as op, replay


def test_hands_shape_the_zero_current_master():
    m = kinesthetic.Master()
    hands = op.Hands(m.model, m.ids, np.random.default_rng(0))
    target = np.zeros(16)
    target[3:9] = [0.4, -0.3, 0.5, 0.3, -0.4, 0.2]
    dt = m.model.opt.timestep
    err0 = np.abs(m.encoders() - target).mean()
    for _ in range(int(8.0 / dt)):
        hands.apply(m.data, target, m.data.time, dt)
        m.mj.mj_step(m.model, m.data)
        assert np.all(m.data.actuator_force == 0.0)      # zero current: the servos exert nothing
    err = np.abs(m.encoders() - target).mean()
    assert err < 0.3 * err0 and err < 0.05, (err0, err)     # limited by the operator's misjudgement (0.03 rad)
    # let go: backdrive friction holds the shape
    m.data.xfrc_applied[:] = 0
    held = m.encoders().copy()
    for _ in range(int(2.0 / dt)):
        m.mj.mj_step(m.model, m.data)
    assert np.abs(m.encoders() - held).max() < 0.05


def test_intent_phases_and_stop_when_over():
    it = op.Intent("beam", "tail_to_head", rng=np.random.default_rng(1))
    far = op.Obs(head_x=0.5, tail_x=0.0, head_z=0.03, min_z=0.02)     # not over yet
    over = op.Obs(head_x=0.9, tail_x=0.2, head_z=0.03, min_z=0.02)     # tail past the far face
    names = []
    for i in range(int(70 * replay.RATE_HZ)):
        th = it.step(far if i < 200 else over, 1.0 / replay.RATE_HZ)
        names.append(it.phase_name())
        assert np.all(np.abs(th) <= np.pi / 2)
    assert names[0] == "settle" and "move" in names and "freeze" in names and names[-1] == "done"
    assert names.index("freeze") > 200      # it only stops after it saw the slave over


def test_approaches_have_distinct_phase_profiles():
    profs = {a: op.phase_profile(a, 0.8) for a in ("head_to_tail", "tail_to_head", "pinch")}
    assert profs["head_to_tail"][1] < profs["head_to_tail"][0]           # head leads
    assert profs["tail_to_head"][-1] > profs["tail_to_head"][0]          # tail leads
    assert profs["pinch"][3] > profs["pinch"][0] and profs["pinch"][4] > profs["pinch"][7]   # middle leads


def test_pairs_outside_the_robust_search_keep_their_recorded_operator_numbers():
    """The intents of the seven pairs that the stricter search did not touch are what their committed
    recordings were made with (their data must stay byte-identical)."""
    import json

    import pytest

    from locolab import kinesthetic_log as kl, logs, operator_tuning as ot
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            if (o, a) in ot.ROBUST_PAIRS:
                continue
            path = kl.reference_path(o, a)
            if not path.exists():
                pytest.skip("no committed recording data")
            meta = logs.read_metadata(path)
            assert json.loads(json.dumps(op.approach_params(o, a))) == meta["operator_params"], (o, a)


def test_pinch_onset_starts_in_the_middle():
    p = op.approach_params("ledge", "pinch")
    p.update({"onset_s": 2.0, "profile": "head_to_tail", "ramp_s": 1.0, "k": 0.8, "f_hz": 0.3, "phi": 1.0})
    th = op.gait(1.5, p, "pinch")
    assert np.abs(th[6:10]).max() > 0.05            # the middle pairs move
    assert np.abs(th[:4]).max() == 0.0 and np.abs(th[12:]).max() == 0.0   # the ends not yet
    late = op.gait(20.0, p, "pinch")
    q = dict(p, onset_s=0.0)
    assert np.allclose(late, op.gait(20.0, q, "pinch"))   # then it is the plain wave of the profile
    assert np.allclose(op.phase_profile("head_to_tail", 0.8), -0.8 * np.arange(8))


def test_placed_sections_start_where_the_approach_says():
    """place = 1 raises the named section first (roll may name front or tail), place = 2 the middle arch."""
    rng = np.random.default_rng(0)
    it = op.Intent("ledge", "roll", {"place": 1, "section": "front", "lift": 1.0, "swing": 0.5}, rng=rng)
    up, _ = op.flop_shape(it.p, "front")
    assert np.allclose(it._move(it.p["lift_s"]), up)
    it = op.Intent("ledge", "roll", {"place": 1, "section": "tail", "lift": 1.0, "swing": 0.5}, rng=rng)
    up, _ = op.flop_shape(it.p, "tail")
    assert np.allclose(it._move(it.p["lift_s"]), up) and np.abs(up[:7]).max() == 0.0
