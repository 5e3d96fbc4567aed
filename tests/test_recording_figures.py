"""The rolling-wheel bound of notebook 01 (locolab.recording_figures)."""
import math

import pytest

from locolab import recording_figures as rf, snake_robot as sr, snake_worlds as sw


def test_climb_friction_is_the_step_geometry():
    assert rf.climb_friction(0.2, 0.1) == pytest.approx(math.tan(math.radians(60)))   # cos = 1/2
    assert rf.climb_friction(0.2, 0.0) == 0.0
    assert rf.climb_friction(0.05, 0.0889) == math.inf                                # the step is higher
    assert rf.climb_friction(0.3, 0.1) < rf.climb_friction(0.2, 0.1)                  # bigger wheels climb more easily
    for h, mu in ((0.0889, 0.6), (0.1524, 0.6), (0.05, 1.5)):
        assert rf.climb_friction(rf.min_climbing_radius(h, mu), h) == pytest.approx(mu)


def test_helix_radius_of_the_rolling_wave():
    l = sr.MODULE_LENGTH_M
    assert rf.serpenoid_helix_radius(0.5, 0.5, 0.0) == pytest.approx(2 * l / 0.5)   # k = 0: the arc 1/kappa
    assert rf.serpenoid_helix_radius(0.5, 0.5, 0.5) == pytest.approx(2 * l / 0.5 / 2)  # tau = kappa: half
    assert rf.serpenoid_helix_radius(0.5, 0.5, 0.2) < rf.serpenoid_helix_radius(0.5, 0.5, 0.0)


def test_no_wheel_the_snake_can_be_climbs_at_our_friction():
    t = rf.rolling_climb_frame()
    assert len(t) == 3 and t["radius_m"].is_monotonic_increasing
    mu = sr.SURFACE_FRICTION
    assert (t["mu_needed_beam"] > mu).all() and (t["mu_needed_ledge"] > mu).all()
    assert rf.min_climbing_radius(sw.BEAM_SIDE_M, mu) > sr.TOTAL_LENGTH_M / (2 * math.pi) + sr.RADIUS_M  # > any hoop
