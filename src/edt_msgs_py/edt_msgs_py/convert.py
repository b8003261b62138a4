"""Conversions at the edge: contract messages <-> SI values (numpy arrays, floats, int ns).

Every builder takes its stamp as a ``builtin_interfaces/msg/Time``: make it once per state with
:func:`stamp_from_ns` (or :func:`stamp_from_seconds`) and pass the same object to every message
of that state, so that all stamped topics of one state carry the same ``header.stamp``.

Float values go into float64 message fields unchanged, so every ``x -> message -> x`` round trip
is exact. Simulated time is best held as integer nanoseconds (:func:`seconds_to_ns`).
"""

import struct
from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseArray, Quaternion, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Joy
from std_msgs.msg import Bool, Float64, Float64MultiArray, MultiArrayDimension, String
from visualization_msgs.msg import Marker

from edt_msgs_py.frames import COM_FRAME, ECI_FRAME, LVLH_FRAME
from edt_msgs_py.values import (NS_PER_S, check_int_ns, command_fraction, ns_to_seconds,
                                seconds_to_ns)

_INT32_MIN, _INT32_MAX = -(2**31), 2**31 - 1


# --- validators -----------------------------------------------------------------------------

def _vector3(value, what):
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,):
        raise ValueError(f"{what} must have shape (3,), got {arr.shape}")
    return arr


def _points(value, what):
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ValueError(f"{what} must have shape (n, 3) with n >= 1, got {arr.shape}")
    return arr


def _write_xyz(target, vector):
    """Set ``target.x, .y, .z`` (a Point or Vector3) from a 3-vector, as Python floats."""
    target.x, target.y, target.z = float(vector[0]), float(vector[1]), float(vector[2])


def _read_xyz(source):
    """A Point or Vector3 as a float64 array (3,)."""
    return np.array((source.x, source.y, source.z), dtype=np.float64)


def _check_frame(msg_frame, expected, what):
    if expected is not None and msg_frame != expected:
        raise ValueError(f"{what} has frame_id {msg_frame!r}, the contract says {expected!r}")


def _header(msg, stamp, frame_id):
    if not isinstance(stamp, Time):
        raise TypeError(f"stamp must be a builtin_interfaces.msg.Time, got {type(stamp).__name__}"
                        " (use stamp_from_ns or stamp_from_seconds)")
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg


# --- time -------------------------------------------------------------------------------------

def stamp_from_ns(ns):
    """Integer nanoseconds -> ``builtin_interfaces/msg/Time`` (sec, nanosec in [0, 1e9)), exact.

    Raises
    ------
    TypeError
        If ``ns`` is not an integer.
    ValueError
        If the seconds do not fit the message's int32 ``sec``.
    """
    sec, nanosec = _sec_nanosec(ns, "ns")
    return Time(sec=sec, nanosec=nanosec)


def ns_from_stamp(stamp):
    """``builtin_interfaces/msg/Time`` -> integer nanoseconds, exact."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_from_seconds(t_s):
    """Seconds -> ``Time`` through :func:`seconds_to_ns` (exact to the nearest ns)."""
    return stamp_from_ns(seconds_to_ns(t_s))


def seconds_from_stamp(stamp):
    """``Time`` -> seconds through :func:`ns_to_seconds`."""
    return ns_to_seconds(ns_from_stamp(stamp))


def clock(stamp):
    """``rosgraph_msgs/msg/Clock`` for ``stamp``."""
    if not isinstance(stamp, Time):
        raise TypeError(f"stamp must be a builtin_interfaces.msg.Time, got {type(stamp).__name__}")
    return Clock(clock=stamp)


# --- scalars ----------------------------------------------------------------------------------

def float64(value):
    """``std_msgs/msg/Float64`` holding ``value`` (e.g. current A, angle rad)."""
    return Float64(data=float(value))


def boolean(value):
    """``std_msgs/msg/Bool`` holding ``value`` (switch state or command, true = closed).

    Raises
    ------
    TypeError
        If ``value`` is not a bool (a numpy bool is accepted).
    """
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"a switch value must be a bool, got {type(value).__name__}: {value!r}")
    return Bool(data=bool(value))


#: ``/edt/current_cmd``'s one button: pressed = current flows (u > 0)
_BUTTON_CLOSED, _BUTTON_OPEN = 1, 0


class Command(NamedTuple):
    """A controller's command as SI values."""

    stamp_ns: int  #: the stamp of the state it answers, integer ns of sim time
    u: float  #: the switch fraction in [0, 1]: 1.0 circuit closed, 0.0 open


