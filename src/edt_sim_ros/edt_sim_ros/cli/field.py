"""Print the IGRF-13 field at one geocentric point: north X, east Y, down Z and total F in nT."""

import json
import math
from datetime import date, datetime, time, timezone

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.igrf import REFERENCE_RADIUS_M, coefficients, field_spherical

_NT_PER_TESLA = 1e9


def add_arguments(parser):
    """Add the options of ``edt field`` to ``parser``."""
    parser.add_argument("--date", required=True, help="UTC date, YYYY-MM-DD (1900-01-01 to 2025-01-01)")
    parser.add_argument("--colat-deg", type=float, required=True,
                        help="geocentric colatitude [deg], 0 (North Pole) to 180")
    parser.add_argument("--lon-deg", type=float, required=True, help="east longitude [deg], -360 to 360")
    parser.add_argument("--radius-km", type=float, required=True,
                        help=f"geocentric radius [km], at least {REFERENCE_RADIUS_M / 1e3} (IGRF's a)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on one line")


def _check_date(text):
    """Midnight UTC of a ``YYYY-MM-DD`` date."""
    try:
        day = date.fromisoformat(text)
    except ValueError:
        raise InputError(f"--date: {text!r} is not a date; expected YYYY-MM-DD") from None
    return datetime.combine(day, time(), tzinfo=timezone.utc)


def _check_between(option, value, low, high, unit):
    """``value`` if ``low <= value <= high`` (NaN fails), else an InputError naming ``option``."""
    if not low <= value <= high:
        raise InputError(f"{option}: {value:g} {unit} is outside the allowed [{low:g}, {high:g}] {unit}")
    return value


def run(args):
    """Print the field for parsed ``args``; return the exit status (0).

    Raises
    ------
    InputError
        For a bad date (not YYYY-MM-DD, or outside IGRF-13), a colatitude outside [0, 180] deg,
        a longitude outside [-360, 360] deg or a radius below IGRF's reference radius.
    """
    epoch = _check_date(args.date)
    colat_deg = _check_between("--colat-deg", args.colat_deg, 0.0, 180.0, "deg")
    lon_deg = _check_between("--lon-deg", args.lon_deg, -360.0, 360.0, "deg")
    radius_km = _check_between("--radius-km", args.radius_km, REFERENCE_RADIUS_M / 1e3, math.inf, "km")
    g, h = coefficients(epoch, where="--date")
    b_r, b_theta, b_phi = field_spherical(radius_km * 1e3, math.radians(colat_deg),
                                          math.radians(lon_deg), g, h)
    x_nt, y_nt, z_nt = -b_theta * _NT_PER_TESLA, b_phi * _NT_PER_TESLA, -b_r * _NT_PER_TESLA
    f_nt = math.sqrt(x_nt**2 + y_nt**2 + z_nt**2)
    if args.json:
        print(json.dumps({"x_nt": x_nt, "y_nt": y_nt, "z_nt": z_nt, "f_nt": f_nt}))
    else:
        print(f"IGRF-13 on {epoch.date()} at r = {radius_km:g} km, colatitude {colat_deg:g} deg, "
              f"east longitude {lon_deg:g} deg (geocentric):")
        print(f"  X (north) {x_nt:12.3f} nT")
        print(f"  Y (east)  {y_nt:12.3f} nT")
        print(f"  Z (down)  {z_nt:12.3f} nT")
        print(f"  F (total) {f_nt:12.3f} nT")
    return 0
