"""Errors the core raises for callers to turn into one clear message."""


class InputError(ValueError):
    """Bad input from a user (scenario file, override, command-line value).

    The message alone must say what was wrong, where, and what is allowed; the command line
    prints it and exits with status 2, without a traceback.
    """


class SimulationError(RuntimeError):
    """A run that cannot go on (for example a state that turned non-finite).

    The message names the simulated time and the quantity; the command line prints it and
    exits with status 1, after closing what it was writing.
    """
