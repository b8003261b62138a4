"""Time and the ECI/ECEF frames (MODEL.md, "Frames and time").

ECI has X toward the vernal equinox and Z toward the North Pole; ECEF turns about Z by the
Earth rotation angle theta(t) = GMST(epoch) + omega_E t, with GMST from the IAU-1982 formula
and UT1 taken equal to UTC.  The epoch helpers are plain Python (called once per run); the
rotations are numba kernels for the hot loop.
"""

import math
from datetime import datetime, timezone

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.jit import kernel

__all__ = [
    "OMEGA_EARTH_RAD_S",
    "parse_epoch",
    "julian_date",
    "gmst_rad",
    "decimal_year",
    "earth_rotation_angle",
    "eci_to_ecef",
    "ecef_to_eci",
    "relative_velocity_eci",
]

OMEGA_EARTH_RAD_S = 7.2921159e-5  # rotation rate of ECEF about Z [rad/s] (MODEL.md)

_J2000_UTC = datetime(2000, 1, 1, 12, tzinfo=timezone.utc)  # JD 2451545.0
_JD_J2000 = 2451545.0
_SECONDS_PER_DAY = 86400.0
_DAYS_PER_CENTURY = 36525.0


def parse_epoch(text, where="epoch"):
    """Parse an ISO-8601 UTC date-time such as ``"2024-01-01T00:00:00Z"``.

    Parameters
    ----------
    text : str
        The date-time.  It must carry its time zone (``Z`` or an offset such as ``+00:00``);
        an offset other than zero is converted to UTC.
    where : str
        Where the value came from, for the error message (e.g. ``"scenario.epoch"``).

    Returns
    -------
    datetime
        Timezone-aware, in UTC.

    Raises
    ------
    InputError
        If ``text`` is not an ISO-8601 date-time with a time zone.
    """
    expected = "an ISO-8601 UTC date-time such as 2024-01-01T00:00:00Z"
    try:
        epoch = datetime.fromisoformat(text)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {text!r} is not a date-time; expected {expected}") from None
    if epoch.tzinfo is None:
        raise InputError(f"{where}: {text!r} has no time zone; expected {expected}")
    return epoch.astimezone(timezone.utc)


def _utc(epoch):
    """``epoch`` in UTC; a naive datetime is taken to be UTC already."""
    if epoch.tzinfo is None:
        return epoch.replace(tzinfo=timezone.utc)
    return epoch.astimezone(timezone.utc)


def _days_since_j2000(epoch):
    """Days from J2000.0 (2000-01-01T12:00 UT1) to ``epoch``, exact to the microsecond."""
    return (_utc(epoch) - _J2000_UTC).total_seconds() / _SECONDS_PER_DAY


def julian_date(epoch):
    """Julian date of ``epoch`` [days], UT1 taken equal to UTC.

    Parameters
    ----------
    epoch : datetime
        Timezone-aware (a naive datetime is taken as UTC).

    Returns
    -------
    float
        Julian date [days]; 2000-01-01T12:00:00Z is 2451545.0.
    """
    return _JD_J2000 + _days_since_j2000(epoch)


def gmst_rad(epoch):
    """Greenwich mean sidereal time of ``epoch`` [rad], in [0, 2 pi).

    IAU-1982 formula (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
    eq. 3-47), with T the Julian centuries of UT1 (= UTC here) from J2000.0::

        GMST [s] = 67310.54841 + (876600 h + 8640184.812866 s) T + 0.093104 T^2 - 6.2e-6 T^3

    Parameters
    ----------
    epoch : datetime
        Timezone-aware (a naive datetime is taken as UTC).

    Returns
    -------
    float
        GMST [rad].
    """
    t = _days_since_j2000(epoch) / _DAYS_PER_CENTURY
    seconds = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * t + 0.093104 * t**2 - 6.2e-6 * t**3
    return (seconds % _SECONDS_PER_DAY) / _SECONDS_PER_DAY * 2.0 * math.pi


