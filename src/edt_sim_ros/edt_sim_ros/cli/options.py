"""Command-line options shared by the verbs."""

import argparse
import math

from edt_sim_ros.core.scenario import MODELS
from edt_validation.validators import finite_non_negative, finite_positive, shown


def _number(text, check):
    """``text`` as the float it spells if ``check`` (a validator) allows it.  argparse names the
    option: the message is the value and what is allowed."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{shown(text)} is not a number; {check(math.nan)}") from None
    allowed = check(value)
    if allowed:
        raise argparse.ArgumentTypeError(f"{shown(text)} {allowed}")
    return value


def positive_float(text):
    """argparse type: a finite number > 0."""
    return _number(text, finite_positive)


def non_negative_float(text):
    """argparse type: a finite number >= 0."""
    return _number(text, finite_non_negative)


def whole_number(low, high):
    """argparse type: a whole number in [low, high]."""
    def check(text):
        try:
            value = int(text)
        except ValueError:  # also more than sys.get_int_max_str_digits() digits
            raise argparse.ArgumentTypeError(
                f"{shown(text)} is not a whole number; must be one in [{low}, {high}]") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{shown(text)} must be a whole number in "
                                             f"[{low}, {high}]")
        return value
    return check


_BOUND_TYPES = {(">", 0.0): positive_float, (">=", 0.0): non_negative_float}


def add_setting(parser, name, given_only=False):
    """Add the flag of the loop knob ``name`` (``--control-period-s`` for ``control_period_s``)
    with the type, unit, description and default of its
    :class:`~edt_sim_ros.loop.settings.LoopSettings` field.

    With ``given_only`` the parsed value is None unless the flag is given (a command that must
    tell; the schema's default applies then, and the help says so).
    """
    from edt_sim_ros.loop.settings import setting_field

    spec = setting_field(name)
    meta = spec.metadata
    units = f"{meta['units']}; " if meta["units"] else ""
    parser.add_argument("--" + name.replace("_", "-"), type=_BOUND_TYPES[meta["bound"]],
                        default=None if given_only else spec.default,
                        metavar=name.rsplit("_", 1)[-1].upper(),  # S for _s, M for _m
                        help=f"{meta['description']} ({units}default {spec.default:g})")


def add_scenario_options(parser):
    """SCENARIO, --set, --model and the run length (--duration-s or --orbits)."""
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a scenario file, or the name of a shipped one (e.g. reference)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a scenario key, e.g. tether.length_m=5000")
    parser.add_argument("--model", choices=MODELS, help="shortcut for --set model=...")
    length = parser.add_mutually_exclusive_group()
    length.add_argument("--duration-s", type=positive_float, metavar="S", help="simulated time, s")
    length.add_argument("--orbits", type=positive_float, metavar="K",
                        help="simulated time in orbital periods (default 1)")


def scenario_overrides(args):
    """The --set overrides, with --model appended last so it wins."""
    return list(args.overrides) + ([f"model={args.model}"] if args.model else [])


def namespace(text):
    """argparse type: a ROS namespace; a relative one ("run7") is taken from the root."""
    from rclpy.exceptions import InvalidNamespaceException  # rclpy: only for the verbs that use it
    from rclpy.validate_namespace import validate_namespace

    absolute = text if text.startswith("/") else "/" + text
    try:
        validate_namespace(absolute)
    except InvalidNamespaceException as error:
        reason = str(error).splitlines()[0].rstrip(":").strip()
        raise argparse.ArgumentTypeError(f"{text!r} is not a ROS namespace ({reason}); e.g. "
                                         "run7 or /fleet/run7") from None
    return absolute
