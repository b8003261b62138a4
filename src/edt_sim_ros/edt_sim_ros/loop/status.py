"""What a run reports: its status while it runs (``/diagnostics``) and the keys of its summary."""

from typing import NamedTuple

#: where a run's wall time goes: the physics (the steps and the sample's evaluation: its
#: Lorentz force, centre of mass and angles), the transport (encoding, publishing and answering
#: the states; named "ros" as in the graph), the bag
WALL_PARTS = ("physics", "ros", "recording")
#: the summary keys a :class:`LoopStatus` carries (``/diagnostics`` values), in its order
STATUS_KEYS = ("sim_time_s", "real_time_factor", "commands", "missed_commands", "late_commands",
               "controller_lost", "energy_rel_drift", "integrator_method", "max_step_s", "steps")


class LoopStatus(NamedTuple):
    """The loop's health as it runs (and at the end): what ``/diagnostics`` shows."""

    level: str  #: "ok", "warn" (a missed or dropped command, no controller) or "error"
    message: str  #: one line: "running", "finished" or the error that stopped the run
    values: dict  #: ``controller_connected`` (bool), then :data:`STATUS_KEYS` of the summary
    final: bool  #: True for the report at the end (its values are the returned summary's)


def status_of(summary, connected, lockstep, final=False):
    """The :class:`LoopStatus` of a summary dict (``ClosedLoop.summary``).

    Parameters
    ----------
    summary : dict
    connected : bool
        A controller publishes commands now.
    lockstep : bool
        The run waits for commands (no controller is then a warning while it runs).
    final : bool
        The report at the end.
    """
    if summary["error"] is not None:
        level, message = "error", f"stopped: {summary['error']}"
    else:
        troubled = (summary["missed_commands"] or summary["late_commands"]
                    or (lockstep and not connected and not final))
        level, message = ("warn" if troubled else "ok"), ("finished" if final else "running")
    values = {"controller_connected": connected, **{key: summary[key] for key in STATUS_KEYS}}
    return LoopStatus(level, message, values, final)
