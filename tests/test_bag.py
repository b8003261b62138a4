"""Bags in rosbag2's MCAP layout, read back by independent readers (as rosbag2's
test_sequential_writer does).

Oracles: ``rosbags.highlevel.AnyReader`` (with a typestore built only from the bag's own
definitions) and ``mcap_ros2.reader.read_ros2_messages`` decode every message of every topic and
must give back the data and timestamps we wrote; the raw ``mcap`` reader shows the records; the
type descriptions rosidl installs (``share/<pkg>/msg/<Type>.json``: the nested types and the
RIHS01 hash) and ``mcap_ros2``'s decoder (it decodes rclpy's CDR of every installed type with the
stored definition) check the definitions; rosbags' Writer (rosbag2 metadata version 8: integer
policies) checks the QoS reading.
"""

import dataclasses
import json
import warnings
from pathlib import Path

import pytest
import yaml
from builtin_interfaces.msg import Duration as DurationMsg
from geometry_msgs.msg import Point, Pose, PoseArray, Vector3Stamped
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, ColorRGBA, Float64
from visualization_msgs.msg import Marker

from edt_sim_ros.bag import (BagReader, BagWriter, message_class, message_definition,
                             offer_for_replay, qos_profiles_to_yaml, read_metadata,
                             request_for_recording)
from edt_sim_ros.core.errors import InputError

with warnings.catch_warnings():  # the module says it is deprecated; it is the named oracle
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

N = 6  # messages per topic
T0_NS = 1_700_000_000_123_456_789  # an epoch-like first log time, ns

RELIABLE_100 = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     deadline=Duration(seconds=2, nanoseconds=5),
                     lifespan=Duration(nanoseconds=1_500_000_000),
                     liveliness=LivelinessPolicy.AUTOMATIC,
                     liveliness_lease_duration=Duration(seconds=3))
# What the graph reports for a Fast DDS publisher (history unknown, infinite durations).
FROM_GRAPH = QoSProfile(history=HistoryPolicy.UNKNOWN, depth=0,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE,
                        deadline=Duration(nanoseconds=2**63 - 1),
                        lifespan=Duration(nanoseconds=2**63 - 1),
                        liveliness=LivelinessPolicy.AUTOMATIC,
                        liveliness_lease_duration=Duration(nanoseconds=2**63 - 1))


def _stamp(msg, i):
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1000 + i, 250_000_000 * (i % 4)
    msg.header.frame_id = "eci"


def make_messages(i):
    """Message i of every topic: varied values (float32 fields exactly representable)."""
    poses = PoseArray()
    _stamp(poses, i)
    poses.poses = [Pose() for _ in range(i + 1)]
    for k, pose in enumerate(poses.poses):
        pose.position.x, pose.position.y, pose.position.z = 7.0e6 + k, -1.5 * i, 1e-9 * k
        pose.orientation.w = 1.0
    libration = Vector3Stamped()
    _stamp(libration, i)
    libration.vector.x, libration.vector.y, libration.vector.z = 0.1 * i, -0.2 * i, 0.3
    odom = Odometry()
    _stamp(odom, i)
    odom.child_frame_id = f"com{i}"
    odom.pose.pose.position.x = 6.8e6 + i
    odom.twist.twist.linear.y = 7612.5 - i
    odom.pose.covariance = [float(k * i) for k in range(36)]
    odom.twist.covariance = [float(-k) for k in range(36)]
    marker = Marker()
    _stamp(marker, i)
    marker.ns, marker.id, marker.type, marker.action = "tether", i, Marker.LINE_STRIP, Marker.ADD
    marker.scale.x = 0.5
    marker.color = ColorRGBA(r=1.0, g=0.5, b=0.25, a=1.0)
    marker.lifetime = DurationMsg(sec=i, nanosec=7)
    marker.points = [Point(x=float(k), y=-float(k), z=0.125 * i) for k in range(3 + i)]
    marker.colors = [ColorRGBA(r=0.75, g=0.0, b=1.0, a=0.5)] * (i % 3)
    marker.text = "ünïcode ok"
    marker.texture.format = "png"
    marker.texture.data = bytes(range(i, i + 4))
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = 1000 + i, 999_999_999 - i
    return {
        "/bagtest/current": Float64(data=0.125 * i - 1e-3),
        "/bagtest/switch_state": Bool(data=i % 2 == 0),
        "/bagtest/tether/nodes": poses,
        "/bagtest/libration": libration,
        "/bagtest/com": odom,
        "/bagtest/clock": clock,
        "/bagtest/tether/marker": marker,
    }


