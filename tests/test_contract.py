"""The graph contract (edt_msgs_py) against issue 4's table, and its conversions round-trip exactly.

Oracles: the table of issue 4 (restated below: the one place outside edt_msgs_py that spells the
topic names, because it is the specification the contract is checked against), rclpy's own QoS
compatibility check and the TimeSource subscriber profile, and exact integer / Fraction arithmetic
for the stamps.
"""

import ast
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from scipy.spatial.transform import Rotation
import yaml
from mcap.reader import make_reader
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSCompatibility,
                       QoSProfile, ReliabilityPolicy, qos_check_compatible)
from rosbags.highlevel import AnyReader

import edt_msgs_py
from edt_msgs_py import convert, frames, topics
from edt_msgs_py.topics import Direction
from edt_sim_ros.bag import BagReader, BagWriter, offer_for_replay, request_for_recording

REPO = Path(__file__).resolve().parent.parent

# Issue 4, "The graph contract": topic, type, direction (plus issue 8's lorentz_torque).
ISSUE_4_TABLE = [
    ("/clock", "rosgraph_msgs/msg/Clock", Direction.FROM_SIM),
    ("/edt/tether/nodes", "geometry_msgs/msg/PoseArray", Direction.FROM_SIM),
    ("/edt/current", "std_msgs/msg/Float64", Direction.FROM_SIM),
    ("/edt/libration_angle", "std_msgs/msg/Float64", Direction.FROM_SIM),
    ("/edt/libration", "geometry_msgs/msg/Vector3Stamped", Direction.FROM_SIM),
    ("/edt/com", "nav_msgs/msg/Odometry", Direction.FROM_SIM),
    ("/edt/lorentz_force", "geometry_msgs/msg/Vector3Stamped", Direction.FROM_SIM),
    # issue 8 (the energy-rate law needs the closed circuit's moment about the centre of mass)
    ("/edt/lorentz_torque", "geometry_msgs/msg/Vector3Stamped", Direction.FROM_SIM),
    ("/edt/switch_state", "std_msgs/msg/Bool", Direction.FROM_SIM),
    # issue 10: the command carries the stamp of the state it answers (std_msgs has no stamped
    # Bool; sensor_msgs/Joy with one button), and the current comes stamped with its state
    ("/edt/current_cmd", "sensor_msgs/msg/Joy", Direction.TO_SIM),
    ("/edt/tether/current", "geometry_msgs/msg/Vector3Stamped", Direction.FROM_SIM),
]
ISSUE_4_OPTIONAL = [("/edt/tether/marker", "visualization_msgs/msg/Marker", Direction.FROM_SIM)]
# issue 11: the latched scenario and the ROS-wide diagnostics
ISSUE_11_LATCHED = [("/edt/scenario", "std_msgs/msg/String", Direction.FROM_SIM)]
ISSUE_11_STATUS = [("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", Direction.FROM_SIM)]
#: issue 11: the ROS-wide topics stay absolute under a namespace; every other one is relative
ROS_WIDE = {"/rosout", "/diagnostics"}
# issue 10: the sim's bag holds the error that stopped a run as a ROS log message
ISSUE_10_LOG = [("/rosout", "rcl_interfaces/msg/Log", Direction.FROM_SIM)]
# issue 18: one record per orbit for mission-length runs (std_msgs has no stamped array; the
# fields are named in the layout's label)
ISSUE_18_PER_ORBIT = [("/edt/orbit", "std_msgs/msg/Float64MultiArray", Direction.FROM_SIM)]
ISSUE_4_STAMPED_STATE = {"/edt/tether/nodes", "/edt/com", "/edt/lorentz_force",
                         "/edt/lorentz_torque", "/edt/tether/current", "/edt/libration"}