def command(u, stamp):
    """A command -> ``sensor_msgs/msg/Joy``: header.stamp = the answered state's,
    buttons = [1] if u > 0 else [0], axes = [u].

    ``u`` is a bool or a switch fraction in [0, 1] (:func:`command_fraction`); an on-off law's
    commands keep the buttons they always had.

    Raises
    ------
    TypeError, ValueError
        As :func:`command_fraction`; TypeError if ``stamp`` is not a ``Time``.
    """
    u = command_fraction(u)
    msg = _header(Joy(), stamp, "")
    msg.buttons = [_BUTTON_CLOSED if u > 0.0 else _BUTTON_OPEN]
    msg.axes = [u]
    return msg


def command_from_joy(msg):
    """``sensor_msgs/msg/Joy`` of ``/edt/current_cmd`` -> :class:`Command`.

    The fraction is ``axes[0]`` when there is one axis, else the button (1 -> 1.0, 0 -> 0.0).

    Raises
    ------
    ValueError
        Unless it has exactly one button, 1 or 0, and no axis or one in [0, 1] that agrees
        with the button (button 1 exactly when u > 0).
    """
    return _command_of(ns_from_stamp(msg.header.stamp), list(msg.buttons),
                       [float(a) for a in msg.axes])


def _command_of(stamp_ns, buttons, axes):
    """:func:`command_from_joy`'s checks and its :class:`Command`."""
    if buttons not in ([_BUTTON_CLOSED], [_BUTTON_OPEN]) or len(axes) > 1:
        raise ValueError(f"a command has buttons [1] (current on) or [0] (open) and at most one "
                         f"axis, got buttons {buttons} and {len(axes)} axes")
    closed = buttons == [_BUTTON_CLOSED]
    if not axes:
        return Command(stamp_ns, 1.0 if closed else 0.0)
    u = axes[0]
    if not 0.0 <= u <= 1.0 or (u > 0.0) != closed:
        raise ValueError(f"a command's axis is the switch fraction in [0, 1], button 1 exactly "
                         f"when it is > 0; got axes {axes} with buttons {buttons}")
    return Command(stamp_ns, u)


# --- the tether's current, stamped -------------------------------------------------------------

def tether_current(current_a, stamp):
    """The mean current flowing, A -> ``Vector3Stamped`` of ``/edt/tether/current`` (x; y, z 0;
    frame '')."""
    return vector3_stamped((current_a, 0.0, 0.0), stamp, "")


def current_from_tether_current(msg):
    """``Vector3Stamped`` of ``/edt/tether/current`` -> the mean current flowing, A (its x).

    Raises
    ------
    ValueError
        If its frame is not '' (the contract's).
    """
    _check_frame(msg.header.frame_id, "", "tether current Vector3Stamped")
    return msg.vector.x


def labelled_values(names, values):
    """A ``std_msgs/Float64MultiArray`` of ``values`` whose one dimension's label names them
    (comma-separated, in order): a record any reader can decode without our code
    (``/edt/orbit``)."""
    names = tuple(names)
    data = [float(v) for v in values]
    if len(names) != len(data) or any("," in name for name in names):
        raise ValueError(f"{len(names)} names without commas for {len(data)} values expected")
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=",".join(names), size=len(data),
                                          stride=len(data))]
    msg.data = data
    return msg


def values_from_labelled(msg):
    """``{name: value}`` of a :func:`labelled_values` message.

    Raises
    ------
    ValueError
        If its layout does not name every value once.
    """
    if len(msg.layout.dim) != 1:
        raise ValueError(f"a labelled record has one dimension, got {len(msg.layout.dim)}")
    names = msg.layout.dim[0].label.split(",")
    data = list(msg.data)
    if len(names) != len(data) or len(set(names)) != len(names):
        raise ValueError(f"the label names {len(names)} fields for {len(data)} values")
    return dict(zip(names, data))


def text(value):
    """``std_msgs/msg/String`` holding ``value`` (e.g. the scenario YAML of ``/edt/scenario``)."""
    return String(data=str(value))