TYPES = {"/bagtest/current": "std_msgs/msg/Float64", "/bagtest/switch_state": "std_msgs/msg/Bool",
         "/bagtest/tether/nodes": "geometry_msgs/msg/PoseArray",
         "/bagtest/libration": "geometry_msgs/msg/Vector3Stamped",
         "/bagtest/com": "nav_msgs/msg/Odometry",
         "/bagtest/clock": "rosgraph_msgs/msg/Clock",
         "/bagtest/tether/marker": "visualization_msgs/msg/Marker"}
QOS = {"/bagtest/current": [RELIABLE_100], "/bagtest/tether/marker": [LATCHED],
       "/bagtest/com": [FROM_GRAPH, RELIABLE_100]}
SCENARIO = {"yaml": "model: ancf\ntether:\n  length_m: 10000\n", "name": "reference"}


def log_time_ns(i, k):
    """Log time of message i of the k-th topic: distinct, interleaved across topics."""
    return T0_NS + i * 10_000_000 + k * 1_000


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """A bag with every topic (a small chunk size, so it spans several chunks)."""
    path = tmp_path_factory.mktemp("bag") / "run.mcap"
    written = []  # (topic, message, log_time_ns, publish_time_ns)
    with BagWriter(path, chunk_size_b=4096) as writer:
        for k, topic in enumerate(TYPES):
            writer.add_topic(topic, TYPES[topic] if k % 2 else type(make_messages(0)[topic]),
                             QOS.get(topic, []))
        writer.add_metadata("scenario", SCENARIO)
        for i in range(N):
            for k, (topic, message) in enumerate(make_messages(i).items()):
                log_ns = log_time_ns(i, k)
                # bytes for some (as a raw subscription gives them), messages for the others
                payload = message if k % 3 else serialize_message(message)
                writer.write(topic, payload, log_ns, publish_time_ns=log_ns - 17)
                written.append((topic, message, log_ns, log_ns - 17))
    return path, written


def plain(value):
    """A message of any of the three libraries as nested dicts and lists of plain values."""
    if hasattr(value, "get_fields_and_field_types"):  # rclpy (a ``byte`` is a bytes of one)
        return {k: getattr(value, k)[0] if kind == "octet" else plain(getattr(value, k))
                for k, kind in value.get_fields_and_field_types().items()}
    # rosbags and mcap_ros2 also list the constants (upper case; fields are lower case)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):  # rosbags
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not f.name.startswith("__") and not f.name.isupper()}
    if hasattr(value, "__slots__") and hasattr(value, "_type"):  # mcap_ros2
        return {k: plain(getattr(value, k)) for k in value.__slots__ if not k.isupper()}
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if hasattr(value, "tolist"):
        return plain(value.tolist())
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        return [plain(v) for v in value]
    return value


def test_rosbags_anyreader_decodes_every_message_with_the_bags_own_definitions(bag):
    path, written = bag
    with AnyReader([path]) as reader:  # no default typestore: only the bag's definitions
        assert {c.topic: c.msgtype for c in reader.connections} == TYPES
        decoded = [(c.topic, plain(reader.deserialize(raw, c.msgtype)), t)
                   for c, t, raw in reader.messages()]
    assert decoded == [(topic, plain(msg), log_ns) for topic, msg, log_ns, _ in written]