def decimal_year(epoch):
    """Decimal year of ``epoch``: the year plus the elapsed fraction of that calendar year.

    2024-07-02T00:00:00Z (day 183 of the 366 of 2024) is 2024 + 183/366.  IGRF's coefficients
    are interpolated in this variable.

    Parameters
    ----------
    epoch : datetime
        Timezone-aware (a naive datetime is taken as UTC).

    Returns
    -------
    float
        Decimal year [yr].
    """
    epoch = _utc(epoch)
    start = datetime(epoch.year, 1, 1, tzinfo=timezone.utc)
    end = datetime(epoch.year + 1, 1, 1, tzinfo=timezone.utc)
    return epoch.year + (epoch - start) / (end - start)


@kernel
def earth_rotation_angle(gmst_epoch_rad, t_s):
    """Earth rotation angle theta(t) = GMST(epoch) + omega_E t [rad], wrapped to [0, 2 pi).

    MODEL.md, "Frames and time".

    Parameters
    ----------
    gmst_epoch_rad : float
        GMST at the epoch [rad] (:func:`gmst_rad`).
    t_s : float
        Time since the epoch [s].

    Returns
    -------
    float
        theta [rad].
    """
    return (gmst_epoch_rad + OMEGA_EARTH_RAD_S * t_s) % (2.0 * math.pi)


@kernel
def eci_to_ecef(vec_eci, theta_rad, out_ecef):
    """Rotate a vector from ECI to ECEF components: out = R3(theta) vec.

    MODEL.md, "Frames and time".  ``out_ecef`` may be ``vec_eci`` itself.

    Parameters
    ----------
    vec_eci : ndarray, shape (3,)
        Vector in ECI components (any unit).
    theta_rad : float
        Earth rotation angle [rad] (:func:`earth_rotation_angle`).
    out_ecef : ndarray, shape (3,)
        Written with the vector in ECEF components (same unit).
    """
    c = math.cos(theta_rad)
    s = math.sin(theta_rad)
    x = vec_eci[0]
    y = vec_eci[1]
    out_ecef[0] = c * x + s * y
    out_ecef[1] = -s * x + c * y
    out_ecef[2] = vec_eci[2]


@kernel
def ecef_to_eci(vec_ecef, theta_rad, out_eci):
    """Rotate a vector from ECEF to ECI components: out = R3(-theta) vec.

    MODEL.md, "Frames and time".  ``out_eci`` may be ``vec_ecef`` itself.

    Parameters
    ----------
    vec_ecef : ndarray, shape (3,)
        Vector in ECEF components (any unit).
    theta_rad : float
        Earth rotation angle [rad] (:func:`earth_rotation_angle`).
    out_eci : ndarray, shape (3,)
        Written with the vector in ECI components (same unit).
    """
    c = math.cos(theta_rad)
    s = math.sin(theta_rad)
    x = vec_ecef[0]
    y = vec_ecef[1]
    out_eci[0] = c * x - s * y
    out_eci[1] = s * x + c * y
    out_eci[2] = vec_ecef[2]


@kernel
def relative_velocity_eci(r_eci, v_eci, out_v_rel_eci):
    """Velocity relative to the co-rotating field and plasma, v_rel = v - omega_E z_hat x r.

    MODEL.md, "EMF, current and Lorentz force".  ``out_v_rel_eci`` may be ``v_eci`` itself.

    Parameters
    ----------
    r_eci : ndarray, shape (3,)
        Position in ECI [m].
    v_eci : ndarray, shape (3,)
        Inertial velocity in ECI [m/s].
    out_v_rel_eci : ndarray, shape (3,)
        Written with v_rel in ECI components [m/s].
    """
    x = r_eci[0]
    y = r_eci[1]
    out_v_rel_eci[0] = v_eci[0] + OMEGA_EARTH_RAD_S * y
    out_v_rel_eci[1] = v_eci[1] - OMEGA_EARTH_RAD_S * x
    out_v_rel_eci[2] = v_eci[2]
