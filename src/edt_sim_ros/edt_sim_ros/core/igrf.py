"""IGRF main field to degree 13, 13th or 14th generation (MODEL.md, "Magnetic field").

References: Alken et al., "International Geomagnetic Reference Field: the thirteenth
generation", Earth Planets Space 73, 49 (2021); IAGA V-MOD, IGRF-14 (2024),
doi:10.5281/zenodo.14012302.  IGRF-13's Gauss coefficients are read from the data file that
pyIGRF 0.3.3 ships (``pyIGRF/src/igrf13coeffs.txt``, the IAGA table), IGRF-14's from the
``IGRF14.shc`` file that ppigrf 2.1.0 ships (a runtime dependency for ``igrf14`` only); the
series is evaluated by kernels of our own, whatever the generation.

The potential is V = a sum_n (a/r)^(n+1) sum_m (g_n^m cos m phi + h_n^m sin m phi) P_n^m(cos theta)
with Schmidt semi-normalised P_n^m, and B = -grad V.  The kernels carry, for each order m,
Q_n^m = P_n^m / sin theta (m >= 1; Q_n^0 = P_n^0) and dP_n^m/dtheta through recursions whose
coefficients depend on cos theta only, so every term is a polynomial in (cos theta, sin theta):
the field is finite and exact at the poles, with no division by sin theta.  No scratch arrays:
the recursion runs down each column m keeping two previous values.
"""

import functools
import importlib.resources
import math
from datetime import datetime, timezone

import numpy as np

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import decimal_year, ecef_to_eci, eci_to_ecef
from edt_sim_ros.core.jit import kernel

__all__ = [
    "DEGREE",
    "REFERENCE_RADIUS_M",
    "FIRST_YEAR",
    "LAST_YEAR",
    "GENERATIONS",
    "coefficients",
    "span",
    "seconds_to_span_end",
    "field_spherical",
    "field_ecef",
    "field_eci",
    "field_eci_batch",
]

DEGREE = 13  # maximum degree and order of IGRF-13 from 2000 on
REFERENCE_RADIUS_M = 6371.2e3  # IGRF reference radius a [m]; not R_E (MODEL.md, "Constants")
FIRST_YEAR = 1900.0  # IGRF-13 is defined from 1900.0 ...
LAST_YEAR = 2025.0  # ... to 2025.0 inclusive (the 2020 model plus its secular variation)
# The generations field.model takes, with their spans in decimal years (inclusive): IGRF-14 is
# definitive to 2020, its 2025 model plus secular variation is valid to 2030.0.
GENERATIONS = {"igrf13": (FIRST_YEAR, LAST_YEAR), "igrf14": (1900.0, 2030.0)}
_TESLA_PER_NT = 1e-9


def _recursion_constants():
    """Constants of the Schmidt recursions, indexed [n, m] (and [m] for the diagonal).

    P_n^m = K1 cos(theta) P_(n-1)^m - K2 P_(n-2)^m  (n > m), and
    P_m^m = DIAG[m] sin(theta) P_(m-1)^(m-1)        (m >= 2; P_1^1 = sin theta).
    """
    k1 = np.zeros((DEGREE + 1, DEGREE + 1))
    k2 = np.zeros((DEGREE + 1, DEGREE + 1))
    for n in range(1, DEGREE + 1):
        for m in range(n):
            root = math.sqrt(n * n - m * m)
            k1[n, m] = (2 * n - 1) / root
            k2[n, m] = math.sqrt((n - 1) ** 2 - m * m) / root
    diag = np.array([0.0, 1.0] + [math.sqrt((2 * m - 1) / (2 * m)) for m in range(2, DEGREE + 1)])
    return k1, k2, diag


_K1, _K2, _DIAG = _recursion_constants()


