"""The IRI plasma (environment.plasma: iri; core/ionosphere.py) against PyIRI 0.1.7.

Oracles: PyIRI's ``IRI_density_1day`` called directly at random points (geodetic latitude,
longitude, altitude above WGS-84, UT), dates and F10.7; the exact geodetic-to-ECEF formula
(x = (N + h) cos(lat) cos(lon), ..., z = (N (1 - e^2) + h) sin(lat); NIMA TR8350.2) for the
geodetic conversion; and frames.eci_to_ecef for the element midpoints of a run.
"""

import math
import subprocess
from datetime import datetime, timezone

import numpy as np
import PyIRI
import PyIRI.main_library as pyiri
import pytest

from conftest import EDT
from edt_sim_ros.core import ionosphere
from edt_sim_ros.core.electrodynamics import (build_electrodynamics, element_fields,
                                              lorentz_state, workspace)
from edt_sim_ros.core.mechanics import ANCF
from edt_sim_ros.core.frames import eci_to_ecef
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

UTC = timezone.utc
TOLERANCE = 0.02  # issue 18


@pytest.fixture(scope="module")
def iri_cache(tmp_path_factory):
    """The cache folder that ``grids`` starts empty and writes its grids to."""
    return tmp_path_factory.mktemp("iri_cache")


@pytest.fixture(scope="module")
def grids(iri_cache):
    """Two random (date, F10.7) pairs and their grids, computed afresh (not from a cache)."""
    rng = np.random.default_rng(18)
    pairs = []
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("EDT_CACHE_DIR", str(iri_cache))
        for _ in range(2):
            day = datetime(int(rng.integers(2015, 2030)), int(rng.integers(1, 13)),
                           int(rng.integers(1, 29)), tzinfo=UTC)
            f107 = float(rng.uniform(70.0, 250.0))
            pairs.append((day, f107, ionosphere.build_iri_grid(day, f107)))
    return pairs


def _pyiri(day, f107, lat, lon, alt_km, ut_h):
    """PyIRI at each point (it evaluates every UT x altitude x horizontal point: diagonal)."""
    *_, edp = pyiri.IRI_density_1day(day.year, day.month, day.day, ut_h, lon, lat, alt_km, f107,
                                     PyIRI.coeff_dir, 0)
    return np.array([edp[i, i, i] for i in range(lat.size)])


@pytest.mark.slow  # the grids: two PyIRI runs of 10-20 s
@pytest.mark.parametrize("low_km, high_km", [(250.0, 1000.0), (1000.0, 2000.0)])
def test_electron_density_matches_pyiri_within_2_percent(grids, low_km, high_km):
    rng = np.random.default_rng(int(low_km))
    n = 100
    scratch = np.empty(11)
    for day, f107, grid in grids:
        lat, lon = rng.uniform(-89.0, 89.0, n), rng.uniform(-180.0, 180.0, n)
        alt, ut = rng.uniform(low_km, high_km, n), rng.uniform(0.0, 24.0, n)
        ours = np.array([ionosphere.electron_density(grid, *point, scratch)
                         for point in zip(lat, lon, alt, ut)])
        error = np.abs(ours / _pyiri(day, f107, lat, lon, alt, ut) - 1.0)
        print(f"IRI {day.date()} F10.7 {f107:.1f} {low_km:g}-{high_km:g} km: max error {error.max():.4f}")
        assert error.max() <= TOLERANCE, (day, f107, error.max())


def test_geodetic_inverts_the_exact_forward_formula():
    rng = np.random.default_rng(3)
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    for lat_deg, lon_deg, alt_km in zip(rng.uniform(-90, 90, 300), rng.uniform(-180, 180, 300),
                                        rng.uniform(0, 36000, 300)):
        lat, lon = math.radians(lat_deg), math.radians(lon_deg)
        n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
        x = (n + alt_km * 1e3) * math.cos(lat) * math.cos(lon)
        y = (n + alt_km * 1e3) * math.cos(lat) * math.sin(lon)
        z = (n * (1 - e2) + alt_km * 1e3) * math.sin(lat)
        got = ionosphere.geodetic(x, y, z)
        assert got[0] == pytest.approx(lat_deg, abs=1e-9)
        assert abs((got[1] - lon_deg + 180) % 360 - 180) < 1e-9 or abs(abs(lat_deg) - 90) < 1e-6
        assert got[2] == pytest.approx(alt_km, abs=1e-6)  # 1 mm


