"""The ROS 2 graph: sim and controller as processes, lockstep, the recorded bag, play.

Oracles: the graph contract (edt_msgs_py), a law whose every command is known before the run
(tests/data/switching_law.py: closed for 3 states, open for 3, ...; the shipped on_off never
opens on the shipped scenarios, so a run of it cannot tell a switch from a stuck one), and two
independent bag readers (rosbags, mcap_ros2).  Each test has its own ROS_DOMAIN_ID.
"""

import json
import os
import subprocess
import threading

import numpy as np
import pytest
import rclpy
from mcap_ros2.reader import read_ros2_messages
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rosbags.highlevel import AnyReader

from bag_processes import wait_until
from conftest import EDT, SWITCHING_LAW_FILE, switching_law
from edt_msgs_py.convert import command_from_joy
from edt_msgs_py.topics import (CLOCK, CONTROLLER_STATE_TOPICS, CURRENT, CURRENT_CMD,
                                SIM_PUBLISHES, SWITCH_STATE, TETHER_MARKER, TETHER_NODES)
from edt_sim_ros import launcher
from edt_sim_ros.bag import BagReader, BagWriter
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.scenario_loader import load_scenario
from edt_sim_ros.scenarios import load

DURATION_S = 20
FAST = ["--set", "tether.elements=4"]
TIMEOUT_S = 120
SWITCH_PERIOD_S = 3.0  # the law's: its switch changes every 3 states
SWITCHING = f"{SWITCHING_LAW_FILE}:EveryFewPeriods"
#: the law's command for each state k = 0 .. DURATION_S - 1 (known before the run)
KNOWN_COMMANDS = switching_law.expected(range(DURATION_S), SWITCH_PERIOD_S)


def edt(domain_id, *args):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    result = subprocess.run([EDT, *args], capture_output=True, text=True, timeout=TIMEOUT_S,
                            env=env)
    assert result.returncode == 0, result.stderr
    return result


def run_graph(domain_id, controller, bag, duration_s=DURATION_S, extra=()):
    result = edt(domain_id, "run", "reference", "--controller", controller, "--bag", str(bag),
                 "--duration-s", str(duration_s), "--json", *FAST, *extra)
    return json.loads(result.stdout.strip().splitlines()[-1])


def by_topic(bag):
    """{topic: [(log_time_ns, message), ...]} decoded by rosbags, with its own typestore."""
    with AnyReader([bag]) as reader:
        out = {}
        for connection, timestamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (timestamp, reader.deserialize(raw, connection.msgtype)))
        return out


@pytest.fixture(scope="module")
def switching_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp("graph") / "switching.mcap"
    return run_graph(81, SWITCHING, bag,
                     extra=("--controller-param", f"period_s={SWITCH_PERIOD_S}")), bag


def test_executables_resolve_through_the_ament_index_like_ros2_run():
    path = launcher.resolve("edt_sim_ros", "sim")
    assert path.parts[-3:] == ("lib", "edt_sim_ros", "sim")
    for name in ("on_off", "passive", "always_on", "libration_damper"):
        assert launcher.resolve("edt_controller_ros", name).name == name
    with pytest.raises(InputError, match="has no executable 'nope'.*on_off"):
        launcher.resolve("edt_controller_ros", "nope")
    with pytest.raises(InputError, match="not in the ament index"):
        launcher.resolve("no_such_package", "sim")


@pytest.mark.graph
def test_lockstep_run_answers_every_state_once(switching_run):
    summary, _ = switching_run
    assert summary["controller"] == SWITCHING
    assert summary["sim_time_s"] == pytest.approx(DURATION_S)
    assert summary["commands"] == DURATION_S  # one per state but the last
    assert summary["missed_commands"] == 0
    for key in ("libration_deg_max", "energy_rel_drift", "current_mean_a", "switch_on_fraction",
                "real_time_factor", "wall_physics_s", "wall_ros_s", "wall_recording_s"):
        assert key in summary


@pytest.mark.graph
def test_bag_holds_every_contract_topic_and_both_readers_decode_it(switching_run):
    _, bag = switching_run
    messages = by_topic(bag)
    for topic in SIM_PUBLISHES:
        assert len(messages[topic.name]) == DURATION_S + 1, topic.name
    assert len(messages[CURRENT_CMD.name]) == DURATION_S
    for t, msg in messages[CURRENT_CMD.name]:  # each answers the state it was received at
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t
    stamps = [t for t, _ in messages[TETHER_NODES.name]]
    assert stamps == [k * 10**9 for k in range(DURATION_S + 1)]  # log_time = sim time
    for t, msg in messages[TETHER_NODES.name]:
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t
        assert len(msg.poses) == 5 and msg.header.frame_id == "eci"
    with open(bag, "rb") as stream:
        decoded = sum(1 for _ in read_ros2_messages(stream))
    assert decoded == sum(len(v) for v in messages.values())
    with BagReader(bag) as reader:
        assert reader.profile == "ros2"
        text = reader.metadata["scenario"]["yaml"]
    scenario_file = bag.with_suffix(".yaml")
    scenario_file.write_text(text)
    assert load_scenario(scenario_file) == load("reference", ["tether.elements=4"])


