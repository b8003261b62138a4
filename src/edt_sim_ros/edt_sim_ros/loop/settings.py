"""How the closed loop runs: each knob declared once, with its default, unit and description.

:class:`LoopSettings` is the schema.  The sim node's ROS parameters
(:class:`~edt_sim_ros.nodes.sim_settings.SimSettings`) and the flags of ``./edt run`` and
``./edt simulate`` (:func:`edt_sim_ros.cli.options.add_setting`) take their defaults, units,
descriptions and bounds from its fields (:func:`setting_field`), so a knob cannot have two
defaults.
"""

import dataclasses

from edt_sim_ros.core.errors import InputError
from edt_validation.validators import (finite_non_negative, finite_number, finite_positive,
                                       require)


def setting(default, description, units="", bound=None):
    """A field of a settings dataclass: its default and its metadata (what ``ros2 param
    describe`` and ``--help`` show): ``description``, ``units``, ``bound`` (e.g. (">", 0.0))."""
    metadata = {"description": description, "units": units, "bound": bound}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


# the validator (edt_validation) of each bound a setting may have: one dialect for the project
_VALIDATORS = {None: finite_number, (">", 0.0): finite_positive, (">=", 0.0): finite_non_negative}


def bound_text(bound):
    """``"> 0"`` for the bound (">", 0.0); "" for none."""
    return "" if bound is None else f"{bound[0]} {bound[1]:g}"


def check_bound(name, value, bound):
    """``value`` as a float if it is a finite number within ``bound`` (e.g. (">", 0.0)).

    Raises
    ------
    InputError
        Otherwise: ``"<name> = <value>: must be a finite number > 0"``.
    """
    return float(require(value, _VALIDATORS[bound], name, InputError))


#: the simulated time between two tether markers by default, s (at the graph's usual real-time
#: factor of about 200 some 20 markers per wall-clock second; one state in ten of a bag has one)
MARKER_PERIOD_S = 10.0


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """How the loop runs (SI units; wall-clock times say so).

    Raises
    ------
    InputError
        A number that is not finite or out of its bound (one line naming it).
    """

    duration_s: float = setting(dataclasses.MISSING, "Simulated time to run.", "s", (">", 0.0))
    control_period_s: float = setting(1.0, "Simulated time between two states / commands.", "s",
                                      (">", 0.0))
    until_altitude_m: float = setting(0.0, "Stop at the end of the first orbit whose mean "
                                      "perigee altitude (above the equatorial radius) is below "
                                      "this; 0 = run the whole duration.", "m", (">=", 0.0))
    lockstep: bool = setting(True, "Wait for the command answering each state before stepping "
                             "on (false: free-run).")
    command_timeout_s: float = setting(5.0, "Lockstep: wall-clock time to wait for a command "
                                       "before counting a miss.", "s (wall clock)", (">", 0.0))
    connect_timeout_s: float = setting(60.0, "Lockstep: wall-clock time to wait for a "
                                       "controller at the start and after it is gone, before "
                                       "the run stops.", "s (wall clock)", (">", 0.0))
    real_time_factor: float = setting(0.0, "Free-run only: simulated seconds per wall-clock "
                                      "second, 0 = as fast as it goes.", "", (">=", 0.0))
    marker_period_s: float = setting(MARKER_PERIOD_S, "Simulated time between two tether "
                                     "markers (/edt/tether/marker, for RViz and Foxglove); "
                                     "0 = no marker.", "s", (">=", 0.0))
    record_period_s: float = setting(0.0, "Simulated time between two states the recorders "
                                     "(the bag, the live view) keep, with the commands answering "
                                     "them; 0 = every state.  Orbit records and errors are always "
                                     "kept.", "s", (">=", 0.0))
    progress: bool = setting(False, "Print progress (sim time, real-time factor) to stderr.")
    status_period_s: float = setting(1.0, "Wall-clock time between two status reports "
                                     "(/diagnostics).", "s (wall clock)", (">", 0.0))

    def __post_init__(self):
        for spec in dataclasses.fields(self):
            if spec.type is float:
                object.__setattr__(self, spec.name, check_bound(
                    spec.name, getattr(self, spec.name), spec.metadata["bound"]))


def setting_field(name):
    """The :class:`LoopSettings` field ``name``: its default and metadata, to declare the same
    knob elsewhere (a ROS parameter, a flag) without a second default."""
    return next(spec for spec in dataclasses.fields(LoopSettings) if spec.name == name)


def same_setting(name):
    """A field for another settings dataclass that is the :class:`LoopSettings` knob ``name``
    (its default and metadata)."""
    spec = setting_field(name)
    return dataclasses.field(default=spec.default, metadata=spec.metadata)
