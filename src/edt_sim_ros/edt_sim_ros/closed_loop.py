"""The lockstep closed loop, shared by the ROS graph and the in-process run.

One loop, :class:`ClosedLoop`: publish the state (the contract's messages of
:func:`~edt_sim_ros.nodes.state_messages.state_messages`), take the controller's command, step
the simulation one control period with it, and again; optionally record every state and command
to a bag (log_time = sim time).  Where the messages go and where the commands come from is a
*transport*:

- the graph (:class:`edt_sim_ros.nodes.sim.GraphTransport`) publishes the messages on the
  contract's topics and waits for ``/edt/current_cmd`` from a controller process;
- :class:`InProcessTransport` hands the same messages to a control law in this process, converted
  and assembled into a :class:`~edt_controller_ros.state.ControllerState` exactly as the
  controller node does it (its ``PART_SOURCES`` conversions, its ``StateAssembler`` and its
  ``answer``), so the law sees bit for bit the state it would see through the graph and answers
  with the same stamped command message.

The protocol (lockstep)
-----------------------
- A command carries the stamp of the state it answers (``header.stamp``).  After publishing the
  state stamped t the loop applies only the first command stamped t; a command stamped otherwise
  (late: an earlier state; early: a later one; duplicate: t again) or malformed is dropped and
  counted (``late_commands``; a throttled warning says why).
- No answer within ``command_timeout_s``: a miss (``missed_commands``).  While a controller
  is still alive (the graph: its command publisher's liveliness lease has not run out) the loop
  holds the last command and steps on; if none is left it waits up to ``connect_timeout_s``
  for one, sends the present state to the one that came until it answers (a controller answers
  each stamp once, so a copy it already has is ignored) and goes on as if it had been there;
  else the run stops: ``controller_lost``.
- Exactly one controller: a second publisher of commands stops the run (its nodes named).
- Free-run applies the latest command received, whatever its stamp.

A run that stops on an error (the state turned non-finite, a lost or second controller) still
returns its summary, with the message in ``error``; a bag gets the message as an ERROR on
``/rosout`` (stamped with the last state's time) and the summary, and is closed.

Status and pictures
-------------------
- With a ``report`` callable the loop hands it a :class:`LoopStatus` about once a second of
  wall clock (``settings.status_period_s``) and once at the end, with the summary's values
  (the sim node publishes it on ``/diagnostics``).  Between two reports the loop only reads the
  monotonic clock.
- The tether marker goes with a state every ``settings.marker_period_s`` of simulated time
  (deterministic: a bag holds the same markers however fast the run went; 0 = none).

:func:`run_in_process` is the Python API (sweeps call it); ``./edt simulate --controller NAME``
is a thin command over it.  Both record with :func:`run_recorded`, as the sim node does, so a bag
holds the same topics and metadata (``scenario`` and ``summary``) whichever way it was made.
"""

import dataclasses
import json
import math
import sys
import time
from typing import NamedTuple, Protocol

import yaml
from rclpy.serialization import serialize_message

from edt_controller_ros.assembler import StateAssembler
from edt_controller_ros.laws import LAWS, make_law
from edt_controller_ros.node import PART_SOURCES, answer
from edt_msgs_py.convert import (command_from_joy, error_log, ns_from_stamp, seconds_to_ns,
                                 stamp_from_ns, text)
from edt_msgs_py.topics import CURRENT_CMD, ROSOUT, SCENARIO, SIM_OPTIONAL, SIM_PUBLISHES
from edt_sim_ros.bag.writer import BagWriter
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.run import RunTracker
from edt_sim_ros.core.scenario_loader import scenario_to_dict
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.nodes.state_messages import state_messages
from edt_sim_ros.progress import StatusLine, sim_time_text
from edt_validation.validators import finite_positive, require

