"""Tests of core.igrf and ``edt field`` against pyIGRF 0.3.3 and ppigrf 2.1.0.

Points: geocentric, altitude 300-1000 km above R_E, uniform over the sphere plus points exactly
at and within 0.01 deg of both poles, all longitudes, random UTC epochs.  Both references take
geocentric coordinates here:

* pyIGRF's public ``igrf_value(lat, lon, alt, year)`` takes *geodetic* latitude and height above
  the WGS-84 ellipsoid (it always calls its synthesis routine with ``itype=1``) and returns
  geodetic X, Y, Z, so it is called at its synthesis routine ``calculate.igrf12syn`` with
  ``itype=2``, where ``alt`` is the geocentric radius in km and ``lat`` the geocentric latitude.
* ppigrf 2.1.0 reads ``IGRF14.shc`` by default; IGRF-13 needs ``coeff_fn=shc_fn_igrf13``.  Its
  ``IGRF13.shc`` equals the IGRF-13 table (pyIGRF's ``igrf13coeffs.txt``) for 1900-2015 only:
  seven 2020 coefficients differ by 0.1 nT and its 2025 column is not 2020 + 5 SV (up to 0.3 nT
  off), which moves the field by up to ~3 nT in 2020-2025.  So ppigrf is used with its own file
  for 1995-2015, and for 2020-2025 with the IGRF-13 table written to an .shc file.
  ``igrf_gc`` divides by sin(theta): at colatitude 0 it returns NaN for B_phi, so it is called
  1e-7 deg from the North Pole instead (the field moves by < 1e-3 nT over that distance).
"""

import argparse
import json
import math
import os
import subprocess
import sys
from datetime import datetime, timedelta, timezone

import numba
import numpy as np
import ppigrf
import pyIGRF.calculate
import pyIGRF.loadCoeffs
import pytest
from ppigrf.ppigrf import shc_fn_igrf13

from oracles import pyigrf_b_eci
from edt_sim_ros.cli import field as field_cli
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import decimal_year
from edt_sim_ros.core.igrf import (
    DEGREE,
    coefficients,
    field_ecef,
    field_eci_batch,
    field_spherical,
)

R_E_KM = 6378.137  # altitude datum of MODEL.md
NT_PER_TESLA = 1e9
TOL_NT = 0.5  # acceptance against ppigrf (other code, interpolation in days rather than years)
TOL_SAME_DATA_NT = 1e-6  # against pyIGRF: same table and decimal year, so rounding only
POLE_COLATS_DEG = [0.0, 1e-6, 0.005, 0.01, 180.0, 180.0 - 1e-6, 179.995, 179.99]
UTC = timezone.utc


def _points(seed, first, last, n=240):
    """Random points plus the pole set: radius [km], colatitude [deg], longitude [deg], epochs."""
    rng = np.random.default_rng(seed)
    colat = np.concatenate([POLE_COLATS_DEG, np.degrees(np.arccos(rng.uniform(-1.0, 1.0, n)))])
    count = colat.size
    lon = rng.uniform(-180.0, 360.0, count)
    r_km = R_E_KM + rng.uniform(300.0, 1000.0, count)
    span_s = (last - first).total_seconds()
    epochs = [first, last] + [first + timedelta(seconds=s) for s in rng.uniform(0, span_s, count - 2)]
    return r_km, colat, lon, epochs


POINTS_2020S = _points(1, datetime(2020, 1, 1, tzinfo=UTC), datetime(2025, 1, 1, tzinfo=UTC))


def _ours_nt(r_km, colat, lon, epochs):
    """(B_r, B_theta, B_phi) [nT] from field_spherical, one row per point."""
    rows = [field_spherical(r * 1e3, math.radians(c), math.radians(p), *coefficients(e))
            for r, c, p, e in zip(r_km, colat, lon, epochs)]
    return np.array(rows) * NT_PER_TESLA


