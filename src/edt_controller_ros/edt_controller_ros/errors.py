"""The error a bad law spec or law parameter raises (no ROS, no edt_sim_ros).

:class:`LawError` is a ValueError whose message alone says what was wrong, where, and what is
allowed, on one line.  The controller executables print it and exit with status 2; ``./edt``
turns it into its own InputError (same message, exit status 2).
"""


class LawError(ValueError):
    """A law that cannot be found, loaded or built, or a parameter it does not take."""


def one_line(text):
    """``text`` with its control characters (newlines included) escaped, for a one-line message.

    (The same rule as ``edt_sim_ros.core.scenario_loader.one_line``; this package may not import
    edt_sim_ros.)
    """
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
