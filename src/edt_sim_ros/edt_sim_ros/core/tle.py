"""The initial orbit from a two-line element set (``orbit.tle_line1``, ``orbit.tle_line2``;
issue 18), through the sgp4 package (Vallado, Crawford, Hujsak and Kelso, "Revisiting
Spacetrack Report #3", AIAA 2006-6753).

SGP4 propagates the TLE to the scenario's epoch (``electro.epoch``, t = 0) and gives the
position and velocity in TEME, the frame whose rotation by GMST (IAU-1982) is the Earth-fixed
one: that is this simulator's ECI (MODEL.md "Frames and time", core/frames.py), so the state
needs no rotation.  The osculating elements of that state (with the scenario's mu) then place
the main satellite exactly there (core/initial_state.py), the tether along its local vertical.
"""

import math
from datetime import timezone

import numpy as np

from edt_sim_ros.core.errors import InputError

__all__ = ["check_tle_line", "orbit_from_tle"]


def _checksum(line):
    """The TLE checksum of the first 68 characters: digits count, '-' counts 1, modulo 10."""
    return sum(int(c) if c.isdigit() else c == "-" for c in line[:68]) % 10


def check_tle_line(number):
    """A validator for TLE line ``number`` (1 or 2): None when it is well formed (or empty,
    the key unused), else what is allowed."""
    def check(value):
        if value == "":
            return None
        if len(value) != 69 or not value.startswith(f"{number} "):
            return f"must be a TLE line {number}: 69 characters starting with '{number} '"
        if not value[68].isdigit() or int(value[68]) != _checksum(value):
            return (f"fails its checksum: the last digit is {value[68]!r}, the sum of the "
                    f"others is {_checksum(value)} (mod 10)")
        return None
    return check


def orbit_from_tle(line1, line2, epoch, mu_m3_s2):
    """Osculating elements of a TLE's SGP4 state at ``epoch``.

    Parameters
    ----------
    line1, line2 : str
        The two lines (checked by :func:`check_tle_line`).
    epoch : datetime
        Timezone-aware UTC date-time to propagate to.
    mu_m3_s2 : float
        Gravitational parameter the elements are computed with, m^3/s^2.

    Returns
    -------
    dict
        ``radius_m`` (|r|, m), ``eccentricity``, ``inclination_rad``, ``raan_rad``,
        ``argument_of_perigee_rad``, ``true_anomaly_rad`` (Curtis, Algorithm 4.2), and
        ``r_eci_m``, ``v_eci_mps`` (the SGP4 state, TEME = this simulator's ECI).

    Raises
    ------
    InputError
        The lines do not parse, or SGP4 fails at the epoch (its message).
    """
    from sgp4.api import SGP4_ERRORS, Satrec, jday

    try:
        satellite = Satrec.twoline2rv(line1, line2)
    except (ValueError, IndexError) as error:
        raise InputError(f"orbit.tle_line1/2: the TLE does not parse ({error})") from None
    utc = epoch.astimezone(timezone.utc)
    jd, fraction = jday(utc.year, utc.month, utc.day, utc.hour, utc.minute,
                        utc.second + utc.microsecond * 1e-6)
    code, r_km, v_km_s = satellite.sgp4(jd, fraction)
    if code != 0:
        raise InputError(f"orbit.tle_line1/2: SGP4 fails at electro.epoch = {utc.isoformat()}: "
                         f"{SGP4_ERRORS.get(code, code)}")
    r = np.array(r_km) * 1e3
    v = np.array(v_km_s) * 1e3
    h = np.cross(r, v)
    node = np.cross([0.0, 0.0, 1.0], h)
    e_vec = ((v @ v - mu_m3_s2 / np.linalg.norm(r)) * r - (r @ v) * v) / mu_m3_s2
    e = float(np.linalg.norm(e_vec))
    inclination = math.acos(h[2] / np.linalg.norm(h))
    node_norm = np.linalg.norm(node)
    raan = math.atan2(node[1], node[0]) if node_norm > 0 else 0.0
    n_hat = node / node_norm if node_norm > 0 else np.array([1.0, 0.0, 0.0])
    m_hat = np.cross(h / np.linalg.norm(h), n_hat)  # 90 deg ahead of the node, in the plane
    latitude_arg = math.atan2(r @ m_hat, r @ n_hat)  # u = omega + nu
    perigee = math.atan2(e_vec @ m_hat, e_vec @ n_hat) if e > 0 else 0.0
    return {"radius_m": float(np.linalg.norm(r)), "eccentricity": e,
            "inclination_rad": inclination, "raan_rad": raan % (2 * math.pi),
            "argument_of_perigee_rad": perigee % (2 * math.pi),
            "true_anomaly_rad": (latitude_arg - perigee) % (2 * math.pi),
            "r_eci_m": r, "v_eci_mps": v}
