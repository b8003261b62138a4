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
  controller node does it (its ``PART_SOURCES`` conversions and its ``StateAssembler``), so the
  law sees bit for bit the state it would see through the graph.

:func:`run_in_process` is the Python API (sweeps call it); ``./edt simulate --controller NAME``
is a thin command over it.  Both record with :func:`run_recorded`, as the sim node does, so a bag
holds the same topics and metadata (``scenario`` and ``summary``) whichever way it was made.
"""

import dataclasses
import json
import math
import sys
import time
from typing import Protocol

import yaml
from rclpy.serialization import serialize_message

from edt_controller_ros.assembler import StateAssembler
from edt_controller_ros.laws import LAWS, make_law
from edt_controller_ros.node import PART_SOURCES, decide
from edt_msgs_py.convert import ns_from_stamp, seconds_to_ns
from edt_msgs_py.topics import CURRENT, CURRENT_CMD, SIM_OPTIONAL, SIM_PUBLISHES
from edt_sim_ros.bag.writer import BagWriter
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.run import RunTracker
from edt_sim_ros.core.scenario_loader import scenario_to_dict
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.nodes.state_messages import state_messages

_TIME_EPS_S = 1e-9
#: where a run's wall time goes: the physics, the transport (building, publishing and answering
#: the messages; named "ros" as in the graph), the bag
WALL_PARTS = ("physics", "ros", "recording")


def published_topics(with_marker=False):
    """The topics a run publishes (and records), in the contract's publication order."""
    return SIM_PUBLISHES + (SIM_OPTIONAL if with_marker else ())


