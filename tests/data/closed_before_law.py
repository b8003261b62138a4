"""A law file for tests/test_law_plugins.py: closed while the simulated time is below a threshold.

Loaded as ``--controller tests/data/closed_before_law.py:ClosedBefore``; its switch sequence is
known from its parameter alone, which makes it the oracle of the plug-in path.
"""


class ClosedBefore:
    """Closed while time_s < until_s, open from then on.

    Parameters
    ----------
    until_s : float
        Simulated time before which the circuit is closed, s (>= 0).
    """

    def __init__(self, until_s=5.0):
        self.until_s = until_s

    def command(self, state):
        return state.time_s < self.until_s


class NoCommand:
    """Not a law: it has no command()."""


class ClosedEvery:
    """Closed on every period-th state (the first included).

    Parameters
    ----------
    period : int
        States from one closed state to the next (>= 1).
    """

    def __init__(self, period=2):
        self.period = period
        self._count = -1

    def command(self, state):
        self._count += 1
        return self._count % self.period == 0
