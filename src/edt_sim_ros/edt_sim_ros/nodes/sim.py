"""The ``sim`` node: steps the core each control period and publishes the contract's topics.

  ros2 run edt_sim_ros sim --ros-args -p scenario:=case1 -p orbits:=2.0 -p bag:=run.mcap

Lockstep (default; the PX4-SITL pattern): it waits until a controller is connected, and after
each publication waits for one ``/edt/current_cmd`` before stepping on; on timeout it holds the
last command, warns and counts the miss.  Free-run: it steps on at ``real_time_factor``
(0 = flat out) and applies the latest command.  With ``bag`` set it records its own run
in-process (log_time = sim time): every state it publishes and every command it receives.
Parameters: :class:`~edt_sim_ros.nodes.sim_settings.SimSettings`.
"""

import dataclasses
import json
import sys
import time

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.serialization import serialize_message

from edt_msgs_py.convert import seconds_to_ns
from edt_msgs_py.topics import CONTROLLER_STATE_TOPICS, CURRENT_CMD, SIM_OPTIONAL, SIM_PUBLISHES
from edt_msgs_py.waiting import SubscriptionWaiter
from edt_sim_ros.bag.writer import BagWriter
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.run import RunTracker
from edt_sim_ros.core.scenario_loader import scenario_to_dict
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.nodes.sim_settings import declare_and_read
from edt_sim_ros.nodes.state_messages import state_messages
from edt_sim_ros.scenarios import load

_TIME_EPS_S = 1e-9


class SimNode(Node):
    """Wiring only: parameters, publishers, the command subscription."""

    def __init__(self):
        super().__init__("edt_sim")
        self.settings = declare_and_read(self)
        self.topics = SIM_PUBLISHES + (SIM_OPTIONAL if self.settings.publish_marker else ())
        self.pubs = {t.name: self.create_publisher(t.msg_type, t.name, t.qos) for t in self.topics}
        command_sub = self.create_subscription(CURRENT_CMD.msg_type, CURRENT_CMD.name,
                                               lambda _msg: None, CURRENT_CMD.qos)
        self.commands = SubscriptionWaiter(self, [command_sub])  # no executor: see its doc

    def controller_connected(self):
        """A controller subscribes to every stamped state topic and publishes commands."""
        return (self.count_publishers(CURRENT_CMD.name) > 0
                and all(self.pubs[t.name].get_subscription_count() > 0
                        for t in CONTROLLER_STATE_TOPICS))


class SimRun:
    """One run of the graph: the loop of publish, wait for a command, step."""

    def __init__(self, node, sim, bag=None):
        self.node, self.sim, self.bag = node, sim, bag
        self.settings = node.settings
        self.tracker = RunTracker(sim)
        self.command = False  # the circuit stays open until a controller says otherwise
        self.commands = 0
        self.missed = 0
        self.switch_on_s = 0.0
        self.wall = {"physics": 0.0, "ros": 0.0, "recording": 0.0}  # where the wall time goes
        if bag is not None:
            for topic in node.topics:
                bag.add_topic(topic.name, topic.type_string, [topic.qos])
            bag.add_topic(CURRENT_CMD.name, CURRENT_CMD.type_string, [CURRENT_CMD.qos])

    def duration_s(self):
        s = self.settings
        return s.duration_s if s.duration_s > 0 else s.orbits * self.sim.orbital_period_s

    def wait_for_controller(self):
        deadline = time.monotonic() + self.settings.connect_timeout_s
        while not self.node.controller_connected():
            if time.monotonic() > deadline:
                raise SimulationError(
                    f"no controller connected within {self.settings.connect_timeout_s:g} s "
                    "(lockstep needs one: start a controller, or set lockstep:=false)")
            time.sleep(0.05)

    def publish(self, switch_applied):
        """Publish the present state; with a bag, serialize once and record the same bytes."""
        stamp_ns = seconds_to_ns(self.sim.time_s)
        start = time.perf_counter()
        messages = state_messages(self.sim, switch_applied, self.settings.publish_marker)
        if self.bag is None:
            for topic, msg in messages:
                self.node.pubs[topic.name].publish(msg)
            self.wall["ros"] += time.perf_counter() - start
            return
        serialized = [(topic, serialize_message(msg)) for topic, msg in messages]  # once for both
        for topic, data in serialized:
            self.node.pubs[topic.name].publish(data)
        published = time.perf_counter()
        for topic, data in serialized:  # while the controller works on the state
            self.bag.write(topic.name, data, log_time_ns=stamp_ns)
        self.wall["ros"] += published - start
        self.wall["recording"] += time.perf_counter() - published

    def take_command(self, wait_s):
        """Collect commands for up to ``wait_s`` (wall clock); True if one arrived."""
        start = time.perf_counter()
        received = [bool(msg.data) for _, msg in self.node.commands.wait(wait_s)]
        self.wall["ros"] += time.perf_counter() - start
        if not received:
            return False
        self.commands += len(received)
        self.command = received[-1]
        if self.bag is not None:
            self.bag.write(CURRENT_CMD.name, CURRENT_CMD.msg_type(data=self.command),
                           log_time_ns=seconds_to_ns(self.sim.time_s))
        return True

    def run(self):
        s = self.settings
        if s.lockstep:
            self.wait_for_controller()
        end = self.sim.time_s + self.duration_s()
        start_wall = time.monotonic()
        self.publish(switch_applied=False)
        last_progress = start_wall
        while self.sim.time_s < end - _TIME_EPS_S:
            if s.lockstep:
                if not self.take_command(s.command_timeout_s):
                    self.missed += 1
                    self.node.get_logger().warning(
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


def run_node(node):
    """Build the simulation from the node's parameters, run it, write the summary."""
    s = node.settings
    scenario = load(s.scenario, s.overrides)
    sim = Simulation(scenario)
    if s.bag:
        with BagWriter(s.bag) as bag:
            bag.add_metadata("scenario", {"yaml": yaml.safe_dump(scenario_to_dict(scenario)),
                                          "source": s.scenario})
            summary = SimRun(node, sim, bag).run()
            bag.add_metadata("summary", {k: json.dumps(v) for k, v in summary.items()})
    else:
        summary = SimRun(node, sim).run()
    if s.summary_path:
        with open(s.summary_path, "w") as stream:
            json.dump(summary, stream)
    return summary


def main(args=None):
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = SimNode()
        run_node(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        status = 130
    except InputError as error:
        print(f"sim: error: {error}", file=sys.stderr)
        status = 2
    except SimulationError as error:
        print(f"sim: run stopped: {error}", file=sys.stderr)
        status = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
