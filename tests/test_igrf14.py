"""IGRF-14 (``field.model: igrf14``) against ppigrf 2.1.0, which ships ``IGRF14.shc``.

Oracle: ppigrf's own evaluator (its Legendre functions, its time interpolation) on its default
coefficient file, at random geocentric points 300-1000 km above R_E and random epochs over
1995-2030 (the definitive models, the 2025 model and its secular variation to 2030).  The IGRF-13
generation keeps its own tests (tests/test_igrf.py).
"""

import math
from datetime import datetime, timedelta, timezone

import numpy as np
import ppigrf
import pytest
from ppigrf.ppigrf import shc_fn_igrf14

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.igrf import GENERATIONS, coefficients, field_spherical

UTC = timezone.utc
R_E_KM = 6378.137
NT_PER_TESLA = 1e9
TOL_NT = 0.5  # as tests/test_igrf.py: other code, time interpolation in days rather than years


def _points(seed, first, last, n=200):
    rng = np.random.default_rng(seed)
    colat = np.degrees(np.arccos(rng.uniform(-1.0, 1.0, n)))
    lon = rng.uniform(-180.0, 360.0, n)
    r_km = R_E_KM + rng.uniform(300.0, 1000.0, n)
    span_s = (last - first).total_seconds()
    epochs = [first, last] + [first + timedelta(seconds=s) for s in rng.uniform(0, span_s, n - 2)]
    return r_km, colat, lon, epochs


def _ours_nt(r_km, colat, lon, epochs, generation):
    rows = [field_spherical(r * 1e3, math.radians(c), math.radians(p),
                            *coefficients(e, generation=generation))
            for r, c, p, e in zip(r_km, colat, lon, epochs)]
    return np.array(rows) * NT_PER_TESLA


def _ppigrf_nt(r_km, colat, lon, epochs):
    dates = [e.replace(tzinfo=None) for e in epochs]
    b = ppigrf.igrf_gc(r_km, colat, lon, dates, coeff_fn=shc_fn_igrf14)
    return np.column_stack([np.diagonal(component) for component in b])


@pytest.mark.parametrize("first, last", [(1995, 2025), (2025, 2030)])
def test_igrf14_matches_ppigrf(first, last):
    points = _points(first, datetime(first, 1, 1, tzinfo=UTC), datetime(last, 1, 1, tzinfo=UTC))
    error = np.abs(_ours_nt(*points, "igrf14") - _ppigrf_nt(*points))
    assert error.max() <= TOL_NT


def test_igrf14_differs_from_igrf13_after_2020():
    # The two generations share the definitive models to 2015 and part ways after 2020 (IGRF-13's
    # 2020-25 was a forecast): tens of nT by 2024 at 450 km.  Oracle: ppigrf with each file.
    points = _points(7, datetime(2024, 1, 1, tzinfo=UTC), datetime(2024, 12, 31, tzinfo=UTC), 40)
    gap = np.abs(_ours_nt(*points, "igrf14") - _ours_nt(*points, "igrf13")).max()
    assert gap > 5.0


@pytest.mark.parametrize("generation, text, span", [
    ("igrf14", "2030-01-01T00:00:01", r"1900\.0 to 2030\.0 inclusive"),
    ("igrf14", "1899-12-31T23:59:59", r"1900\.0 to 2030\.0 inclusive"),
    ("igrf13", "2027-01-01T00:00:00", r"1900\.0 to 2025\.0 inclusive")])
def test_dates_outside_a_generation_are_refused(generation, text, span):
    epoch = datetime.fromisoformat(text).replace(tzinfo=UTC)
    with pytest.raises(InputError, match=span):
        coefficients(epoch, generation=generation)


def test_the_spans_are_the_files():
    # Oracle: the coefficient files themselves (ppigrf.read_shc reads IGRF14.shc's years).
    g, _ = ppigrf.ppigrf.read_shc(shc_fn_igrf14)
    assert (g.index[0].year, g.index[-1].year) == (1900, 2030)
    assert GENERATIONS["igrf14"] == (1900.0, 2030.0)


def test_field_model_key_selects_the_generation_and_its_span():
    # Oracle: coefficients() of each generation (tested against ppigrf above) at the epoch.
    from edt_sim_ros.core.scenario import FIELD_GENERATIONS
    from edt_sim_ros.core.simulation import Simulation
    from edt_sim_ros.scenarios import load

    assert set(FIELD_GENERATIONS) == set(GENERATIONS)
    epoch = "2027-03-01T00:00:00Z"
    sim = Simulation(load("reference", ["model=dumbbell", "field.model=igrf14",
                                        f"electro.epoch={epoch}"]))
    g, h = coefficients(datetime(2027, 3, 1, tzinfo=UTC), generation="igrf14")
    assert np.array_equal(sim.electrodynamics.igrf_g, g)
    assert np.array_equal(sim.electrodynamics.igrf_h, h)
    with pytest.raises(InputError, match=r"electro\.epoch = 2027-03-01T00:00:00\+00:00: must lie inside "
                                         r"IGRF-13, 1900\.0 to 2025\.0"):
        load("reference", [f"electro.epoch={epoch}"])
