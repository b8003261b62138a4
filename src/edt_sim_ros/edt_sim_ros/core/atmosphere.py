"""Aerodynamic drag of a co-rotating atmosphere on the end bodies and the tether
(``environment.atmosphere``; issue 18).

Drag of a body of drag area C_D A (Vallado, Fundamentals of Astrodynamics and Applications,
4th ed., eq. 8-28), with the velocity relative to an atmosphere that turns with the Earth,
v_rel = v - omega_E z_hat x r:

    F = -1/2 rho C_D A |v_rel| v_rel.

Drag of a tether element (nodes e, e + 1, midpoint density and velocity): the cross-flow
principle on a cylinder, only the velocity normal to the element counts,
v_n = v_rel - (v_rel . t) t with t the element's unit tangent, and the projected area is the
element length times the mean width of the section over its roll angle, which is its perimeter
over pi (Cauchy's mean-width formula: d for a round wire, 2 (w + t) / pi for a tape whose roll
the model does not follow):

    F_e = -1/2 rho C_D (p / pi) l_e |v_n| v_n,  half on each node (linear shape functions and
    a load uniform over the element).

Densities: ``exponential``, rho = rho_0 exp(-(h - h_0) / H) with h = |r| - R_E (the spherical
atmosphere of King-Hele's theory, for the decay test); ``msis``, NRLMSIS 2.1 through pymsis,
computed once at scenario load on a (UT, geodetic latitude, longitude, altitude) grid of the
epoch's day and interpolated linearly in log rho (pymsis costs ~10 us per point from Python,
far too slow per step), kept in the cache of :func:`edt_sim_ros.core.ionosphere.cache_dir`.
"""

import math
import os
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.ionosphere import cache_dir, geodetic
from edt_sim_ros.core.jit import kernel

__all__ = ["ATMOSPHERES", "Atmosphere", "NO_ATMOSPHERE", "build_msis_grid", "density",
           "drag_forces", "no_atmosphere"]

NONE = 0
EXPONENTIAL = 1
MSIS = 2
ATMOSPHERES = {"none": NONE, "exponential": EXPONENTIAL, "msis": MSIS}
AP_RANGE = (0.0, 400.0)  # the daily planetary index Ap is defined on 0-400
# MSIS grid: UT, latitude, longitude, altitude steps and the altitude span, km
# (accuracy against pymsis called directly: tests/test_atmosphere.py)
MSIS_UT_STEP_H = 1.0
MSIS_LAT_STEP_DEG = 5.0
MSIS_LON_STEP_DEG = 15.0
MSIS_ALT_STEP_KM = 10.0
MSIS_ALT_RANGE_KM = (90.0, 1500.0)


class Atmosphere(NamedTuple):
    """What the drag kernels need (SI units unless named otherwise)."""

    model: int  # NONE, EXPONENTIAL or MSIS
    body_drag_area_m2: np.ndarray  # (2,) C_D A of the main satellite (node 0) and the sub
    tether_drag_width_m: float  # C_D p / pi of the tether section, m (0: no tether drag)
    earth_rotation_rad_s: float  # omega_E: the atmosphere co-rotates
    earth_radius_m: float  # R_E, the exponential model's altitude datum (sphere)
    reference_density_kg_m3: float  # exponential: rho_0
    reference_altitude_m: float  # exponential: h_0
    scale_height_m: float  # exponential: H
    gmst_epoch_rad: float  # GMST at t = 0, rad (MSIS: ECEF of a point)
    epoch_ut_h: float  # UT of t = 0 in the grid's day, h
    log_density: np.ndarray  # MSIS: (n_ut, n_lat, n_lon, n_alt) ln(rho / (kg/m^3))
    axes: np.ndarray  # MSIS: ut0_h, ut_step_h, lat0, lat_step, lon0, lon_step, alt0, alt_step
    update_period_s: float = 0.0  # the drag is held this long once computed, s (0: every step)


def no_atmosphere():
    """The record of a run without drag (numba needs one of the same type)."""
    return Atmosphere(NONE, np.zeros(2), 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0,
                      np.zeros((1, 1, 1, 2)), np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0]))


NO_ATMOSPHERE = no_atmosphere()


