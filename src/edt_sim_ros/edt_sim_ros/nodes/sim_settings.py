"""The ROS parameters of the ``sim`` node, declared, described, read and validated in one place.

Each field of :class:`SimSettings` is a parameter; its metadata (:func:`_doc`) gives the
description, units and bound that ``ros2 param describe`` shows.  They are declared and checked
by the controller package's :func:`~edt_controller_ros.ros_parameters.declare_typed` (the same
rules as a law's parameters: an int is taken for a float, a bound is enforced, the final
declaration is statically typed, read only, with its descriptor), so a law's and the sim's
parameters behave alike.  ``params/sim.yaml`` (installed to ``share/edt_sim_ros/params``) lists
every one with its default.
"""

import math
from dataclasses import dataclass, field, fields

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from edt_controller_ros.errors import LawError
from edt_controller_ros.parameters import LawParameter
from edt_controller_ros.ros_parameters import declare_typed
from edt_sim_ros.closed_loop import MARKER_PERIOD_S
from edt_sim_ros.core.errors import InputError


def _doc(description, units="", bound=None):
    """A field's parameter metadata: what it is, its units and its bound, e.g. (">", 0.0)."""
    return {"description": description, "units": units, "bound": bound}


def _field(default, description, units="", bound=None):
    return field(default=default, metadata=_doc(description, units, bound))


@dataclass(frozen=True)
class SimSettings:
    """Parameters of the sim node (SI units; wall-clock times say so)."""

    scenario: str = _field("reference", "Scenario file path or shipped name (case1, case2, "
                           "case3, reference).")
    overrides: tuple = _field((), "Scenario overrides, each key=value (e.g. "
                              "tether.elements=4).")
    control_period_s: float = _field(1.0, "Simulated time between two published states.", "s",
                                     (">", 0.0))
    lockstep: bool = _field(True, "Wait for the command answering each state before stepping "
                            "on (false: free-run).")
    command_timeout_s: float = _field(5.0, "Lockstep: wall-clock time to wait for a command "
                                      "before counting a miss.", "s (wall clock)", (">", 0.0))
    connect_timeout_s: float = _field(60.0, "Lockstep: wall-clock time to wait for a "
                                      "controller at the start and after it is gone.",
                                      "s (wall clock)", (">", 0.0))
    real_time_factor: float = _field(0.0, "Free-run only: simulated seconds per wall-clock "
                                     "second, 0 = as fast as it goes.", "", (">=", 0.0))
    duration_s: float = _field(0.0, "Simulated time to run; 0 = orbits orbital periods.", "s",
                               (">=", 0.0))
    orbits: float = _field(1.0, "Run length in orbital periods when duration_s is 0.",
                           "orbital periods", (">", 0.0))
    bag: str = _field("", "MCAP file the node records its own run to; empty = none.")
    marker_period_s: float = _field(MARKER_PERIOD_S, "Simulated time between two tether "
                                    "markers (/edt/tether/marker); 0 = no marker.", "s",
                                    (">=", 0.0))
    summary_path: str = _field("", "Where to write the run's JSON summary; empty = none.")
    progress: bool = _field(False, "Print progress (sim time, real-time factor) to stderr.")

    def validate(self):
        """Raise InputError naming the first number that is not finite (bounds are checked as
        each parameter is declared)."""
        for spec in fields(self):
            value = getattr(self, spec.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise InputError(f"parameter {spec.name} = {value!r}: must be a finite number "
                                 f"{_bound_text(spec.metadata['bound'])}".rstrip())
        return self


def _bound_text(bound):
    return "" if bound is None else f"{bound[0]} {bound[1]:g}"


def sim_parameters():
    """The :class:`~edt_controller_ros.parameters.LawParameter` of each scalar parameter (all
    but ``overrides``), in declaration order."""
    return tuple(LawParameter(spec.name, type(spec.default), spec.default,
                              spec.metadata["description"], spec.metadata["units"],
                              spec.metadata["bound"])
                 for spec in fields(SimSettings) if spec.name != "overrides")


def declare_and_read(node):
    """Declare every parameter of :class:`SimSettings` on ``node`` and read them back.

    Every parameter is read-only (the node reads them once): ``ros2 param set`` is refused
    instead of silently ignored.

    Raises
    ------
    InputError
        A parameter has the wrong type or is out of range (one line naming it).
    """
    overrides = next(spec for spec in fields(SimSettings) if spec.name == "overrides")
    node.declare_parameter(overrides.name, Parameter.Type.STRING_ARRAY, ParameterDescriptor(
        description=overrides.metadata["description"], read_only=True))
    try:
        values = {overrides.name: tuple(node.get_parameter(overrides.name).value)}
    except ParameterUninitializedException:
        values = {overrides.name: ()}
    try:
        for param in sim_parameters():
            values[param.name] = declare_typed(node, param)
    except LawError as error:
        raise InputError(str(error)) from None
    return SimSettings(**values).validate()