class Transport(Protocol):
    """Where the loop's states go and where its commands come from."""

    def connect(self):
        """Wait until a controller is there to answer (lockstep only)."""

    def send(self, messages, serialized=None):
        """Deliver one state: ``[(topic, message), ...]``, and the same as CDR bytes when a bag
        records the run (``[(topic, bytes), ...]``, else None)."""

    def receive(self, wait_s):
        """The commands (bools, oldest first) that arrived within ``wait_s`` s of wall clock."""

    def warn(self, text):
        """Report a problem that does not stop the run (a missed command)."""


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """How the loop runs (SI units; wall-clock times say so)."""

    duration_s: float  # simulated time to run
    control_period_s: float = 1.0  # simulated time between two states / commands
    lockstep: bool = True  # wait for one command after each state before stepping on
    command_timeout_s: float = 5.0  # wall clock: how long lockstep waits for a command
    real_time_factor: float = 0.0  # free-run only: sim seconds per wall second, 0 = flat out
    publish_marker: bool = False  # also the tether as a Marker
    progress: bool = False  # print progress (sim time, real-time factor) to stderr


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
        Records every published state and every command taken (log_time = sim time, ns).
    """

    def __init__(self, sim, transport, settings, bag=None):
        self.sim, self.transport, self.settings, self.bag = sim, transport, settings, bag
        self.tracker = RunTracker(sim)
        self.command = False  # the circuit stays open until a controller says otherwise
        self.commands = 0
        self.missed = 0
        self.switch_on_s = 0.0
        self.wall = dict.fromkeys(WALL_PARTS, 0.0)
        if bag is not None:
            for topic in published_topics(settings.publish_marker) + (CURRENT_CMD,):
                bag.add_topic(topic.name, topic.type_string, [topic.qos])

    def publish(self, switch_applied):
        """Send the present state; with a bag, serialize once and record the same bytes."""
        stamp_ns = seconds_to_ns(self.sim.time_s)
        start = time.perf_counter()
        messages = state_messages(self.sim, switch_applied, self.settings.publish_marker)
        if self.bag is None:
            self.transport.send(messages)
            self.wall["ros"] += time.perf_counter() - start
            return
        serialized = [(topic, serialize_message(msg)) for topic, msg in messages]  # once for both
        self.transport.send(messages, serialized)
        sent = time.perf_counter()
        for topic, data in serialized:  # while the controller works on the state
            self.bag.write(topic.name, data, log_time_ns=stamp_ns)
        self.wall["ros"] += sent - start
        self.wall["recording"] += time.perf_counter() - sent

    def take_command(self, wait_s):
        """Collect commands for up to ``wait_s`` (wall clock); True if one arrived."""
        start = time.perf_counter()
        received = self.transport.receive(wait_s)
        self.wall["ros"] += time.perf_counter() - start
        if not received:
            return False
        self.commands += len(received)
        self.command = bool(received[-1])
        if self.bag is not None:
            self.bag.write(CURRENT_CMD.name, CURRENT_CMD.msg_type(data=self.command),
                           log_time_ns=seconds_to_ns(self.sim.time_s))
        return True

    def run(self):
        """Run ``settings.duration_s`` of simulated time; the summary dict.

        Returns
        -------
        dict
            The :class:`~edt_sim_ros.core.run.RunSummary` fields, then ``commands``,
            ``missed_commands``, ``switch_on_fraction``, ``real_time_factor``, ``wall_time_s``
            and ``wall_<part>_s`` for each of :data:`WALL_PARTS`.

        Raises
        ------
        SimulationError
            The state turned non-finite, or (graph) no controller connected.
        """
        s = self.settings
        if s.lockstep:
            self.transport.connect()
        end = self.sim.time_s + s.duration_s
        start_wall = time.monotonic()
        self.publish(switch_applied=False)
        last_progress = start_wall
        while self.sim.time_s < end - _TIME_EPS_S:
            if s.lockstep:
                if not self.take_command(s.command_timeout_s):
                    self.missed += 1
                    self.transport.warn(
                        f"no command within {s.command_timeout_s:g} s at t = {self.sim.time_s:g} s;"
                        f" holding {'closed' if self.command else 'open'} (miss {self.missed})")
            else:
                self.take_command(0.0)
                if s.real_time_factor > 0:
                    ahead = self.sim.time_s / s.real_time_factor - (time.monotonic() - start_wall)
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
            if s.progress and time.monotonic() - last_progress > 0.5:
                last_progress = time.monotonic()
                rtf = self.sim.time_s / max(last_progress - start_wall, 1e-9)
                print(f"\rt = {self.sim.time_s:9.1f} / {end:.1f} s   real-time factor {rtf:7.0f}",
                      end="", file=sys.stderr, flush=True)
        if s.progress:
            print(file=sys.stderr)
        wall = time.monotonic() - start_wall
        summary = dataclasses.asdict(self.tracker.summary(self.sim))
        summary.update(commands=self.commands, missed_commands=self.missed,
                       switch_on_fraction=self.switch_on_s / max(self.sim.time_s, 1e-12),
                       real_time_factor=self.sim.time_s / max(wall, 1e-9), wall_time_s=wall,
                       **{f"wall_{part}_s": seconds for part, seconds in self.wall.items()})
        return summary


def run_recorded(sim, transport, settings, bag_path=None, source=""):
    """Run a :class:`ClosedLoop`, recorded to ``bag_path`` when given; the summary dict.

    The bag gets the metadata records ``scenario`` (``yaml``: the scenario as loaded, ``source``:
    where it came from) and, at the end, ``summary`` (each value as JSON).

    Raises
    ------
    InputError
        The bag cannot be created.
    """
    if not bag_path:
        return ClosedLoop(sim, transport, settings).run()
    with BagWriter(bag_path) as bag:
        bag.add_metadata("scenario", {"yaml": yaml.safe_dump(scenario_to_dict(sim.scenario)),
                                      "source": str(source)})
        summary = ClosedLoop(sim, transport, settings, bag).run()
        bag.add_metadata("summary", {k: json.dumps(v) for k, v in summary.items()})
    return summary


class InProcessTransport:
    """A control law in this process, fed the state exactly as the controller node feeds it.

    Each state's stamped messages are converted by the node's ``PART_SOURCES`` (topic ->
    SI value) and offered to a :class:`~edt_controller_ros.assembler.StateAssembler`, the latest
    ``/edt/current`` is set first (the contract publishes it before the stamped topics); when the
    state completes the law is called once (``decide``) and its command is what :meth:`receive`
    returns next.  The law answers every state, the last one included, as in the graph.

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

    def connect(self):
        """Nothing to wait for: the law is here."""

    def send(self, messages, serialized=None):
        """Assemble the state from ``messages`` and ask the law.

        Raises
        ------
        SimulationError
            The messages did not complete a state (a stamped topic missing or out of order).
        """
        state = None
        for topic, msg in messages:
            if topic.name == CURRENT.name:
                self.assembler.set_current(msg.data)
            elif topic.name in self._parts:
                part, convert = self._parts[topic.name]
                _, completed = self.assembler.offer(part, ns_from_stamp(msg.header.stamp),
                                                    convert(msg))
                state = completed if completed is not None else state
        if state is None:
            wanted = ", ".join(topic.name for topic, _ in PART_SOURCES.values())
            raise SimulationError(f"a published state did not complete a controller state "
                                  f"(it needs {wanted}, one stamp each)")
        self._pending.append(decide(self.law, state))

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
    if not (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0):
        raise InputError(f"{name} = {value!r}: must be a finite number > 0")
    return float(value)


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
        The state turned non-finite.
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
    return {**summary, "controller": name}