# rclpy's TimeSource subscribes to /clock with this profile (rclpy/time_source.py, Jazzy).
TIME_SOURCE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def ros_type_string(msg_type):
    """'pkg/msg/Type' from a generated class (its module is pkg.msg._type)."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


# --- the table --------------------------------------------------------------------------------

@pytest.mark.parametrize("name, type_string, direction",
                         ISSUE_4_TABLE + ISSUE_4_OPTIONAL + ISSUE_10_LOG + ISSUE_11_LATCHED
                         + ISSUE_11_STATUS + ISSUE_18_PER_ORBIT)
def test_every_topic_of_the_table_is_in_the_contract(name, type_string, direction):
    topic = topics.topic_by_name(name)
    assert topic.type_string == type_string
    assert ros_type_string(topic.msg_type) == type_string
    assert topic.direction is direction
    assert topic.stamped == ("header" in topic.msg_type.get_fields_and_field_types())


def test_the_contract_has_exactly_the_tables_topics_and_sets():
    names = lambda ts: {t.name for t in ts}  # noqa: E731
    assert names(topics.ALL_TOPICS) == {row[0] for row in
                                        ISSUE_4_TABLE + ISSUE_4_OPTIONAL + ISSUE_10_LOG
                                        + ISSUE_11_LATCHED + ISSUE_11_STATUS
                                        + ISSUE_18_PER_ORBIT}
    assert names(topics.SIM_PER_ORBIT) == {r[0] for r in ISSUE_18_PER_ORBIT}
    assert names(topics.SIM_LATCHED) == {r[0] for r in ISSUE_11_LATCHED}
    assert names(topics.SIM_STATUS) == {r[0] for r in ISSUE_11_STATUS}
    assert len(topics.ALL_TOPICS) == len(names(topics.ALL_TOPICS))
    assert names(topics.SIM_PUBLISHES) == {r[0] for r in ISSUE_4_TABLE
                                           if r[2] is Direction.FROM_SIM}
    assert names(topics.SIM_OPTIONAL) == {r[0] for r in ISSUE_4_OPTIONAL}
    assert names(topics.SIM_LOG) == {r[0] for r in ISSUE_10_LOG}
    assert names(topics.SIM_SUBSCRIBES) == {r[0] for r in ISSUE_4_TABLE if r[2] is Direction.TO_SIM}
    assert names(topics.CONTROLLER_STATE_TOPICS) == ISSUE_4_STAMPED_STATE
    assert all(t.stamped for t in topics.CONTROLLER_STATE_TOPICS)
    with pytest.raises(KeyError, match="not a topic of the contract"):
        topics.topic_by_name("/edt/nope")


def test_nodes_use_relative_names_but_for_the_ros_wide_topics():
    for topic in topics.ALL_TOPICS:
        if topic.name in ROS_WIDE:
            assert topic.ros_name == topic.name
            assert topics.resolved(topic, "/run7") == topic.name
        else:
            assert topic.ros_name == topic.name[1:]  # the same name, relative
            assert topics.resolved(topic, "/run7") == "/run7" + topic.name
            assert topics.resolved(topic, "/") == topic.name


def test_the_scenario_is_latched():
    qos = topics.SCENARIO.qos
    assert qos.durability is DurabilityPolicy.TRANSIENT_LOCAL
    assert qos.reliability is ReliabilityPolicy.RELIABLE and qos.depth == 1
    # a volatile late subscriber still matches (it just gets no old sample)
    volatile = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
    compat, why = qos_check_compatible(qos, volatile)
    assert compat is not QoSCompatibility.ERROR, why


def test_frames_and_package_exports():
    assert frames.ECI_FRAME == "eci"
    assert len({frames.ECI_FRAME, frames.COM_FRAME, frames.LVLH_FRAME}) == 3
    for name in edt_msgs_py.__all__:
        assert hasattr(edt_msgs_py, name), name


# --- QoS --------------------------------------------------------------------------------------

def test_lockstep_topics_are_reliable_volatile_keep_last():
    lockstep = [t for t in topics.ALL_TOPICS
                if t not in (topics.CLOCK, topics.TETHER_MARKER, topics.ROSOUT, topics.SCENARIO,
                             topics.DIAGNOSTICS, topics.CURRENT_CMD)]
    assert {t.name for t in lockstep} >= ISSUE_4_STAMPED_STATE
    for t in lockstep:
        assert t.qos is edt_msgs_py.LOCKSTEP_QOS, t.name
    qos = edt_msgs_py.LOCKSTEP_QOS
    assert qos.reliability is ReliabilityPolicy.RELIABLE
    assert qos.durability is DurabilityPolicy.VOLATILE
    assert qos.history is HistoryPolicy.KEEP_LAST
    assert qos.depth == edt_msgs_py.LOCKSTEP_DEPTH >= 1
    compat, why = qos_check_compatible(qos, qos)
    assert compat is not QoSCompatibility.ERROR, why


def test_commands_have_the_lockstep_qos_and_a_liveliness_lease():
    """Issue 17: a dead controller noticed from its liveliness within a lease (1 s)."""
    qos = topics.CURRENT_CMD.qos
    assert qos is edt_msgs_py.COMMAND_QOS
    lockstep = edt_msgs_py.LOCKSTEP_QOS
    assert (qos.history, qos.depth, qos.reliability, qos.durability) == (
        lockstep.history, lockstep.depth, lockstep.reliability, lockstep.durability)
    assert qos.liveliness is LivelinessPolicy.AUTOMATIC  # asserted by DDS, not by the law
    assert qos.liveliness_lease_duration.nanoseconds == 10**9
    assert edt_msgs_py.COMMAND_LIVELINESS_LEASE_S == 1.0
    compat, why = qos_check_compatible(qos, qos)  # the controllers' offer, the sim's request
    assert compat == QoSCompatibility.OK, why
    # a recorder's request (rosbag2's rule: no lease asked) hears the controllers (rclpy warns
    # that its system-default liveliness is the middleware's: automatic with Fast DDS)
    compat, why = qos_check_compatible(qos, request_for_recording([qos]))
    assert compat != QoSCompatibility.ERROR, why
    # a publisher with ROS' default (infinite) lease does not match the sim's request
    default_offer = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    compat, _ = qos_check_compatible(default_offer, qos)
    assert compat == QoSCompatibility.ERROR


def test_a_bag_records_the_command_lease_as_rosbag2_writes_it(tmp_path):
    """The offered QoS of the commands in a bag: rosbag2's YAML (qos.cpp), read back by rosbags
    with the lease, and offered again by play."""
    path = tmp_path / "cmd.mcap"
    with BagWriter(path) as bag:
        bag.add_topic(topics.CURRENT_CMD.name, topics.CURRENT_CMD.type_string,
                      [topics.CURRENT_CMD.qos])
        bag.write(topics.CURRENT_CMD.name, convert.command(True, convert.stamp_from_ns(0)), 0)
    with open(path, "rb") as stream:
        (channel,) = make_reader(stream).get_summary().channels.values()
    (offered,) = yaml.safe_load(channel.metadata["offered_qos_profiles"])
    assert offered == {"history": "keep_last", "depth": edt_msgs_py.LOCKSTEP_DEPTH,
                       "reliability": "reliable", "durability": "volatile",
                       # 0: rmw's "unspecified", the middleware's default (no deadline,
                       # no lifespan), as for the other topics the sim records
                       "deadline": {"sec": 0, "nsec": 0}, "lifespan": {"sec": 0, "nsec": 0},
                       "liveliness": "automatic",
                       "liveliness_lease_duration": {"sec": 1, "nsec": 0},
                       "avoid_ros_namespace_conventions": False}
    with AnyReader([path]) as reader:
        (connection,) = reader.connections
        (read,) = connection.ext.offered_qos_profiles
    assert (read.liveliness.name, read.liveliness_lease_duration.sec,
            read.liveliness_lease_duration.nsec) == ("AUTOMATIC", 1, 0)
    with BagReader(path) as reader:
        replayed = offer_for_replay(reader.topics[topics.CURRENT_CMD.name].offered_qos_profiles)
    assert replayed == topics.CURRENT_CMD.qos


def test_clock_qos_matches_rclpy_time_source_and_reliable_readers():
    assert topics.CLOCK.qos is edt_msgs_py.CLOCK_QOS
    for subscriber in (TIME_SOURCE_QOS, edt_msgs_py.CLOCK_QOS):
        compat, why = qos_check_compatible(edt_msgs_py.CLOCK_QOS, subscriber)
        assert compat is not QoSCompatibility.ERROR, why
    assert edt_msgs_py.CLOCK_QOS.durability is DurabilityPolicy.VOLATILE


# rcl's rosout publisher profile (rcl/logging_rosout.h rcl_qos_profile_rosout_default, Jazzy)
RCL_ROSOUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_rosout_qos_is_rcls():
    qos = topics.ROSOUT.qos
    assert (qos.history, qos.depth, qos.reliability, qos.durability) == (
        RCL_ROSOUT_QOS.history, RCL_ROSOUT_QOS.depth, RCL_ROSOUT_QOS.reliability,
        RCL_ROSOUT_QOS.durability)
    assert qos.lifespan.nanoseconds == 10 * 10**9


# --- no topic name spelled outside the contract ------------------------------------------------

def test_no_topic_name_literal_outside_edt_msgs_py():
    spelled = {t.name for t in topics.ALL_TOPICS} | {t.name.lstrip("/") for t in topics.ALL_TOPICS}
    contract = REPO / "src" / "edt_msgs_py"
    offenders = []
    for root in ("src", "tests", "bench", "tools"):
        for path in sorted((REPO / root).rglob("*.py")):
            if contract in path.parents or path == Path(__file__).resolve():
                continue
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Constant) and node.value in spelled:
                    offenders.append(f"{path.relative_to(REPO)}:{node.lineno}: {node.value!r}")
    assert not offenders, "use edt_msgs_py.topics instead of:\n" + "\n".join(offenders)


def test_importing_the_contract_does_not_initialise_rclpy():
    code = ("import edt_msgs_py, edt_msgs_py.convert, rclpy; "
            "print(rclpy.ok(), edt_msgs_py.TETHER_NODES.name)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[0] == "False"


# --- stamps: exact integer nanoseconds ---------------------------------------------------------

@pytest.mark.parametrize("ns", [0, 1, 999_999_999, 1_000_000_000, 5_612_000_000_123,
                                -1, -1_000_000_001, (2**31 - 1) * 10**9 + 999_999_999,
                                -(2**31) * 10**9])
def test_stamp_round_trips_exactly_in_ns(ns):
    stamp = convert.stamp_from_ns(ns)
    assert 0 <= stamp.nanosec < 10**9
    assert stamp.sec * 10**9 + stamp.nanosec == ns  # oracle: the definition of Time
    assert convert.ns_from_stamp(stamp) == ns


def test_stamp_rejects_out_of_range_and_non_integers():
    with pytest.raises(ValueError, match="int32"):
        convert.stamp_from_ns(2**31 * 10**9)
    with pytest.raises(TypeError, match="seconds_to_ns"):
        convert.stamp_from_ns(1.5)
    with pytest.raises(ValueError, match="finite"):
        convert.seconds_to_ns(float("nan"))
    with pytest.raises(TypeError, match="Time"):
        convert.pose_array(np.zeros((2, 3)), 1.0)


def test_seconds_to_ns_rounds_the_exact_float_value():
    # 0.1 is 0.1000000000000000055511151231257827 s: 100000000 ns.
    assert convert.seconds_to_ns(0.1) == 100_000_000
    # 575258.7261741915 s is 575258.7261741914553567767143... s exactly, so 575258726174191 ns;
    # the float product t * 1e9 rounds up to ...192 (it would be off by one ns).
    assert convert.seconds_to_ns(575258.7261741915) == 575_258_726_174_191
    assert round(575258.7261741915 * 1e9) == 575_258_726_174_192
    rng = np.random.default_rng(4)
    for t in rng.uniform(-1e6, 1e7, 200).tolist():
        assert convert.seconds_to_ns(t) == round(Fraction(t) * 10**9)


def test_ns_to_seconds_to_ns_is_exact_below_2_to_the_52():
    rng = np.random.default_rng(5)
    samples = [int(x) for x in rng.integers(-(2**52) + 1, 2**52, 500)]
    samples += [0, 1, 2**52 - 1, -(2**52) + 1, 5_612 * 10**9 + 7]
    for ns in samples:
        t = convert.ns_to_seconds(ns)
        assert t == float(Fraction(ns, 10**9))  # correctly rounded
        assert convert.seconds_to_ns(t) == ns
        assert convert.seconds_from_stamp(convert.stamp_from_seconds(t)) == t
    assert convert.clock(convert.stamp_from_ns(42)).clock == Time(sec=0, nanosec=42)


# --- commands ---------------------------------------------------------------------------------

@pytest.mark.parametrize("answer, button, u", [
    (True, 1, 1.0), (False, 0, 0.0), (np.bool_(True), 1, 1.0), (1.0, 1, 1.0), (0, 0, 0.0),
    (0.25, 1, 0.25), (0.1, 1, float(np.float32(0.1))), (5e-324, 0, 0.0)])
def test_command_round_trips_with_the_stamp_of_the_state_it_answers(answer, button, u):
    """buttons[0] = 1 exactly when u > 0 (an on-off law's commands as they always were), axes[0]
    = u as a float32 (a fraction too small for one is 0: open)."""
    stamp = convert.stamp_from_ns(5_612_000_000_123)
    msg = convert.command(answer, stamp)
    assert msg.header.stamp == stamp and list(msg.buttons) == [button] and list(msg.axes) == [u]
    assert convert.command_from_joy(msg) == (5_612_000_000_123, u)


@pytest.mark.parametrize("button, u", [(1, 1.0), (0, 0.0)])
def test_a_command_without_axes_is_read_from_its_button(button, u):
    msg = convert.command(u, convert.stamp_from_ns(7))
    msg.axes = []
    assert convert.command_from_joy(msg) == (7, u)


@pytest.mark.parametrize("buttons, axes", [([], []), ([2], []), ([1, 0], []), ([1], [0.5, 0.5]),
                                           ([0], [0.5]), ([1], [0.0]), ([1], [1.5]),
                                           ([1], [-0.5]), ([1], [float("nan")])])
def test_a_malformed_command_is_refused(buttons, axes):
    msg = convert.command(True, convert.stamp_from_ns(0))
    msg.buttons, msg.axes = buttons, axes
    with pytest.raises(ValueError, match=r"buttons \[1\] \(current on\) or \[0\]|axis is the "
                                         r"switch fraction in \[0, 1\], button 1 exactly when"):
        convert.command_from_joy(msg)
    with pytest.raises(TypeError, match="a bool or a number in"):
        convert.command("1", convert.stamp_from_ns(0))
    with pytest.raises(ValueError, match=r"a number in \[0, 1\], got 1.5"):
        convert.command(1.5, convert.stamp_from_ns(0))


# --- message round trips ----------------------------------------------------------------------

def awkward_floats(rng, shape):
    """Random values over many magnitudes, with signed zero and subnormal/huge extremes."""
    values = rng.standard_normal(shape) * 10.0 ** rng.integers(-12, 9, shape)
    flat = values.reshape(-1)
    extremes = (-0.0, 5e-324, 1.7976931348623157e308, 6.9e6 + 1e-9)[:flat.size]
    flat[:len(extremes)] = extremes
    return values


def test_pose_array_round_trips_exactly():
    rng = np.random.default_rng(1)
    positions = awkward_floats(rng, (21, 3))
    stamp = convert.stamp_from_ns(1_234_567_890_123)
    msg = convert.pose_array(positions, stamp)
    assert msg.header.frame_id == "eci" and msg.header.stamp == stamp
    assert len(msg.poses) == 21
    back = convert.positions_from_pose_array(msg)
    assert back.dtype == np.float64
    assert back.tobytes() == positions.tobytes()  # bit-exact, signed zero included
    msg.header.frame_id = "ecef"
    with pytest.raises(ValueError, match="frame_id 'ecef'"):
        convert.positions_from_pose_array(msg)
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        convert.pose_array(np.zeros(3), stamp)


def rotated_x(quaternions):
    """Each quaternion's image of the x axis, by scipy (an independent quaternion convention:
    scalar last, as geometry_msgs)."""
    return Rotation.from_quat(quaternions).apply([1.0, 0.0, 0.0])


def test_tether_poses_turn_x_toward_the_next_node():
    rng = np.random.default_rng(7)
    positions = 7e6 + rng.standard_normal((12, 3)) * 1e3
    positions[4] = positions[3] - (250.0, 0.0, 0.0)  # along -x exactly
    positions[6] = positions[5] + (-100.0, 1e-9, -2e-9)  # next to -x
    msg = convert.pose_array(positions, convert.stamp_from_ns(0))
    q = np.array([(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
                  for p in msg.poses])
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=0, atol=1e-15)
    elements = np.diff(positions, axis=0)
    toward = np.vstack((elements, elements[-1:]))  # the last pose: along the last element
    toward /= np.linalg.norm(toward, axis=1)[:, None]
    np.testing.assert_allclose(rotated_x(q), toward, rtol=0, atol=1e-15)
    # a zero-length element and a single node: the identity
    still = convert.along_tether_quaternions([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    assert still.tolist() == [[0.0, 0.0, 0.0, 1.0]] * 2
    assert convert.along_tether_quaternions([[1.0, 2.0, 3.0]]).tolist() == [[0.0, 0.0, 0.0, 1.0]]


def test_diagnostics_message_reads_back():
    stamp = convert.stamp_from_ns(3 * 10**9)
    msg = convert.diagnostics(stamp, "/run7/edt_sim: run", "edt_sim", "warn", "running",
                              {"real_time_factor": 0.1 + 0.2, "controller_connected": False,
                               "commands": 3})
    (status,) = msg.status
    assert msg.header.stamp == stamp and status.level == DiagnosticStatus.WARN
    values = {kv.key: kv.value for kv in status.values}
    assert float(values["real_time_factor"]) == 0.1 + 0.2  # exact
    assert values == {"real_time_factor": repr(0.1 + 0.2), "controller_connected": "false",
                      "commands": "3"}
    with pytest.raises(ValueError, match="level 'fine'"):
        convert.diagnostics(stamp, "n", "h", "fine", "", {})


def test_odometry_round_trips_exactly():
    rng = np.random.default_rng(2)
    r, v = awkward_floats(rng, (3,)), awkward_floats(rng, (3,))
    msg = convert.odometry(r, v, convert.stamp_from_ns(7))
    assert (msg.header.frame_id, msg.child_frame_id) == ("eci", "com")
    r2, v2 = convert.position_velocity_from_odometry(msg)
    assert r2.tobytes() == r.tobytes() and v2.tobytes() == v.tobytes()


def test_vectors_libration_scalars_and_marker_round_trip_exactly():
    rng = np.random.default_rng(3)
    stamp = convert.stamp_from_ns(10**9)
    force = awkward_floats(rng, (3,))
    msg = convert.vector3_stamped(force, stamp)
    assert msg.header.frame_id == "eci"
    assert convert.vector_from_vector3_stamped(msg).tobytes() == force.tobytes()

    angles = (0.125, -3e-7, np.pi)
    lib = convert.libration(*angles, stamp)
    assert lib.header.frame_id == "lvlh"
    assert (lib.vector.x, lib.vector.y, lib.vector.z) == angles
    assert tuple(convert.libration_from_vector3_stamped(lib)) == angles
    with pytest.raises(ValueError, match="lvlh"):
        convert.libration_from_vector3_stamped(msg)

    assert convert.float64(np.float64(1.5e-3)).data == 1.5e-3
    assert convert.boolean(np.bool_(True)).data is True
    with pytest.raises(TypeError, match="bool"):
        convert.boolean(1)

    current = convert.tether_current(1.5e-3, stamp)
    assert current.header.stamp == stamp and current.header.frame_id == ""
    assert convert.current_from_tether_current(current) == 1.5e-3
    assert (current.vector.y, current.vector.z) == (0.0, 0.0)
    with pytest.raises(ValueError, match="frame_id 'eci'"):
        convert.current_from_tether_current(msg)

    log = convert.error_log("it blew up", "edt_sim", stamp)
    assert (log.stamp, log.level, log.name, log.msg) == (stamp, 40, "edt_sim", "it blew up")

    positions = awkward_floats(rng, (5, 3))[::-1] * 1e-3 + 7e6
    com = positions.mean(axis=0)
    marker = convert.tether_marker(positions, com, stamp)
    assert marker.header.frame_id == "com" and marker.type == marker.LINE_STRIP
    assert convert.points_from_marker(marker).tobytes() == (positions - com).tobytes()


# --- the loop's sample through the messages ---------------------------------------------------

def sample_bits(sample):
    """Every field of a Sample, each float as its exact hex form (bit for bit, -0.0 too)."""
    from dataclasses import fields

    out = []
    for spec in fields(sample):
        value = getattr(sample, spec.name)
        if isinstance(value, np.ndarray):
            assert value.dtype == np.float64 and not value.flags.writeable, spec.name
            value = (value.shape, tuple(float(v).hex() for v in value.ravel()))
        elif isinstance(value, float):
            value = value.hex()
        out.append((spec.name, value))
    return out


def real_samples():
    """Samples of a real run: ANCF with the Lorentz force, the switch open, then closed."""
    from edt_sim_ros.core.simulation import Simulation
    from edt_sim_ros.loop.sample import sample_of
    from edt_sim_ros.scenarios import load

    sim = Simulation(load("reference", ["tether.elements=4", "electro.enabled=true"]))
    samples = [sample_of(sim, 0.0)]
    sim.switch_fraction = 1.0
    sim.advance(1.5)
    samples.append(sample_of(sim, 1.0))
    return samples


def awkward_sample(rng):
    from edt_sim_ros.loop.sample import Sample

    def frozen(shape):
        values = awkward_floats(rng, shape)
        values.setflags(write=False)
        return values

    return Sample(stamp_ns=(2**31 - 1) * 10**9 + 999_999_999, r_nodes_eci_m=frozen((6, 3)),
                  r_com_eci_m=frozen((3,)), v_com_eci_mps=frozen((3,)),
                  f_lorentz_closed_eci_n=frozen((3,)), tau_lorentz_closed_eci_nm=frozen((3,)),
                  libration_in_plane_rad=-0.0, libration_out_of_plane_rad=5e-324,
                  libration_rad=np.pi, current_a=1.7976931348623157e308, switch_fraction=1.0)


@pytest.mark.parametrize("with_marker", [False, True])
def test_a_sample_decoded_from_its_messages_is_the_sample_bit_for_bit(with_marker):
    """decode(encode(sample)) == sample, for real states and for awkward values; the messages
    of one state share one stamp and come in the contract's publication order."""
    from edt_sim_ros.nodes.messages import published_topics, sample_from_messages, state_messages

    for sample in real_samples() + [awkward_sample(np.random.default_rng(5))]:
        messages = state_messages(sample, with_marker)
        assert [topic for topic, _ in messages] == list(published_topics(with_marker))
        stamps = {convert.ns_from_stamp(msg.header.stamp if hasattr(msg, "header") else msg.clock)
                  for topic, msg in messages if topic.stamped or topic is topics.CLOCK}
        assert stamps == {sample.stamp_ns}
        assert sample_bits(sample_from_messages(messages)) == sample_bits(sample)