def _pyigrf_nt(r_km, colat, lon, epochs):
    """pyIGRF's geocentric synthesis, turned from (north, east, down) into (B_r, B_theta, B_phi)."""
    rows = [pyIGRF.calculate.igrf12syn(decimal_year(e), 2, r, 90.0 - c, p)[:3]
            for r, c, p, e in zip(r_km, colat, lon, epochs)]
    north, east, down = np.array(rows).T
    return np.column_stack([-down, -north, east])


def _ppigrf_nt(r_km, colat, lon, epochs, coeff_fn):
    """ppigrf.igrf_gc at each point's own epoch (it evaluates every epoch at every point)."""
    colat = np.where(colat == 0.0, 1e-7, colat)
    dates = [e.replace(tzinfo=None) for e in epochs]
    b = ppigrf.igrf_gc(r_km, colat, lon, dates, coeff_fn=coeff_fn)
    return np.column_stack([np.diagonal(component) for component in b])


def _write_igrf13_table_shc(path):
    """The IGRF-13 table as pyIGRF reads it (get_coeffs at the model years) in .shc form."""
    years = np.arange(1900.0, 2025.1, 5.0)
    tables = [pyIGRF.loadCoeffs.get_coeffs(year) for year in years]
    lines = ["# IGRF-13 from pyIGRF 0.3.3 igrf13coeffs.txt (2025 = 2020 + 5 SV)",
             f"1 {DEGREE} {years.size} 2 1 1900.0 2025.0", " ".join(f"{y:.1f}" for y in years)]
    for n in range(1, DEGREE + 1):
        for m in range(n + 1):
            def column(part):
                return " ".join(f"{t[part][n][m] if n < len(t[part]) else 0.0:.4f}" for t in tables)
            lines.append(f"{n} {m} {column(0)}")
            if m > 0:
                lines.append(f"{n} {-m} {column(1)}")
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_coefficients_match_pyigrf_over_the_whole_span():
    # Oracle: pyIGRF 0.3.3's own reading and interpolation of its table (get_coeffs), at the
    # model years, between them (degree 10 before 1995) and on the 2020-25 secular variation.
    rng = np.random.default_rng(2)
    years = np.concatenate([np.arange(1900.0, 2025.1, 5.0), rng.uniform(1900.0, 2025.0, 60)])
    for year in years:
        whole = int(year)
        start = datetime(whole, 1, 1, tzinfo=UTC)
        epoch = start + (datetime(whole + 1, 1, 1, tzinfo=UTC) - start) * (year - whole)
        g, h = coefficients(epoch)
        g_ref, h_ref = pyIGRF.loadCoeffs.get_coeffs(decimal_year(epoch))
        n_max = len(g_ref) - 1
        for n in range(1, n_max + 1):
            for m in range(n + 1):
                assert g[n, m] * NT_PER_TESLA == pytest.approx(g_ref[n][m], abs=1e-8)
                if m > 0:
                    assert h[n, m] * NT_PER_TESLA == pytest.approx(h_ref[n][m], abs=1e-8)
        assert not g[n_max + 1:].any() and not h[n_max + 1:].any()
        assert not np.triu(g, 1).any() and not h[:, 0].any() and g[0, 0] == 0.0


@pytest.mark.parametrize("text", ["1899-12-31T23:59:59", "2025-01-01T00:00:01"])
def test_coefficients_outside_igrf13_raise(text):
    epoch = datetime.fromisoformat(text).replace(tzinfo=UTC)
    with pytest.raises(InputError, match=r"1900\.0 to 2025\.0 inclusive"):
        coefficients(epoch)


def test_coefficients_at_the_ends_of_the_span():
    # Oracle: the table itself: g_1^0 is -31543 nT in 1900 and -29404.8 + 5 x 5.7 in 2025.
    assert coefficients(datetime(1900, 1, 1, tzinfo=UTC))[0][1, 0] == pytest.approx(-31543e-9, abs=1e-20)
    assert coefficients(datetime(2025, 1, 1, tzinfo=UTC))[0][1, 0] == pytest.approx(-29376.3e-9, abs=1e-17)


