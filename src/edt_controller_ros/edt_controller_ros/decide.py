"""A law's answer to one state as the switch fraction u the contract carries (no ROS).

The controller node and the in-process loop (``edt_sim_ros.loop.in_process``) both call
:func:`decide`, so a law's answer means the same whichever way it runs.
"""

from edt_msgs_py.values import command_fraction


def decide(law, state):
    """Call ``law.command(state)`` once; its answer as a switch fraction u in [0, 1].

    A bool answer is 1.0 (closed) or 0.0 (open); a number in [0, 1] is u, rounded to float32 as
    ``/edt/current_cmd`` carries it (:func:`edt_msgs_py.values.command_fraction`).

    Raises
    ------
    TypeError
        The law answered neither a bool nor a number.
    ValueError
        The law answered a number outside [0, 1] (or NaN).
    """
    value = law.command(state)
    try:
        return command_fraction(value)
    except (TypeError, ValueError) as error:
        raise type(error)(f"{type(law).__name__}.command must return a bool or a number in "
                          f"[0, 1], got {type(value).__name__}: {value!r}") from None
