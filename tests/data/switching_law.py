"""Law files for the graph tests: a switch that changes every few control periods, known in
advance from the state's stamp alone.

The shipped laws are poor oracles of the graph: on every shipped scenario ``on_off`` never opens
the circuit, so "the recorded switch equals the law's" holds for a law that always closes.
These laws decide from ``state.time_s`` only, so a test knows every command before the run
(:func:`expected`) and a mix-up of states, commands or graphs shows at once.  Loaded as
``--controller tests/data/switching_law.py:EveryFewPeriods --controller-param period_s=3``.
"""

import os
import signal


def closed_at(time_s, period_s=3.0):
    """The command of :class:`EveryFewPeriods` for the state at ``time_s``: closed during the
    first ``period_s`` of every ``2 * period_s`` of simulated time."""
    return int(round(time_s, 6) // period_s) % 2 == 0


def expected(times_s, period_s=3.0):
    """The commands of :class:`EveryFewPeriods` for the states at ``times_s``."""
    return [closed_at(t, period_s) for t in times_s]


class EveryFewPeriods:
    """Closed for ``period_s`` of simulated time, then open for ``period_s``, and so on.

    Parameters
    ----------
    period_s : float
        Simulated time between two switch changes, s (> 0).
    """

    def __init__(self, period_s=3.0):
        self.period_s = period_s

    def command(self, state):
        return closed_at(state.time_s, self.period_s)


class FreezesAt(EveryFewPeriods):
    """:class:`EveryFewPeriods` that freezes its own process (SIGSTOP) on the state at
    ``freeze_at_s``, before answering it: a controller that stops answering at a known state,
    whatever the machine's speed (its DDS threads stop too, so its liveliness ends).

    Parameters
    ----------
    period_s : float
        Simulated time between two switch changes, s (> 0).
    freeze_at_s : float
        Simulated time of the state it freezes on, s; negative: never.
    """

    def __init__(self, period_s=3.0, freeze_at_s=-1.0):
        super().__init__(period_s)
        self.freeze_at_s = freeze_at_s

    def command(self, state):
        if self.freeze_at_s >= 0 and abs(state.time_s - self.freeze_at_s) < 1e-6:
            os.kill(os.getpid(), signal.SIGSTOP)
        return super().command(state)


class ConstantFraction:
    """A modulated command: the fraction ``fraction`` of the closed circuit's current at every
    state (a float answer: ``Joy.axes[0]``, realised by the sim as PWM of the switch).

    Parameters
    ----------
    fraction : float
        The switch fraction u, in [0, 1].
    """

    def __init__(self, fraction=0.25):
        self.fraction = fraction

    def command(self, state):
        return self.fraction