def test_field_matches_pyigrf_2020_2025():
    # Oracle: pyIGRF 0.3.3 (geocentric synthesis routine), incl. exactly at both poles.
    error = np.abs(_ours_nt(*POINTS_2020S) - _pyigrf_nt(*POINTS_2020S))
    assert error.max() <= TOL_SAME_DATA_NT


def test_field_matches_ppigrf_with_the_igrf13_table_2020_2025(tmp_path):
    # Oracle: ppigrf 2.1.0's evaluator (its own Legendre functions, time interpolation by
    # pandas) on the IGRF-13 table, 2020-2025.
    coeff_fn = _write_igrf13_table_shc(tmp_path / "igrf13_table.shc")
    error = np.abs(_ours_nt(*POINTS_2020S) - _ppigrf_nt(*POINTS_2020S, coeff_fn))
    assert error.max() <= TOL_NT


def test_field_matches_ppigrf_with_its_igrf13_file_1995_2015():
    # Oracle: ppigrf 2.1.0 with the IGRF13.shc it ships, where that file equals the table.
    points = _points(4, datetime(1995, 1, 1, tzinfo=UTC), datetime(2015, 1, 1, tzinfo=UTC))
    error = np.abs(_ours_nt(*points) - _ppigrf_nt(*points, shc_fn_igrf13))
    assert error.max() <= TOL_NT


def test_field_at_the_poles_is_the_limit_and_one_vector():
    # Oracles: continuity (the value at the pole is the limit 1e-9 deg away along the same
    # meridian) and geometry (a vector on the axis cannot depend on the meridian chosen, so
    # field_ecef on the axis equals field_spherical's components from any longitude).
    g, h = coefficients(datetime(2024, 1, 1, tzinfo=UTC))
    r_m = (R_E_KM + 450.0) * 1e3
    for pole_deg, z_sign in [(0.0, 1.0), (180.0, -1.0)]:
        near_deg = abs(pole_deg - 1e-9)
        b_ecef = np.empty(3)
        field_ecef(np.array([0.0, 0.0, z_sign * r_m]), g, h, b_ecef)
        for lon_deg in [0.0, 37.0, -150.0, 271.0]:
            lon = math.radians(lon_deg)
            b_pole = np.array(field_spherical(r_m, math.radians(pole_deg), lon, g, h))
            b_near = np.array(field_spherical(r_m, math.radians(near_deg), lon, g, h))
            np.testing.assert_allclose(b_pole, b_near, rtol=0, atol=1e-3 / NT_PER_TESLA)
            b_r, b_theta, b_phi = b_pole
            e_theta = np.array([z_sign * math.cos(lon), z_sign * math.sin(lon), 0.0])
            e_phi = np.array([-math.sin(lon), math.cos(lon), 0.0])
            cartesian = b_r * np.array([0.0, 0.0, z_sign]) + b_theta * e_theta + b_phi * e_phi
            np.testing.assert_allclose(b_ecef, cartesian, rtol=0, atol=1e-6 / NT_PER_TESLA)


