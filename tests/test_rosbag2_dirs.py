"""Bags as rosbag2 lays them out (directories, split files, sqlite3) play and analyse like ours.

Oracle: ``rosbags``' own Writer writes each bag, a rosbag2 directory (``metadata.yaml`` and its
``.mcap`` or ``.db3`` files), with the contract's topics (names and types taken from
``edt_msgs_py.topics`` at run time) and states of known values; the split bag is two files of one
directory with the ``metadata.yaml`` rosbag2's SequentialWriter writes for a split (files listed
in order, counts summed), which rosbags' AnyReader reads whole. The analysis must give back the
values written, ``./edt play`` must deliver every message to a subscriber in this process, and
``./edt analyze`` must read each form.
"""

import json
import math

import numpy as np
import pytest
import yaml
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, \
    QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from bag_processes import TIMEOUT_S, killed_at_exit, ros_node, start_edt, wait_until
from edt_msgs_py import convert
from edt_msgs_py.topics import (CLOCK, COM, CURRENT, LIBRATION, LORENTZ_FORCE, SWITCH_STATE,
                                TETHER_NODES)
from edt_sim_ros.analysis import load_run
from edt_sim_ros.bag import BagReader
from edt_sim_ros.cli.main import main as edt_main

STATES = 60
T0_S = 500.0
ORBIT_S = 480.0
R_M = 6.8e6
TOPICS = (TETHER_NODES, COM, LORENTZ_FORCE, LIBRATION, CURRENT, SWITCH_STATE)  # sim's order
# The contract's lockstep QoS as rosbags writes it (keep_last 100, reliable, volatile).
OFFERED = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.VOLATILE,
              QosTime(0, 0), QosTime(0, 0), QosLiveliness.SYSTEM_DEFAULT, QosTime(0, 0), False)
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def state(k):
    """The SI values of state k: a circular orbit, a tilting tether, a switch every third."""
    angle = 2.0 * math.pi * k / ORBIT_S
    radial = np.array([math.cos(angle), math.sin(angle), 0.0])
    along = np.array([-math.sin(angle), math.cos(angle), 0.0])
    pitch = 0.01 * math.sin(0.1 * k)
    return {"t": T0_S + k, "libration": (pitch, -0.5 * pitch, abs(pitch)), "r": R_M * radial,
            "v": R_M * 2.0 * math.pi / ORBIT_S * along, "force": (0.5 + 0.01 * k) * -along,
            "current": 0.25 * k, "switch": k % 3 == 0,
            "nodes": R_M * radial + np.outer(np.linspace(0.0, -1.0, 4), 1e4 * radial)}


def contract_messages(k):
    """``[(topic, message)]`` of state k in the order the sim publishes them."""
    s = state(k)
    stamp = convert.stamp_from_seconds(s["t"])
    built = {CURRENT.name: convert.float64(s["current"]),
             SWITCH_STATE.name: convert.boolean(s["switch"]),
             TETHER_NODES.name: convert.pose_array(s["nodes"], stamp),
             COM.name: convert.odometry(s["r"], s["v"], stamp),
             LORENTZ_FORCE.name: convert.vector3_stamped(s["force"], stamp),
             LIBRATION.name: convert.libration(*s["libration"], stamp)}
    return [(t, built[t.name]) for t in TOPICS]


