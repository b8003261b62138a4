"""The lockstep closed loop: send a sample, receive commands, step; no ROS, no messages.

One loop, :class:`ClosedLoop`: send the present :class:`~edt_sim_ros.loop.sample.Sample` to
the controller, take its command (a switch fraction u in [0, 1]), step the simulation one
control period with it (``sim.switch_fraction = u``), and again.  Where samples go and where
commands come from is a :class:`Transport`; an optional :class:`Recorder` keeps every sample
and every command received (a bag: :mod:`edt_sim_ros.nodes.recording`):

- the graph (:class:`edt_sim_ros.nodes.sim.GraphTransport`) encodes the sample as the
  contract's messages, publishes them and decodes ``/edt/current_cmd`` from a controller process;
- :class:`~edt_sim_ros.loop.in_process.InProcessTransport` hands the sample to a control law in
  this process as the :class:`~edt_controller_ros.state.ControllerState` the controller node
  would build from the messages (bit for bit the same values).

The protocol (lockstep)
-----------------------
- A command carries the stamp of the state it answers.  After sending the state stamped t the
  loop applies only the first command stamped t; a command stamped otherwise (late: an earlier
  state; early: a later one; duplicate: t again) or malformed is dropped and counted
  (``late_commands``; a throttled warning says why).
- No answer within ``command_timeout_s``: a miss (``missed_commands``).  While a controller
  is still alive (the graph: its command publisher's liveliness lease has not run out) the loop
  holds the last command and steps on; if none is left it waits up to ``connect_timeout_s``
  for one, sends the present state to the one that came until it answers (a controller answers
  each stamp once, so a copy it already has is ignored) and goes on as if it had been there;
  else the run stops: ``controller_lost``.
- Exactly one controller: a second publisher of commands stops the run (its nodes named).
- Free-run applies the latest command received, whatever its stamp.

After every step the loop feeds an :class:`~edt_sim_ros.core.orbit_record.OrbitAverager`;
the record of each orbit that ends goes to the transport (the graph: ``/edt/orbit``) and the
recorder, and with ``settings.until_altitude_m`` the run stops at the end of the first orbit
whose mean perigee altitude is below it (``stop_reason`` "altitude", ``deorbit_time_s``).  A
run never goes past the end of its field model's span (IGRF-14: 2030.0; its coefficients are
the epoch's, held): it stops there with ``stop_reason`` "field_range"
(:func:`~edt_sim_ros.core.run.field_range_end_s`).

The circuit is open until the first command.  A run that stops on an error (the state turned
non-finite, a lost or second controller) still returns its summary, with the message in
``error``; the recorder gets the message (a bag: an ERROR on ``/rosout``).

Status and pictures
-------------------
- With a ``report`` callable the loop hands it a :class:`~edt_sim_ros.loop.status.LoopStatus`
  about once a second of wall clock (``settings.status_period_s``) and once at the end.  Between
  two reports the loop only reads the monotonic clock.
- The transport and the recorder are told which states carry the tether marker: one every
  ``settings.marker_period_s`` of simulated time (deterministic: a bag holds the same markers
  however fast the run went; 0 = none).
- The recorder keeps one state every ``settings.record_period_s`` of simulated time (0: every
  one; the first and the last always) and the commands received while a kept state is the
  present one: a deorbit's bag of states every few minutes stays small.  The transport gets
  every state.
"""

import dataclasses
import math
import time
from typing import NamedTuple, Protocol

from edt_msgs_py.values import CURRENT_CMD_NAME, seconds_to_ns
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.orbit_record import AltitudeStop, OrbitAverager
from edt_sim_ros.core.run import RunTracker, field_range_end_s, raise_non_finite
from edt_sim_ros.core.sampling import BAD, Stop
from edt_sim_ros.loop.sample import sample_of, sample_of_batch
from edt_sim_ros.loop.status import WALL_PARTS, status_of
from edt_sim_ros.progress import StatusLine, sim_time_text

