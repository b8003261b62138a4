"""Orbit and small-libration periods against their analytic values (MODEL.md reference figures).

Oracles: Kepler's circular mean motion n = sqrt(mu / r_c^3); the linearised libration of a
body along the local vertical in a circular orbit, in-plane sqrt(3) n and out-of-plane 2 n.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS, crossing_times, simulate

MODELS = ["ancf", "dumbbell"]


@pytest.mark.parametrize("model", MODELS)
def test_orbit_period_matches_kepler(model):
    sim, summary, rows = simulate("reference", MECHANICS + [f"model={model}"], duration_s=6000.0,
                                  sample_s=10.0)
    n = sim.orbit_rate_rad_s
    # the main satellite's polar angle in the equatorial plane, unwrapped
    angle = np.unwrap(np.arctan2(rows[:, 6], rows[:, 5]))
    t = rows[:, 0]
    period = np.interp(2 * math.pi, angle, t)
    assert period == pytest.approx(2 * math.pi / n, rel=1e-3)


def _period(t, signal):
    crossings = crossing_times(t, signal)
    assert len(crossings) >= 2, "fewer than two full libration periods were simulated"
    return np.mean(np.diff(crossings))


@pytest.mark.parametrize("model", MODELS)
def test_small_in_plane_libration_period_is_2pi_over_sqrt3_n(model):
    offset = math.radians(2.0)
    sim, _, rows = simulate("reference",
                            MECHANICS + [f"model={model}", f"initial.in_plane_offset_rad={offset}"],
                            duration_s=8000.0, sample_s=2.0)
    period = _period(rows[:, 0], rows[:, 2])
    assert period == pytest.approx(2 * math.pi / (math.sqrt(3) * sim.orbit_rate_rad_s), rel=0.01)
    assert np.max(np.abs(rows[:, 2])) == pytest.approx(offset, rel=0.05)


@pytest.mark.parametrize("model", MODELS)
def test_small_out_of_plane_libration_period_is_2pi_over_2n(model):
    offset = math.radians(2.0)
    sim, _, rows = simulate("reference",
                            MECHANICS + [f"model={model}",
                                         f"initial.out_of_plane_offset_rad={offset}"],
                            duration_s=7000.0, sample_s=2.0)
    period = _period(rows[:, 0], rows[:, 3])
    assert period == pytest.approx(2 * math.pi / (2 * sim.orbit_rate_rad_s), rel=0.01)


@pytest.mark.slow
def test_very_stiff_tether_librates_like_the_dumbbell():
    """Oracle: the rigid-rod limit.  A 1000x stiffer ANCF tether follows the dumbbell."""
    offset = f"initial.in_plane_offset_rad={math.radians(5.0)}"
    stiff = ["tether.elements=4", "tether.youngs_modulus_pa=131e12",
             offset]
    _, _, ancf = simulate("reference", MECHANICS + stiff, duration_s=3500.0, sample_s=5.0)
    _, _, rigid = simulate("reference", MECHANICS + ["model=dumbbell", offset], duration_s=3500.0,
                           sample_s=5.0)
    amplitude = np.max(np.abs(rigid[:, 2]))
    assert np.max(np.abs(ancf[:, 2] - rigid[:, 2])) < 0.01 * amplitude
    assert np.max(np.abs(ancf[:, 1])) == pytest.approx(np.max(np.abs(rigid[:, 1])), rel=0.01)
