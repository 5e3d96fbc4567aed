"""Planar snakes of other numbers of joints, built from the committed 8-joint model."""
import numpy as np
import pytest

import locolab  # noqa: F401
import mujoco

from locolab import planar_snake as ps
from locolab.errors import UsageError

FIELDS = ("body_mass", "body_pos", "body_inertia", "geom_size", "geom_rgba", "pair_friction", "actuator_gainprm",
          "actuator_biasprm", "actuator_forcerange", "actuator_ctrlrange", "dof_damping", "dof_armature", "jnt_range",
          "jnt_pos", "jnt_axis")


def test_eight_joints_built_from_the_spec_is_the_committed_file():
    """The spec path (no module added or removed) compiles to the very model loaded from the file."""
    committed, built = ps.model(8), ps.spec(8).compile()
    for f in FIELDS:
        assert np.array_equal(getattr(committed, f), getattr(built, f)), f


@pytest.mark.parametrize("n", [2, 4, 6, 12, 16])
def test_every_module_is_the_committed_last_one(n):
    m8, m = ps.model(8), ps.model(n)
    assert (m.nu, m.npair, m.nbody, m.njnt) == (n, n + 1, n + 2, n + 1)
    assert m.body_mass.sum() == pytest.approx(0.5 + 0.1 * n)
    last = m8.body("seg8").id
    for i in range(1, n + 1):
        b = m.body(f"seg{i}").id
        assert np.array_equal(m.body_pos[b], m8.body_pos[last]) and m.body_mass[b] == m8.body_mass[last]
        assert np.array_equal(m.geom_size[m.geom(f"seg{i}").id], m8.geom_size[m8.geom("seg8").id])
        j, j8 = m.joint(f"j{i}").id, m8.joint("j8").id
        assert m.dof_damping[m.jnt_dofadr[j]] == m8.dof_damping[m8.jnt_dofadr[j8]] > 0 and np.array_equal(m.jnt_range[j], m8.jnt_range[j8])
        a = m.actuator(f"a{i}").id
        assert m.actuator_trnid[a, 0] == j
        assert np.array_equal(m.actuator_gainprm[a], m8.actuator_gainprm[7])
        assert np.array_equal(m.actuator_biasprm[a], m8.actuator_biasprm[7])
    assert np.array_equal(m.pair_friction, np.repeat(m8.pair_friction[:1], n + 1, axis=0))
    # one contact pair per segment with the floor, nothing else collides
    names = {frozenset((mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, m.pair_geom1[p]),
                        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, m.pair_geom2[p]))) for p in range(m.npair)}
    assert names == {frozenset((f"seg{i}", "floor")) for i in range(n + 1)}
    assert not m.geom_contype.any() and not m.geom_conaffinity.any()


@pytest.mark.parametrize("bad", [1, 17, 4.0, True, "8", None])
def test_bad_number_of_joints_is_refused_by_name(bad):
    with pytest.raises(UsageError, match="n_joints"):
        ps.model(bad)
