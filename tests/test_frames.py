"""Tests of core.frames: epochs, GMST and the ECI/ECEF rotations (MODEL.md, "Frames and time")."""

import math
from datetime import datetime, timezone

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import (
    OMEGA_EARTH_RAD_S,
    decimal_year,
    earth_rotation_angle,
    ecef_to_eci,
    eci_to_ecef,
    gmst_rad,
    julian_date,
    parse_epoch,
    relative_velocity_eci,
)


def test_parse_epoch_gives_aware_utc():
    epoch = parse_epoch("2024-01-01T00:00:00Z")
    assert epoch == datetime(2024, 1, 1, tzinfo=timezone.utc)
    assert epoch.utcoffset().total_seconds() == 0.0
    assert parse_epoch("2024-01-01T02:00:00+02:00") == epoch


@pytest.mark.parametrize("text", ["2024-13-01T00:00:00Z", "yesterday", "", "2024-01-01T00:00:00"])
def test_parse_epoch_rejects_bad_strings(text):
    with pytest.raises(InputError, match=r"scenario\.epoch.*2024-01-01T00:00:00Z") as error:
        parse_epoch(text, where="scenario.epoch")
    assert repr(text) in str(error.value)


def test_julian_date_of_published_epochs():
    # Oracle: the definition (J2000.0 = JD 2451545.0) and Vallado, Fundamentals of
    # Astrodynamics and Applications, example 3-5 (1992-08-20 12:14 UT1: JD 2448855.009722).
    assert julian_date(parse_epoch("2000-01-01T12:00:00Z")) == 2451545.0
    assert julian_date(parse_epoch("1992-08-20T12:14:00Z")) == pytest.approx(2448855.009722, abs=1e-6)


@pytest.mark.parametrize("text, gmst_deg, tol_deg", [
    # Vallado, example 3-5 (IAU-1982): 152.578788810 deg; the book rounds T_UT1 to 9 digits,
    # which moves its value by 1e-6 deg (0.2 ms); a 1 s error in the epoch would be 4e-3 deg.
    ("1992-08-20T12:14:00Z", 152.578788810, 2e-6),
    # Meeus, Astronomical Algorithms (2nd ed.), examples 12.a and 12.b (the same IAU-1982
    # series): 13h10m46.3668s and 8h34m57.0896s.
    ("1987-04-10T00:00:00Z", (13 + 10 / 60 + 46.3668 / 3600) * 15.0, 5e-7),
    ("1987-04-10T19:21:00Z", (8 + 34 / 60 + 57.0896 / 3600) * 15.0, 5e-7),
])
def test_gmst_against_published_values(text, gmst_deg, tol_deg):
    assert math.degrees(gmst_rad(parse_epoch(text))) == pytest.approx(gmst_deg, abs=tol_deg)


def test_earth_rotation_angle_adds_omega_t_and_wraps():
    # Oracle: the definition theta = GMST + omega_E t (MODEL.md) and periodicity.
    gmst = 6.2
    assert earth_rotation_angle(gmst, 10.0) == pytest.approx(gmst + OMEGA_EARTH_RAD_S * 10.0, abs=1e-15)
    assert earth_rotation_angle(gmst, 2000.0) == pytest.approx(
        gmst + OMEGA_EARTH_RAD_S * 2000.0 - 2 * math.pi, abs=1e-15)
    sidereal_day_s = 2.0 * math.pi / OMEGA_EARTH_RAD_S
    assert earth_rotation_angle(1.0, 3 * sidereal_day_s) == pytest.approx(1.0, abs=1e-12)


def test_decimal_year_uses_the_length_of_the_year():
    # Oracle: calendar arithmetic (2024 has 366 days, 2023 has 365).
    assert decimal_year(parse_epoch("2024-07-02T00:00:00Z")) == 2024.0 + 183.0 / 366.0
    assert decimal_year(parse_epoch("2023-07-02T12:00:00Z")) == 2023.0 + 182.5 / 365.0
    assert decimal_year(parse_epoch("2025-01-01T00:00:00Z")) == 2025.0


def test_rotation_matches_scipy_and_round_trips():
    # Oracle: scipy's rotation about Z; ECEF components are those of ECI seen from axes
    # turned by +theta, i.e. the vector rotated by -theta.
    rng = np.random.default_rng(3)
    for theta in rng.uniform(-10.0, 10.0, 20):
        vec_eci = rng.normal(size=3) * 7e6
        vec_ecef = np.empty(3)
        eci_to_ecef(vec_eci, theta, vec_ecef)
        expected = Rotation.from_euler("z", -theta).apply(vec_eci)
        np.testing.assert_allclose(vec_ecef, expected, rtol=0, atol=1e-8)
        back = vec_ecef.copy()
        ecef_to_eci(back, theta, back)  # in place
        np.testing.assert_allclose(back, vec_eci, rtol=0, atol=1e-8)


def test_point_at_rest_in_ecef_has_zero_relative_velocity():
    # Oracle: the time derivative of r_eci(t) = R3(-theta(t)) r_ecef for a point fixed on the
    # equator, by central differences (truncation ~ omega^3 R dt^2 / 6 ~ 5e-7 m/s); its
    # v_rel must vanish, and its inertial speed is omega_E R_E ~ 465.1 m/s.
    r_ecef = np.array([6378137.0, 0.0, 0.0])
    gmst = gmst_rad(parse_epoch("2024-01-01T00:00:00Z"))
    t, dt = 1234.5, 1.0
    r_eci, r_ahead, r_behind = np.empty(3), np.empty(3), np.empty(3)
    ecef_to_eci(r_ecef, earth_rotation_angle(gmst, t), r_eci)
    ecef_to_eci(r_ecef, earth_rotation_angle(gmst, t + dt), r_ahead)
    ecef_to_eci(r_ecef, earth_rotation_angle(gmst, t - dt), r_behind)
    v_eci = (r_ahead - r_behind) / (2.0 * dt)
    assert np.linalg.norm(v_eci) == pytest.approx(465.1, abs=0.05)
    v_rel = np.empty(3)
    relative_velocity_eci(r_eci, v_eci, v_rel)
    np.testing.assert_allclose(v_rel, 0.0, rtol=0, atol=1e-6)