def build_msis_grid(epoch, f107_sfu, f107a_sfu, ap):
    """ln(rho) of NRLMSIS 2.1 (pymsis) on the grid of ``epoch``'s UTC day, and its axes.

    Parameters
    ----------
    epoch : datetime
        Timezone-aware UTC date-time.
    f107_sfu, f107a_sfu : float
        Daily and 81-day mean F10.7, sfu.
    ap : float
        Daily Ap, in :data:`AP_RANGE` (all seven of MSIS's Ap inputs take it).

    Returns
    -------
    log_density : ndarray, shape (n_ut, n_lat, n_lon, n_alt)
    axes : ndarray, shape (8,)

    Raises
    ------
    InputError
        Ap outside its range.
    """
    if not AP_RANGE[0] <= ap <= AP_RANGE[1]:
        raise InputError(f"environment.ap = {ap:g}: must be in [{AP_RANGE[0]:g}, "
                         f"{AP_RANGE[1]:g}]")
    import pymsis

    axes = np.array([0.0, MSIS_UT_STEP_H, -90.0, MSIS_LAT_STEP_DEG, -180.0, MSIS_LON_STEP_DEG,
                     MSIS_ALT_RANGE_KM[0], MSIS_ALT_STEP_KM])
    path = cache_dir() / (f"msis21_{pymsis.__version__}_{epoch.date().isoformat()}_"
                          f"{f107_sfu!r}_{f107a_sfu!r}_{ap!r}.npy")
    try:
        return np.load(path), axes
    except (OSError, ValueError):
        pass
    ut_h = np.arange(0.0, 24.0, MSIS_UT_STEP_H)
    day = np.datetime64(epoch.date().isoformat())
    dates = day + (ut_h * 3600).astype("timedelta64[s]")
    lat = np.arange(-90.0, 90.0 + 1e-9, MSIS_LAT_STEP_DEG)
    lon = np.arange(-180.0, 180.0, MSIS_LON_STEP_DEG)
    alt = np.arange(MSIS_ALT_RANGE_KM[0], MSIS_ALT_RANGE_KM[1] + 1e-9, MSIS_ALT_STEP_KM)
    n = ut_h.size
    rho = pymsis.calculate(dates, lon, lat, alt, f107s=np.full(n, f107_sfu),
                           f107as=np.full(n, f107a_sfu), aps=np.full((n, 7), ap),
                           version=2.1)[..., 0]  # (ut, lon, lat, alt)
    log_density = np.ascontiguousarray(np.log(np.swapaxes(rho, 1, 2)))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.partial")
        with open(partial, "wb") as stream:
            np.save(stream, log_density)
        os.replace(partial, path)
    except OSError:
        pass
    return log_density, axes


@kernel
def _msis_density(atm, x_ecef, y_ecef, z_ecef, ut_h):
    """Quadrilinear interpolation of ln(rho) at an ECEF point and UT, kg/m^3."""
    lat, lon, alt = geodetic(x_ecef, y_ecef, z_ecef)
    table = atm.log_density
    ax = atm.axes
    n_t, n_lat, n_lon, n_alt = table.shape
    ft = ((ut_h - ax[0]) / ax[1]) % n_t
    it = min(int(ft), n_t - 1)
    wt = ft - it
    fl = min(max((lat - ax[2]) / ax[3], 0.0), n_lat - 1.0)
    il = min(int(fl), n_lat - 2)
    wl = fl - il
    fo = ((lon - ax[4]) / ax[5]) % n_lon
    io = min(int(fo), n_lon - 1)
    wo = fo - io
    fa = min(max((alt - ax[6]) / ax[7], 0.0), n_alt - 1.0)
    ia = min(int(fa), n_alt - 2)
    wa = fa - ia
    value = 0.0
    for a in range(2):
        ta = (it + a) % n_t
        w_a = wt if a == 1 else 1.0 - wt
        for b in range(2):
            w_ab = w_a * (wl if b == 1 else 1.0 - wl)
            for c in range(2):
                oc = (io + c) % n_lon
                w_abc = w_ab * (wo if c == 1 else 1.0 - wo)
                value += w_abc * ((1.0 - wa) * table[ta, il + b, oc, ia]
                                  + wa * table[ta, il + b, oc, ia + 1])
    return math.exp(value)


@kernel
def _density(atm, x_eci, y_eci, z_eci, cos_theta, sin_theta, ut_h):
    """:func:`density` with the Earth's rotation angle's cosine and sine and the UT (h) given
    (:func:`drag_forces` computes them once for all its points)."""
    if atm.model == EXPONENTIAL:
        height = math.sqrt(x_eci * x_eci + y_eci * y_eci + z_eci * z_eci) - atm.earth_radius_m
        return atm.reference_density_kg_m3 * math.exp(
            -(height - atm.reference_altitude_m) / atm.scale_height_m)
    if atm.model == MSIS:
        return _msis_density(atm, cos_theta * x_eci + sin_theta * y_eci,
                             cos_theta * y_eci - sin_theta * x_eci, z_eci, ut_h)
    return 0.0