@pytest.mark.slow  # the grids
def test_the_cache_gives_the_grid_back(grids, iri_cache, monkeypatch):
    """The grids computed afresh were written to the empty cache folder; read back from it (with
    PyIRI out of reach, so nothing is computed again) they are the same, NaNs included."""
    assert len(list(iri_cache.glob("*.npy"))) == len(grids)  # written, one file per grid
    monkeypatch.setenv("EDT_CACHE_DIR", str(iri_cache))

    def no_pyiri(*args):
        raise AssertionError("PyIRI called: the grid was not read from the cache")

    monkeypatch.setattr(ionosphere, "_run_pyiri", no_pyiri)
    for day, f107, grid in grids:
        again = ionosphere.build_iri_grid(day, f107)
        assert np.array_equal(again.parameters, grid.parameters, equal_nan=True)


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_each_element_gets_the_density_at_its_midpoint(model):
    """IRI at each midpoint: exactly for the dumbbell and at the ANCF's first midpoint (its
    layer parameters are the ends' interpolated, electrodynamics._densities_along), within
    0.3 % at the others."""
    sim = Simulation(load("reference", [f"model={model}", "tether.elements=10",
                                        "environment.plasma=iri", "orbit.inclination_rad=0.9",
                                        "electro.epoch=2024-03-10T06:30:00Z"]))
    sim.advance(1234.0)
    ed = sim.electrodynamics
    state = lorentz_state(ed, sim.pos_eci_m, sim.vel_eci_m_s, sim.time_s)
    theta = (ed.gmst_epoch_rad + ed.earth_rotation_rad_s * sim.time_s) % (2 * math.pi)
    expected = iri_at_midpoints(ed, state.mid_pos_eci, theta, 6.5 + sim.time_s / 3600.0)
    assert state.density_m3[0] == expected[0]
    assert state.density_m3 == pytest.approx(expected, rel=3e-3)
    assert np.ptp(state.density_m3) > 0.0 if model == "ancf" else state.density_m3.size == 1
    # the OML current follows the local density: the constant plasma at the rod's value
    # gives the same current when the density is uniform (dumbbell)
    if model == "dumbbell":
        constant = Simulation(load("reference", [
            "model=dumbbell", "orbit.inclination_rad=0.9", "electro.epoch=2024-03-10T06:30:00Z",
            f"electro.electron_density_m3={float(state.density_m3[0])!r}"]))
        same = lorentz_state(constant.electrodynamics, sim.pos_eci_m, sim.vel_eci_m_s, sim.time_s)
        assert same.current_mean_a == pytest.approx(state.current_mean_a, rel=1e-9)


def iri_at_midpoints(ed, mid_pos_eci, theta_rad, ut_h):
    """IRI's density at every midpoint (ECI), evaluated at each one whole, m^-3."""
    scratch, ecef, out = np.empty(11), np.empty(3), []
    for mid in mid_pos_eci:
        eci_to_ecef(mid, theta_rad, ecef)
        out.append(ionosphere.electron_density(ed.iri, *ionosphere.geodetic(*ecef), ut_h,
                                               scratch))
    return np.array(out)


def test_the_layers_from_the_ends_give_every_midpoints_density_within_0_3_percent():
    """The ANCF's densities (layer parameters at the end midpoints, linear in between, the
    profile at each midpoint's altitude) against IRI evaluated whole at every midpoint: 900
    random 20-element tethers of 5, 10 or 20 km, straight or bowed, at any attitude, their
    centre 255-1000 km up, at three dates and solar inputs."""
    rng = np.random.default_rng(1)
    errors = []
    for epoch, f107 in (("2024-03-10T06:30:00Z", 150.0), ("2027-03-01T00:00:00Z", 70.0),
                        ("2027-07-01T12:00:00Z", 250.0)):
        ed = build_electrodynamics(ANCF, 1e-3, epoch=epoch, plasma="iri", f107_sfu=f107,
                                   field_generation="igrf14")
        for _ in range(300):
            length_m = rng.choice([5e3, 10e3, 20e3])
            centre = rng.normal(size=3)
            centre *= (6378e3 + rng.uniform(255e3, 1000e3)) / np.linalg.norm(centre)
            along = rng.normal(size=3)
            along /= np.linalg.norm(along)
            s = np.linspace(-0.5, 0.5, 21)
            pos = (centre + np.outer(s, length_m * along)
                   + np.outer(1 - 4 * s**2, rng.normal(size=3) * 0.05 * length_m))
            t_s = rng.uniform(0.0, 86400.0)
            work = workspace(21)
            element_fields(ed, pos, np.zeros_like(pos), t_s, work)
            theta = (ed.gmst_epoch_rad + ed.earth_rotation_rad_s * t_s) % (2 * math.pi)
            expected = iri_at_midpoints(ed, work.mid_pos_eci, theta, ed.epoch_ut_h + t_s / 3600)
            assert work.density_m3[0] == expected[0]
            errors.extend(np.abs(work.density_m3 / expected - 1.0))
    assert max(errors) <= 3e-3 and np.median(errors) <= 1e-4


def test_f107_out_of_range_is_one_line_and_exit_2():
    result = subprocess.run([EDT, "simulate", "reference", "--set", "environment.plasma=iri",
                             "--set", "environment.f107_sfu=500"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and result.stderr.strip().count("\n") == 0
    assert "environment.f107_sfu = 500.0: must be in [60, 370]" in result.stderr


def test_scenario_names_are_the_kernel_names():
    from edt_sim_ros.core.electrodynamics import PLASMA_MODELS as KERNEL
    from edt_sim_ros.core.scenario import PLASMA_MODELS

    assert set(PLASMA_MODELS) == set(KERNEL)