@pytest.mark.graph
def test_commands_follow_the_law_and_become_the_next_switch_state(switching_run):
    _, bag = switching_run
    messages = by_topic(bag)
    commands = [bool(m.buttons[0]) for _, m in messages[CURRENT_CMD.name]]
    switch = [m.data for _, m in messages[SWITCH_STATE.name]]
    assert commands == KNOWN_COMMANDS  # the law's, state by state
    assert sum(a != b for a, b in zip(commands, commands[1:])) == 6  # it does switch
    assert switch[1:] == commands  # lockstep: the command answering state k drives step k
    assert switch[0] is False  # nothing commanded before the first state
    current = [m.data for _, m in messages[CURRENT.name]][1:]
    assert all((c > 0.1) == closed for c, closed in zip(current, commands))  # and flows


@pytest.mark.graph
@pytest.mark.parametrize("domain_id, controller", [(82, "passive"), (83, "always_on")])
def test_swapping_the_controller_changes_the_recorded_switch_and_current(tmp_path, domain_id,
                                                                          controller):
    bag = tmp_path / f"{controller}.mcap"
    summary = run_graph(domain_id, controller, bag, duration_s=5)
    messages = by_topic(bag)
    switch = [m.data for _, m in messages[SWITCH_STATE.name]][1:]
    current = np.array([m.data for _, m in messages[CURRENT.name]][1:])
    if controller == "passive":
        assert not any(switch) and np.all(current == 0.0)
        assert summary["switch_on_fraction"] == 0.0
    else:
        assert all(switch) and np.all(current > 0.1)
        assert summary["switch_on_fraction"] == 1.0


@pytest.mark.graph
def test_a_controller_fed_by_play_issues_the_recorded_commands(switching_run, tmp_path):
    _, bag = switching_run
    states = tmp_path / "states.mcap"
    wanted = {t.name for t in CONTROLLER_STATE_TOPICS}
    with BagReader(bag) as reader, BagWriter(states) as writer:
        for name in wanted:
            info = reader.topics[name]
            writer.add_topic(name, info.type, info.offered_qos_profiles)
        for message in reader.messages(sorted(wanted)):
            writer.write(message.topic, message.data, log_time_ns=message.log_time_ns)
        recorded = [command_from_joy(m.deserialize()) for m in reader.messages([CURRENT_CMD.name])]
    domain_id = 84
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    controller = launcher.start("edt_controller_ros", "controller", [
        "-p", f"law:={SWITCHING}", "-p", f"period_s:={SWITCH_PERIOD_S}"], env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    received = []
    spinner = None
    try:
        node = Node("graph_test_listener", context=context)
        node.create_subscription(CURRENT_CMD.msg_type, CURRENT_CMD.name,
                                 lambda msg: received.append(command_from_joy(msg)),
                                 CURRENT_CMD.qos)
        # play waits for a subscriber on each topic it publishes, its /clock too: this one, so
        # that it starts when the controller has subscribed (an event), not at a timeout
        node.create_subscription(CLOCK.msg_type, CLOCK.name, lambda _msg: None, CLOCK.qos)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        def spin():
            try:
                while context.ok():
                    executor.spin_once(timeout_sec=0.05)
            except ExternalShutdownException:
                pass

        spinner = threading.Thread(target=spin, daemon=True)
        spinner.start()
        # bounds only (a controller that never comes fails instead of hanging): generous for a
        # loaded machine
        wait_until(lambda: node.count_publishers(CURRENT_CMD.name) > 0, "the controller",
                   timeout_s=TIMEOUT_S)
        edt(domain_id, "play", str(states), "--rate", "0", "--wait-for-subscribers-s",
            str(TIMEOUT_S))
        wait_until(lambda: len(received) == DURATION_S + 1, "an answer to every played state",
                   timeout_s=TIMEOUT_S)
    finally:
        launcher.stop(controller)
        rclpy.try_shutdown(context=context)
        if spinner is not None:
            spinner.join(timeout=5)
    assert [closed for _, closed in recorded] == KNOWN_COMMANDS
    assert received[:DURATION_S] == recorded
    assert len(received) == DURATION_S + 1  # it answers the last state too


@pytest.mark.graph
def test_free_run_with_the_marker(tmp_path):
    bag = tmp_path / "free.mcap"
    summary = run_graph(86, "always_on", bag, duration_s=10,
                        extra=("--free-run", "--marker-period-s", "1"))
    assert summary["sim_time_s"] == pytest.approx(10)
    messages = by_topic(bag)
    markers = messages[TETHER_MARKER.name]
    assert len(markers) == 11
    _, last = markers[-1]
    assert last.header.frame_id == "com" and len(last.points) == 5
    assert summary["commands"] <= 10  # free-run takes what has arrived, never waits


@pytest.mark.parametrize("parameter, words", [
    ("orbits:=-1.0", "node edt_sim: orbits = -1.0: must be > 0 orbital periods"),
    ("lockstep:=3", "node edt_sim: lockstep = 3: expected a bool (true or false)"),
    ("control_period_s:=.inf", "parameter control_period_s = inf: must be a finite number > 0"),
    ("scenario:=no_such_scenario", "neither a file nor a shipped scenario"),
])
@pytest.mark.graph
def test_sim_node_rejects_bad_parameters_in_one_line(parameter, words):
    env = dict(os.environ, ROS_DOMAIN_ID="85")
    result = subprocess.run([str(launcher.resolve("edt_sim_ros", "sim")), "--ros-args", "-p",
                             parameter], capture_output=True, text=True, timeout=TIMEOUT_S,
                            env=env)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert words in result.stderr and result.stderr.strip().count("\n") == 0
