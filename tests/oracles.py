"""Independent reference computations shared by several tests (not our code under test)."""

import math

import numpy as np
import pyIGRF
from scipy.spatial.transform import Rotation

from edt_sim_ros.core.frames import decimal_year


def pyigrf_b_eci(r_eci, theta_rad, epoch):
    """IGRF-13 field (T) at ECI points (n, 3) from pyIGRF 0.3.3, rotated by scipy (oracle)."""
    r_eci = np.atleast_2d(r_eci)
    to_eci = Rotation.from_euler("z", theta_rad)
    r_ecef = to_eci.inv().apply(r_eci)
    x, y, z = r_ecef.T
    radius = np.linalg.norm(r_ecef, axis=1)
    colat = np.arccos(z / radius)
    lon = np.arctan2(y, x)
    north, east, down = np.array([
        pyIGRF.calculate.igrf12syn(decimal_year(epoch), 2, r / 1e3, 90.0 - math.degrees(c),
                                   math.degrees(p))[:3]
        for r, c, p in zip(radius, colat, lon)]).T
    e_r = np.column_stack([np.sin(colat) * np.cos(lon), np.sin(colat) * np.sin(lon), np.cos(colat)])
    e_theta = np.column_stack([np.cos(colat) * np.cos(lon), np.cos(colat) * np.sin(lon),
                               -np.sin(colat)])
    e_phi = np.column_stack([-np.sin(lon), np.cos(lon), np.zeros_like(lon)])
    b_ecef_nt = -down[:, None] * e_r - north[:, None] * e_theta + east[:, None] * e_phi
    return to_eci.apply(b_ecef_nt) * 1e-9


def king_hele_circular_decay_m(a0_m, t_s, mu_m3_s2, rho_a0_kg_m3, scale_height_m,
                               ballistic_m2_kg, rotation_factor=1.0):
    """a(t) - a0 of a circular orbit in an exponential atmosphere, m (oracle).

    King-Hele, Satellite Orbits in an Atmosphere (Blackie 1987), ch. 4: for e = 0 the orbit
    stays circular and da/dt = -F delta sqrt(mu a) rho(a), delta = C_D A / m (``ballistic``),
    F = (1 - omega_E a cos i / v)^2 the atmosphere's rotation factor, rho(a) = rho(a0)
    exp(-(a - a0) / H); with sqrt(a) held at a0 over the decay,
    exp((a - a0) / H) = 1 - F delta sqrt(mu a0) rho(a0) t / H.
    """
    return scale_height_m * math.log(1.0 - rotation_factor * ballistic_m2_kg
                                     * math.sqrt(mu_m3_s2 * a0_m) * rho_a0_kg_m3 * t_s
                                     / scale_height_m)
