"""Print the environment at one point: B (IGRF-13 and IGRF-14), N_e (constant and IRI) and the
neutral density (NRLMSIS 2.1), at a geodetic latitude, longitude and altitude above WGS-84."""

import json
import math
from datetime import date, datetime, time, timezone

import numpy as np

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import parse_epoch
from edt_sim_ros.core.igrf import coefficients, field_ecef
from edt_sim_ros.core.ionosphere import (F107_RANGE_SFU, WGS84_A_M, WGS84_F, build_iri_grid,
                                         electron_density)
from edt_sim_ros.core.scenario import Electro

AP_RANGE = (0.0, 400.0)  # the planetary index Ap is defined on 0-400
ALTITUDE_RANGE_KM = (100.0, 2000.0)  # where IRI and MSIS describe the thermosphere
_NT_PER_TESLA = 1e9
GENERATIONS = ("igrf13", "igrf14")


def add_arguments(parser):
    """Add the options of ``edt environment`` to ``parser``."""
    parser.add_argument("--date", required=True,
                        help="UTC date (YYYY-MM-DD, midnight) or date-time with its zone "
                             "(2027-03-01T12:00:00Z)")
    parser.add_argument("--lat-deg", type=float, required=True,
                        help="geodetic latitude [deg], -90 to 90")
    parser.add_argument("--lon-deg", type=float, required=True,
                        help="east longitude [deg], -360 to 360")
    parser.add_argument("--altitude-km", type=float, required=True,
                        help="altitude above the WGS-84 ellipsoid [km], "
                             f"{ALTITUDE_RANGE_KM[0]:g} to {ALTITUDE_RANGE_KM[1]:g}")
    parser.add_argument("--f107-sfu", type=float, default=150.0,
                        help="daily F10.7 [sfu] (IRI and MSIS), default %(default)g")
    parser.add_argument("--f107a-sfu", type=float, default=150.0,
                        help="81-day mean F10.7 [sfu] (MSIS), default %(default)g")
    parser.add_argument("--ap", type=float, default=15.0,
                        help="daily planetary index Ap (MSIS), default %(default)g")
    parser.add_argument("--json", action="store_true", help="print one JSON object on one line")


def _epoch(text):
    """A UTC datetime from ``YYYY-MM-DD`` (midnight) or an ISO date-time with its zone."""
    try:
        return datetime.combine(date.fromisoformat(text), time(), tzinfo=timezone.utc)
    except ValueError:
        return parse_epoch(text, "--date")


def _between(option, value, low, high, unit):
    if not low <= value <= high:  # NaN fails
        raise InputError(f"{option}: {value:g} {unit} is outside the allowed "
                         f"[{low:g}, {high:g}] {unit}")
    return value


def _ned_from_ecef(b_ecef, lat_rad, lon_rad):
    """(north, east, down) of an ECEF vector at a geodetic latitude and longitude."""
    sp, cp = math.sin(lat_rad), math.cos(lat_rad)
    sl, cl = math.sin(lon_rad), math.cos(lon_rad)
    north = -sp * cl * b_ecef[0] - sp * sl * b_ecef[1] + cp * b_ecef[2]
    east = -sl * b_ecef[0] + cl * b_ecef[1]
    down = -cp * cl * b_ecef[0] - cp * sl * b_ecef[1] - sp * b_ecef[2]
    return [north, east, down]