_TIME_EPS_S = 1e-9
#: where a run's wall time goes: the physics, the transport (building, publishing and answering
#: the messages; named "ros" as in the graph), the bag
WALL_PARTS = ("physics", "ros", "recording")
#: the sim's node name, and the logger name of the error it records in a bag
SIM_NODE_NAME = "edt_sim"
#: least wall-clock time between two warnings about dropped commands, s
DROP_WARNING_PERIOD_S = 5.0
#: the sim-time period of the tether marker by default, s (at the graph's usual real-time factor
#: of about 200 some 20 markers per wall-clock second; one state in ten of a bag has one)
MARKER_PERIOD_S = 10.0
#: the summary keys a :class:`LoopStatus` carries (``/diagnostics`` values), in its order
STATUS_KEYS = ("sim_time_s", "real_time_factor", "commands", "missed_commands", "late_commands",
               "controller_lost", "energy_rel_drift", "integrator_method", "max_step_s", "steps")


class LoopStatus(NamedTuple):
    """The loop's health as it runs (and at the end): what ``/diagnostics`` shows."""

    level: str  #: "ok", "warn" (a missed or dropped command, no controller) or "error"
    message: str  #: one line: "running", "finished" or the error that stopped the run
    values: dict  #: ``controller_connected`` (bool), then :data:`STATUS_KEYS` of the summary
    final: bool  #: True for the report at the end (its values are the returned summary's)


def scenario_yaml(scenario):
    """The scenario as loaded, every key, as YAML (the bag's ``scenario`` record and
    ``/edt/scenario``)."""
    return yaml.safe_dump(scenario_to_dict(scenario))


def published_topics(with_marker=False):
    """The topics a run publishes (and records), in the contract's publication order."""
    return SIM_PUBLISHES + (SIM_OPTIONAL if with_marker else ())


class Transport(Protocol):
    """Where the loop's states go and where its commands come from."""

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

    def send(self, messages, serialized=None):
        """Deliver one state: ``[(topic, message), ...]``, and the same as CDR bytes when a bag
        records the run (``[(topic, bytes), ...]``, else None)."""

    def receive(self, wait_s):
        """The command messages (``CURRENT_CMD.msg_type``, oldest first) that arrived within
        ``wait_s`` s of wall clock (returns as soon as there are some)."""

    def warn(self, text):
        """Report a problem that does not stop the run (a missed or dropped command)."""


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """How the loop runs (SI units; wall-clock times say so)."""

    duration_s: float  # simulated time to run
    control_period_s: float = 1.0  # simulated time between two states / commands
    lockstep: bool = True  # wait for one command after each state before stepping on
    command_timeout_s: float = 5.0  # wall clock: how long lockstep waits for a command
    connect_timeout_s: float = 60.0  # wall clock: how long lockstep waits for a controller
    real_time_factor: float = 0.0  # free-run only: sim seconds per wall second, 0 = flat out
    marker_period_s: float = MARKER_PERIOD_S  # sim time between two tether markers, 0 = none
    progress: bool = False  # print progress (sim time, real-time factor) to stderr
    status_period_s: float = 1.0  # wall clock between two status reports