def write_with_rosbags(path, storage, states):
    """A rosbag2 directory written by rosbags' Writer: ``states`` (indices), 1 us apart."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Writer(path, version=9, storage_plugin=STORAGES[storage]) as writer:
        connections = {t.name: writer.add_connection(t.name, t.type_string, typestore=typestore,
                                                     offered_qos_profiles=[OFFERED])
                       for t in TOPICS}
        for k in states:
            base_ns = convert.seconds_to_ns(state(k)["t"])
            for j, (topic, message) in enumerate(contract_messages(k)):
                writer.write(connections[topic.name], base_ns + 1000 * j,
                             serialize_message(message))
    return path


def split_bag(folder):
    """Two rosbags bags of the first and second half, made one split bag: ``folder/split``."""
    half = STATES // 2
    parts = [write_with_rosbags(folder / f"split_{i}", "mcap", states)
             for i, states in enumerate((range(half), range(half, STATES)))]
    infos = [yaml.safe_load((p / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
             for p in parts]
    target = folder / "split"
    target.mkdir()
    for part in parts:
        (part / f"{part.name}.mcap").rename(target / f"{part.name}.mcap")
    start_ns = infos[0]["starting_time"]["nanoseconds_since_epoch"]
    end_ns = (infos[1]["starting_time"]["nanoseconds_since_epoch"]
              + infos[1]["duration"]["nanoseconds"])
    info = dict(infos[0])
    info.update(relative_file_paths=[f"{p.name}.mcap" for p in parts],
                files=[f for i in infos for f in i["files"]],
                message_count=sum(i["message_count"] for i in infos),
                duration={"nanoseconds": end_ns - start_ns})
    for topic, other in zip(info["topics_with_message_count"],
                            infos[1]["topics_with_message_count"]):
        topic["message_count"] += other["message_count"]
    (target / "metadata.yaml").write_text(
        yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
    return target


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """``{form: path}``: rosbag2 directories (mcap, sqlite3, split mcap) and their lone files."""
    folder = tmp_path_factory.mktemp("rosbag2")
    made = {storage: write_with_rosbags(folder / storage, storage, range(STATES))
            for storage in STORAGES}
    made["split"] = split_bag(folder)
    made["mcap file"] = made["mcap"] / "mcap.mcap"
    made["db3 file"] = made["sqlite3"] / "sqlite3.db3"
    return made


def test_the_split_bag_is_one_bag_to_rosbags(bags):
    with AnyReader([bags["split"]]) as reader:
        assert reader.message_count == STATES * len(TOPICS)
        times = [t for _, t, _ in reader.messages()]
    assert times == sorted(times) and len(times) == STATES * len(TOPICS)


@pytest.mark.parametrize("form", ["mcap", "sqlite3", "split", "mcap file", "db3 file"])
def test_every_form_is_read_with_its_topics_qos_and_values(bags, form):
    with BagReader(bags[form]) as bag:
        assert {n: (i.type, i.message_count) for n, i in bag.topics.items()} == {
            t.name: (t.type_string, STATES) for t in TOPICS}
        qos = bag.topics[LIBRATION.name].offered_qos_profiles[0]
        assert (qos.history.name, qos.depth, qos.reliability.name, qos.durability.name) == (
            "KEEP_LAST", 100, "RELIABLE", "VOLATILE")
        assert bag.message_count == STATES * len(TOPICS)
    series = load_run(bags[form])
    states = [state(k) for k in range(STATES)]
    np.testing.assert_array_equal(series.t_s, [s["t"] for s in states])
    np.testing.assert_array_equal(series.in_plane_rad, [s["libration"][0] for s in states])
    np.testing.assert_array_equal(series.out_of_plane_rad, [s["libration"][1] for s in states])
    np.testing.assert_array_equal(series.r_com_eci_m, [s["r"] for s in states])
    np.testing.assert_array_equal(series.v_com_eci_mps, [s["v"] for s in states])
    np.testing.assert_array_equal(series.force_closed_eci_n, [s["force"] for s in states])
    np.testing.assert_array_equal(series.current_a, [s["current"] for s in states])
    np.testing.assert_array_equal(series.switch_closed, [s["switch"] for s in states])
    np.testing.assert_array_equal(series.nodes_eci_m, [s["nodes"] for s in states])


def test_edt_analyze_reads_each_form(bags, capsys):
    forms = ["mcap", "sqlite3", "split", "db3 file"]
    assert edt_main(["analyze", "--json", *(str(bags[f]) for f in forms)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(rows) == len(forms)
    for row in rows:
        assert row["sim_time_s"] == pytest.approx(STATES - 1)
        assert row["switch_on_fraction"] == pytest.approx(
            sum(state(k)["switch"] for k in range(1, STATES)) / (STATES - 1))


@pytest.mark.graph
@pytest.mark.parametrize("form, domain_id", [("mcap", 180), ("sqlite3", 181), ("split", 182)])
def test_edt_play_republishes_a_rosbag2_directory(bags, tmp_path, form, domain_id):
    got = {t.name: [] for t in TOPICS + (CLOCK,)}
    with ros_node("dirs_subscriber", domain_id) as (node, executor):
        for topic in TOPICS + (CLOCK,):
            node.create_subscription(topic.msg_type, topic.name,
                                     lambda m, name=topic.name: got[name].append(m), topic.qos)
        args = ["play", bags[form], "--rate", "0", "--wait-for-subscribers-s", TIMEOUT_S,
                "--ack-timeout-s", "5"]
        last_clock_ns = convert.seconds_to_ns(state(STATES - 1)["t"]) + 1000 * (len(TOPICS) - 1)

        def all_in():  # every message, and the /clock before the last one (its own topic)
            return all(len(got[t.name]) == STATES for t in TOPICS) and got[CLOCK.name] and \
                convert.ns_from_stamp(got[CLOCK.name][-1].clock) == last_clock_ns

        with killed_at_exit(start_edt(args, domain_id, tmp_path)) as proc:
            wait_until(all_in, "every replayed message and the last /clock", executor)
            stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, stderr
    total = STATES * len(TOPICS)
    assert f"play: {total} of {total} messages" in stdout
    assert [m.data for m in got[CURRENT.name]] == [state(k)["current"] for k in range(STATES)]
    assert [convert.libration_from_vector3_stamped(m) for m in got[LIBRATION.name]] == [
        state(k)["libration"] for k in range(STATES)]
    assert [convert.seconds_from_stamp(m.header.stamp) for m in got[COM.name]] == [
        state(k)["t"] for k in range(STATES)]
    assert convert.ns_from_stamp(got[CLOCK.name][-1].clock) == last_clock_ns
