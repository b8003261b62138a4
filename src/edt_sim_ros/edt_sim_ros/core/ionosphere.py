"""The IRI-2020 ionosphere through PyIRI 0.1.7, precomputed once and evaluated in a kernel
(``environment.plasma: iri``; issue 18).

PyIRI (Forsythe et al., "PyIRI: Whole-Globe Approach to the International Reference
Ionosphere Modeling Implemented in Python", Space Weather 21 (2023)) builds the electron
density in two stages: the layer parameters (peak densities NmF2, NmF1, NmE, peak heights
hmF2, hmF1, hmE and thicknesses of the F2, F1 and E layers) on a horizontal grid and in
universal time, from its CCIR and URSI coefficients for the month and the solar input F10.7;
then, at each altitude, a sum of Epstein layers (``PyIRI.main_library.EDP_builder``).

Here :func:`build_iri_grid` calls PyIRI once, at scenario load, for the layer parameters of the
epoch's day on a (UT, geodetic latitude, longitude) grid; :func:`electron_density` interpolates
them (tricubic Catmull-Rom, the peak densities in log; trilinear for F1) and evaluates the
Epstein profile of ``EDP_builder`` at the altitude, exactly as PyIRI does.  The altitude
dependence is therefore PyIRI's own, and the grid only carries the smooth horizontal and
diurnal variation.  No file is read at run time beyond PyIRI's coefficients, which it ships.

Validity: PyIRI's grid is for the epoch's UTC day; a run beyond it sees that day's cycle again
(the monthly coefficients change the profile slowly: from one day to the next by about 1/30
of the difference between two monthly means).  F1 is "absent" (NaN in PyIRI) at night and in
winter; where any grid corner lacks it, the point is taken without it.
"""

import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.jit import kernel

__all__ = ["IriGrid", "build_iri_grid", "cache_dir", "electron_density", "empty_iri_grid",
           "geodetic", "layer_parameters", "profile_density", "F107_RANGE_SFU",
           "LAYER_PARAMETERS"]

# Order of the layer parameters in IriGrid.parameters (EDP_builder's order)
LAYER_PARAMETERS = ("NmF2", "NmF1", "NmE", "hmF2", "hmF1", "hmE", "B_F2_bot", "B_F2_top",
                    "B_F1_bot", "B_E_bot", "B_E_top")
_NM_F2, _NM_F1, _NM_E, _HM_F2, _HM_F1, _HM_E, _B_F2_BOT, _B_F2_TOP, _B_F1_BOT, _B_E_BOT, \
    _B_E_TOP = range(11)
# F10.7 accepted, sfu: the daily index has stayed within about 60-370 over the space age
# (choice; PyIRI interpolates between its solar minimum and maximum coefficients in IG12 and
# extrapolates beyond them)
F107_RANGE_SFU = (60.0, 370.0)
# Grid steps.  Against PyIRI called directly (tests/test_ionosphere.py; 150 random points per
# altitude band, 2024-03-10, F10.7 = 150): max |error| 1.3 % at 250-1000 km, 0.7 % at
# 1000-2000 km, but 4.6 % at 200-250 km (the bottomside, where F1's presence flips between
# grid nodes); 95th percentiles 0.2, 0.1 and 1.0 %.
UT_STEP_H = 0.5
LAT_STEP_DEG = 2.5
LON_STEP_DEG = 5.0

# WGS-84 (NIMA TR8350.2): the ellipsoid PyIRI, pymsis and ppigrf take altitudes above
WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
_WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
_WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
_WGS84_EP2 = _WGS84_E2 / (1.0 - _WGS84_E2)


class IriGrid(NamedTuple):
    """Layer parameters of IRI on a regular (UT, latitude, longitude) grid, in PyIRI's units
    (ln of m^-3 for the peak densities, km for heights and thicknesses), as its EDP formula
    takes them."""

    parameters: np.ndarray  # (n_ut, n_lat, n_lon, 11): log(Nm) for the peaks, km otherwise
    axes: np.ndarray  # (6,) ut0_h, ut_step_h, lat0_deg, lat_step_deg, lon0_deg, lon_step_deg


def empty_iri_grid():
    """A one-point grid of zeros: the record an unused ionosphere carries (numba needs one)."""
    return IriGrid(np.zeros((1, 1, 1, 11)), np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0]))