class ClosedLoop:
    """One run: publish the state, take a command, step; the summary at the end.

    Parameters
    ----------
    sim : Simulation
        The simulation to drive (from its present time on).
    transport : Transport
        Where states go and commands come from.
    settings : LoopSettings
    bag : BagWriter, optional
        Records every published state and every command received (log_time = sim time, ns).
    report : callable, optional
        Called with a :class:`LoopStatus` every ``settings.status_period_s`` of wall clock and
        at the end.
    """

    def __init__(self, sim, transport, settings, bag=None, report=None):
        self.sim, self.transport, self.settings, self.bag = sim, transport, settings, bag
        self.report = report
        self.tracker = RunTracker(sim)
        self.command = False  # the circuit stays open until a controller says otherwise
        self.commands = 0  # applied
        self.late = 0  # dropped: late, early, duplicate or malformed
        self.missed = 0
        self.controller_lost = False
        self.error = None
        self.switch_on_s = 0.0
        self.wall = dict.fromkeys(WALL_PARTS, 0.0)
        self._sent = None  # the last state sent: (messages, serialized)
        self._answered_ns = None  # stamp of the last applied command
        self._drop_warned = -math.inf  # wall clock of the last warning about a dropped command
        self._marker_period_ns = seconds_to_ns(settings.marker_period_s)
        self._next_marker_ns = -math.inf  # the first state has a marker (if any)
        self._start_wall = None
        if bag is not None:
            for topic in published_topics(settings.marker_period_s > 0) + (CURRENT_CMD,):
                bag.add_topic(topic.name, topic.type_string, [topic.qos])

    @property
    def stamp_ns(self):
        """The stamp of the present state, integer ns of sim time."""
        return seconds_to_ns(self.sim.time_s)

    def publish(self, switch_applied):
        """Send the present state; with a bag, serialize once and record the same bytes."""
        stamp_ns = self.stamp_ns
        start = time.perf_counter()
        with_marker = self._marker_period_ns > 0 and stamp_ns >= self._next_marker_ns
        if with_marker:
            self._next_marker_ns = stamp_ns + self._marker_period_ns
        messages = state_messages(self.sim, switch_applied, with_marker)
        if self.bag is None:
            self._sent = (messages, None)
            self.transport.send(messages)
            self.wall["ros"] += time.perf_counter() - start
            return
        serialized = [(topic, serialize_message(msg)) for topic, msg in messages]  # once for both
        self._sent = (messages, serialized)
        self.transport.send(messages, serialized)
        sent = time.perf_counter()
        for topic, data in serialized:  # while the controller works on the state
            self.bag.write(topic.name, data, log_time_ns=stamp_ns)
        self.wall["ros"] += sent - start
        self.wall["recording"] += time.perf_counter() - sent

    def _receive(self, wait_s):
        """The transport's commands within ``wait_s``, each recorded as received."""
        start = time.perf_counter()
        received = self.transport.receive(wait_s)
        self.wall["ros"] += time.perf_counter() - start
        if self.bag is not None:
            for msg in received:
                self.bag.write(CURRENT_CMD.name, msg, log_time_ns=self.stamp_ns)
        return received

    def _drop(self, why):
        """Count a dropped command; warn at most every DROP_WARNING_PERIOD_S of wall clock."""
        self.late += 1
        now = time.monotonic()
        if now - self._drop_warned >= DROP_WARNING_PERIOD_S:
            self._drop_warned = now
            self.transport.warn(f"dropped a command at t = {self.sim.time_s:g} s: {why} "
                                f"({self.late} dropped so far)")

    def _accept(self, msg, state_ns):
        """Apply ``msg`` if it answers the state stamped ``state_ns`` (None: free-run, any
        stamp) and none has yet; else drop it.  True when applied."""
        try:
            stamp_ns, closed = command_from_joy(msg)
        except ValueError as error:
            self._drop(f"malformed: {error}")
            return False
        if state_ns is not None and (stamp_ns != state_ns or stamp_ns == self._answered_ns):
            kind = ("a duplicate" if stamp_ns == self._answered_ns else
                    "late" if stamp_ns < state_ns else "early")
            self._drop(f"{kind}, it answers t = {stamp_ns / 1e9:g} s (lockstep applies only the "
                       f"command stamped t = {state_ns / 1e9:g} s)")
            return False
        self.command, self._answered_ns = closed, stamp_ns
        self.commands += 1
        return True

    def take_latest(self):
        """Free-run: apply the latest command that has arrived, if any."""
        for msg in self._receive(0.0):
            self._accept(msg, None)

    def take_answer(self, wait_s):
        """Wait up to ``wait_s`` (wall clock) for the command answering the present state;
        True when it came and was applied."""
        state_ns = self.stamp_ns
        deadline = time.monotonic() + wait_s
        answered = False
        while not answered:
            remaining = deadline - time.monotonic()
            for msg in self._receive(max(remaining, 0.0)):
                answered = self._accept(msg, state_ns) or answered
            if remaining <= 0:
                break
        return answered

    def check_one_controller(self):
        """Raise SimulationError if more than one node publishes commands."""
        if self.transport.command_publishers() > 1:
            names = self.transport.command_publisher_names()
            raise SimulationError(
                f"{len(names)} publishers of {CURRENT_CMD.name} at t = {self.sim.time_s:g} s "
                f"({', '.join(names)}): lockstep takes exactly one controller (mixed commands "
                "would be a wrong result); stop the others")

    def await_command(self):
        """Lockstep: the command for the present state, through misses and a lost controller.

        Raises
        ------
        SimulationError
            The controller is lost: no command publisher and none came back within
            ``connect_timeout_s`` (``controller_lost`` is set).
        """
        s = self.settings
        if self.take_answer(s.command_timeout_s):
            return
        self.missed += 1
        held = "closed" if self.command else "open"
        if self.transport.surviving_command_publishers():
            self.transport.warn(
                f"no command within {s.command_timeout_s:g} s at t = {self.sim.time_s:g} s;"
                f" holding {held} (miss {self.missed})")
            return
        self.transport.warn(
            f"no command within {s.command_timeout_s:g} s at t = {self.sim.time_s:g} s and "
            f"no live controller publishes {CURRENT_CMD.name}: waiting up to "
            f"{s.connect_timeout_s:g} s for one (miss {self.missed})")
        deadline = time.monotonic() + s.connect_timeout_s
        wait_s = s.connect_timeout_s
        # the present state to the one that came, until it answers: it may have matched our
        # command subscription before its state subscriptions (a copy it has is ignored)
        while wait_s > 0 and self.transport.wait_for_controller(wait_s):
            self.transport.send(*self._sent)
            if self.take_answer(s.command_timeout_s):
                return
            wait_s = deadline - time.monotonic()
        self.controller_lost = True
        raise SimulationError(
            f"controller lost at t = {self.sim.time_s:g} s: no publisher of "
            f"{CURRENT_CMD.name} came back within {s.connect_timeout_s:g} s")

    def record_error(self, text):
        """Write ``text`` into the bag as an ERROR on ``/rosout`` at the present sim time."""
        self.bag.add_topic(ROSOUT.name, ROSOUT.type_string, [ROSOUT.qos])
        self.bag.write(ROSOUT.name, error_log(text, SIM_NODE_NAME, stamp_from_ns(self.stamp_ns)),
                       log_time_ns=self.stamp_ns)

    def summary(self):
        """The summary dict of the run so far (the keys of :meth:`run`)."""
        wall = time.monotonic() - self._start_wall
        summary = dataclasses.asdict(self.tracker.summary(self.sim))
        summary.update(commands=self.commands, late_commands=self.late,
                       missed_commands=self.missed, controller_lost=self.controller_lost,
                       error=self.error,
                       switch_on_fraction=self.switch_on_s / max(self.sim.time_s, 1e-12),
                       real_time_factor=self.sim.time_s / max(wall, 1e-9), wall_time_s=wall,
                       **{f"wall_{part}_s": seconds for part, seconds in self.wall.items()})
        return summary

    def status(self, summary, final=False):
        """The :class:`LoopStatus` of ``summary`` (a :meth:`summary` dict)."""
        connected = self.transport.command_publishers() > 0
        if summary["error"] is not None:
            level, message = "error", f"stopped: {summary['error']}"
        else:
            troubled = (summary["missed_commands"] or summary["late_commands"]
                        or (self.settings.lockstep and not connected and not final))
            level, message = ("warn" if troubled else "ok"), ("finished" if final else "running")
        values = {"controller_connected": connected,
                  **{key: summary[key] for key in STATUS_KEYS}}
        return LoopStatus(level, message, values, final)

    def run(self):
        """Run ``settings.duration_s`` of simulated time; the summary dict.

        A run stopped by a SimulationError on the way (non-finite state, lost or second
        controller) returns its summary too, with the message in ``error`` (else None).

        Returns
        -------
        dict
            The :class:`~edt_sim_ros.core.run.RunSummary` fields, then ``commands`` (applied),
            ``late_commands`` (dropped), ``missed_commands``, ``controller_lost``, ``error``,
            ``switch_on_fraction``, ``real_time_factor``, ``wall_time_s`` and ``wall_<part>_s``
            for each of :data:`WALL_PARTS`.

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
        start_wall = self._start_wall = time.monotonic()
        progress = StatusLine(enabled=s.progress)
        next_status = start_wall if self.report is not None else math.inf
        try:
            self.publish(switch_applied=False)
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
                self.sim.switch_closed = self.command
                start = time.perf_counter()
                self.sim.advance(step)
                self.wall["physics"] += time.perf_counter() - start
                self.switch_on_s += step if self.command else 0.0
                self.publish(switch_applied=self.command)
                self.tracker.sample(self.sim)  # while the controller works on the state
                if time.monotonic() >= next_status:
                    next_status = time.monotonic() + s.status_period_s
                    self.report(self.status(self.summary()))
                if s.progress:
                    progress.show(sim_time_text(self.sim.time_s, end,
                                                time.monotonic() - start_wall))
        except SimulationError as error:
            self.error = str(error)
            if self.bag is not None:
                self.record_error(self.error)
        progress.close()
        summary = self.summary()
        if self.report is not None:
            self.report(self.status(summary, final=True))
        return summary


def run_recorded(sim, transport, settings, bag_path=None, source="", *, namespace="/",
                 report=None):
    """Run a :class:`ClosedLoop`, recorded to ``bag_path`` when given; the summary dict.

    The bag gets the metadata records ``scenario`` (``yaml``: the scenario as loaded, ``source``:
    where it came from), ``graph`` (``namespace``: the ROS namespace of the graph that ran it;
    the bag's topic names are the contract's, those of the default namespace, whatever it was)
    and, at the end, ``summary`` (each value as JSON), also when the run stopped on an error
    (``summary["error"]``; the bag then holds it on ``/rosout`` too).  Its first message is the
    scenario YAML on ``/edt/scenario`` (latched, at the start time), as the sim publishes it.

    Parameters
    ----------
    sim, transport, settings
        As :class:`ClosedLoop`'s.
    bag_path : str or os.PathLike, optional
    source : str
        Where the scenario came from.
    namespace : str
        The graph's namespace, for the ``graph`` record.
    report : callable, optional
        The loop's status reports (:class:`ClosedLoop`).

    Raises
    ------
    InputError
        The bag cannot be created.
    SimulationError
        Lockstep and no controller connected (:meth:`ClosedLoop.run`).
    """
    if not bag_path:
        return ClosedLoop(sim, transport, settings, report=report).run()
    with BagWriter(bag_path) as bag:
        scenario = scenario_yaml(sim.scenario)
        bag.add_metadata("scenario", {"yaml": scenario, "source": str(source)})
        bag.add_metadata("graph", {"namespace": namespace})
        bag.add_topic(SCENARIO.name, SCENARIO.type_string, [SCENARIO.qos])
        bag.write(SCENARIO.name, text(scenario), log_time_ns=seconds_to_ns(sim.time_s))
        summary = ClosedLoop(sim, transport, settings, bag, report).run()
        bag.add_metadata("summary", {k: json.dumps(v) for k, v in summary.items()})
    return summary


class InProcessTransport:
    """A control law in this process, fed the state exactly as the controller node feeds it.

    Each state's stamped messages are converted by the node's ``PART_SOURCES`` (topic ->
    SI value) and offered to a :class:`~edt_controller_ros.assembler.StateAssembler`; when the
    state completes the law answers it once (the node's ``answer``: the command message stamped
    with the state's stamp) and that message is what :meth:`receive` returns next.  The law
    answers every state, the last one included, as in the graph.

    Parameters
    ----------
    law : object with ``command(state) -> bool``
    """

    def __init__(self, law):
        self.law = law
        self.assembler = StateAssembler()
        self._parts = {topic.name: (part, convert)
                       for part, (topic, convert) in PART_SOURCES.items()}
        self._pending = []

    def wait_for_controller(self, timeout_s):
        """The law is here: True at once."""
        return True

    def command_publishers(self):
        """One: the law."""
        return 1

    def surviving_command_publishers(self):
        """One: the law (it never dies)."""
        return 1

    def command_publisher_names(self):
        """The law's class name."""
        return [type(self.law).__name__]

    def send(self, messages, serialized=None):
        """Assemble the state from ``messages`` and ask the law.

        Raises
        ------
        SimulationError
            The messages did not complete a state (a stamped topic missing or out of order).
        """
        state = None
        for topic, msg in messages:
            if topic.name in self._parts:
                part, convert = self._parts[topic.name]
                _, completed = self.assembler.offer(part, ns_from_stamp(msg.header.stamp),
                                                    convert(msg))
                state = completed if completed is not None else state
        if state is None:
            wanted = ", ".join(topic.name for topic, _ in PART_SOURCES.values())
            raise SimulationError(f"a published state did not complete a controller state "
                                  f"(it needs {wanted}, one stamp each)")
        self._pending.append(answer(self.law, state))

    def receive(self, wait_s):
        """The law's answer to the last state (never waits)."""
        answers, self._pending = self._pending, []
        return answers

    def warn(self, text):
        print(f"edt: {text}", file=sys.stderr)


def law_named(name):
    """A new instance of the built-in law ``name``.

    Raises
    ------
    InputError
        If no built-in law has that name (the message lists the known ones).
    """
    if name not in LAWS:
        raise InputError(f"controller {name!r} is not a built-in law; known: {', '.join(LAWS)}")
    return make_law(name)


def _check_positive(name, value):
    return float(require(value, finite_positive, name, InputError))


def run_in_process(scenario, controller, duration_s=None, control_period_s=1.0, bag=None, *,
                   orbits=1.0, source="", progress=False):
    """Run ``scenario`` in lockstep with a control law in this process, without ROS; the summary.

    The same loop, states and recording as ``./edt run`` (the sim node and a controller node),
    so the switch sequence and the final state agree with a graph run bit for bit.

    Parameters
    ----------
    scenario : Scenario
        A loaded scenario (``edt_sim_ros.scenarios.load(name_or_path, overrides)``).
    controller : str or object with ``command(state) -> bool``
        A built-in law's name (``edt_controller_ros.laws.LAWS``) or a law object.
    duration_s : float, optional
        Simulated time to run, s; None: ``orbits`` orbital periods.
    control_period_s : float
        Simulated time between two states / commands, s.
    bag : str or os.PathLike, optional
        Record the run to this MCAP file (the sim node's topics and metadata).
    orbits : float
        Run length in orbital periods when ``duration_s`` is None.
    source : str
        Where the scenario came from, for the bag's ``scenario`` metadata (e.g. its file path).
    progress : bool
        Print the sim time and real-time factor to stderr while running.

    Returns
    -------
    dict
        The keys of :meth:`ClosedLoop.run`, then ``controller`` (the name, or the law's class
        name): those of ``./edt run``, in its order (``missed_commands`` is 0 here).

    Raises
    ------
    InputError
        Unknown controller name, a non-positive duration or period, a bag that cannot be created.
    SimulationError
        The run stopped on an error (the state turned non-finite); the bag, when given, is
        closed and holds the error and the summary.
    """
    law = law_named(controller) if isinstance(controller, str) else controller
    name = controller if isinstance(controller, str) else type(controller).__name__
    control_period_s = _check_positive("control_period_s", control_period_s)
    sim = Simulation(scenario)
    if duration_s is None:
        duration_s = _check_positive("orbits", orbits) * sim.orbital_period_s
    settings = LoopSettings(duration_s=_check_positive("duration_s", duration_s),
                            control_period_s=control_period_s, progress=progress)
    summary = run_recorded(sim, InProcessTransport(law), settings, bag, source)
    if summary["error"] is not None:
        raise SimulationError(summary["error"])
    return {**summary, "controller": name}