# --- log --------------------------------------------------------------------------------------

def error_log(text, logger_name, stamp):
    """An ERROR ``rcl_interfaces/msg/Log`` (``/rosout``) of ``logger_name`` saying ``text``."""
    if not isinstance(stamp, Time):
        raise TypeError(f"stamp must be a builtin_interfaces.msg.Time, got {type(stamp).__name__}")
    return Log(stamp=stamp, level=Log.ERROR, name=logger_name, msg=str(text))


# --- tether nodes -----------------------------------------------------------------------------

def along_tether_quaternions(positions_m):
    """Unit quaternions (n, 4), ``(x, y, z, w)``, turning the x axis toward the next node.

    Row k turns x onto the direction of ``positions_m[k + 1] - positions_m[k]``; the last row
    along the last element (the same as the row before it).  Each is the shortest rotation,
    ``q = (1 + d_x, x cross d) / |.|`` for the unit direction ``d``, with ``1 + d_x`` computed as
    ``(d_y^2 + d_z^2) / (1 - d_x)`` when ``d_x < 0`` (no cancellation near ``d = -x``; exactly
    ``-x`` turns about z).  A zero-length (or non-finite) element, or a single node, gives the
    identity.

    Parameters
    ----------
    positions_m : array_like (n, 3)
        Node positions, m (any frame: the rotation is in that frame).
    """
    r = _points(positions_m, "positions_m")
    quats = np.zeros((r.shape[0], 4))
    quats[:, 3] = 1.0
    if r.shape[0] < 2:
        return quats
    with np.errstate(all="ignore"):  # a non-finite or zero-length element keeps the identity
        d = np.diff(r, axis=0)
        d = np.vstack((d, d[-1:]))
        length = np.linalg.norm(d, axis=1)
        ok = np.isfinite(length) & (length > 0.0)
        d[ok] /= length[ok, None]
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        one_plus_dx = np.where(dx >= 0.0, 1.0 + dx, (dy * dy + dz * dz) / (1.0 - dx))
    turned = ok & (one_plus_dx > 0.0)
    q = np.column_stack((np.zeros_like(dx), -dz, dy, one_plus_dx))  # (x cross d, 1 + d . x)
    quats[turned] = q[turned] / np.linalg.norm(q[turned], axis=1)[:, None]
    quats[ok & ~turned] = (0.0, 0.0, 1.0, 0.0)  # d = -x: half a turn about z
    return quats


def pose_array(positions_eci_m, stamp, frame_id=ECI_FRAME):
    """Node positions (n, 3), m, ECI -> ``PoseArray``, each pose's x axis toward the next node.

    poses[0] is the main satellite, poses[-1] the sub-satellite (the order of the rows); the
    orientations are :func:`along_tether_quaternions` (the last along the last element), so
    viewers that draw poses as arrows draw the tether.
    """
    rows = _points(positions_eci_m, "positions_eci_m")
    quats = along_tether_quaternions(rows).tolist()
    msg = _header(PoseArray(), stamp, frame_id)
    msg.poses = [Pose(position=Point(x=x, y=y, z=z),
                      orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))
                 for (x, y, z), (qx, qy, qz, qw) in zip(rows.tolist(), quats)]
    return msg


#: CDR encapsulation of little-endian plain CDR (what rclpy's serializer writes here)
_CDR_LE = b"\x00\x01\x00\x00"
_POSE_DOUBLES = 7  # position x, y, z and orientation x, y, z, w


def _align(offset, size):
    return (offset + size - 1) // size * size


def _pose_array_layout(frame_id_bytes):
    """Offsets, from the start of the CDR data (after the encapsulation), of a PoseArray's
    pose count and first pose (std_msgs/Header: int32 sec, uint32 nanosec, the frame id as a
    uint32 length with its NUL then the bytes; the poses' sequence length aligned to 4, its
    float64 values to 8)."""
    count_at = _align(12 + len(frame_id_bytes) + 1, 4)
    return count_at, _align(count_at + 4, 8)