def test_the_switch_state_says_whether_current_flows():
    """/edt/switch_state is a Bool: a sample's fraction reads back as 1.0 when u > 0, else 0.0
    (the fraction itself is the command's, on /edt/current_cmd)."""
    from dataclasses import replace

    from edt_sim_ros.nodes.messages import sample_from_messages, state_messages

    sample = awkward_sample(np.random.default_rng(6))
    for u, read in ((0.25, 1.0), (0.0, 0.0), (1.0, 1.0)):
        assert sample_from_messages(state_messages(replace(sample, switch_fraction=u))) \
            .switch_fraction == read


@pytest.mark.parametrize("frame_id", ["eci", "", "com", "a_longer_frame"])
@pytest.mark.parametrize("stamp_ns", [0, 5_612_000_000_123, -1_500_000_001])
def test_pose_array_cdr_is_what_rclpy_serializes(frame_id, stamp_ns):
    """Oracle: rclpy's own serializer and deserializer.  The bytes written straight from the
    array read back as pose_array's message; rclpy's bytes read back as the positions and
    stamp, bit for bit (every frame id length, so every alignment of the poses)."""
    from geometry_msgs.msg import PoseArray
    from rclpy.serialization import deserialize_message, serialize_message

    positions = awkward_floats(np.random.default_rng(11), (21, 3))
    stamp = convert.stamp_from_ns(stamp_ns)
    built = convert.pose_array(positions, stamp, frame_id)
    assert deserialize_message(convert.pose_array_cdr(positions, stamp_ns, frame_id),
                               PoseArray) == built
    read_ns, read = convert.stamped_positions_from_pose_array_cdr(serialize_message(built),
                                                                  frame_id)
    assert read_ns == stamp_ns and read.dtype == np.float64
    assert read.tobytes() == positions.tobytes()