_TIME_EPS_S = 1e-9
#: least wall-clock time between two warnings about dropped commands, s
DROP_WARNING_PERIOD_S = 5.0


class Answer(NamedTuple):
    """A command as the loop receives it."""

    stamp_ns: int  #: the stamp of the state it answers
    u: float  #: the switch fraction in [0, 1]
    raw: object = None  #: the message it came in, if any (what a recorder keeps)


class Malformed(NamedTuple):
    """Something on the commands' channel that is not a command."""

    reason: str  #: why, one line
    raw: object = None  #: the message, if any


class Transport(Protocol):
    """Where the loop's samples go and where its commands come from."""

    def wait_for_controller(self, timeout_s):
        """Wait up to ``timeout_s`` (wall clock) until a controller is there to answer; True if
        one is."""

    def command_publishers(self):
        """How many live publishers of commands there are now (cheap: asked before every
        state)."""

    def surviving_command_publishers(self):
        """After a miss: how many publishers of commands are still alive, once a dead one has
        had the time to show as dead (the graph waits up to a liveliness lease, and returns as
        soon as none is left)."""

    def command_publisher_names(self):
        """The fully qualified names of the nodes publishing commands."""

    def send(self, sample, with_marker):
        """Deliver one state (``with_marker``: this state carries the tether marker)."""

    def send_orbit(self, record):
        """Deliver the :class:`~edt_sim_ros.core.orbit_record.OrbitRecord` of an orbit that
        ended in the step just taken (after that step's state)."""

    def receive(self, wait_s):
        """The :class:`Answer` and :class:`Malformed` items (oldest first) that arrived within
        ``wait_s`` s of wall clock (returns as soon as there are some)."""

    def warn(self, text):
        """Report a problem that does not stop the run (a missed or dropped command)."""


class Recorder(Protocol):
    """Keeps a run: every state sent and every command received, in that order."""

    def state(self, sample, with_marker):
        """Keep one state (after the transport had it)."""

    def orbit(self, record, stamp_ns):
        """Keep an orbit's :class:`~edt_sim_ros.core.orbit_record.OrbitRecord`, learnt at the
        state stamped ``stamp_ns`` (the first state after the orbit's end)."""

    def command(self, item, stamp_ns):
        """Keep an :class:`Answer` or :class:`Malformed` received while the state stamped
        ``stamp_ns`` was the present one."""

    def error(self, text, stamp_ns):
        """Keep the error that stopped the run at the state stamped ``stamp_ns``."""


def _held_text(u):
    return "closed" if u == 1.0 else "open" if u == 0.0 else f"at u = {u:g}"