def _stamped_doubles_cdr(data, count, what, expected_frame, strings=0):
    """``(stamp ns, frame id, float64 (count,))`` of the CDR bytes of a message that is a
    std_msgs/Header, ``strings`` more strings, then ``count`` float64 values (Vector3Stamped:
    0 and 3; Odometry: its child frame id, then 7 + 36 + 6 + 36)."""
    data = bytes(data)
    if data[:4] != _CDR_LE or len(data) < 16:
        raise ValueError(f"{what} bytes are not little-endian CDR")
    sec, nanosec, length = struct.unpack_from("<iII", data, 4)
    frame = data[16:16 + length - 1].decode()
    _check_frame(frame, expected_frame, what)
    offset = 12 + length
    for _ in range(strings):
        offset = _align(offset, 4)
        offset += 4 + struct.unpack_from("<I", data, 4 + offset)[0]
    offset = _align(offset, 8)
    if len(data) < 4 + offset + 8 * count:
        raise ValueError(f"{what} bytes end before its {count} values")
    values = np.frombuffer(data, dtype="<f8", count=count, offset=4 + offset)
    return sec * NS_PER_S + nanosec, frame, values.astype(np.float64)


def stamped_vector_from_vector3_stamped_cdr(data, expected_frame=ECI_FRAME):
    """``(stamp ns, vector (3,))`` of a ``Vector3Stamped``'s CDR bytes, read with numpy (as
    :func:`vector_from_vector3_stamped` reads the message).

    Raises
    ------
    ValueError
        Bytes that are not a little-endian CDR Vector3Stamped, or another frame than
        ``expected_frame`` (None: any).
    """
    stamp_ns, _, values = _stamped_doubles_cdr(data, 3, "Vector3Stamped", expected_frame)
    return stamp_ns, values


_ODOMETRY_DOUBLES = 7 + 36 + 6 + 36  # pose, its covariance, twist, its covariance
_TWIST_LINEAR = 7 + 36


def stamped_position_velocity_from_odometry_cdr(data, expected_frame=ECI_FRAME):
    """``(stamp ns, (position (3,), velocity (3,)))`` of an ``Odometry``'s CDR bytes, read with
    numpy (as :func:`position_velocity_from_odometry` reads the message).

    Raises
    ------
    ValueError
        As :func:`stamped_vector_from_vector3_stamped_cdr`, for an Odometry.
    """
    stamp_ns, _, values = _stamped_doubles_cdr(data, _ODOMETRY_DOUBLES, "Odometry",
                                               expected_frame, strings=1)
    return stamp_ns, (values[:3].copy(), values[_TWIST_LINEAR:_TWIST_LINEAR + 3].copy())


def stamped_current_from_tether_current_cdr(data):
    """``(stamp ns, current A)`` of ``/edt/tether/current``'s CDR bytes (as
    :func:`current_from_tether_current`).

    Raises
    ------
    ValueError
        As :func:`stamped_vector_from_vector3_stamped_cdr` (its frame must be '').
    """
    stamp_ns, _, values = _stamped_doubles_cdr(data, 3, "tether current Vector3Stamped", "")
    return stamp_ns, float(values[0])


def stamped_libration_from_vector3_stamped_cdr(data):
    """``(stamp ns, LibrationAngles)`` of ``/edt/libration``'s CDR bytes (as
    :func:`libration_from_vector3_stamped`).

    Raises
    ------
    ValueError
        As :func:`stamped_vector_from_vector3_stamped_cdr` (its frame must be "lvlh").
    """
    stamp_ns, _, values = _stamped_doubles_cdr(data, 3, "libration Vector3Stamped", LVLH_FRAME)
    return stamp_ns, LibrationAngles(*values.tolist())


def labelled_values_cdr(names, values):
    """The CDR bytes of :func:`labelled_values`'s message, written directly with zero padding.

    rclpy's serializer leaves the alignment padding after a string uninitialised, so two
    serializations of one ``Float64MultiArray`` can differ in those bytes: these are the same
    message (any reader decodes the same values; tests/test_orbit_record.py) with the same bytes
    every time, so a bag is reproducible bit for bit.
    """
    msg = labelled_values(names, values)  # checks the names and values
    label = msg.layout.dim[0].label.encode() + b"\0"
    out = bytearray(_CDR_LE)
    body = bytearray(struct.pack("<I", 1))  # one dimension
    body += struct.pack("<I", len(label)) + label
    body += bytes(_align(len(body), 4) - len(body))
    body += struct.pack("<III", len(msg.data), len(msg.data), 0)  # size, stride, data_offset
    body += struct.pack("<I", len(msg.data))
    body += bytes(_align(len(body), 8) - len(body))
    body += struct.pack(f"<{len(msg.data)}d", *msg.data)
    return bytes(out + body)


