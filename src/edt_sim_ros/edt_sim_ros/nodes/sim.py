"""The ``sim`` node: steps the core each control period and publishes the contract's topics.

  ros2 run edt_sim_ros sim --ros-args -p scenario:=case1 -p orbits:=2.0 -p bag:=run.mcap

Lockstep (default; the PX4-SITL pattern): it waits until a controller is connected, and after
each publication waits for the ``/edt/current_cmd`` stamped with that state's stamp before
stepping on (the protocol, with late commands, misses, a lost or a second controller, is
:mod:`edt_sim_ros.loop.protocol`'s).  Free-run: it steps on at ``real_time_factor`` (0 = flat out)
and applies the latest command.  With ``bag`` set it records its own run in-process
(log_time = sim time): every state it publishes and every command it receives.  It answers its
parameter services while it runs (the parameters are read-only).
Parameters: :class:`~edt_sim_ros.nodes.sim_settings.SimSettings`.  The loop itself is
:class:`edt_sim_ros.loop.protocol.ClosedLoop`, shared with the in-process run
(``./edt simulate --controller``); this node gives it the graph as its transport, which encodes
each SI sample as the contract's messages (:mod:`edt_sim_ros.nodes.messages`) and decodes the
commands.

Standard tools: its topics are relative (``--ros-args -r __ns:=/run7`` moves the whole graph);
it publishes the scenario once, latched, on ``edt/scenario``, its health on ``/diagnostics``
about once a second of wall clock and at the end (status ``<node full name>: run``), and logs
its summary at the end (INFO).  Its parameters carry descriptions, units and bounds
(``ros2 param describe``); ``share/edt_sim_ros/params/sim.yaml`` lists them with their
defaults for ``--params-file``.
"""

import dataclasses
import json
import sys
import time

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node

from edt_msgs_py import convert
from edt_msgs_py.qos import COMMAND_LIVELINESS_LEASE_S
from edt_msgs_py.session import RosSession
from edt_msgs_py.topics import (CONTROLLER_STATE_TOPICS, CURRENT_CMD, DIAGNOSTICS, ORBIT, SCENARIO,
                                SIM_PER_ORBIT)
from edt_msgs_py.waiting import SubscriptionWaiter, wait_for_acks
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.nodes.messages import StateEncoder, answer_of, orbit_bytes, published_topics
from edt_sim_ros.nodes.recording import SIM_NODE_NAME, run_recorded, scenario_yaml
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.foxglove_endpoint import foxglove_endpoint
from edt_sim_ros.launcher import StopSignals
from edt_sim_ros.nodes.foxglove_view import live_view
from edt_sim_ros.nodes.record import STOP_SIGNALS
from edt_sim_ros.nodes.sim_settings import declare_and_read
from edt_sim_ros.scenarios import load


class SimNode(Node):
    """Wiring only: parameters, publishers, the command subscription.

    Every endpoint uses the topic's ``ros_name`` (relative: resolved under the node's namespace;
    ``/diagnostics`` absolute).  The command subscription requests the contract's liveliness
    lease (``CURRENT_CMD.qos``) and counts, from its liveliness-changed events, the matched
    publishers that lost their liveliness (:meth:`live_command_publishers`).
    """

    def __init__(self):
        super().__init__(SIM_NODE_NAME)
        self.settings = declare_and_read(self)
        self.topics = published_topics(self.settings.marker_period_s > 0)
        self.pubs = {t.name: self.create_publisher(t.msg_type, t.ros_name, t.qos)
                     for t in self.topics + SIM_PER_ORBIT + (SCENARIO, DIAGNOSTICS)}
        self.not_alive_publishers = 0  # matched command publishers whose lease ran out
        self.command_sub = self.create_subscription(  # raw: decoded from the CDR bytes
            CURRENT_CMD.msg_type, CURRENT_CMD.ros_name, lambda _msg: None, CURRENT_CMD.qos,
            event_callbacks=SubscriptionEventCallbacks(liveliness=self._on_liveliness), raw=True)
        # no executor (see its doc); it answers the parameter services and runs the events too
        self.commands = SubscriptionWaiter(self, [self.command_sub])

    def _on_liveliness(self, status):
        """A liveliness-changed event (``rmw_liveliness_changed_status_t``: absolute counts)."""
        self.not_alive_publishers = status.not_alive_count

    def live_command_publishers(self):
        """Matched command publishers less those whose liveliness lease ran out.

        DDS keeps a dead publisher matched until its participant's lease ends (about 20 s with
        Fast DDS); its liveliness ends one lease (COMMAND_LIVELINESS_LEASE_S) after its last
        assertion and it is counted in ``not_alive_count`` until it is unmatched.  A publisher
        that has not asserted yet (just matched) counts as live.  Fast DDS unmatches before it
        updates the liveliness counts, so this may undercount for a moment, never overcount.
        """
        return max(self.command_sub.get_publisher_count() - self.not_alive_publishers, 0)

    def controller_connected(self):
        """A controller's command publisher is matched with our subscription and live, and
        the state topics have subscribers."""
        return (self.live_command_publishers() > 0
                and all(self.pubs[t.name].get_subscription_count() > 0
                        for t in CONTROLLER_STATE_TOPICS))