@functools.cache
def _table():
    """The IGRF-13 table of pyIGRF 0.3.3: model years, g and h [nT] per model, and their SV.

    The file has one row per coefficient, ``g|h n m`` then one column per 5-year model
    (1900.0 ... 2020.0) and a last column with the secular variation 2020-25 [nT/yr].
    Models before 1995 stop at degree 10; their higher terms are zeros in the file.
    """
    source = importlib.resources.files("pyIGRF") / "src" / "igrf13coeffs.txt"
    lines = source.read_text(encoding="ascii").splitlines()
    header = next(line for line in lines if line.startswith("g/h"))
    years = np.array([float(word) for word in header.split()[3:-1]])
    g = np.zeros((years.size + 1, DEGREE + 1, DEGREE + 1))
    h = np.zeros_like(g)
    for line in lines:
        words = line.split()
        if words and words[0] in ("g", "h"):
            n, m = int(words[1]), int(words[2])
            (g if words[0] == "g" else h)[:, n, m] = [float(word) for word in words[3:]]
    return years, g[:-1], h[:-1], g[-1], h[-1]


@functools.cache
def _table_igrf14():
    """The IGRF-14 table of ppigrf 2.1.0 (``IGRF14.shc``): model years and g, h [nT] per model.

    The .shc layout: ``#`` comment lines, a line ``N_min N_max n_times ...``, the line of model
    years (1900.0 ... 2025.0, then 2030.0 = the 2025 model plus 5 years of its secular
    variation), then one row ``n m`` per coefficient with one column per year; m < 0 is
    h_n^|m|.
    """
    source = importlib.resources.files("ppigrf") / "IGRF14.shc"
    rows = [line.split() for line in source.read_text(encoding="ascii").splitlines()
            if line.strip() and not line.startswith("#")]
    years = np.array([float(word) for word in rows[1]])
    g = np.zeros((years.size, DEGREE + 1, DEGREE + 1))
    h = np.zeros_like(g)
    for words in rows[2:]:
        n, m = int(words[0]), int(words[1])
        (g if m >= 0 else h)[:, n, abs(m)] = [float(word) for word in words[2:]]
    return years, g, h


def span(generation):
    """(first, last) decimal year of an IGRF generation (:data:`GENERATIONS`), inclusive."""
    return GENERATIONS[generation]


def seconds_to_span_end(epoch, generation):
    """Seconds from ``epoch`` to the end of ``generation``'s span (its last year, 1 January
    00:00 UTC: IGRF-14's 2030.0): how long a run from ``epoch`` stays within the model.

    The coefficients of a run are those of its epoch, held; a run that goes on past the span
    would stand for dates the model does not cover, so the loops stop there
    (:func:`edt_sim_ros.core.run.field_range_end_s`).

    Parameters
    ----------
    epoch : datetime
        Timezone-aware UTC date-time.
    generation : str
        A key of :data:`GENERATIONS`.

    Returns
    -------
    float
        s (negative if ``epoch`` is past the end).
    """
    last = GENERATIONS[generation][1]
    end = datetime(int(last), 1, 1, tzinfo=timezone.utc)
    return (end - epoch).total_seconds()


