"""The contract's values that need no ROS: stamps and the command's switch fraction.

The ROS-free closed loop (``edt_sim_ros.loop``) and the laws' side of a controller use them as
the messages do:

- a stamp is the state's simulated time in integer nanoseconds, rounded to the nearest ns from
  the float's exact binary value; every message of a state and the command answering it carry it;
- a command is a switch fraction u in [0, 1] as ``sensor_msgs/Joy`` carries it (a float32
  axis): 1.0 closed, 0.0 open.
"""

import math

import numpy as np

NS_PER_S = 1_000_000_000
#: the name of the commands' topic (``topics.CURRENT_CMD``), spelled once here so that the
#: ROS-free loop's messages name it too
CURRENT_CMD_NAME = "/edt/current_cmd"


def check_int_ns(ns, what):
    """``ns`` as an int if it is an integer (a numpy integer too, not a bool).

    Raises
    ------
    TypeError
        Otherwise.
    """
    if isinstance(ns, bool) or not isinstance(ns, (int, np.integer)):
        raise TypeError(f"{what} must be an integer number of nanoseconds, got {type(ns).__name__}"
                        " (use seconds_to_ns for seconds)")
    return int(ns)


def seconds_to_ns(t_s):
    """Time in seconds (float) -> integer nanoseconds, rounded to the nearest ns.

    Exact: the float's exact binary value n / d (d a power of two) is rounded (half to even) in
    integer arithmetic, no ``t * 1e9`` rounding error, so ``seconds_to_ns(ns_to_seconds(ns)) ==
    ns`` for every |ns| < 2**52 (about 52 days).

    Raises
    ------
    ValueError
        If ``t_s`` is not finite.
    """
    t_s = float(t_s)
    if not math.isfinite(t_s):
        raise ValueError(f"time must be finite, got {t_s}")
    numerator, denominator = t_s.as_integer_ratio()
    ns, remainder = divmod(numerator * NS_PER_S, denominator)
    twice = 2 * remainder
    return ns + (twice > denominator or (twice == denominator and ns % 2 == 1))


def ns_to_seconds(ns):
    """Integer nanoseconds -> seconds, the float nearest to ns / 1e9 (correctly rounded)."""
    return check_int_ns(ns, "ns") / NS_PER_S


def command_fraction(value):
    """A law's answer as the switch fraction the contract carries: a float32 in [0, 1].

    A bool (or numpy bool) is 1.0 (closed) or 0.0 (open); a number in [0, 1] is rounded to the
    nearest float32 (``sensor_msgs/Joy`` axes are float32), so a fraction reads back exactly.

    Raises
    ------
    TypeError
        If ``value`` is neither a bool nor a real number.
    ValueError
        If it is not a finite number in [0, 1].
    """
    if isinstance(value, (bool, np.bool_)):
        return 1.0 if value else 0.0
    if not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"a command is a bool or a number in [0, 1], got {type(value).__name__}: "
                        f"{value!r}")
    u = float(np.float32(value))
    if not 0.0 <= u <= 1.0:  # also NaN
        raise ValueError(f"a command is a number in [0, 1], got {value!r}")
    return u