def float64_from_cdr(data):
    """The value of a ``std_msgs/Float64``'s CDR bytes.

    Raises
    ------
    ValueError
        Bytes that are not a little-endian CDR Float64.
    """
    data = bytes(data)
    if data[:4] != _CDR_LE or len(data) < 12:
        raise ValueError("Float64 bytes are not little-endian CDR")
    return struct.unpack_from("<d", data, 4)[0]


def boolean_from_cdr(data):
    """The value of a ``std_msgs/Bool``'s CDR bytes.

    Raises
    ------
    ValueError
        Bytes that are not a little-endian CDR Bool.
    """
    data = bytes(data)
    if data[:4] != _CDR_LE or len(data) < 5:
        raise ValueError("Bool bytes are not little-endian CDR")
    return data[4] != 0


def pose_array_cdr(positions_eci_m, stamp_ns, frame_id=ECI_FRAME):
    """The CDR bytes of :func:`pose_array`'s message, built straight from the array.

    ``rclpy.serialization.deserialize_message`` reads them back as :func:`pose_array` builds
    the message (tests/test_contract.py), without creating a Python object per pose: the
    sim's tether is n Pose, Point and Quaternion objects per state otherwise.
    """
    rows = _points(positions_eci_m, "positions_eci_m")
    return poses_cdr(np.hstack((rows, along_tether_quaternions(rows))), stamp_ns, frame_id)


def poses_cdr(poses, stamp_ns, frame_id=ECI_FRAME):
    """The CDR bytes of a ``PoseArray`` whose poses are the rows ``(x, y, z, qx, qy, qz, qw)``
    of ``poses`` (n, 7): :func:`pose_array_cdr` of poses computed elsewhere (the sim's kernel).
    """
    sec, nanosec = _sec_nanosec(stamp_ns)
    frame = frame_id.encode()
    count_at, poses_at = _pose_array_layout(frame)
    head = bytearray(poses_at)
    struct.pack_into("<iII", head, 0, sec, nanosec, len(frame) + 1)
    head[12:12 + len(frame)] = frame
    struct.pack_into("<I", head, count_at, len(poses))
    return _CDR_LE + bytes(head) + np.asarray(poses, dtype="<f8").tobytes()


# --- the state's and the command's CDR bytes, written directly -------------------------------
#
# The sim encodes a state every control period and a controller a command: building rclpy
# message objects and serializing them costs more than the round trip through DDS.  These write
# the bytes rclpy's serializer writes for the builders' messages above (the same lengths and
# values; their alignment padding zero, where rclpy's is uninitialised memory), so every
# encoding of one value gives the same bytes (tests/test_contract.py reads them back with
# rclpy).

def _sec_nanosec(stamp_ns, what="stamp_ns"):
    """``(sec, nanosec)`` of a ``builtin_interfaces/Time`` for integer ns.

    Raises
    ------
    TypeError
        If ``stamp_ns`` is not an integer.
    ValueError
        If the seconds do not fit the message's int32 ``sec``.
    """
    sec, nanosec = divmod(check_int_ns(stamp_ns, what), NS_PER_S)
    if not _INT32_MIN <= sec <= _INT32_MAX:
        raise ValueError(f"time {stamp_ns} ns is outside the int32 seconds of "
                         "builtin_interfaces/Time")
    return sec, nanosec


def _header_cdr(stamp_ns, frame_id, size_after):
    """A ``bytearray`` of a message that starts with a std_msgs/Header, and the offset of what
    follows the header.

    It holds the encapsulation, the header of ``stamp_ns`` and ``frame_id``, zero padding to the
    alignment of what follows, then that many zero bytes (``size_after``:
    ``(alignment, size)``), for the caller to write."""
    align, size = size_after
    frame = frame_id.encode()
    at = _align(12 + len(frame) + 1, align)
    out = bytearray(4 + at + size)
    out[:4] = _CDR_LE
    struct.pack_into("<iII", out, 4, *_sec_nanosec(stamp_ns), len(frame) + 1)
    out[16:16 + len(frame)] = frame
    return out, 4 + at