class GraphTransport:
    """The closed loop's transport over the graph: publish each sample on the contract's
    topics, wait for ``/edt/current_cmd`` (:class:`~edt_sim_ros.loop.protocol.Transport`).

    Parameters
    ----------
    node : SimNode
    encoder : StateEncoder
        Encodes each sample once (a bag records the same bytes).
    """

    def __init__(self, node, encoder):
        self.node, self.encoder = node, encoder

    #: wall-clock period of the checks while waiting for a controller, s
    POLL_S = 0.05

    #: after a miss, how long to wait for a dead controller's liveliness to run out: one lease
    #: from its last assertion (at the latest when the sim began to wait for the answer), and a
    #: lease of margin for a loaded machine's timers and the event's delivery, s.  A live
    #: controller (a law that stalls) costs this once per miss; a dead one is noticed as soon
    #: as its lease runs out
    LIVELINESS_SETTLE_S = 2 * COMMAND_LIVELINESS_LEASE_S

    def wait_for_controller(self, timeout_s):
        """Wait up to ``timeout_s`` (wall clock) for a connected controller, answering the
        parameter services meanwhile; True if one is connected."""
        return self.node.commands.wait_until(self.node.controller_connected, timeout_s,
                                             self.POLL_S)

    def command_publishers(self):
        """Live publishers of commands matched with the sim's subscription (no wait)."""
        return self.node.live_command_publishers()

    def surviving_command_publishers(self):
        """After a miss: the live publishers of commands once a dead one has had the time to
        lose its liveliness (up to LIVELINESS_SETTLE_S; at once when none is left)."""
        self.node.commands.wait_until(lambda: self.node.live_command_publishers() == 0,
                                      self.LIVELINESS_SETTLE_S, self.POLL_S)
        return self.node.live_command_publishers()

    #: how long to wait for the graph to learn a new publisher's node name, s
    NAME_DISCOVERY_S = 2.0
    _UNKNOWN_NAME = "_NODE_NAME_UNKNOWN_"  # rmw's name of a node not yet discovered

    def command_publisher_names(self):
        """``/namespace/name`` of each node publishing commands (waiting up to
        NAME_DISCOVERY_S for the names of publishers discovered before their nodes)."""
        deadline = time.monotonic() + self.NAME_DISCOVERY_S
        while True:
            infos = self.node.get_publishers_info_by_topic(
                self.node.resolve_topic_name(CURRENT_CMD.ros_name))
            if time.monotonic() > deadline or all(
                    info.node_name != self._UNKNOWN_NAME for info in infos):
                return sorted(f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                              for info in infos)
            time.sleep(self.POLL_S)

    def send(self, sample, with_marker):
        """Publish the sample's messages as the encoder's bytes (a bag records the same)."""
        for topic, data in self.encoder.encode(sample, with_marker):
            self.node.pubs[topic.name].publish(data)

    def send_orbit(self, record):
        """Publish an orbit's record on ``/edt/orbit``."""
        self.node.pubs[ORBIT.name].publish(orbit_bytes(record))

    def receive(self, wait_s):
        """The commands received within ``wait_s`` s of wall clock, decoded from their bytes
        (:func:`~edt_sim_ros.nodes.messages.answer_of`)."""
        return [answer_of(msg) for _, msg in self.node.commands.wait(wait_s)]

    def warn(self, text):
        self.node.get_logger().warning(text)

    def report(self, status):
        """Publish a :class:`~edt_sim_ros.loop.status.LoopStatus` on ``/diagnostics``: one
        status named ``<node full name>: run`` (diagnostic_updater's naming), stamped with the
        present sim time."""
        node = self.node
        stamp = convert.stamp_from_seconds(status.values["sim_time_s"])
        node.pubs[DIAGNOSTICS.name].publish(convert.diagnostics(
            stamp, f"{node.get_fully_qualified_name()}: run", SIM_NODE_NAME, status.level,
            status.message, status.values))