def test_pose_array_cdr_refuses_what_is_not_the_contracts():
    data = convert.pose_array_cdr(np.zeros((2, 3)), 0)
    with pytest.raises(ValueError, match="frame_id 'eci', the contract says 'lvlh'"):
        convert.stamped_positions_from_pose_array_cdr(data, "lvlh")
    with pytest.raises(ValueError, match="end before its 2 poses"):
        convert.stamped_positions_from_pose_array_cdr(data[:-8])
    with pytest.raises(ValueError, match="not little-endian CDR"):
        convert.stamped_positions_from_pose_array_cdr(b"\x00\x00\x00\x00" + data[4:])
    from rclpy.serialization import serialize_message

    empty = serialize_message(convert.pose_array(np.zeros((2, 3)), convert.stamp_from_ns(0)))
    empty = empty[:20] + b"\x00\x00\x00\x00"  # the pose count set to 0
    with pytest.raises(ValueError, match="no poses"):
        convert.stamped_positions_from_pose_array_cdr(empty)


@pytest.mark.parametrize("stamp_ns", [0, 5_612_000_000_123, -1_500_000_001])
def test_the_state_topics_read_from_their_cdr_bytes_as_from_their_messages(stamp_ns):
    """Oracle: rclpy's serializer.  Each reader of CDR bytes gives the stamp and the values the
    message readers give, bit for bit; a wrong frame is refused as by the message readers."""
    from rclpy.serialization import serialize_message

    rng = np.random.default_rng(12)
    stamp = convert.stamp_from_ns(stamp_ns)
    force, r, v = (awkward_floats(rng, (3,)) for _ in range(3))
    data = serialize_message(convert.vector3_stamped(force, stamp))
    read_ns, read = convert.stamped_vector_from_vector3_stamped_cdr(data)
    assert read_ns == stamp_ns and read.tobytes() == force.tobytes()
    with pytest.raises(ValueError, match="frame_id 'eci', the contract says 'lvlh'"):
        convert.stamped_libration_from_vector3_stamped_cdr(data)
    read_ns, (r2, v2) = convert.stamped_position_velocity_from_odometry_cdr(
        serialize_message(convert.odometry(r, v, stamp)))
    assert read_ns == stamp_ns and r2.tobytes() == r.tobytes() and v2.tobytes() == v.tobytes()
    angles = (0.125, -3e-7, np.pi)
    assert convert.stamped_libration_from_vector3_stamped_cdr(
        serialize_message(convert.libration(*angles, stamp))) == (stamp_ns, angles)
    assert convert.stamped_current_from_tether_current_cdr(
        serialize_message(convert.tether_current(-1.5e-3, stamp))) == (stamp_ns, -1.5e-3)
    assert convert.float64_from_cdr(serialize_message(convert.float64(-0.0))).hex() == "-0x0.0p+0"
    assert convert.boolean_from_cdr(serialize_message(convert.boolean(True))) is True
    assert convert.boolean_from_cdr(serialize_message(convert.boolean(False))) is False
    with pytest.raises(ValueError, match="end before its 85 values"):
        convert.stamped_position_velocity_from_odometry_cdr(
            serialize_message(convert.odometry(r, v, stamp))[:-8])