def build_iri_grid(epoch, f107_sfu, where="environment"):
    """Run PyIRI once for the layer parameters of ``epoch``'s UTC day.

    Parameters
    ----------
    epoch : datetime
        Timezone-aware UTC date-time (its day and month select PyIRI's coefficients).
    f107_sfu : float
        Daily solar radio flux F10.7, sfu (10^-22 W m^-2 Hz^-1), in :data:`F107_RANGE_SFU`.
    where : str
        Prefix of the error message.

    Returns
    -------
    IriGrid

    Raises
    ------
    InputError
        F10.7 outside :data:`F107_RANGE_SFU`.

    Notes
    -----
    One PyIRI call takes 10-20 s on this machine (its ``gamma``): the grid is kept in
    :func:`cache_dir` under a name made of PyIRI's version, the grid steps, the day and
    F10.7, and read from there on the next load of the same day and F10.7.
    """
    low, high = F107_RANGE_SFU
    if not low <= f107_sfu <= high:
        raise InputError(f"{where}.f107_sfu = {f107_sfu:g}: must be in [{low:g}, {high:g}] sfu")
    axes = np.array([0.0, UT_STEP_H, -90.0, LAT_STEP_DEG, -180.0, LON_STEP_DEG])
    import PyIRI

    path = cache_dir() / (f"iri_{PyIRI.__version__}_{UT_STEP_H:g}h_{LAT_STEP_DEG:g}x"
                          f"{LON_STEP_DEG:g}deg_{epoch.date().isoformat()}_{f107_sfu!r}sfu.npy")
    try:
        return IriGrid(np.load(path), axes)
    except (OSError, ValueError):
        pass
    parameters = _run_pyiri(epoch, f107_sfu)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.partial")
        with open(partial, "wb") as stream:
            np.save(stream, parameters)
        os.replace(partial, path)
    except OSError:  # a read-only home: compute again next time
        pass
    return IriGrid(parameters, axes)


def cache_dir():
    """Where computed grids are kept: ``$EDT_CACHE_DIR``, else ``~/.cache/edt_sim_ros``."""
    return Path(os.environ.get("EDT_CACHE_DIR") or Path.home() / ".cache" / "edt_sim_ros")


def _run_pyiri(epoch, f107_sfu):
    """PyIRI's layer parameters of ``epoch``'s day, (n_ut, n_lat, n_lon, 11), log for peaks."""
    import PyIRI
    import PyIRI.main_library as iri

    ut_h = np.arange(0.0, 24.0, UT_STEP_H)
    lat_deg = np.arange(-90.0, 90.0 + 1e-9, LAT_STEP_DEG)
    lon_deg = np.arange(-180.0, 180.0, LON_STEP_DEG)
    lon_grid, lat_grid = np.meshgrid(lon_deg, lat_deg)
    f2, f1, e_layer, *_ = iri.IRI_density_1day(
        epoch.year, epoch.month, epoch.day, ut_h, lon_grid.ravel(), lat_grid.ravel(),
        np.array([300.0]), float(f107_sfu), PyIRI.coeff_dir, 0)
    columns = (f2["Nm"], f1["Nm"], e_layer["Nm"], f2["hm"], f1["hm"], e_layer["hm"],
               f2["B_bot"], f2["B_top"], f1["B_bot"], e_layer["B_bot"], e_layer["B_top"])
    parameters = np.stack(columns, axis=-1).reshape(ut_h.size, lat_deg.size, lon_deg.size, 11)
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in (_NM_F2, _NM_F1, _NM_E):
            parameters[..., k] = np.log(parameters[..., k])
    return np.ascontiguousarray(parameters)


@kernel
def geodetic(x_m, y_m, z_m):
    """Geodetic latitude (deg), longitude (deg) and altitude above WGS-84 (km) of an ECEF point.

    Bowring's iteration on the parametric latitude (Bowring, Survey Review 23 (1976) 323-327),
    three passes: below 1e-9 deg and 1 mm from the surface to GEO.  Each pass is
    tan(phi) = (z + e'^2 b sin^3 beta) / (p - e^2 a cos^3 beta), then
    tan(beta) = (1 - f) tan(phi); the sines and cosines come from normalising those two
    ratios, so the passes need no trigonometric function (two arctangents in all, for the
    latitude and the longitude).

    Parameters
    ----------
    x_m, y_m, z_m : float
        ECEF coordinates, m (not at Earth's centre).
    """
    p = math.sqrt(x_m * x_m + y_m * y_m)
    lon = math.atan2(y_m, x_m)
    # beta0 = atan2(z, (1 - f) p)
    ty = z_m
    tx = (1.0 - WGS84_F) * p
    norm = math.sqrt(tx * tx + ty * ty)
    sb = ty / norm
    cb = tx / norm
    num = 0.0
    den = 1.0
    for _ in range(3):
        num = z_m + _WGS84_EP2 * _WGS84_B_M * sb * sb * sb
        den = p - _WGS84_E2 * WGS84_A_M * cb * cb * cb
        ty = (1.0 - WGS84_F) * num  # tan(beta) = (1 - f) tan(phi), phi = atan2(num, den)
        norm = math.sqrt(ty * ty + den * den)
        sb = ty / norm
        cb = den / norm
    norm = math.sqrt(num * num + den * den)
    sl = num / norm
    cl = den / norm
    n = WGS84_A_M / math.sqrt(1.0 - _WGS84_E2 * sl * sl)
    if abs(sl) < math.sqrt(0.5):  # |latitude| < 45 deg
        alt = p / cl - n
    else:
        alt = z_m / sl - n * (1.0 - _WGS84_E2)
    return math.degrees(math.atan2(num, den)), math.degrees(lon), alt * 1e-3