def test_mcap_ros2_decodes_every_message_with_times(bag):
    path, written = bag
    decoded = [(m.channel.topic, m.schema.name, plain(m.ros_msg), m.log_time_ns,
                m.publish_time_ns) for m in read_ros2_messages(str(path))]
    assert decoded == [(topic, TYPES[topic], plain(msg), log_ns, pub_ns)
                       for topic, msg, log_ns, pub_ns in written]


def test_own_reader_replays_bytes_and_messages_in_log_time_order(bag):
    path, written = bag
    with BagReader(path) as reader:
        got = list(reader.messages(deserialize=True))
        assert {t: (i.type, i.message_count) for t, i in reader.topics.items()} == {
            t: (TYPES[t], N) for t in TYPES}
        assert reader.start_time_ns == written[0][2] and reader.end_time_ns == written[-1][2]
        assert reader.message_count == len(written) and reader.profile == "ros2"
        assert [m.log_time_ns for m in reader.messages(topics=["/bagtest/com"])] == [
            log for topic, _, log, _ in written if topic == "/bagtest/com"]
    assert [(m.topic, m.type, m.message, m.deserialize(), m.log_time_ns) for m in got] == [
        (t, TYPES[t], msg, msg, log) for t, msg, log, _ in written]
    # (not bytes == serialize_message(msg): Fast CDR leaves alignment padding uninitialised)


def _json(type_name):
    """The rosidl type description installed for ``pkg/msg/Type`` (the oracle)."""
    from ament_index_python.packages import get_package_share_directory
    package, namespace, name = type_name.split("/")
    path = Path(get_package_share_directory(package)) / namespace / f"{name}.json"
    return json.loads(path.read_text())


def _nested_names(text):
    """The ``pkg/msg/Type`` of each ``MSG:`` section of a ros2msg definition."""
    return [line[len("MSG: "):].replace("/", "/msg/") for line in text.split("\n")
            if line.startswith("MSG: ")]


def test_profile_schemas_and_the_80_equals_separators(bag):
    path, _ = bag
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    assert sorted(s.name for s in summary.schemas.values()) == sorted(TYPES.values())
    for schema in summary.schemas.values():
        assert schema.encoding == "ros2msg"
        lines = schema.data.decode().split("\n")
        separators = [k for k, line in enumerate(lines) if line and set(line) == {"="}]
        assert all(lines[k] == "=" * 80 and lines[k + 1].startswith("MSG: ")
                   for k in separators)
        nested = _nested_names(schema.data.decode())
        expected = {t["type_name"] for t in
                    _json(schema.name)["type_description_msg"]["referenced_type_descriptions"]}
        assert len(nested) == len(separators) == len(set(nested)) and set(nested) == expected, \
            schema.name


def _installed_message_types():
    import os
    for prefix in os.environ["AMENT_PREFIX_PATH"].split(os.pathsep):
        for path in sorted(Path(prefix, "share").glob("*/msg/*.msg")):
            yield f"{path.parts[-3]}/msg/{path.stem}"


def test_every_installed_message_type_gets_a_complete_definition():
    """All ~160 installed types: the nested types are those of the rosidl .json, rosbags parses
    the text back to the RIHS01 hash in the .json (rosbags hashes ``char`` differently from
    rosidl, so types holding a ``char`` are checked for the nested types only), and mcap_ros2's
    decoder, given only the stored text, decodes rclpy's CDR of a message of the type."""
    import re

    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    failures, checked = [], 0
    for name in _installed_message_types():
        encoding, text = message_definition(name)
        description = _json(name)
        expected = {t["type_name"] for t in
                    description["type_description_msg"]["referenced_type_descriptions"]}
        if encoding != "ros2msg" or set(_nested_names(text)) != expected:
            failures.append(f"{name}: {encoding}, nested {sorted(set(_nested_names(text)))}")
            continue
        if not re.search(r"(?m)^\s*char[\[\s]", text):
            typestore = get_typestore(Stores.EMPTY)
            typestore.register(get_types_from_msg(text, name))
            if typestore.hash_rihs01(name) != description["type_hashes"][0]["hash_string"]:
                failures.append(f"{name}: rosbags' hash differs")
        schema = Schema(id=1, name=name, encoding=encoding, data=text.encode())
        message = message_class(name)()
        decoded = DecoderFactory().decoder_for("cdr", schema)(serialize_message(message))
        if plain(decoded) != plain(message):
            failures.append(f"{name}: mcap_ros2 decodes {plain(decoded)}")
        checked += 1
    assert checked > 100 and not failures


