"""The loop's values as the contract's messages and back: the only place they are encoded.

- :func:`state_messages` turns a :class:`~edt_sim_ros.loop.sample.Sample` into one message per
  published topic, all with the same ``header.stamp``, in the contract's publication order (the
  unstamped topics first, then the stamped ones a controller assembles into one state);
  :func:`sample_from_messages` reads the sample back, bit for bit (tests/test_contract.py);
- :class:`StateEncoder` encodes each sample once, as CDR bytes, for both the graph and the bag;
- :func:`command_bytes` and :func:`answer_of` are a command's way in and out
  (``sensor_msgs/Joy`` as CDR bytes, :mod:`edt_msgs_py.convert`);
- :func:`orbit_bytes` an orbit's record (``/edt/orbit``; read back by
  :mod:`edt_sim_ros.analysis.series`).
"""

import numpy as np
from rclpy.serialization import serialize_message

from edt_msgs_py import convert
from edt_msgs_py.topics import (CLOCK, COM, CURRENT, LIBRATION, LIBRATION_ANGLE, LORENTZ_FORCE,
                                LORENTZ_TORQUE, SIM_OPTIONAL, SIM_PUBLISHES, SWITCH_STATE,
                                TETHER_CURRENT, TETHER_MARKER, TETHER_NODES)
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS
from edt_sim_ros.loop.protocol import Answer, Malformed
from edt_sim_ros.loop.sample import Sample
from edt_sim_ros.nodes.tether_poses import write_tether_poses


def orbit_bytes(record):
    """The serialized ``/edt/orbit`` message of an
    :class:`~edt_sim_ros.core.orbit_record.OrbitRecord` (its fields named in the layout)."""
    return convert.labelled_values_cdr(ORBIT_FIELDS, record)


def published_topics(with_marker=False):
    """The topics a run publishes (and records), in the contract's publication order."""
    return SIM_PUBLISHES + (SIM_OPTIONAL if with_marker else ())


def _messages_but_the_nodes(sample, stamp):
    """``{topic name: message}`` of every published topic of ``sample`` but the tether's nodes."""
    return {
        CLOCK.name: convert.clock(stamp),
        CURRENT.name: convert.float64(sample.current_a),
        LIBRATION_ANGLE.name: convert.float64(sample.libration_rad),
        SWITCH_STATE.name: convert.boolean(sample.switch_fraction > 0.0),
        COM.name: convert.odometry(sample.r_com_eci_m, sample.v_com_eci_mps, stamp),
        LORENTZ_FORCE.name: convert.vector3_stamped(sample.f_lorentz_closed_eci_n, stamp),
        LORENTZ_TORQUE.name: convert.vector3_stamped(sample.tau_lorentz_closed_eci_nm, stamp),
        TETHER_CURRENT.name: convert.tether_current(sample.current_a, stamp),
        LIBRATION.name: convert.libration(sample.libration_in_plane_rad,
                                          sample.libration_out_of_plane_rad,
                                          sample.libration_rad, stamp),
    }


def state_messages(sample, with_marker=False):
    """``[(topic, message), ...]`` of one sample.

    Parameters
    ----------
    sample : Sample
    with_marker : bool
        Also the tether as a LINE_STRIP marker centred on the centre of mass.
    """
    stamp = convert.stamp_from_ns(sample.stamp_ns)
    built = _messages_but_the_nodes(sample, stamp)
    built[TETHER_NODES.name] = convert.pose_array(sample.r_nodes_eci_m, stamp)
    messages = [(topic, built[topic.name]) for topic in SIM_PUBLISHES]
    if with_marker:
        messages.append((TETHER_MARKER, convert.tether_marker(sample.r_nodes_eci_m,
                                                              sample.r_com_eci_m, stamp)))
    return messages


def _read_only(array):
    array.setflags(write=False)
    return array


def sample_from_messages(messages):
    """The :class:`~edt_sim_ros.loop.sample.Sample` of one state's ``[(topic, message), ...]``.

    The switch fraction is what ``/edt/switch_state`` can say: 1.0 (current on) or 0.0.

    Raises
    ------
    ValueError
        A message that breaks the contract (a frame, an empty PoseArray); KeyError: a topic of
        the state missing.
    """
    by_name = {topic.name: msg for topic, msg in messages}
    nodes = by_name[TETHER_NODES.name]
    r_com, v_com = convert.position_velocity_from_odometry(by_name[COM.name])
    libration = convert.libration_from_vector3_stamped(by_name[LIBRATION.name])
    return Sample(
        stamp_ns=convert.ns_from_stamp(nodes.header.stamp),
        r_nodes_eci_m=_read_only(convert.positions_from_pose_array(nodes)),
        r_com_eci_m=_read_only(r_com), v_com_eci_mps=_read_only(v_com),
        f_lorentz_closed_eci_n=_read_only(
            convert.vector_from_vector3_stamped(by_name[LORENTZ_FORCE.name])),
        tau_lorentz_closed_eci_nm=_read_only(
            convert.vector_from_vector3_stamped(by_name[LORENTZ_TORQUE.name])),
        libration_in_plane_rad=libration.in_plane_rad,
        libration_out_of_plane_rad=libration.out_of_plane_rad, libration_rad=libration.paper_rad,
        current_a=convert.current_from_tether_current(by_name[TETHER_CURRENT.name]),
        switch_fraction=1.0 if by_name[SWITCH_STATE.name].data else 0.0)