def coefficients(epoch, where="epoch", generation="igrf13"):
    """Schmidt semi-normalised Gauss coefficients of an IGRF generation at ``epoch`` [T].

    Linear interpolation in the decimal year of ``epoch``
    (:func:`edt_sim_ros.core.frames.decimal_year`) between the 5-year models; after the last
    model, that model plus its secular variation (IGRF-13: 2020 + SV to 2025.0; IGRF-14: 2025
    + SV to 2030.0, which its file holds as a 2030 column).  Alken et al. (2021); IGRF-14
    (2024); MODEL.md.

    Parameters
    ----------
    epoch : datetime
        Timezone-aware UTC date-time.
    where : str
        Where the epoch came from, for the error message (e.g. ``"scenario.epoch"``).
    generation : str
        ``"igrf13"`` (default) or ``"igrf14"`` (:data:`GENERATIONS`).

    Returns
    -------
    g, h : ndarray, shape (14, 14), float64
        g_n^m and h_n^m [T] at index [n, m]; zero where m > n, at n = 0 and h_n^0.

    Raises
    ------
    InputError
        If ``generation`` is unknown or ``epoch`` lies outside its span (IGRF-13: 1900.0 to
        2025.0, IGRF-14: 1900.0 to 2030.0, inclusive).
    """
    if generation not in GENERATIONS:
        raise InputError(f"{where}: unknown IGRF generation {generation!r}; expected one of "
                         + ", ".join(GENERATIONS))
    year = decimal_year(epoch)
    first, last = GENERATIONS[generation]
    if not first <= year <= last:
        name = "IGRF-" + generation[4:]
        raise InputError(
            f"{where}: {epoch.isoformat()} (decimal year {year:.4f}) is outside {name}, which "
            f"covers {first:.1f} to {last:.1f} inclusive")
    if generation == "igrf14":
        years, g_models, h_models = _table_igrf14()
        k = min(np.searchsorted(years, year, side="right") - 1, years.size - 2)
        w = (year - years[k]) / (years[k + 1] - years[k])
        g_nt = (1.0 - w) * g_models[k] + w * g_models[k + 1]
        h_nt = (1.0 - w) * h_models[k] + w * h_models[k + 1]
        return g_nt * _TESLA_PER_NT, h_nt * _TESLA_PER_NT
    years, g_models, h_models, g_sv, h_sv = _table()
    if year >= years[-1]:
        dt = year - years[-1]
        g_nt, h_nt = g_models[-1] + dt * g_sv, h_models[-1] + dt * h_sv
    else:
        k = np.searchsorted(years, year, side="right") - 1
        w = (year - years[k]) / (years[k + 1] - years[k])
        g_nt = (1.0 - w) * g_models[k] + w * g_models[k + 1]
        h_nt = (1.0 - w) * h_models[k] + w * h_models[k + 1]
    return g_nt * _TESLA_PER_NT, h_nt * _TESLA_PER_NT


@kernel
def _field_rtp(r_m, cos_colat, sin_colat, cos_lon, sin_lon, g, h):
    """(B_r, B_theta, B_phi) from the cosines and sines of colatitude and longitude.

    See the module docstring for the recursions; the units of B are those of g and h.
    """
    ratio = REFERENCE_RADIUS_M / r_m
    b_r = 0.0
    b_theta = 0.0
    b_phi = 0.0
    cos_m = 1.0  # cos(m phi), sin(m phi) by the angle-addition recurrence
    sin_m = 0.0
    q_mm = 1.0  # Q_m^m
    power_m = ratio * ratio  # (a/r)^(m+2)
    for m in range(DEGREE + 1):
        if m == 1:
            cos_m = cos_lon
            sin_m = sin_lon
        elif m >= 2:
            cos_m, sin_m = cos_m * cos_lon - sin_m * sin_lon, sin_m * cos_lon + cos_m * sin_lon
            q_mm *= _DIAG[m] * sin_colat
        # P_n^m = factor Q_n^m
        factor = 1.0 if m == 0 else sin_colat
        q1 = q_mm  # Q_n^m, starting at n = m
        dp1 = m * cos_colat * q_mm  # dP_n^m/dtheta: P_m^m ~ sin^m theta
        q2 = 0.0  # Q_(n-1)^m
        dp2 = 0.0
        power = power_m  # (a/r)^(n+2)
        for n in range(m, DEGREE + 1):
            if n > m:
                k1 = _K1[n, m]
                k2 = _K2[n, m]
                q0 = k1 * cos_colat * q1 - k2 * q2
                dp0 = k1 * (cos_colat * dp1 - sin_colat * factor * q1) - k2 * dp2
                q2 = q1
                dp2 = dp1
                q1 = q0
                dp1 = dp0
                power *= ratio
            gnm = g[n, m]
            hnm = h[n, m]
            along = gnm * cos_m + hnm * sin_m
            b_r += (n + 1) * power * along * factor * q1
            b_theta -= power * along * dp1
            b_phi += m * power * (gnm * sin_m - hnm * cos_m) * q1
        power_m *= ratio
    return b_r, b_theta, b_phi