@kernel
def density(atm, x_eci, y_eci, z_eci, t_s):
    """Neutral mass density at an ECI point (m) and time since the epoch (s), kg/m^3."""
    theta = atm.gmst_epoch_rad + atm.earth_rotation_rad_s * t_s
    return _density(atm, x_eci, y_eci, z_eci, math.cos(theta), math.sin(theta),
                    atm.epoch_ut_h + t_s / 3600.0)


@kernel
def _body_drag(atm, pos, vel, k, drag_area_m2, cos_theta, sin_theta, ut_h, out):
    """Add -1/2 rho C_D A |v_rel| v_rel of node k to out[k] (module docstring)."""
    rho = _density(atm, pos[k, 0], pos[k, 1], pos[k, 2], cos_theta, sin_theta, ut_h)
    vx = vel[k, 0] + atm.earth_rotation_rad_s * pos[k, 1]
    vy = vel[k, 1] - atm.earth_rotation_rad_s * pos[k, 0]
    vz = vel[k, 2]
    scale = -0.5 * rho * drag_area_m2 * math.sqrt(vx * vx + vy * vy + vz * vz)
    out[k, 0] += scale * vx
    out[k, 1] += scale * vy
    out[k, 2] += scale * vz


@kernel
def drag_forces(atm, pos, vel, t_s, out):
    """Generalised nodal drag forces, N, ECI, written to ``out`` (module docstring).

    Parameters
    ----------
    atm : Atmosphere
    pos, vel : ndarray, shape (n_nodes, 3)
        Node positions (m) and inertial velocities (m/s), ECI; node 0 is the main satellite,
        the last node the sub-satellite; the elements join consecutive nodes (the dumbbell's
        rod is one element).
    t_s : float
        Time since the epoch, s.
    out : ndarray, shape (n_nodes, 3)
        Written, N.
    """
    n = pos.shape[0]
    for k in range(n):
        for j in range(3):
            out[k, j] = 0.0
    if atm.model == NONE:
        return
    theta = atm.gmst_epoch_rad + atm.earth_rotation_rad_s * t_s
    cos_theta = math.cos(theta)
    sin_theta = math.sin(theta)
    ut_h = atm.epoch_ut_h + t_s / 3600.0
    _body_drag(atm, pos, vel, 0, atm.body_drag_area_m2[0], cos_theta, sin_theta, ut_h, out)
    _body_drag(atm, pos, vel, n - 1, atm.body_drag_area_m2[1], cos_theta, sin_theta, ut_h, out)
    if atm.tether_drag_width_m == 0.0:
        return
    omega = atm.earth_rotation_rad_s
    for e in range(n - 1):
        mx = 0.5 * (pos[e, 0] + pos[e + 1, 0])
        my = 0.5 * (pos[e, 1] + pos[e + 1, 1])
        mz = 0.5 * (pos[e, 2] + pos[e + 1, 2])
        vx = 0.5 * (vel[e, 0] + vel[e + 1, 0]) + omega * my
        vy = 0.5 * (vel[e, 1] + vel[e + 1, 1]) - omega * mx
        vz = 0.5 * (vel[e, 2] + vel[e + 1, 2])
        tx = pos[e + 1, 0] - pos[e, 0]
        ty = pos[e + 1, 1] - pos[e, 1]
        tz = pos[e + 1, 2] - pos[e, 2]
        length = math.sqrt(tx * tx + ty * ty + tz * tz)
        tx /= length
        ty /= length
        tz /= length
        along = vx * tx + vy * ty + vz * tz
        nx = vx - along * tx
        ny = vy - along * ty
        nz = vz - along * tz
        rho = _density(atm, mx, my, mz, cos_theta, sin_theta, ut_h)
        half = -0.25 * rho * atm.tether_drag_width_m * length * math.sqrt(
            nx * nx + ny * ny + nz * nz)
        out[e, 0] += half * nx
        out[e, 1] += half * ny
        out[e, 2] += half * nz
        out[e + 1, 0] += half * nx
        out[e + 1, 1] += half * ny
        out[e + 1, 2] += half * nz