def clock_cdr(stamp_ns):
    """The CDR bytes of :func:`clock`'s message for ``stamp_ns``."""
    return _CDR_LE + struct.pack("<iI", *_sec_nanosec(stamp_ns))


def float64_cdr(value):
    """The CDR bytes of :func:`float64`'s message."""
    return _CDR_LE + struct.pack("<d", value)


def boolean_cdr(value):
    """The CDR bytes of :func:`boolean`'s message (padded to 4 bytes, as rclpy's).

    Raises
    ------
    TypeError
        As :func:`boolean`.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"a switch value must be a bool, got {type(value).__name__}: {value!r}")
    return _CDR_LE + (b"\x01\x00\x00\x00" if value else b"\x00\x00\x00\x00")


def vector3_stamped_cdr(vector, stamp_ns, frame_id=ECI_FRAME):
    """The CDR bytes of :func:`vector3_stamped`'s message (stamped ``stamp_ns``)."""
    v = _vector3(vector, "vector")
    out, at = _header_cdr(stamp_ns, frame_id, (8, 24))
    struct.pack_into("<3d", out, at, *v.tolist())
    return bytes(out)


def tether_current_cdr(current_a, stamp_ns):
    """The CDR bytes of :func:`tether_current`'s message."""
    return vector3_stamped_cdr((current_a, 0.0, 0.0), stamp_ns, "")


def libration_cdr(in_plane_rad, out_of_plane_rad, paper_rad, stamp_ns):
    """The CDR bytes of :func:`libration`'s message."""
    return vector3_stamped_cdr((in_plane_rad, out_of_plane_rad, paper_rad), stamp_ns, LVLH_FRAME)


_COM_FRAME_CDR = struct.pack("<I", len(COM_FRAME) + 1) + COM_FRAME.encode() + b"\0"


def odometry_cdr(position_eci_m, velocity_eci_mps, stamp_ns):
    """The CDR bytes of :func:`odometry`'s message (orientation identity, angular twist and
    covariances zero)."""
    r = _vector3(position_eci_m, "position_eci_m")
    v = _vector3(velocity_eci_mps, "velocity_eci_mps")
    frame = ECI_FRAME.encode()
    child_at = 4 + _align(12 + len(frame) + 1, 4)
    values_at = 4 + _align(child_at - 4 + len(_COM_FRAME_CDR), 8)
    out, _ = _header_cdr(stamp_ns, ECI_FRAME, (4, values_at - child_at + 8 * _ODOMETRY_DOUBLES))
    out[child_at:child_at + len(_COM_FRAME_CDR)] = _COM_FRAME_CDR
    struct.pack_into("<3d", out, values_at, *r.tolist())
    struct.pack_into("<d", out, values_at + 8 * 6, 1.0)  # orientation w
    struct.pack_into("<3d", out, values_at + 8 * _TWIST_LINEAR, *v.tolist())
    return bytes(out)


def command_cdr(u, stamp_ns):
    """The CDR bytes of :func:`command`'s message: a ``sensor_msgs/Joy`` with frame '',
    ``axes = [u]`` (float32) and ``buttons = [1 if u > 0 else 0]``.

    Raises
    ------
    TypeError, ValueError
        As :func:`command`.
    """
    u = command_fraction(u)
    out, at = _header_cdr(stamp_ns, "", (4, 16))
    struct.pack_into("<IfIi", out, at, 1, u, 1, _BUTTON_CLOSED if u > 0.0 else _BUTTON_OPEN)
    return bytes(out)


def command_from_joy_cdr(data):
    """:func:`command_from_joy` of a ``sensor_msgs/Joy``'s CDR bytes (a raw subscription's), read
    without building the message.

    Raises
    ------
    ValueError
        Bytes that are not a little-endian CDR Joy, or a Joy that is not a command (as
        :func:`command_from_joy`).
    """
    data = bytes(data)
    try:
        if data[:4] != _CDR_LE:
            raise struct.error("not little-endian CDR")
        sec, nanosec, length = struct.unpack_from("<iII", data, 4)
        at = 4 + _align(12 + length, 4)
        n_axes, = struct.unpack_from("<I", data, at)
        axes = struct.unpack_from(f"<{n_axes}f", data, at + 4) if n_axes <= len(data) else ()
        at = _align(at + 4 + 4 * n_axes, 4)
        n_buttons, = struct.unpack_from("<I", data, at)
        buttons = struct.unpack_from(f"<{n_buttons}i", data, at + 4) \
            if n_buttons <= len(data) else ()
        if len(axes) != n_axes or len(buttons) != n_buttons:
            raise struct.error("sequences longer than the bytes")
    except struct.error as error:
        raise ValueError(f"Joy bytes are not a little-endian CDR sensor_msgs/Joy ({error})") \
            from None
    return _command_of(sec * NS_PER_S + nanosec, list(buttons), [float(a) for a in axes])