def test_batched_eci_field_matches_pyigrf_rotated_by_scipy():
    # Oracle: pyIGRF at the geocentric coordinates of each point (numpy), its (north, east,
    # down) components put on the local basis and turned from ECEF to ECI by scipy.
    rng = np.random.default_rng(5)
    theta = 2.345
    r_eci = rng.normal(size=(60, 3))
    r_eci[:2] = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]  # on the axis: both poles
    r_eci *= ((R_E_KM + rng.uniform(300.0, 1000.0, 60)) * 1e3 / np.linalg.norm(r_eci, axis=1))[:, None]
    epoch = datetime(2024, 5, 17, 6, tzinfo=UTC)
    b_eci = np.empty_like(r_eci)
    field_eci_batch(r_eci, theta, *coefficients(epoch), b_eci)

    expected = pyigrf_b_eci(r_eci, theta, epoch) * NT_PER_TESLA
    np.testing.assert_allclose(b_eci * NT_PER_TESLA, expected, rtol=0, atol=TOL_SAME_DATA_NT)


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="counts allocations of compiled kernels")
def test_batched_kernel_allocates_nothing_per_point():
    # Oracle: numba's runtime allocation counter (NUMBA_NRT_STATS=1, in a fresh process).
    # Each call from Python wraps its 4 array arguments; a per-point scratch array would add
    # allocations proportional to the number of points.
    script = """
import numpy as np
from datetime import datetime, timezone
from numba.core.runtime import rtsys
from edt_sim_ros.core.igrf import coefficients, field_eci_batch
g, h = coefficients(datetime(2024, 1, 1, tzinfo=timezone.utc))
def allocations(n):
    r = np.full((n, 3), 4.0e6); out = np.empty_like(r)
    field_eci_batch(r, 0.3, g, h, out)
    before = rtsys.get_allocation_stats().alloc
    field_eci_batch(r, 0.3, g, h, out)
    return rtsys.get_allocation_stats().alloc - before
print(allocations(1), allocations(1000))
"""
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          check=True, timeout=120)
    one, thousand = map(int, done.stdout.split())
    assert thousand == one <= 4


def _field_args(*argv):
    parser = argparse.ArgumentParser()
    field_cli.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_field_command_json_matches_ppigrf(capsys):
    # Oracle: ppigrf 2.1.0 with its IGRF13.shc (equal to the table before 2015).
    args = _field_args("--date", "2012-03-04", "--colat-deg", "63.5", "--lon-deg", "-71.25",
                       "--radius-km", "6828.137", "--json")
    assert field_cli.run(args) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    result = json.loads(out)
    b_r, b_theta, b_phi = (c.item() for c in ppigrf.igrf_gc(
        6828.137, 63.5, -71.25, datetime(2012, 3, 4), coeff_fn=shc_fn_igrf13))
    assert result["x_nt"] == pytest.approx(-b_theta, abs=TOL_NT)
    assert result["y_nt"] == pytest.approx(b_phi, abs=TOL_NT)
    assert result["z_nt"] == pytest.approx(-b_r, abs=TOL_NT)
    assert result["f_nt"] == pytest.approx(math.sqrt(b_r**2 + b_theta**2 + b_phi**2), abs=TOL_NT)


def test_field_command_prints_text(capsys):
    args = _field_args("--date", "2024-01-01", "--colat-deg", "0", "--lon-deg", "0", "--radius-km", "6828")
    assert field_cli.run(args) == 0
    assert "Z (down)" in capsys.readouterr().out


@pytest.mark.parametrize("option, value, message", [
    ("--date", "2024-02-30", r"--date: '2024-02-30' is not a date; expected YYYY-MM-DD"),
    ("--date", "2025-01-02", r"--date: 2025-01-02T00:00:00\+00:00 .* 1900\.0 to 2025\.0 inclusive"),
    ("--colat-deg", "180.5", r"--colat-deg: 180\.5 deg is outside the allowed \[0, 180\] deg"),
    ("--colat-deg", "nan", r"--colat-deg: nan deg is outside"),
    ("--radius-km", "6371.1", r"--radius-km: 6371\.1 km is outside the allowed \[6371\.2, inf\] km"),
])
def test_field_command_rejects_bad_values(option, value, message):
    values = {"--date": "2024-01-01", "--colat-deg": "45", "--lon-deg": "10", "--radius-km": "7000"}
    values[option] = value
    args = _field_args(*[word for pair in values.items() for word in pair])
    with pytest.raises(InputError, match=message):
        field_cli.run(args)