def assert_rclpys_bytes_but_zero_padding(ours, msg):
    """``ours`` is what rclpy serializes for ``msg``: the same length, read back as ``msg``, and
    byte for byte the same but where rclpy leaves alignment padding uninitialised (ours: 0)."""
    from rclpy.serialization import deserialize_message, serialize_message

    theirs = serialize_message(msg)
    assert isinstance(ours, bytes) and len(ours) == len(theirs)
    assert deserialize_message(ours, type(msg)) == msg
    assert all(o == t or o == 0 for o, t in zip(ours, theirs)), (ours.hex(), theirs.hex())


@pytest.mark.parametrize("stamp_ns", [0, 5_612_000_000_123, -1_500_000_001,
                                      (2**31 - 1) * 10**9 + 999_999_999])
def test_the_state_and_command_writers_are_what_rclpy_serializes(stamp_ns):
    """Oracle: rclpy's serializer and deserializer, for each message the sim and a controller
    write straight to CDR (every alignment their frame ids give)."""
    rng = np.random.default_rng(13)
    stamp = convert.stamp_from_ns(stamp_ns)
    r, v, force = (awkward_floats(rng, (3,)) for _ in range(3))
    cases = [
        (convert.clock_cdr(stamp_ns), convert.clock(stamp)),
        (convert.float64_cdr(-0.0), convert.float64(-0.0)),
        (convert.float64_cdr(1.7976931348623157e308), convert.float64(1.7976931348623157e308)),
        (convert.boolean_cdr(True), convert.boolean(True)),
        (convert.boolean_cdr(np.bool_(False)), convert.boolean(False)),
        (convert.vector3_stamped_cdr(force, stamp_ns), convert.vector3_stamped(force, stamp)),
        (convert.vector3_stamped_cdr(force, stamp_ns, "a_longer_frame"),
         convert.vector3_stamped(force, stamp, "a_longer_frame")),
        (convert.tether_current_cdr(-1.5e-3, stamp_ns), convert.tether_current(-1.5e-3, stamp)),
        (convert.libration_cdr(0.125, -3e-7, np.pi, stamp_ns),
         convert.libration(0.125, -3e-7, np.pi, stamp)),
        (convert.odometry_cdr(r, v, stamp_ns), convert.odometry(r, v, stamp)),
    ] + [(convert.command_cdr(u, stamp_ns), convert.command(u, stamp))
         for u in (True, False, 0.0, 0.25, 1.0, 1e-30)]
    for ours, msg in cases:
        assert_rclpys_bytes_but_zero_padding(ours, msg)
    with pytest.raises(ValueError, match="int32 seconds"):
        convert.clock_cdr(2**31 * 10**9)
    with pytest.raises(TypeError, match="must be a bool"):
        convert.boolean_cdr(1)
    with pytest.raises(ValueError, match=r"in \[0, 1\]"):
        convert.command_cdr(1.5, stamp_ns)