def stamped_positions_from_pose_array_cdr(data, expected_frame=ECI_FRAME):
    """``(stamp ns, positions (n, 3) m)`` of a PoseArray's CDR bytes (a raw subscription's or a
    bag's), read with numpy; the inverse of :func:`pose_array_cdr`.

    Raises
    ------
    ValueError
        Bytes that are not a little-endian CDR PoseArray, an empty one, or its frame is not
        ``expected_frame`` (None: any frame).
    """
    stamp_ns, frame, _ = _stamped_doubles_cdr(data, 0, "PoseArray", expected_frame)
    count_at, poses_at = _pose_array_layout(frame.encode())
    count, = struct.unpack_from("<I", data, 4 + count_at)
    if not count:
        raise ValueError("PoseArray has no poses; the contract needs at least the two end nodes")
    if len(data) < 4 + poses_at + count * _POSE_DOUBLES * 8:
        raise ValueError(f"PoseArray bytes end before its {count} poses")
    poses = np.frombuffer(data, dtype="<f8", count=count * _POSE_DOUBLES, offset=4 + poses_at)
    return stamp_ns, poses.reshape(count, _POSE_DOUBLES)[:, :3].astype(np.float64)


def positions_from_pose_array(msg, expected_frame=ECI_FRAME):
    """``PoseArray`` -> node positions, float64 array (n, 3), m.

    Raises
    ------
    ValueError
        If the message is empty, or its frame is not ``expected_frame`` (None: any frame).
    """
    _check_frame(msg.header.frame_id, expected_frame, "PoseArray")
    if not msg.poses:
        raise ValueError("PoseArray has no poses; the contract needs at least the two end nodes")
    return np.array([(p.position.x, p.position.y, p.position.z) for p in msg.poses],
                    dtype=np.float64)


# --- centre of mass ---------------------------------------------------------------------------

def odometry(position_eci_m, velocity_eci_mps, stamp):
    """Centre-of-mass position (m) and velocity (m/s), ECI -> ``Odometry``.

    header.frame_id = "eci", child_frame_id = "com" (axes parallel to ECI, so the twist, which
    nav_msgs expresses in the child frame, holds the ECI velocity components). Orientation
    identity, angular twist zero, covariances zero (the simulated state is known exactly).
    """
    r = _vector3(position_eci_m, "position_eci_m")
    v = _vector3(velocity_eci_mps, "velocity_eci_mps")
    msg = _header(Odometry(), stamp, ECI_FRAME)
    msg.child_frame_id = COM_FRAME
    _write_xyz(msg.pose.pose.position, r)
    _write_xyz(msg.twist.twist.linear, v)
    return msg


def position_velocity_from_odometry(msg, expected_frame=ECI_FRAME):
    """``Odometry`` -> (position (3,) m, velocity (3,) m/s), ECI.

    Raises
    ------
    ValueError
        If the frame is not ``expected_frame`` (None: any frame).
    """
    _check_frame(msg.header.frame_id, expected_frame, "Odometry")
    return _read_xyz(msg.pose.pose.position), _read_xyz(msg.twist.twist.linear)


# --- vectors ----------------------------------------------------------------------------------

def vector3_stamped(vector, stamp, frame_id=ECI_FRAME):
    """A 3-vector (e.g. the Lorentz force, N, ECI) -> ``Vector3Stamped``."""
    v = _vector3(vector, "vector")
    msg = _header(Vector3Stamped(), stamp, frame_id)
    _write_xyz(msg.vector, v)
    return msg


def vector_from_vector3_stamped(msg, expected_frame=ECI_FRAME):
    """``Vector3Stamped`` -> float64 array (3,).

    Raises
    ------
    ValueError
        If the frame is not ``expected_frame`` (None: any frame).
    """
    _check_frame(msg.header.frame_id, expected_frame, "Vector3Stamped")
    return _read_xyz(msg.vector)