def test_marker_definition_holds_time_duration_and_same_package_types():
    encoding, text = message_definition("visualization_msgs/msg/Marker")
    assert encoding == "ros2msg"
    for name in ("builtin_interfaces/Time", "builtin_interfaces/Duration", "std_msgs/Header",
                 "visualization_msgs/UVCoordinate", "visualization_msgs/MeshFile",
                 "sensor_msgs/CompressedImage"):
        assert text.count(f"\n{'=' * 80}\nMSG: {name}\n") == 1, name


def test_channel_metadata_qos_yaml_and_type_hash(bag):
    path, _ = bag
    with open(path, "rb") as stream:
        channels = {c.topic: c for c in make_reader(stream).get_summary().channels.values()}
    with AnyReader([path]) as reader:
        rosbags_qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        rosbags_hash = {t: reader.typestore.hash_rihs01(t) for t in TYPES.values()}
    for topic, channel in channels.items():
        assert channel.message_encoding == "cdr"
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        digest = channel.metadata["topic_type_hash"]
        json_hash = [h["hash_string"] for h in _json(TYPES[topic])["type_hashes"]
                     if h["type_name"] == TYPES[topic]]
        assert digest == json_hash[0] == rosbags_hash[TYPES[topic]]
        assert digest.startswith("RIHS01_") and len(digest) == 7 + 64
        items = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert len(items) == len(QOS.get(topic, [])) == len(rosbags_qos[topic])
    marker = yaml.safe_load(channels["/bagtest/tether/marker"].metadata["offered_qos_profiles"])
    assert marker == [{"history": "keep_last", "depth": 1, "reliability": "best_effort",
                       "durability": "transient_local", "deadline": {"sec": 2, "nsec": 5},
                       "lifespan": {"sec": 1, "nsec": 500_000_000}, "liveliness": "automatic",
                       "liveliness_lease_duration": {"sec": 3, "nsec": 0},
                       "avoid_ros_namespace_conventions": False}]
    assert list(marker[0]) == ["history", "depth", "reliability", "durability", "deadline",
                               "lifespan", "liveliness", "liveliness_lease_duration",
                               "avoid_ros_namespace_conventions"]  # rosbag2's order
    graph = yaml.safe_load(channels["/bagtest/com"].metadata["offered_qos_profiles"])[0]
    assert graph["history"] == "unknown" and graph["deadline"] == {"sec": 9223372036,
                                                                   "nsec": 854775807}
    q = rosbags_qos["/bagtest/tether/marker"][0]  # rosbags parses the same values
    assert (q.history.name, q.depth, q.reliability.name, q.durability.name, q.deadline.sec,
            q.deadline.nsec, q.liveliness.name) == ("KEEP_LAST", 1, "BEST_EFFORT",
                                                    "TRANSIENT_LOCAL", 2, 5, "AUTOMATIC")


def test_chunked_and_compressed(bag):
    path, written = bag
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert len(summary.chunk_indexes) > 1
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    assert all(c.compressed_size < c.uncompressed_size for c in summary.chunk_indexes)
    assert summary.statistics.message_count == len(written)
    assert summary.statistics.chunk_count == len(summary.chunk_indexes)