def point_environment(epoch, lat_deg, lon_deg, altitude_km, f107_sfu=150.0, f107a_sfu=150.0,
                      ap=15.0):
    """The environment at one point and time (the work of ``edt environment``).

    Parameters
    ----------
    epoch : datetime
        Timezone-aware UTC date-time.
    lat_deg, lon_deg : float
        Geodetic latitude and east longitude, deg.
    altitude_km : float
        Altitude above the WGS-84 ellipsoid, km.
    f107_sfu, f107a_sfu : float
        Daily and 81-day mean F10.7, sfu (IRI takes the daily value; MSIS both).
    ap : float
        Daily Ap (MSIS).

    Returns
    -------
    dict
        ``b_igrf13_ned_nt``, ``b_igrf14_ned_nt`` (north, east, down, nT; the simulator's IGRF
        kernel; None for a generation whose span does not hold the date: IGRF-13 ends in 2025,
        IGRF-14 in 2030), ``electron_density_constant_m3`` (the scenario default, electro.
        electron_density_m3), ``electron_density_iri_m3`` (the simulator's IRI kernel,
        core/ionosphere.py), ``neutral_density_msis_kg_m3`` (pymsis, NRLMSIS 2.1).

    Raises
    ------
    InputError
        A value out of range, or a date outside both IGRF generations.
    """
    _between("--lat-deg", lat_deg, -90.0, 90.0, "deg")
    _between("--lon-deg", lon_deg, -360.0, 360.0, "deg")
    _between("--altitude-km", altitude_km, *ALTITUDE_RANGE_KM, "km")
    _between("--f107-sfu", f107_sfu, *F107_RANGE_SFU, "sfu")
    _between("--f107a-sfu", f107a_sfu, *F107_RANGE_SFU, "sfu")
    _between("--ap", ap, *AP_RANGE, "")
    fields, refusals = {}, []
    for generation in GENERATIONS:
        try:
            fields[generation] = coefficients(epoch, "--date", generation)
        except InputError as refusal:  # outside this generation's span: null, said in text
            fields[generation] = None
            refusals.append(refusal)
    if len(refusals) == len(GENERATIONS):
        raise refusals[-1]
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A_M / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
    h = altitude_km * 1e3
    r_ecef = np.array([(n + h) * math.cos(lat) * math.cos(lon),
                       (n + h) * math.cos(lat) * math.sin(lon),
                       (n * (1.0 - e2) + h) * math.sin(lat)])  # NIMA TR8350.2 eq. 4-14
    result = {}
    for generation, gh in fields.items():
        if gh is None:
            result[f"b_{generation}_ned_nt"] = None
            continue
        g, hh = gh
        b_ecef = np.empty(3)
        field_ecef(r_ecef, g, hh, b_ecef)
        result[f"b_{generation}_ned_nt"] = [c * _NT_PER_TESLA
                                            for c in _ned_from_ecef(b_ecef, lat, lon)]
    result["electron_density_constant_m3"] = Electro().electron_density_m3
    ut_h = (epoch.hour * 3600 + epoch.minute * 60 + epoch.second) / 3600.0
    result["electron_density_iri_m3"] = electron_density(
        build_iri_grid(epoch, f107_sfu, "--f107-sfu"), lat_deg, lon_deg, altitude_km, ut_h,
        np.empty(11))
    import pymsis

    msis = pymsis.calculate(np.datetime64(epoch.replace(tzinfo=None)), lon_deg, lat_deg,
                            altitude_km, f107s=f107_sfu, f107as=f107a_sfu, aps=[[ap] * 7],
                            version=2.1)
    result["neutral_density_msis_kg_m3"] = float(np.ravel(msis)[0])
    return result


def run(args):
    """Print the environment for parsed ``args``; return the exit status (0).

    Raises
    ------
    InputError
        See :func:`point_environment`; or a date that is not one.
    """
    epoch = _epoch(args.date)
    result = point_environment(epoch, args.lat_deg, args.lon_deg, args.altitude_km,
                               args.f107_sfu, args.f107a_sfu, args.ap)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"Environment at {epoch.isoformat()}, geodetic latitude {args.lat_deg:g} deg, "
          f"longitude {args.lon_deg:g} deg, {args.altitude_km:g} km above WGS-84:")
    for generation in GENERATIONS:
        b_ned_nt = result[f"b_{generation}_ned_nt"]
        if b_ned_nt is None:
            print(f"  B, IGRF-{generation[4:]}            (the date is outside its span)")
            continue
        north, east, down = b_ned_nt
        print(f"  B, IGRF-{generation[4:]} (N, E, D)  {north:11.2f} {east:11.2f} {down:11.2f} nT")
    print(f"  N_e, constant            {result['electron_density_constant_m3']:.4g} m^-3")
    print(f"  N_e, IRI-2020 (F10.7 {args.f107_sfu:g})  "
          f"{result['electron_density_iri_m3']:.4g} m^-3")
    print(f"  neutral density, NRLMSIS 2.1  {result['neutral_density_msis_kg_m3']:.4g} kg/m^3")
    return 0