@kernel
def _fexp(x):
    """PyIRI's clipped exponential (``main_library.fexp``)."""
    if x > 80.0:
        return 5.5406e34
    if x < -80.0:
        return 1.8049e-35
    return math.exp(x)


@kernel
def _epstein(amplitude, hm, thickness, alt):
    """PyIRI's Epstein layer (``epstein_function_array``), m^-3."""
    alpha = (alt - hm) / thickness if thickness != 0.0 else 30.0
    if alpha > 25.0:
        return 0.0
    ex = _fexp(alpha)
    return amplitude * ex / (1.0 + ex) ** 2


@kernel
def _epstein_top(amplitude, hm, thickness, alt):
    """PyIRI's F2 topside (``epstein_function_top_array``, g = 0.125, r = 100), m^-3."""
    dh = alt - hm
    z = dh / (thickness * (1.0 + (100.0 * 0.125 * dh / (100.0 * thickness + 0.125 * dh))))
    ex = _fexp(z)
    if ex > 1e11:
        return amplitude / ex
    return amplitude * ex / (ex + 1.0) ** 2


@kernel
def profile_density(p, alt):
    """Electron density (m^-3) at ``alt`` (km) from the 11 layer parameters ``p`` (linear Nm),
    as ``PyIRI.main_library.EDP_builder`` builds it (its branches, in its order)."""
    nm_f2, nm_f1, nm_e = p[_NM_F2], p[_NM_F1], p[_NM_E]
    hm_f2, hm_f1, hm_e = p[_HM_F2], p[_HM_F1], p[_HM_E]
    b_f2_bot, b_f2_top, b_f1_bot = p[_B_F2_BOT], p[_B_F2_TOP], p[_B_F1_BOT]
    b_e_bot, b_e_top = p[_B_E_BOT], p[_B_E_TOP]
    if b_f1_bot <= 0.0:
        b_f1_bot = 10.0
    if b_f2_top <= 0.0:
        b_f2_top = 30.0
    a1 = 4.0 * nm_f2
    a2 = 4.0 * nm_f1
    a3 = 4.0 * nm_e
    f2 = 0.0
    f1 = 0.0
    e = 0.0
    if alt >= hm_f2:
        f2 = _epstein_top(a1, hm_f2, b_f2_top, alt)
    if alt <= hm_e:
        e = _epstein(a3, hm_e, b_e_bot, alt)
    has_f1 = not (math.isnan(nm_f1) or math.isnan(hm_f1) or math.isnan(b_f1_bot))
    if has_f1 and hm_f1 <= alt < hm_f2:
        f2 = _epstein(a1, hm_f2, b_f2_bot, alt)
    if hm_e < alt < hm_f1:  # false when hm_f1 is nan, as in PyIRI
        drop_1 = 1.0 - ((alt - hm_e) / (hm_f1 - hm_e)) ** 4
        drop_2 = 1.0 - ((hm_f1 - alt) / (hm_f1 - hm_e)) ** 4
        e = _epstein(a3, hm_e, b_e_top, alt) * drop_1
        f1 = _epstein(a2, hm_f1, b_f1_bot, alt) * drop_2
    if not has_f1 and hm_e < alt < hm_f2:
        drop_1 = 1.0 - ((alt - hm_e) / (hm_f2 - hm_e)) ** 4
        drop_2 = 1.0 - ((hm_f2 - alt) / (hm_f2 - hm_e)) ** 4
        e = _epstein(a3, hm_e, b_e_top, alt) * drop_1
        f2 = _epstein(a1, hm_f2, b_f2_bot, alt) * drop_2
    density = f2 + f1 + e
    return density if density > 1.0 else 1.0