def test_metadata_records_hold_the_scenario_and_rosbag2s(bag):
    path, written = bag
    with open(path, "rb") as stream:
        records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    assert records["scenario"] == SCENARIO
    assert read_metadata(path) == records
    info = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == len(written)
    assert info["starting_time"]["nanoseconds_since_epoch"] == written[0][2]
    assert info["duration"]["nanoseconds"] == written[-1][2] - written[0][2]
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert {t: v["topic_metadata"]["type"] for t, v in topics.items()} == TYPES
    assert all(v["message_count"] == N for v in topics.values())


def test_a_bag_closed_after_an_exception_keeps_what_was_recorded(tmp_path):
    path = tmp_path / "failed.mcap"
    with pytest.raises(RuntimeError, match="diverged"):
        with BagWriter(path) as writer:
            writer.add_topic("/bagtest/current", "std_msgs/msg/Float64", [RELIABLE_100])
            writer.add_metadata("scenario", SCENARIO)
            for i in range(3):
                writer.write("/bagtest/current", Float64(data=float(i)), T0_NS + i)
            raise RuntimeError("state diverged at t = 12 s")
    assert writer.closed
    writer.close()  # idempotent
    with pytest.raises(ValueError, match="closed"):
        writer.write("/bagtest/current", Float64(), T0_NS)
    with AnyReader([path]) as reader:
        assert [(t, reader.deserialize(raw, c.msgtype).data) for c, t, raw in reader.messages()] \
            == [(T0_NS + i, float(i)) for i in range(3)]
    assert [m.ros_msg.data for m in read_ros2_messages(str(path))] == [0.0, 1.0, 2.0]
    assert read_metadata(path)["scenario"] == SCENARIO


