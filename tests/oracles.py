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
