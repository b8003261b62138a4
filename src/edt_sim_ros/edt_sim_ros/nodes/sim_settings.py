"""The ROS parameters of the ``sim`` node, declared, described, read and validated in one place.

Each field of :class:`SimSettings` is a parameter; its metadata
(:func:`~edt_sim_ros.loop.settings.setting`) gives the description, units and bound that
``ros2 param describe`` shows.  The loop's knobs (periods, timeouts, the marker, lockstep) are
the fields of :class:`~edt_sim_ros.loop.settings.LoopSettings` itself, default and metadata
(:func:`~edt_sim_ros.loop.settings.same_setting`): declared once.  They are declared and checked
by the controller package's :func:`~edt_controller_ros.ros_parameters.declare_typed` (the same
rules as a law's parameters: an int is taken for a float, a bound is enforced, the final
declaration is statically typed, read only, with its descriptor), so a law's and the sim's
parameters behave alike.  ``params/sim.yaml`` (installed to ``share/edt_sim_ros/params``) lists
every one with its default.
"""

import math
from dataclasses import dataclass, fields

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from edt_controller_ros.errors import LawError
from edt_controller_ros.parameters import LawParameter
from edt_controller_ros.ros_parameters import declare_typed
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.loop.settings import bound_text, same_setting, setting


@dataclass(frozen=True)
class SimSettings:
    """Parameters of the sim node (SI units; wall-clock times say so)."""

    scenario: str = setting("reference", "Scenario file path or shipped name (case1, case2, "
                           "case3, reference).")
    overrides: tuple = setting((), "Scenario overrides, each key=value (e.g. "
                              "tether.elements=4).")
    control_period_s: float = same_setting("control_period_s")
    lockstep: bool = same_setting("lockstep")
    command_timeout_s: float = same_setting("command_timeout_s")
    connect_timeout_s: float = same_setting("connect_timeout_s")
    real_time_factor: float = same_setting("real_time_factor")
    until_altitude_m: float = same_setting("until_altitude_m")
    duration_s: float = setting(0.0, "Simulated time to run; 0 = orbits orbital periods.", "s",
                               (">=", 0.0))
    orbits: float = setting(1.0, "Run length in orbital periods when duration_s is 0.",
                           "orbital periods", (">", 0.0))
    bag: str = setting("", "MCAP file the node records its own run to; empty = none.")
    foxglove: str = setting("", "Serve the run live to the Foxglove app over WebSocket at "
                            "[HOST:]PORT (a loopback address; PORT 0: a free one); empty = "
                            "none.")
    marker_period_s: float = same_setting("marker_period_s")
    record_period_s: float = same_setting("record_period_s")
    summary_path: str = setting("", "Where to write the run's JSON summary; empty = none.")
    progress: bool = same_setting("progress")

    def validate(self):
        """Raise InputError naming the first number that is not finite (bounds are checked as
        each parameter is declared)."""
        for spec in fields(self):
            value = getattr(self, spec.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise InputError(f"parameter {spec.name} = {value!r}: must be a finite number "
                                 f"{bound_text(spec.metadata['bound'])}".rstrip())
        return self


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
