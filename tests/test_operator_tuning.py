"""The operator tuning search: its stricter stage for three pairs uses seeds disjoint from the committed
trials, draws a fixed candidate order, and does not count a beam run that went round the beam's end."""
import locolab  # noqa: F401
import numpy as np

from locolab import exp_recording as er, kinesthetic_log as kl, operator_tuning as ot, snake_worlds as sw


def _committed_seeds():
    seeds = set()
    for o in kl.OBSTACLES:
        for a in kl.APPROACHES:
            s = er._seed(o, a)
            rec = {s} | {s + 50 + n for n in range(1, er.MAX_ATTEMPTS)}
            seeds |= rec | {r + 1 for r in rec}                      # record seeds and their intent seeds
            seeds |= {er.trial_seed(o, a, k) for k in range(1, er.N_TRIALS + 1)}
    return seeds


def test_tuning_seeds_are_disjoint_from_the_committed_ones():
    tune = set(ot.TUNE_SEEDS_A) | set(ot.ROBUST_SEEDS_A) | {ot.RECORD_SEED}
    for rec, reps in ot.TUNE_SEEDS_B + ot.ROBUST_SEEDS_B:
        tune |= {rec, rec + 1, *reps}
    assert not tune & _committed_seeds()
    assert len(ot.ROBUST_SEEDS_A) >= 6 and len(ot.ROBUST_SEEDS_B) >= 3


def test_robust_candidates_are_a_fixed_distinct_order():
    for pair in ot.ROBUST_PAIRS:
        a = ot.robust_candidates(*pair, 30)
        b = ot.robust_candidates(*pair, 30)
        assert a == b and len(a) == 30
        assert len({tuple(sorted(c.items())) for c in a}) == 30
        for c in a:
            for k, v in c.items():
                assert v in ot.ROBUST_SPACE[pair][k]


def test_went_round_sees_a_module_past_the_beams_end():
    import mujoco
    m = sw.load_model("beam")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    start = d.qpos.copy()
    assert not ot.went_round("beam", [(0.0, start)])
    # the same straight snake moved to the beam's end, lying across the beam's x span
    moved = start.copy()
    moved[0] = 0.04
    moved[1] = sw.BEAM_LENGTH_M / 2 - 0.3
    assert ot.went_round("beam", [(0.0, start), (1.0, moved)])
    # beyond the far face (over it) it is not going round, wherever it is along the beam
    over = start.copy()
    over[0] = sw.beam_far_face_x() + 0.3
    over[1] = sw.BEAM_LENGTH_M / 2 + 0.5
    assert not ot.went_round("beam", [(0.0, over)])
    assert not ot.went_round("ledge", [(0.0, moved)])
