"""The ROS parameters of the ``sim`` node, declared, read and validated in one place."""

import math
from dataclasses import dataclass, fields

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from edt_sim_ros.core.errors import InputError


@dataclass(frozen=True)
class SimSettings:
    """Parameters of the sim node (SI units; wall-clock times say so)."""

    scenario: str = "reference"  # scenario file path or shipped name
    overrides: tuple = ()  # scenario overrides, key=value
    control_period_s: float = 1.0  # simulated time between two published states
    lockstep: bool = True  # wait for one command after each state before stepping on
    command_timeout_s: float = 5.0  # wall clock: how long lockstep waits for a command
    connect_timeout_s: float = 60.0  # wall clock: how long to wait for a controller to connect
    real_time_factor: float = 0.0  # free-run only: sim seconds per wall second, 0 = flat out
    duration_s: float = 0.0  # simulated time to run; 0 = use `orbits`
    orbits: float = 1.0  # run length in orbital periods when duration_s is 0
    bag: str = ""  # MCAP file the node records its own run to; empty = none
    publish_marker: bool = False  # also publish the tether as a Marker for RViz / Foxglove
    summary_path: str = ""  # where to write the run's JSON summary; empty = none
    progress: bool = False  # print progress (sim time, real-time factor) to stderr

    def validate(self):
        """Raise InputError naming the first parameter out of range."""
        checks = {
            "control_period_s": self.control_period_s > 0,
            "command_timeout_s": self.command_timeout_s > 0,
            "connect_timeout_s": self.connect_timeout_s > 0,
            "real_time_factor": self.real_time_factor >= 0,
            "duration_s": self.duration_s >= 0,
            "orbits": self.orbits > 0,
        }
        allowed = {"real_time_factor": ">= 0", "duration_s": ">= 0 (0 = use orbits)"}
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or not math.isfinite(value):
                raise InputError(f"parameter {name} = {value!r}: must be a finite number "
                                 f"{allowed.get(name, '> 0')}")
        return self


def declare_and_read(node):
    """Declare every parameter of :class:`SimSettings` on ``node`` and read them back.

    Numbers are declared with dynamic typing so that ``orbits:=2`` is accepted for a float;
    each value is then checked against the field's type here.  Every parameter is read-only
    (the node reads them once): ``ros2 param set`` is refused instead of silently ignored.

    Raises
    ------
    InputError
        A parameter has the wrong type or is out of range.
    """
    values = {}
    for spec in fields(SimSettings):
        if spec.name == "overrides":
            node.declare_parameter(spec.name, Parameter.Type.STRING_ARRAY,
                                   ParameterDescriptor(read_only=True))
            try:
                values[spec.name] = tuple(node.get_parameter(spec.name).value)
            except ParameterUninitializedException:
                values[spec.name] = ()
            continue
        node.declare_parameter(spec.name, spec.default,
                               ParameterDescriptor(dynamic_typing=True, read_only=True))
        values[spec.name] = _checked(spec.name, node.get_parameter(spec.name).value, spec.default)
    return SimSettings(**values).validate()


def _checked(name, value, default):
    kind = type(default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
        expected = {float: "a number", bool: "true or false", str: "a string"}[kind]
        raise InputError(f"parameter {name} = {value!r}: must be {expected}")
    return value