def _state_bytes(sample, poses):
    """``{topic name: CDR bytes}`` of every published topic of ``sample`` but the marker, written
    straight from its values (:mod:`edt_msgs_py.convert`'s ``*_cdr`` writers: the bytes rclpy
    serializes for :func:`state_messages`' messages, with zero padding); ``poses`` (n, 7) is
    written with the tether's poses (:func:`~edt_sim_ros.nodes.tether_poses.write_tether_poses`)."""
    stamp_ns = sample.stamp_ns
    write_tether_poses(sample.r_nodes_eci_m, poses)
    return {
        CLOCK.name: convert.clock_cdr(stamp_ns),
        CURRENT.name: convert.float64_cdr(sample.current_a),
        LIBRATION_ANGLE.name: convert.float64_cdr(sample.libration_rad),
        SWITCH_STATE.name: convert.boolean_cdr(sample.switch_fraction > 0.0),
        COM.name: convert.odometry_cdr(sample.r_com_eci_m, sample.v_com_eci_mps, stamp_ns),
        LORENTZ_FORCE.name: convert.vector3_stamped_cdr(sample.f_lorentz_closed_eci_n, stamp_ns),
        LORENTZ_TORQUE.name: convert.vector3_stamped_cdr(sample.tau_lorentz_closed_eci_nm,
                                                         stamp_ns),
        TETHER_CURRENT.name: convert.tether_current_cdr(sample.current_a, stamp_ns),
        LIBRATION.name: convert.libration_cdr(sample.libration_in_plane_rad,
                                              sample.libration_out_of_plane_rad,
                                              sample.libration_rad, stamp_ns),
        TETHER_NODES.name: convert.poses_cdr(poses, stamp_ns),
    }


class StateEncoder:
    """Each sample's messages as CDR bytes, encoded once for every user of that sample: the
    graph's publishers and the bag get the same bytes.

    Every topic but the marker (a viewer's, one state in many) is written straight to CDR
    (:func:`_state_bytes`): no Python message object, no rclpy serialization.
    """

    def __init__(self):
        self._sample = None
        self._encoded = None
        self._poses = np.empty((2, 7))  # the tether's poses, reused while n stays
        write_tether_poses(np.zeros((2, 3)), self._poses)  # compiled (or loaded) before a run

    def encode(self, sample, with_marker):
        """``[(topic, bytes), ...]`` of ``sample`` in the contract's publication order; the same
        list for the same sample."""
        if sample is not self._sample:
            if len(self._poses) != len(sample.r_nodes_eci_m):
                self._poses = np.empty((len(sample.r_nodes_eci_m), 7))
            built = _state_bytes(sample, self._poses)
            encoded = [(topic, built[topic.name]) for topic in SIM_PUBLISHES]
            if with_marker:
                encoded.append((TETHER_MARKER, serialize_message(convert.tether_marker(
                    sample.r_nodes_eci_m, sample.r_com_eci_m,
                    convert.stamp_from_ns(sample.stamp_ns)))))
            self._sample, self._encoded = sample, encoded
        return self._encoded


def command_bytes(item):
    """The CDR bytes of the ``sensor_msgs/Joy`` of a received
    :class:`~edt_sim_ros.loop.protocol.Answer` or :class:`~edt_sim_ros.loop.protocol.Malformed`:
    the bytes it came in, else (an in-process answer) those a controller node would have sent
    (:func:`edt_msgs_py.convert.command_cdr`)."""
    if item.raw is not None:
        return item.raw
    return convert.command_cdr(item.u, item.stamp_ns)


def answer_of(data):
    """A received ``sensor_msgs/Joy`` (its CDR bytes: the sim takes commands raw) as an
    :class:`~edt_sim_ros.loop.protocol.Answer`, or a
    :class:`~edt_sim_ros.loop.protocol.Malformed` saying why it is not a command."""
    try:
        command = convert.command_from_joy_cdr(data)
    except ValueError as error:
        return Malformed(str(error), data)
    return Answer(command.stamp_ns, command.u, data)