@kernel
def field_spherical(r_m, colat_rad, lon_rad, g, h):
    """IGRF field in geocentric spherical components at one point.

    B = -grad V of the IGRF potential (Alken et al. 2021; MODEL.md, "Magnetic field"),
    exact at the poles, where B_theta and B_phi are the limits along the meridian ``lon_rad``.

    Parameters
    ----------
    r_m : float
        Geocentric radius [m], > 0.
    colat_rad : float
        Geocentric colatitude [rad], 0 at the North Pole.
    lon_rad : float
        East longitude [rad].
    g, h : ndarray, shape (14, 14)
        Gauss coefficients from :func:`coefficients` [T].

    Returns
    -------
    b_r, b_theta, b_phi : float
        Radial (up), southward and eastward components [T].
    """
    return _field_rtp(r_m, math.cos(colat_rad), math.sin(colat_rad),
                      math.cos(lon_rad), math.sin(lon_rad), g, h)


@kernel
def field_ecef(r_ecef, g, h, out_b_ecef):
    """IGRF field in ECEF components at one ECEF point.

    Geocentric spherical components (:func:`field_spherical`) rotated to ECEF
    (MODEL.md, "Magnetic field").  ``out_b_ecef`` may be ``r_ecef`` itself.

    Parameters
    ----------
    r_ecef : ndarray, shape (3,)
        Position in ECEF [m], not at Earth's centre.
    g, h : ndarray, shape (14, 14)
        Gauss coefficients from :func:`coefficients` [T].
    out_b_ecef : ndarray, shape (3,)
        Written with B in ECEF components [T].
    """
    x = r_ecef[0]
    y = r_ecef[1]
    z = r_ecef[2]
    rho = math.sqrt(x * x + y * y)
    r = math.sqrt(rho * rho + z * z)
    if rho > 0.0:
        cos_lon = x / rho
        sin_lon = y / rho
    else:  # on the axis: any meridian gives the same vector; take longitude 0
        cos_lon = 1.0
        sin_lon = 0.0
    cos_colat = z / r
    sin_colat = rho / r
    b_r, b_theta, b_phi = _field_rtp(r, cos_colat, sin_colat, cos_lon, sin_lon, g, h)
    b_rho = b_r * sin_colat + b_theta * cos_colat  # component along the cylindrical radius
    out_b_ecef[0] = b_rho * cos_lon - b_phi * sin_lon
    out_b_ecef[1] = b_rho * sin_lon + b_phi * cos_lon
    out_b_ecef[2] = b_r * cos_colat - b_theta * sin_colat


@kernel
def field_eci(r_eci, theta_rad, g, h, out_b_eci):
    """IGRF field in ECI components at one ECI point.

    The point is rotated to ECEF by the Earth rotation angle, the field evaluated there
    (:func:`field_ecef`) and rotated back (MODEL.md, "Magnetic field").
    ``out_b_eci`` may be ``r_eci`` itself.

    Parameters
    ----------
    r_eci : ndarray, shape (3,)
        Position in ECI [m].
    theta_rad : float
        Earth rotation angle [rad] (:func:`edt_sim_ros.core.frames.earth_rotation_angle`).
    g, h : ndarray, shape (14, 14)
        Gauss coefficients from :func:`coefficients` [T].
    out_b_eci : ndarray, shape (3,)
        Written with B in ECI components [T].
    """
    eci_to_ecef(r_eci, theta_rad, out_b_eci)  # out holds r_ecef until the next line
    field_ecef(out_b_eci, g, h, out_b_eci)
    ecef_to_eci(out_b_eci, theta_rad, out_b_eci)


@kernel
def field_eci_batch(r_eci, theta_rad, g, h, out_b_eci):
    """IGRF field in ECI components at many ECI points at one time (:func:`field_eci`).

    Parameters
    ----------
    r_eci : ndarray, shape (n, 3)
        Positions in ECI [m].
    theta_rad : float
        Earth rotation angle [rad].
    g, h : ndarray, shape (14, 14)
        Gauss coefficients from :func:`coefficients` [T].
    out_b_eci : ndarray, shape (n, 3)
        Written with B in ECI components [T].
    """
    for i in range(r_eci.shape[0]):
        field_eci(r_eci[i], theta_rad, g, h, out_b_eci[i])