class ClosedLoop:
    """One run: send the state, take a command, step; the summary at the end.

    Parameters
    ----------
    sim : Simulation
        The simulation to drive (from its present time on).
    transport : Transport
        Where states go and commands come from.
    settings : LoopSettings
    recorder : Recorder, optional
        Keeps every state and every command received.
    report : callable, optional
        Called with a :class:`~edt_sim_ros.loop.status.LoopStatus` every
        ``settings.status_period_s`` of wall clock and at the end.
    """

    def __init__(self, sim, transport, settings, recorder=None, report=None):
        self.sim, self.transport, self.settings = sim, transport, settings
        self.recorder, self.report = recorder, report
        self.tracker = RunTracker(sim)
        self.orbits = OrbitAverager(sim)
        self.altitude_stop = AltitudeStop(settings.until_altitude_m)
        self.stop_reason = "duration"
        self.command = 0.0  # the switch fraction; open until a controller says otherwise
        self.commands = 0  # applied
        self.late = 0  # dropped: late, early, duplicate or malformed
        self.missed = 0
        self.controller_lost = False
        self.error = None
        self.switch_on_s = 0.0  # Int u dt
        self.wall = dict.fromkeys(WALL_PARTS, 0.0)
        self.sample = None  # the last state sent
        self._batch = self.tracker.batch(self.orbits, 1)  # one control period's sample
        self._with_marker = False  # whether it carried the marker
        self._answered_ns = None  # stamp of the last applied command
        self._drop_warned = -math.inf  # wall clock of the last warning about a dropped command
        self._marker_period_ns = seconds_to_ns(settings.marker_period_s)
        self._next_marker_ns = -math.inf  # the first state has a marker (if any)
        self._record_period_ns = seconds_to_ns(settings.record_period_s)
        self._next_record_ns = -math.inf  # the first state is recorded
        self._recorded = False  # whether the recorder kept the present state
        self._start_wall = None
        self._end_s = math.inf  # the simulated time the run ends at (set by run)

    @property
    def stamp_ns(self):
        """The stamp of the present state, integer ns of sim time."""
        return self.sample.stamp_ns

    def step(self, duration_s, u):
        """Advance ``duration_s`` with the switch fraction ``u`` set, sample the state reached
        and track it; the :class:`~edt_sim_ros.loop.sample.Sample` and the record of an orbit
        that ended in the step (None if none did).

        One kernel call steps, samples (:func:`~edt_sim_ros.loop.sample.sample_of_batch`),
        tracks the extremes and feeds the orbit averager; a period with a capture due in it or a
        switch fraction strictly between 0 and 1 goes through ``sim.advance`` and the same
        evaluations from Python (:func:`~edt_sim_ros.loop.sample.sample_of`).  Both count as
        physics in the wall-clock parts.

        Raises
        ------
        SimulationError
            A step or the sample's closed-circuit evaluation failed, or the state turned
            non-finite (before it is sent).
        """
        start = time.perf_counter()
        try:
            sim, batch = self.sim, self._batch
            _, stop = sim.advance_samples(duration_s, self._end_s, 1, batch, closed_lorentz=True)
            if stop == Stop.SINGLE:
                sim.advance(duration_s)
                sample = sample_of(sim, u)
                self.tracker.sample(sim, sample.libration_angles)
                return sample, self.orbits.add(sim, sample.libration_angles,
                                               (sample.r_com_eci_m, sample.v_com_eci_mps))
            if stop == Stop.NON_FINITE:
                raise_non_finite(batch.rows[0], int(batch.counts[BAD]))
            record = self.orbits.end_orbit() if stop == Stop.ORBIT_ENDED else None
            return sample_of_batch(sim, batch, u), record
        finally:
            self.wall["physics"] += time.perf_counter() - start

    def publish(self, sample):
        """Send ``sample``, the present state's, then record it."""
        start = time.perf_counter()
        self.sample = sample
        with_marker = self._with_marker = (self._marker_period_ns > 0
                                           and sample.stamp_ns >= self._next_marker_ns)
        if with_marker:
            self._next_marker_ns = sample.stamp_ns + self._marker_period_ns
        self.transport.send(sample, with_marker)
        sent = time.perf_counter()
        self.wall["ros"] += sent - start
        self._recorded = (self.recorder is not None
                          and (sample.stamp_ns >= self._next_record_ns or self.sim.time_s >=
                               self._end_s - _TIME_EPS_S))  # the last state: always
        if self._recorded:  # while the controller works on the state
            self._next_record_ns = sample.stamp_ns + self._record_period_ns
            self.recorder.state(sample, with_marker)
            self.wall["recording"] += time.perf_counter() - sent

    def _receive(self, wait_s):
        """The transport's commands within ``wait_s``, each recorded as received."""
        start = time.perf_counter()
        received = self.transport.receive(wait_s)
        self.wall["ros"] += time.perf_counter() - start
        if self._recorded:
            for item in received:
                self.recorder.command(item, self.stamp_ns)
        return received

    def _drop(self, why):
        """Count a dropped command; warn at most every DROP_WARNING_PERIOD_S of wall clock."""
        self.late += 1
        now = time.monotonic()
        if now - self._drop_warned >= DROP_WARNING_PERIOD_S:
            self._drop_warned = now
            self.transport.warn(f"dropped a command at t = {self.sim.time_s:g} s: {why} "
                                f"({self.late} dropped so far)")

    def _accept(self, item, state_ns):
        """Apply ``item`` if it answers the state stamped ``state_ns`` (None: free-run, any
        stamp) and none has yet; else drop it.  True when applied."""
        if isinstance(item, Malformed):
            self._drop(f"malformed: {item.reason}")
            return False
        stamp_ns = item.stamp_ns
        if state_ns is not None and (stamp_ns != state_ns or stamp_ns == self._answered_ns):
            kind = ("a duplicate" if stamp_ns == self._answered_ns else
                    "late" if stamp_ns < state_ns else "early")
            self._drop(f"{kind}, it answers t = {stamp_ns / 1e9:g} s (lockstep applies only the "
                       f"command stamped t = {state_ns / 1e9:g} s)")
            return False
        self.command, self._answered_ns = item.u, stamp_ns
        self.commands += 1
        return True

    def take_latest(self):
        """Free-run: apply the latest command that has arrived, if any."""
        for item in self._receive(0.0):
            self._accept(item, None)

    def take_answer(self, wait_s):
        """Wait up to ``wait_s`` (wall clock) for the command answering the present state;
        True when it came and was applied."""
        state_ns = self.stamp_ns
        deadline = time.monotonic() + wait_s
        answered = False
        while not answered:
            remaining = deadline - time.monotonic()
            for item in self._receive(max(remaining, 0.0)):
                answered = self._accept(item, state_ns) or answered
            if remaining <= 0:
                break
        return answered

    def check_one_controller(self):
        """Raise SimulationError if more than one node publishes commands."""
        if self.transport.command_publishers() > 1:
            names = self.transport.command_publisher_names()
            raise SimulationError(
                f"{len(names)} publishers of {CURRENT_CMD_NAME} at t = {self.sim.time_s:g} s "
                f"({', '.join(names)}): lockstep takes exactly one controller (mixed commands "
                "would be a wrong result); stop the others")

    def await_command(self):
        """Lockstep: the command for the present state, through misses and a lost controller.

        Raises
        ------
        SimulationError
            The controller is lost: no live command publisher and none came back within
            ``connect_timeout_s`` (``controller_lost`` is set).
        """
        s = self.settings
        if self.take_answer(s.command_timeout_s):
            return
        self.missed += 1
        if self.transport.surviving_command_publishers():
            self.transport.warn(
                f"no command within {s.command_timeout_s:g} s at t = {self.sim.time_s:g} s;"
                f" holding {_held_text(self.command)} (miss {self.missed})")
            return
        self.transport.warn(
            f"no command within {s.command_timeout_s:g} s at t = {self.sim.time_s:g} s and "
            f"no live controller publishes {CURRENT_CMD_NAME}: waiting up to "
            f"{s.connect_timeout_s:g} s for one (miss {self.missed})")
        deadline = time.monotonic() + s.connect_timeout_s
        wait_s = s.connect_timeout_s
        # the present state to the one that came, until it answers: it may have matched our
        # command subscription before its state subscriptions (a copy it has is ignored)
        while wait_s > 0 and self.transport.wait_for_controller(wait_s):
            self.transport.send(self.sample, self._with_marker)
            if self.take_answer(s.command_timeout_s):
                return
            wait_s = deadline - time.monotonic()
        self.controller_lost = True
        raise SimulationError(
            f"controller lost at t = {self.sim.time_s:g} s: no publisher of "
            f"{CURRENT_CMD_NAME} came back within {s.connect_timeout_s:g} s")

    def take_orbit(self, record):
        """After a step: the ``record`` of an orbit that ended in it (None: none did) to the
        transport and the recorder; True when it ends the run (``settings.until_altitude_m``)."""
        sample = self.sample
        if record is None:
            return False
        self.transport.send_orbit(record)
        if self.recorder is not None:
            self.recorder.orbit(record, sample.stamp_ns)
        if self.altitude_stop.reached(record):
            self.stop_reason = "altitude"
            if self.recorder is not None and not self._recorded:  # the last state: always
                self.recorder.state(sample, self._with_marker)
            return True
        return False

    def summary(self):
        """The summary dict of the run so far (the keys of :meth:`run`)."""
        wall = time.monotonic() - self._start_wall
        summary = dataclasses.asdict(self.tracker.summary(
            self.sim, len(self.orbits.records), self.stop_reason,
            self.altitude_stop.deorbit_time_s))
        summary.update(commands=self.commands, late_commands=self.late,
                       missed_commands=self.missed, controller_lost=self.controller_lost,
                       error=self.error,
                       switch_on_fraction=self.switch_on_s / max(self.sim.time_s, 1e-12),
                       real_time_factor=self.sim.time_s / max(wall, 1e-9), wall_time_s=wall,
                       **{f"wall_{part}_s": seconds for part, seconds in self.wall.items()})
        return summary

    def status(self, summary, final=False):
        """The :class:`~edt_sim_ros.loop.status.LoopStatus` of ``summary``."""
        return status_of(summary, self.transport.command_publishers() > 0,
                         self.settings.lockstep, final)

    def run(self):
        """Run ``settings.duration_s`` of simulated time (or until the mean perigee falls below
        ``settings.until_altitude_m``); the summary dict.

        A run stopped by a SimulationError on the way (non-finite state, lost or second
        controller) returns its summary too, with the message in ``error`` (else None).

        Returns
        -------
        dict
            The :class:`~edt_sim_ros.core.run.RunSummary` fields (``stop_reason``: "duration",
            "altitude", "field_range" or "error"), then ``commands`` (applied),
            ``late_commands`` (dropped), ``missed_commands``, ``controller_lost``, ``error``,
            ``switch_on_fraction`` (the time mean of u), ``real_time_factor``, ``wall_time_s``
            and ``wall_<part>_s`` for each of :data:`~edt_sim_ros.loop.status.WALL_PARTS`.

        Raises
        ------
        SimulationError
            Lockstep and no controller connected within ``connect_timeout_s`` (nothing ran).
        """
        s = self.settings
        if s.lockstep and not self.transport.wait_for_controller(s.connect_timeout_s):
            raise SimulationError(
                f"no controller connected within {s.connect_timeout_s:g} s "
                "(lockstep needs one: start a controller, or set lockstep:=false)")
        end = self.sim.time_s + s.duration_s
        field_end = field_range_end_s(self.sim.scenario)
        if field_end < end:  # the field model's span ends first: stop there, saying so
            end, self.stop_reason = max(field_end, self.sim.time_s), "field_range"
        self._end_s = end
        start_wall = self._start_wall = time.monotonic()
        progress = StatusLine(enabled=s.progress)
        next_status = start_wall if self.report is not None else math.inf
        try:
            self.publish(sample_of(self.sim, 0.0))
            while self.sim.time_s < end - _TIME_EPS_S:
                if s.lockstep:
                    self.check_one_controller()
                    self.await_command()
                else:
                    self.take_latest()
                    if s.real_time_factor > 0:
                        ahead = (self.sim.time_s / s.real_time_factor
                                 - (time.monotonic() - start_wall))
                        if ahead > 0:
                            time.sleep(ahead)
                step = min(s.control_period_s, end - self.sim.time_s)
                u = self.command
                if u != self.sim.switch_fraction:  # setting it refreshes the applied force
                    self.sim.switch_fraction = u
                sample, record = self.step(step, u)
                self.switch_on_s += step * u
                self.publish(sample)
                if self.take_orbit(record):
                    break
                if time.monotonic() >= next_status:
                    next_status = time.monotonic() + s.status_period_s
                    self.report(self.status(self.summary()))
                if s.progress:
                    progress.show(sim_time_text(self.sim.time_s, end,
                                                time.monotonic() - start_wall))
        except SimulationError as error:
            self.error = str(error)
            self.stop_reason = "error"
            if self.recorder is not None:
                self.recorder.error(self.error, seconds_to_ns(self.sim.time_s))
        progress.close()
        summary = self.summary()
        if self.report is not None:
            self.report(self.status(summary, final=True))
        return summary