def test_definitions_of_a_package_found_through_the_ament_index(tmp_path, monkeypatch):
    """A package of rosbag2's test_local_message_definition_source.cpp (a .msg nesting another,
    a .msg nesting a type that has only an .idl, a missing type): the texts in ros2msg syntax
    written out by hand, ``unknown`` where a definition is missing (what rosbag2 stores)."""
    package = "edt_test_msgdefs"
    share = tmp_path / "share"
    (share / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (share / "ament_index" / "resource_index" / "packages" / package).write_text("")
    msg = share / package / "msg"
    msg.mkdir(parents=True)
    (msg / "ComplexMsg.msg").write_text(f"# a comment\n{package}/BasicMsg b\nBasicMsg[2] pair\n")
    (msg / "BasicMsg.msg").write_text("float32 c  # m\nuint8 ON=1\n")
    (msg / "BasicIdl.idl").write_text(
        f"module {package} {{\n  module msg {{\n    struct BasicIdl {{\n        float x;\n"
        "    };\n  };\n};\n")
    (msg / "NeedsIdl.msg").write_text(f"{package}/BasicIdl a\n")
    (msg / "NeedsMissing.msg").write_text(f"{package}/Missing a\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    message_definition.cache_clear()
    try:
        sep = "=" * 80
        assert message_definition(f"{package}/ComplexMsg") == (
            "ros2msg", f"{package}/BasicMsg b\n{package}/BasicMsg[2] pair\n"
                       f"{sep}\nMSG: {package}/BasicMsg\nuint8 ON=1\nfloat32 c\n")
        assert message_definition(f"{package}/msg/NeedsIdl") == (
            "ros2msg", f"{package}/BasicIdl a\n{sep}\nMSG: {package}/BasicIdl\nfloat32 x\n")
        assert message_definition(f"{package}/msg/Missing") == ("unknown", "")
        assert message_definition(f"{package}/msg/NeedsMissing") == ("unknown", "")
    finally:
        message_definition.cache_clear()


def test_qos_read_back_through_rosbags_also_from_version_8_integers(tmp_path, bag):
    """Our YAML (version 9 names) and rosbags' Writer at version 8 (integer policies, as
    rosbag2 before Jazzy) both come back as the profiles that were written."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, \
        QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    path, _ = bag
    with BagReader(path) as reader:
        for topic in TYPES:
            assert list(reader.topics[topic].offered_qos_profiles) == QOS.get(topic, []), topic
    old = tmp_path / "v8"
    written = Qos(QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT,
                  QosDurability.TRANSIENT_LOCAL, QosTime(2, 5), QosTime(0, 0),
                  QosLiveliness.AUTOMATIC, QosTime(3, 0), False)
    with Writer(old, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/bagtest/old", "std_msgs/msg/Float64",
                                           typestore=get_typestore(Stores.ROS2_JAZZY),
                                           offered_qos_profiles=[written])
        writer.write(connection, T0_NS, serialize_message(Float64(data=2.5)))
    assert "reliability: 2" in (old / "metadata.yaml").read_text()  # integers, as in version 8
    with BagReader(old) as reader:
        (profile,) = reader.topics["/bagtest/old"].offered_qos_profiles
        assert [m.deserialize().data for m in reader.messages()] == [2.5]
    assert profile == QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                                 reliability=ReliabilityPolicy.BEST_EFFORT,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL,
                                 deadline=Duration(seconds=2, nanoseconds=5),
                                 liveliness=LivelinessPolicy.AUTOMATIC,
                                 liveliness_lease_duration=Duration(seconds=3))
    assert qos_profiles_to_yaml([]) == "[]"


def test_qos_adaptation_follows_rosbag2():
    """rosbag2_storage qos.cpp: adapt_request_to_offers, adapt_offer_to_recorded_offers."""
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    request = request_for_recording([RELIABLE_100, best_effort])
    assert request.reliability == ReliabilityPolicy.BEST_EFFORT  # hears both
    assert request.durability == DurabilityPolicy.VOLATILE and request.depth >= 100
    assert request_for_recording([LATCHED, LATCHED]).durability == \
        DurabilityPolicy.TRANSIENT_LOCAL
    assert request_for_recording([]).reliability == ReliabilityPolicy.RELIABLE
    assert offer_for_replay([LATCHED]).durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert offer_for_replay([FROM_GRAPH]).depth == 10  # history unknown: rosbag2's keep_last 10
    mixed = offer_for_replay([RELIABLE_100, LATCHED])  # not effectively the same: default offer
    assert (mixed.reliability, mixed.durability, mixed.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, 10)


def test_writer_refuses_bad_input(tmp_path):
    path = tmp_path / "bad.mcap"
    with BagWriter(path) as writer:
        with pytest.raises(InputError, match="not installed"):
            writer.add_topic("/x", "nope_msgs/msg/Nothing")
        with pytest.raises(InputError, match="pkg/msg/Type"):
            writer.add_topic("/x", "Float64")
        writer.add_topic("/x", "std_msgs/Float64")  # pkg/Type is normalized
        with pytest.raises(InputError, match="already"):
            writer.add_topic("/x", "std_msgs/msg/Bool")
        with pytest.raises(TypeError, match="integer"):
            writer.write("/x", Float64(), 1.5)  # seconds by mistake
        with pytest.raises(ValueError, match="outside"):
            writer.write("/x", Float64(), -1)
        with pytest.raises(KeyError, match="add_topic"):
            writer.write("/y", Float64(), 1)
        with pytest.raises(ValueError, match="reserved"):
            writer.add_metadata("rosbag2", {})
        with pytest.raises(TypeError):
            writer.add_metadata("scenario", {"length_m": 10000})
        assert writer.topics == {"/x": "std_msgs/msg/Float64"}
    with pytest.raises(InputError, match="exists"):
        BagWriter(path, overwrite=False)
    with pytest.raises(InputError, match="not a bag"):
        BagReader(Path(__file__))
    (tmp_path / "text.mcap").write_text("not a bag\n")
    with pytest.raises(InputError, match="not a complete MCAP file"):
        BagReader(tmp_path / "text.mcap")
    with pytest.raises(InputError, match="not a readable rosbag2 bag"):
        BagReader(tmp_path)  # a directory without metadata.yaml
    with pytest.raises(InputError, match="cannot open"):
        BagReader(tmp_path / "missing.mcap")