@kernel
def _catmull_rom(w):
    """Weights of the 4 nodes i-1, i, i+1, i+2 at the fraction w in [0, 1) of [i, i+1]
    (Catmull-Rom cubic: exact for cubics, error O(h^4) for smooth data)."""
    w2 = w * w
    w3 = w2 * w
    return (-0.5 * w3 + w2 - 0.5 * w, 1.5 * w3 - 2.5 * w2 + 1.0,
            -1.5 * w3 + 2.0 * w2 + 0.5 * w, 0.5 * w3 - 0.5 * w2)


@kernel
def electron_density(grid, lat_deg, lon_deg, alt_km, ut_h, scratch):
    """IRI electron density at a point, m^-3 (module docstring).

    :func:`layer_parameters` there, then PyIRI's Epstein profile at the altitude
    (:func:`profile_density`).

    Parameters
    ----------
    grid : IriGrid
        From :func:`build_iri_grid`.
    lat_deg : float
        Geodetic latitude, deg, [-90, 90].
    lon_deg : float
        East longitude, deg (any value; wrapped).
    alt_km : float
        Altitude above the WGS-84 ellipsoid, km.
    ut_h : float
        Universal time of the grid's day, h (any value; wrapped to [0, 24)).
    scratch : ndarray, shape (11,)
        Written with the interpolated layer parameters (m^-3 and km).
    """
    layer_parameters(grid, lat_deg, lon_deg, ut_h, scratch)
    return profile_density(scratch, alt_km)


@kernel
def layer_parameters(grid, lat_deg, lon_deg, ut_h, scratch):
    """The 11 layer parameters (:data:`LAYER_PARAMETERS`; m^-3 and km) at a place and time into
    ``scratch``.

    Interpolated in UT (periodic over the day), geodetic latitude (clamped at the poles) and
    longitude (periodic): tricubic (Catmull-Rom) for the F2 and E parameters (the peak
    densities in log), trilinear for the F1 ones (PyIRI leaves them NaN where F1 is absent: any
    NaN corner makes the point F1-free).  Arguments as :func:`electron_density`'s.
    """
    par = grid.parameters
    ax = grid.axes
    n_t, n_lat, n_lon = par.shape[0], par.shape[1], par.shape[2]
    ft = ((ut_h - ax[0]) / ax[1]) % n_t
    it = min(int(ft), n_t - 1)
    wt = ft - it
    fl = min(max((lat_deg - ax[2]) / ax[3], 0.0), n_lat - 1.0)
    il = min(int(fl), max(n_lat - 2, 0))
    wl = fl - il
    fo = ((lon_deg - ax[4]) / ax[5]) % n_lon
    io = min(int(fo), n_lon - 1)
    wo = fo - io
    ct = _catmull_rom(wt)
    cl = _catmull_rom(wl)
    co = _catmull_rom(wo)
    ti = ((it - 1) % n_t, it, (it + 1) % n_t, (it + 2) % n_t)
    li = (max(il - 1, 0), il, min(il + 1, n_lat - 1), min(il + 2, n_lat - 1))
    oi = ((io - 1) % n_lon, io, (io + 1) % n_lon, (io + 2) % n_lon)
    for k in range(11):
        scratch[k] = 0.0
    for a in range(4):  # tricubic: every parameter (the F1 ones are redone below)
        for b in range(4):
            w_ab = ct[a] * cl[b]
            for c in range(4):
                w = w_ab * co[c]
                i, j, m = ti[a], li[b], oi[c]  # indexed in full: no view per corner
                for k in range(11):
                    scratch[k] += w * par[i, j, m, k]
    scratch[_NM_F1] = 0.0
    scratch[_HM_F1] = 0.0
    scratch[_B_F1_BOT] = 0.0
    for a in range(2):  # trilinear for F1 (nan where it is absent)
        wa = wt if a == 1 else 1.0 - wt
        for b in range(2):
            w_ab = wa * (wl if b == 1 else 1.0 - wl)
            for c in range(2):
                w = w_ab * (wo if c == 1 else 1.0 - wo)
                i, j, m = ti[a + 1], li[b + 1], oi[c + 1]
                scratch[_NM_F1] += w * par[i, j, m, _NM_F1]
                scratch[_HM_F1] += w * par[i, j, m, _HM_F1]
                scratch[_B_F1_BOT] += w * par[i, j, m, _B_F1_BOT]
    for k in (_NM_F2, _NM_F1, _NM_E):
        scratch[k] = math.exp(scratch[k])
