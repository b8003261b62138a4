"""The error a bad law spec or law parameter raises (no ROS, no edt_sim_ros).

Its one-line messages are made with :mod:`edt_validation.validators`.

:class:`LawError` is a ValueError whose message alone says what was wrong, where, and what is
allowed, on one line.  The controller executables print it and exit with status 2; ``./edt``
turns it into its own InputError (same message, exit status 2).
"""


class LawError(ValueError):
    """A law that cannot be found, loaded or built, or a parameter it does not take."""
