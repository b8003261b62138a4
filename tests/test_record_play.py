"""``record`` and ``play`` on a real graph, and their ROS-free logic.

Oracles: the messages a publisher sent (record must store every one, decoded by the independent
``rosbags`` AnyReader, with receive times between the wall (or sim) times around the sending);
the messages written into a bag (play must deliver every one, in order, and /clock must carry
their log times); a fake wall clock for the pacing arithmetic (log-time gaps divided by the rate).

Graph tests start ``record`` / ``play`` as processes (``python -m edt_sim_ros.nodes.*``, the
console scripts' ``main``) and talk to them from a node in this process with its own rclpy
context; each uses its own ROS_DOMAIN_ID (61..64) and bounded waits.
"""

import argparse
import signal
import time

import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseArray, Vector3Stamped
from mcap.reader import make_reader
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from bag_processes import killed_at_exit, ros_node, start_module, wait_until
from edt_msgs_py.topics import CLOCK
from edt_sim_ros.bag import BagMessage, BagReader, BagWriter
from edt_sim_ros.cli import play as play_command
from edt_sim_ros.cli import record as record_command
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.nodes import play as play_node
from edt_sim_ros.nodes import record as record_node

N = 20  # messages per topic
TIMEOUT_S = 60.0  # bound on every wait of a graph test (each ends at its event: a hang guard)
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                 reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def poses(i):
    msg = PoseArray()
    msg.header.frame_id = "eci"
    msg.poses = [Pose() for _ in range(i % 4 + 1)]
    for k, pose in enumerate(msg.poses):
        pose.position.x = 7.0e6 + 100.0 * k + i
    return msg


@pytest.mark.graph
@pytest.mark.parametrize("domain_id, stop_signal, sim_time", [
    (61, signal.SIGINT, False), (62, signal.SIGTERM, True)])