def loop_settings(settings, orbital_period_s):
    """The :class:`~edt_sim_ros.loop.settings.LoopSettings` of the node's parameters (each
    loop knob the node has, by name; the run length from ``duration_s`` or ``orbits``)."""
    s = settings
    knobs = {spec.name: getattr(s, spec.name) for spec in dataclasses.fields(LoopSettings)
             if spec.name != "duration_s" and hasattr(s, spec.name)}
    return LoopSettings(
        duration_s=s.duration_s if s.duration_s > 0 else s.orbits * orbital_period_s, **knobs)


def summary_line(summary):
    """The summary in one line for the log, e.g. ``run finished: 5400 s simulated in 25.1 s
    (real-time factor 215), 5400 commands, 0 missed, 0 late, libration max 3.2 deg, energy
    drift 1.2e-09, switch closed 48 %``."""
    s = summary
    outcome = "finished" if s["error"] is None else f"stopped ({s['error']})"
    return (f"run {outcome}: {s['sim_time_s']:g} s simulated in {s['wall_time_s']:.3g} s "
            f"(real-time factor {s['real_time_factor']:.3g}), {s['commands']} commands, "
            f"{s['missed_commands']} missed, {s['late_commands']} late, libration max "
            f"{s['libration_deg_max']:.3g} deg, energy drift {s['energy_rel_drift']:.2g}, "
            f"switch closed {100 * s['switch_on_fraction']:.0f} %")


#: at the end of a run, the longest the sim waits for its subscribers to acknowledge what it
#: published, s of wall clock (a subscriber that is gone or stuck costs this once).  2 s was too
#: short for a recorder on a loaded machine (tests/test_ecosystem.py's namespaced recording lost
#: the last ~90 states of its run in 1 of 4 runs at 2 busy processes; 0 of 5 with 10 s)
FINAL_ACK_TIMEOUT_S = 10.0


def run_node(node):
    """Build the simulation from the node's parameters, publish the scenario (latched), run it,
    log and write the summary (also of a run stopped by an error: its ``error`` says why); the
    summary."""
    s = node.settings
    endpoint = foxglove_endpoint(s.foxglove or None)  # a bad one: exit 2 before anything runs
    sim = Simulation(load(s.scenario, s.overrides))
    node.pubs[SCENARIO.name].publish(convert.text(scenario_yaml(sim.scenario)))
    encoder = StateEncoder()
    transport = GraphTransport(node, encoder)
    with live_view(endpoint) as view:
        summary = run_recorded(sim, transport, loop_settings(s, sim.orbital_period_s), s.bag,
                               s.scenario, namespace=node.get_namespace(),
                               report=transport.report, encoder=encoder, view=view)
    # the final state (and orbit record) reach a controller or a recorder before the process
    # exits: DDS drops what a writer that is gone has not delivered
    wait_for_acks(node.pubs.values(), FINAL_ACK_TIMEOUT_S, node.context.ok)
    node.get_logger().info(summary_line(summary))
    if s.summary_path:
        with open(s.summary_path, "w") as stream:
            json.dump(summary, stream)
    return summary


def main(args=None):
    """Run the node; the exit status: 0 done, 130 stopped, 2 bad input, 1 the run failed.

    SIGINT and SIGTERM stop it: rclpy's handlers wake the wait and shut the context down, so the
    stop surfaces at a wait (ExternalShutdownException) or at a publish on the shut-down
    context, never inside a bag write; ``run_recorded`` leaves its ``with BagWriter`` and the bag
    is closed, so it reads whole (:class:`RosSession`).  The Python handlers that rclpy's chain
    to only remember the signal (:class:`~edt_sim_ros.launcher.StopSignals`, disarmed): Python's
    own SIGINT handler would raise KeyboardInterrupt wherever the interpreter is, a chunk being
    compressed into the bag included (seen: a bag with no message at all).
    A run stopped by an error (non-finite state, lost or second controller) prints it in one
    line and exits 1, with its bag closed and its summary written.
    """
    try:
        with StopSignals(STOP_SIGNALS), RosSession(args) as session:
            session.node = SimNode()
            error = run_node(session.node)["error"]
    except InputError as error:
        print(f"sim: error: {error}", file=sys.stderr)
        return 2
    except SimulationError as error:
        print(f"sim: run stopped: {error}", file=sys.stderr)
        return 1
    if session.stopped:
        return 130
    if error is not None:
        print(f"sim: run stopped: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