def test_a_command_reads_from_its_cdr_bytes_as_from_its_message():
    """Oracle: rclpy's serializer.  ``command_from_joy_cdr`` of rclpy's bytes gives what
    ``command_from_joy`` gives of the message, and refuses what it refuses, with its words."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Joy

    stamp_ns = 5_612_000_000_123
    stamp = convert.stamp_from_ns(stamp_ns)
    for u in (True, False, 0.25, 1.0):
        msg = convert.command(u, stamp)
        assert convert.command_from_joy_cdr(serialize_message(msg)) == \
            convert.command_from_joy(msg) == (stamp_ns, float(u))
    framed = convert.command(0.5, stamp)
    framed.header.frame_id = "a_frame_of_some_length"  # moves the sequences' alignment
    assert convert.command_from_joy_cdr(serialize_message(framed)) == (stamp_ns, 0.5)
    no_axis = Joy(header=framed.header, buttons=[1])
    assert convert.command_from_joy_cdr(serialize_message(no_axis)) == (stamp_ns, 1.0)
    for buttons, axes in (([1, 1], [1.0]), ([2], []), ([], []), ([1], [0.5, 0.5]),
                          ([0], [0.5]), ([1], [1.5])):
        bad = Joy(header=framed.header, buttons=buttons, axes=axes)
        with pytest.raises(ValueError) as from_message:
            convert.command_from_joy(bad)
        with pytest.raises(ValueError) as from_bytes:
            convert.command_from_joy_cdr(serialize_message(bad))
        assert str(from_bytes.value) == str(from_message.value)
    data = serialize_message(convert.command(True, stamp))
    for broken in (data[:-4], data[:20], b"\x00\x00\x00\x00" + data[4:],
                   data[:20] + b"\xff\xff\xff\x7f" + data[24:]):
        with pytest.raises(ValueError, match="not a little-endian CDR sensor_msgs/Joy"):
            convert.command_from_joy_cdr(broken)


def test_the_tether_poses_kernel_is_the_numpy_quaternions_bit_for_bit():
    """Oracle: ``convert.along_tether_quaternions`` (numpy), on random tethers at every scale,
    with a zero-length, a non-finite and an exactly backward (-x) element, and a single node."""
    from edt_sim_ros.nodes.tether_poses import write_tether_poses

    rng = np.random.default_rng(14)
    for trial in range(400):
        n = int(rng.integers(1, 25))
        r = rng.standard_normal((n, 3)) * 10.0 ** rng.uniform(-3, 7) \
            + rng.standard_normal(3) * 7e6
        if n > 3:
            r[trial % (n - 1) + 1] = r[trial % (n - 1)]  # a zero-length element
            r[(trial + 1) % n] = r[(trial + 1) % n - 1] if trial % 3 else r[0]
        if n > 4 and trial % 5 == 0:
            r[2] = r[1] - (5.0, 0.0, 0.0)  # exactly -x
        if n > 5 and trial % 7 == 0:
            r[4, trial % 3] = (np.nan, np.inf, -np.inf)[trial % 3]
        poses = np.full((n, 7), 99.0)
        write_tether_poses(r, poses)
        expected = np.hstack((r, convert.along_tether_quaternions(r)))
        assert poses.view(np.int64).tolist() == expected.view(np.int64).tolist(), trial


def test_the_state_encoders_bytes_are_rclpys_of_the_state_messages():
    """Oracle: rclpy's serializer.  What the sim publishes and records for a sample (the
    encoder's bytes, written straight to CDR) reads back as ``state_messages``' messages, the
    tether's orientations included, for real states and awkward values."""
    from edt_sim_ros.nodes.messages import StateEncoder, state_messages

    for sample in real_samples() + [awkward_sample(np.random.default_rng(15))]:
        encoder = StateEncoder()
        encoded = encoder.encode(sample, False)
        assert encoder.encode(sample, False) is encoded  # once per sample
        messages = state_messages(sample, False)
        assert [topic for topic, _ in encoded] == [topic for topic, _ in messages]
        for (topic, ours), (_, msg) in zip(encoded, messages):
            assert_rclpys_bytes_but_zero_padding(ours, msg)