def test_record_stores_every_message_a_publisher_sent(tmp_path, domain_id, stop_signal,
                                                      sim_time):
    out = tmp_path / "recorded.mcap"
    args = [out, "--topics", "/rp/value", "rp/poses:geometry_msgs/msg/PoseArray"] + (
        ["--use-sim-time"] if sim_time else [])
    sim_start_ns = 1000 * 10**9
    with killed_at_exit(start_module("edt_sim_ros.cli.record", args, domain_id, tmp_path)) as proc:
        with ros_node("rp_publisher", domain_id) as (node, _):
            value_pub = node.create_publisher(Float64, "/rp/value", QOS)
            poses_pub = node.create_publisher(PoseArray, "/rp/poses", QOS)
            publishers = [value_pub, poses_pub]
            if sim_time:
                clock_pub = node.create_publisher(Clock, CLOCK.name, QOS)
                publishers.append(clock_pub)
            wait_until(lambda: all(p.get_subscription_count() for p in publishers),
                       "record to subscribe", timeout_s=TIMEOUT_S)
            if sim_time:
                clock_pub.publish(Clock(clock=Time(sec=1000)))
                # the recorder's clock is at 1000 s before the first message: its TimeSource
                # subscribes BEST_EFFORT (no acknowledgment to wait for) and nothing outside the
                # recorder shows its clock, so this one wait is on the wall clock (issue 17: not
                # made an event yet)
                time.sleep(0.3)
            wall_before_ns = time.time_ns()
            for i in range(N):
                if sim_time:
                    clock_pub.publish(Clock(clock=Time(sec=1000, nanosec=1000 * i)))
                value_pub.publish(Float64(data=0.5 * i - 3.0))
                poses_pub.publish(poses(i))
            wall_after_ns = time.time_ns()
            # every sample in the recorder's reader (reliable: it acknowledged them), an event,
            # not a guess; the bound only turns a lost recorder into a failure
            assert all(p.wait_for_all_acked(Duration(seconds=TIMEOUT_S))
                       for p in (value_pub, poses_pub))
        proc.send_signal(stop_signal)
        stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, stderr
    assert f"record: {2 * N} messages" in stdout
    with AnyReader([out]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {
            "/rp/value": "std_msgs/msg/Float64", "/rp/poses": "geometry_msgs/msg/PoseArray"}
        assert all(c.ext.offered_qos_profiles[0].reliability.name == "RELIABLE"
                   for c in reader.connections)
        got = {"/rp/value": [], "/rp/poses": []}
        for connection, log_ns, raw in reader.messages():
            got[connection.topic].append((log_ns, reader.deserialize(raw, connection.msgtype)))
    assert [m.data for _, m in got["/rp/value"]] == [0.5 * i - 3.0 for i in range(N)]
    assert [[p.position.x for p in m.poses] for _, m in got["/rp/poses"]] == [
        [p.position.x for p in poses(i).poses] for i in range(N)]
    log_times = [t for messages in got.values() for t, _ in messages]
    if sim_time:  # log time = the recorder's sim time (the /clock it heard)
        assert all(sim_start_ns <= t <= sim_start_ns + N * 1000 for t in log_times)
    else:  # log time = wall time of reception
        assert all(wall_before_ns <= t <= wall_after_ns + 10**9 for t in log_times)
    with open(out, "rb") as stream:  # publish times: the mcap library (rosbags gives log times)
        publish_times = [m.publish_time for _, _, m in make_reader(stream).iter_messages()]
    assert publish_times and all(wall_before_ns <= t <= wall_after_ns for t in publish_times)  # source stamps


@pytest.mark.graph
def test_play_republishes_every_message_with_clock(tmp_path):
    domain_id = 63
    path = tmp_path / "to_play.mcap"
    start_ns, step_ns = 5000 * 10**9, 10_000_000  # 10 ms apart: 0.2 s at rate 1
    log_times = []
    with BagWriter(path) as bag:
        bag.add_topic("/pp/value", "std_msgs/msg/Float64", [QOS])
        bag.add_topic("/pp/vector", "geometry_msgs/msg/Vector3Stamped", [QOS])
        for i in range(N):
            bag.write("/pp/value", Float64(data=float(i)), start_ns + i * step_ns)
            vector = Vector3Stamped()
            vector.vector.x, vector.header.frame_id = -float(i), "eci"
            bag.write("/pp/vector", vector, start_ns + i * step_ns + step_ns // 2)
            log_times += [start_ns + i * step_ns, start_ns + i * step_ns + step_ns // 2]
    values, vectors, clock = [], [], []
    with ros_node("pp_subscriber", domain_id) as (node, executor):
        node.create_subscription(Float64, "/pp/value", lambda m: values.append(m.data), QOS)
        node.create_subscription(Vector3Stamped, "/pp/vector",
                                 lambda m: vectors.append(m.vector.x), QOS)
        node.create_subscription(
            Clock, CLOCK.name,
            lambda m: clock.append(m.clock.sec * 10**9 + m.clock.nanosec), QOS)
        args = [path, "--rate", "1", "--wait-for-subscribers-s", TIMEOUT_S]
        with killed_at_exit(start_module("edt_sim_ros.cli.play", args, domain_id, tmp_path)) as proc:
            wait_until(lambda: len(values) == N and len(vectors) == N, "the replayed messages",
                       executor, TIMEOUT_S)
            wait_until(lambda: proc.poll() is not None, "play to exit", executor, TIMEOUT_S)
            stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, stderr
    assert f"play: {2 * N} of {2 * N} messages, {2 * N} /clock ticks" in stdout
    assert values == [float(i) for i in range(N)]
    assert vectors == [-float(i) for i in range(N)]
    assert clock and clock == sorted(clock) and set(clock) <= set(log_times)
    assert clock[-1] == log_times[-1]


@pytest.mark.graph
def test_play_republishes_a_recorded_clock_instead_of_making_one(tmp_path):
    path = tmp_path / "with_clock.mcap"
    with BagWriter(path) as bag:
        bag.add_topic(CLOCK.name, "rosgraph_msgs/msg/Clock", [QOS])
        bag.add_topic("/pp/value", "std_msgs/msg/Float64", [])
    with BagReader(path) as bag, ros_node("pp_check", 64) as (node, _):
        player = play_node.PlayNode(bag.topics, context=node.context)
        try:
            assert player.clock_publisher is None
            assert sorted(player.topic_publishers) == [CLOCK.name, "/pp/value"]
            clock_qos = player.topic_publishers[CLOCK.name].qos_profile
            assert (clock_qos.reliability, clock_qos.depth) == (QOS.reliability, QOS.depth)
        finally:
            player.destroy_node()


class FakeWall:
    """A wall clock that only moves when slept on."""

    def __init__(self):
        self.now_s = 0.0
        self.slept_s = []

    def monotonic(self):
        return self.now_s

    def sleep(self, seconds):
        self.slept_s.append(seconds)
        self.now_s += seconds


def _messages(log_times_ns):
    return [BagMessage("/t", "std_msgs/msg/Float64", b"", t, t) for t in log_times_ns]


@pytest.mark.parametrize("rate", [1.0, 2.0, 0.5])
def test_pacing_divides_log_time_gaps_by_the_rate(rate):
    wall, events = FakeWall(), []
    log_times = [0, 0, 10**9, 3 * 10**9, 3 * 10**9 + 1]
    stats = play_node.play_messages(
        _messages(log_times), lambda m: events.append(("msg", m.log_time_ns, wall.now_s)),
        lambda t: events.append(("tick", t, wall.now_s)), rate,
        monotonic=wall.monotonic, sleep=wall.sleep)
    published = [(t, at) for kind, t, at in events if kind == "msg"]
    assert [t for t, _ in published] == log_times
    assert [at for _, at in published] == pytest.approx([t * 1e-9 / rate for t in log_times])
    assert max(wall.slept_s) <= play_node.SLEEP_SLICE_S
    # one /clock per new log time, just before the message
    assert [t for kind, t, _ in events if kind == "tick"] == sorted(set(log_times))
    assert [e[0] for e in events[:3]] == ["tick", "msg", "msg"]
    assert (stats.messages, stats.clock_ticks, stats.stopped) == (5, 4, False)


def test_rate_zero_never_sleeps_and_a_stop_ends_between_messages():
    wall = FakeWall()
    stats = play_node.play_messages(_messages([0, 10**12, 2 * 10**12]), lambda m: None, None,
                                    0.0, monotonic=wall.monotonic, sleep=wall.sleep)
    assert wall.slept_s == [] and stats.messages == 3 and stats.clock_ticks == 0
    published = []
    stats = play_node.play_messages(_messages([0, 1, 2, 3]), published.append, None, 0.0,
                                    ok=lambda: len(published) < 2)
    assert len(published) == 2 and stats.stopped


def test_topic_specs_and_type_choice():
    parse = record_node.parse_topic_specs
    assert parse(["/a", "b:std_msgs/Float64", "/a"]) == [
        record_node.TopicRequest("/a"), record_node.TopicRequest("/b", "std_msgs/msg/Float64")]
    for bad, match in [(["bad name!"], "not a valid topic"), ([], "at least one"),
                       (["/a:Float64"], "pkg/msg/Type"),
                       (["/a:std_msgs/msg/Bool", "/a:std_msgs/msg/Float64"], "given as")]:
        with pytest.raises(InputError, match=match):
            parse(bad)
    choose = record_node.choose_type
    assert choose(record_node.TopicRequest("/a"), ["std_msgs/msg/Float64"]) == (
        "std_msgs/msg/Float64", None)
    assert choose(record_node.TopicRequest("/a"), [])[0] is None
    assert "several types" in choose(record_node.TopicRequest("/a"), ["x/msg/A", "x/msg/B"])[1]
    given = record_node.TopicRequest("/a", "std_msgs/msg/Bool")
    assert choose(given, ["std_msgs/msg/Float64"])[0] == "std_msgs/msg/Bool"


def _args(command, argv):
    parser = argparse.ArgumentParser()
    command.add_arguments(parser)
    return parser.parse_args(argv)


def test_commands_refuse_bad_input_before_starting_ros(tmp_path, capsys):
    with pytest.raises(InputError, match="not installed"):
        record_command.run(_args(record_command, [str(tmp_path / "o.mcap"), "--topics",
                                                  "/a:nope_msgs/msg/Nothing"]))
    existing = tmp_path / "exists.mcap"
    existing.write_bytes(b"")
    with pytest.raises(InputError, match="exists"):
        record_command.run(_args(record_command, [str(existing), "--topics", "/a"]))
    with pytest.raises(InputError, match="cannot open"):
        play_command.run(_args(play_command, [str(tmp_path / "missing.mcap")]))
    with pytest.raises(InputError, match="MCAP"):
        play_command.run(_args(play_command, [str(existing)]))
    with pytest.raises(SystemExit):
        _args(play_command, [str(existing), "--rate", "-1"])
    with pytest.raises(InputError, match="--rate"):
        play_node.check_rate(float("nan"))
    assert record_command.main(["record", str(existing), "--topics", "/a"]) == 2
    assert play_command.main(["play", str(tmp_path / "missing.mcap")]) == 2
    err = capsys.readouterr().err
    assert "record: error:" in err and "play: error:" in err
