"""A latched topic (TRANSIENT_LOCAL) survives ``./edt record`` and ``./edt play`` as in rosbag2.

Oracle: DDS durability. A transient_local publisher in this process publishes the scenario text
once, before the recorder starts: only a recorder that requests transient_local (rosbag2's rule
when every publisher offers it) gets that sample. On replay, the subscriber in this process
requests transient_local, which a volatile publisher does not match: it receives the text only
if ``play`` offers the topic transient_local again.
"""

import time

import pytest
from rclpy.qos import DurabilityPolicy
from rosbags.highlevel import AnyReader
from std_msgs.msg import String

from bag_processes import TIMEOUT_S, killed_at_exit, ros_node, start_edt, wait_until
from edt_msgs_py.topics import SCENARIO
from edt_sim_ros.bag import BagReader

pytestmark = pytest.mark.graph

SCENARIO_TOPIC = SCENARIO.name  # the sim's latched topic
LATCHED = SCENARIO.qos  # TRANSIENT_LOCAL
SCENARIO_YAML = "model: dumbbell\ntether:\n  length_m: 5000.0\n"
#: the recorder's wall-clock duration: discovery takes about a second on a quiet machine and
#: several on a loaded one (CI), and the recorder must have matched the publisher within it
RECORD_S = 20.0


def test_record_keeps_a_latched_message_published_before_it_started_and_play_relatches(
        tmp_path):
    bag = tmp_path / "latched.mcap"
    with ros_node("latched_publisher", 183) as (node, executor):
        publisher = node.create_publisher(String, SCENARIO_TOPIC, LATCHED)
        publisher.publish(String(data=SCENARIO_YAML))
        time.sleep(0.5)  # published well before the recorder exists
        args = ["record", bag, "--topics", SCENARIO_TOPIC, "--duration-s", RECORD_S]
        with killed_at_exit(start_edt(args, 183, tmp_path)) as proc:
            wait_until(lambda: proc.poll() is not None, "record to end", executor,
                       timeout_s=RECORD_S + TIMEOUT_S)
            stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
        assert proc.returncode == 0, stderr
        assert "transient_local" in stderr  # the recorder's "recording ..." line
    assert f"record: 1 messages in {bag} ({SCENARIO_TOPIC} 1)" in stdout
    with AnyReader([bag]) as reader:
        (connection,) = reader.connections
        assert connection.ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"
        assert [reader.deserialize(raw, connection.msgtype).data
                for _, _, raw in reader.messages()] == [SCENARIO_YAML]
    with BagReader(bag) as reader:
        assert reader.topics[SCENARIO_TOPIC].offered_qos_profiles[0].durability == \
            DurabilityPolicy.TRANSIENT_LOCAL

    received = []
    with ros_node("latched_subscriber", 184) as (node, executor):
        node.create_subscription(String, SCENARIO_TOPIC, lambda m: received.append(m.data),
                                 LATCHED)
        # both bounds end as soon as the subscriber matched / acknowledged: generous for CI
        args = ["play", bag, "--rate", "0", "--wait-for-subscribers-s", "30",
                "--ack-timeout-s", "30"]
        with killed_at_exit(start_edt(args, 184, tmp_path)) as proc:
            wait_until(lambda: proc.poll() is not None, "play to end", executor)
            stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
            wait_until(lambda: received, "the replayed scenario", executor)
    assert proc.returncode == 0, stderr
    assert received == [SCENARIO_YAML]