class LibrationAngles(NamedTuple):
    """The three libration angles of MODEL.md "Libration angle", rad."""

    in_plane_rad: float  #: pitch, positive when the sub-satellite leads along-track
    out_of_plane_rad: float  #: roll, positive toward the orbit normal h
    paper_rad: float  #: the paper's angle arccos(u_v . e_line), in [0, pi]


def libration(in_plane_rad, out_of_plane_rad, paper_rad, stamp):
    """The libration angles -> ``Vector3Stamped`` (x in-plane, y out-of-plane, z paper; "lvlh")."""
    return vector3_stamped((in_plane_rad, out_of_plane_rad, paper_rad), stamp, LVLH_FRAME)


def libration_from_vector3_stamped(msg):
    """``Vector3Stamped`` of ``/edt/libration`` -> :class:`LibrationAngles`.

    Raises
    ------
    ValueError
        If the frame is not "lvlh".
    """
    _check_frame(msg.header.frame_id, LVLH_FRAME, "libration Vector3Stamped")
    return LibrationAngles(msg.vector.x, msg.vector.y, msg.vector.z)


# --- visualisation ----------------------------------------------------------------------------

def tether_marker(positions_eci_m, com_eci_m, stamp, line_width_m=20.0,
                  rgba=(1.0, 0.6, 0.1, 1.0), ns="edt_tether", marker_id=0):
    """Tether as a ``Marker`` LINE_STRIP in the "com" frame (positions minus the centre of mass).

    Parameters
    ----------
    positions_eci_m : array_like (n, 3)
        Node positions, m, ECI.
    com_eci_m : array_like (3,)
        Centre of mass, m, ECI.
    stamp : builtin_interfaces.msg.Time
        Sim time of the state.
    line_width_m : float
        Line width (``scale.x``), m; a 10 km tether needs tens of metres to be seen.
    rgba : tuple of 4 float
        Colour, each in [0, 1].
    ns, marker_id : str, int
        Marker namespace and id (a new message with the same pair replaces the old one).
    """
    rel = _points(positions_eci_m, "positions_eci_m") - _vector3(com_eci_m, "com_eci_m")
    if not line_width_m > 0.0:
        raise ValueError(f"line_width_m must be > 0, got {line_width_m}")
    msg = _header(Marker(), stamp, COM_FRAME)
    msg.ns = ns
    msg.id = int(marker_id)
    msg.type = Marker.LINE_STRIP
    msg.action = Marker.ADD
    msg.pose.orientation.w = 1.0
    msg.scale.x = float(line_width_m)
    msg.color.r, msg.color.g, msg.color.b, msg.color.a = (float(c) for c in rgba)
    msg.points = [Point(x=x, y=y, z=z) for x, y, z in rel.tolist()]
    return msg


def points_from_marker(msg):
    """``Marker`` -> its points (n, 3), m, in the marker's frame ("com" for the tether marker)."""
    return np.array([(p.x, p.y, p.z) for p in msg.points], dtype=np.float64).reshape(-1, 3)


# --- diagnostics ------------------------------------------------------------------------------

#: level name -> the DiagnosticStatus level byte
_LEVELS = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN,
           "error": DiagnosticStatus.ERROR}


def diagnostics(stamp, name, hardware_id, level, message, values):
    """One ``diagnostic_msgs/msg/DiagnosticArray`` holding one status.

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time
    name : str
        The status name, by diagnostic_updater's convention ``"<node>: <task>"``.
    hardware_id : str
    level : str
        "ok", "warn" or "error".
    message : str
        One line.
    values : mapping of str to object
        Key -> value; a float is written with ``repr`` (it reads back exactly), a bool as
        ``true`` / ``false``, anything else with ``str``.

    Raises
    ------
    ValueError
        An unknown level.
    """
    if level not in _LEVELS:
        raise ValueError(f"level {level!r}: must be one of {', '.join(_LEVELS)}")
    status = DiagnosticStatus(level=_LEVELS[level], name=name, hardware_id=hardware_id,
                              message=message,
                              values=[KeyValue(key=key, value=_diagnostic_text(value))
                                      for key, value in values.items()])
    msg = _header(DiagnosticArray(), stamp, "")
    msg.status = [status]
    return msg


def _diagnostic_text(value):
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)
