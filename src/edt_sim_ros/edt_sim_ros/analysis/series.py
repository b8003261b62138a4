"""A recorded run as SI time series, read from the graph contract's topics only.

:func:`load_run` needs nothing but the contract (``edt_msgs_py.topics``): a bag recorded with
``./edt record`` from someone else's graph, which carries no scenario, is analysable like the
sim's own bag.

Times
-----
Every state is identified by its simulated time, the ``header.stamp`` shared by the stamped
topics (``/edt/libration``, ``/edt/com``, ``/edt/lorentz_force``, ``/edt/tether/nodes``). The
unstamped ``/edt/current`` and ``/edt/switch_state`` carry no time of their own:

- in the sim's own bag every message's log time is its state's sim time, so each unstamped
  message belongs to the state stamped with its log time (whatever the order of the messages:
  the sim's bags of every version);
- in any other recording (``./edt record``, wall clock or ``--use-sim-time``) it belongs to the
  state of the stamped message before it in the bag's log-time order (ties in log time keep the
  order of the file): the sim publishes a state's ``/clock``, its stamped messages, then its
  unstamped values (``SIM_PUBLISHES``).  Before 2026-12-18 the sim published the unstamped
  values first: such a recording (not the sim's own bag) reads them one state late.

A bag is read as the sim's own when the log time of every stamped message is its stamp.

The states kept are those for which every required topic has a message (a recording that started
late or lost a sample keeps the states it has complete); a topic with two messages for one stamp
keeps the later one.
"""

import json
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from rclpy.serialization import deserialize_message

from edt_msgs_py import convert
from edt_msgs_py.topics import (COM, CURRENT, LIBRATION, LORENTZ_FORCE, LORENTZ_TORQUE, ORBIT,
                                SWITCH_STATE, TETHER_NODES)
from edt_sim_ros.bag.reader import BagReader
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.orbit_record import record_from_values

#: The topics :func:`load_run` cannot do without (metrics need each of them).
REQUIRED_TOPICS = (LIBRATION, COM, LORENTZ_FORCE, CURRENT, SWITCH_STATE)
#: Read when present (the tether's shape, the closed circuit's moment about the centre of mass);
#: a bag without them still gives every metric.
OPTIONAL_TOPICS = (TETHER_NODES, LORENTZ_TORQUE)
#: The ``summary`` metadata record the sim writes at the end of a run (nodes/sim.py ``run_node``).
SUMMARY_METADATA = "summary"


@dataclass(frozen=True)
class RunSeries:
    """The time series of one run, one row per recorded state (K states), SI units.

    Attributes
    ----------
    source : str
        Where the run came from (the bag's path).
    t_s : ndarray (K,)
        Simulated time of each state (its ``header.stamp``), s, strictly increasing.
    in_plane_rad, out_of_plane_rad, paper_rad : ndarray (K,)
        Libration angles of ``/edt/libration`` (x pitch, y roll, z the paper's angle), rad.
    current_a : ndarray (K,)
        ``/edt/current``: the mean current flowing in the state, A.
    force_closed_eci_n : ndarray (K, 3)
        ``/edt/lorentz_force``: the force the CLOSED circuit gives in the state (also while the
        switch is open), N, ECI.
    switch_closed : ndarray of bool (K,)
        ``/edt/switch_state``: the switch applied over the step that ENDS at ``t_s[k]``
        (row 0: before the first step; the sim publishes False there).
    r_com_eci_m, v_com_eci_mps : ndarray (K, 3)
        ``/edt/com``: centre of mass position, m, and velocity, m/s, ECI.
    nodes_eci_m : ndarray (K, n, 3) or None
        ``/edt/tether/nodes``: node positions, m, ECI (row 0 the main satellite); None when the
        bag does not hold that topic.
    torque_closed_eci_nm : ndarray (K, 3) or None
        ``/edt/lorentz_torque``: the moment of the CLOSED circuit's Lorentz force about the centre
        of mass, N m, ECI; None when the bag does not hold that topic.
    real_time_factor : float or None
        From the sim's ``summary`` metadata when present (simulated / wall time), else None.
    missed_commands : int or None
        From the sim's ``summary`` metadata when present (lockstep commands that timed out).
    orbit_records : tuple of OrbitRecord
        ``/edt/orbit``: the sim's record of each orbit (:mod:`edt_sim_ros.core.orbit_record`),
        in order; empty when the bag has none.
    """

    source: str
    t_s: np.ndarray
    in_plane_rad: np.ndarray
    out_of_plane_rad: np.ndarray
    paper_rad: np.ndarray
    current_a: np.ndarray
    force_closed_eci_n: np.ndarray
    switch_closed: np.ndarray
    r_com_eci_m: np.ndarray
    v_com_eci_mps: np.ndarray
    nodes_eci_m: Optional[np.ndarray] = None
    torque_closed_eci_nm: Optional[np.ndarray] = None
    real_time_factor: Optional[float] = None
    missed_commands: Optional[int] = None
    orbit_records: tuple = ()

    def __len__(self):
        return int(self.t_s.shape[0])


def _check_topics(bag, optional_topics):
    """The optional topics present; InputError naming the required ones that are missing."""
    for topic in REQUIRED_TOPICS + OPTIONAL_TOPICS:
        info = bag.topics.get(topic.name)
        if info is not None and info.type != topic.type_string:
            raise InputError(f"{bag.path}: topic {topic.name} has type {info.type}, the contract "
                             f"says {topic.type_string}")
    missing = [t.name for t in REQUIRED_TOPICS
               if t.name not in bag.topics or bag.topics[t.name].message_count == 0]
    if missing:
        raise InputError(f"{bag.path} lacks the contract topic(s) {', '.join(missing)} "
                         f"(needed: {', '.join(t.name for t in REQUIRED_TOPICS)})")
    return tuple(t for t in optional_topics
                 if t.name in bag.topics and bag.topics[t.name].message_count > 0)


#: contract topic -> its CDR bytes -> (stamp ns or None for an unstamped topic, SI value)
_READERS = {
    LIBRATION.name: lambda data: _as_array(convert.stamped_libration_from_vector3_stamped_cdr(
        data)),
    COM.name: lambda data: _joined(convert.stamped_position_velocity_from_odometry_cdr(data)),
    LORENTZ_FORCE.name: convert.stamped_vector_from_vector3_stamped_cdr,
    LORENTZ_TORQUE.name: convert.stamped_vector_from_vector3_stamped_cdr,
    TETHER_NODES.name: convert.stamped_positions_from_pose_array_cdr,
    CURRENT.name: lambda data: (None, convert.float64_from_cdr(data)),
    SWITCH_STATE.name: lambda data: (None, convert.boolean_from_cdr(data)),
}


def _as_array(stamped):
    stamp_ns, angles = stamped
    return stamp_ns, np.array(angles, dtype=np.float64)


def _joined(stamped):
    stamp_ns, (position, velocity) = stamped
    return stamp_ns, np.concatenate((position, velocity))


def summary_values(summary):
    """(real_time_factor, missed_commands) of a run's summary (:meth:`ClosedLoop.run`'s dict),
    None where absent or not a finite number."""
    def value(key, kind):
        parsed = summary.get(key)
        if isinstance(parsed, bool) or not isinstance(parsed, (int, float)):
            return None
        if not math.isfinite(parsed):
            return None
        return kind(parsed)

    return value("real_time_factor", float), value("missed_commands", int)


def _summary_values(bag):
    """:func:`summary_values` of the bag's ``summary`` record (each value as JSON)."""
    parsed = {}
    for key, text in bag.metadata.get(SUMMARY_METADATA, {}).items():
        try:
            parsed[key] = json.loads(text)
        except ValueError:
            pass
    return summary_values(parsed)


def _read_states(bag, topics):
    """``{topic name: {stamp ns: value}}`` with the unstamped topics attached to their state."""
    by_name = {t.name: t for t in topics}
    values = {t.name: {} for t in topics}
    unstamped = []  # (topic name, log time ns, stamp of the stamped message before it, value)
    previous_ns = None
    logged_at_stamp = True  # every stamped message's log time is its stamp: the sim's own bag
    for record in bag.messages(topics=list(by_name)):  # values read from the CDR bytes
        topic = by_name[record.topic]
        try:
            stamp_ns, value = _READERS[topic.name](record.data)
        except ValueError as error:
            raise InputError(f"{bag.path}: a {topic.name} message does not follow the contract "
                             f"({error})") from None
        if not topic.stamped:
            unstamped.append((topic.name, record.log_time_ns, previous_ns, value))
            continue
        values[topic.name][stamp_ns] = value
        previous_ns = stamp_ns
        logged_at_stamp = logged_at_stamp and record.log_time_ns == stamp_ns
    for name, log_time_ns, before_ns, value in unstamped:
        stamp_ns = log_time_ns if logged_at_stamp else before_ns
        if stamp_ns is not None:  # in a recording: before the first stamped message, no state
            values[name][stamp_ns] = value
    return values


def _read_orbit_records(bag):
    """The bag's ``/edt/orbit`` records, in log-time order (none: an empty tuple)."""
    if ORBIT.name not in bag.topics:
        return ()
    if bag.topics[ORBIT.name].type != ORBIT.type_string:
        raise InputError(f"{bag.path}: topic {ORBIT.name} has type "
                         f"{bag.topics[ORBIT.name].type}, the contract says {ORBIT.type_string}")
    records = []
    for record in bag.messages(topics=[ORBIT.name]):
        try:
            records.append(record_from_values(convert.values_from_labelled(
                deserialize_message(record.data, ORBIT.msg_type))))
        except ValueError as error:
            raise InputError(f"{bag.path}: an {ORBIT.name} message does not follow the "
                             f"contract ({error})") from None
    return tuple(records)


def load_run(path, with_nodes=True):
    """Read a recorded run (a bag) into a :class:`RunSeries`.

    Parameters
    ----------
    path : str or os.PathLike
        A bag holding at least :data:`REQUIRED_TOPICS`: a rosbag2 directory (split or not,
        MCAP or sqlite3) or one ``.mcap`` or ``.db3`` file (:class:`edt_sim_ros.bag.BagReader`).
    with_nodes : bool
        Also read the :data:`OPTIONAL_TOPICS` the bag has (``/edt/tether/nodes`` for the shape
        plot, ``/edt/lorentz_torque``). False skips them (``nodes_eci_m`` and
        ``torque_closed_eci_nm`` None): the metrics do not need them, and decoding the nodes is
        most of the reading time of a many-element tether.

    Returns
    -------
    RunSeries
        The states that every required topic (and each optional topic read) covers,
        in time order; see the module docstring for how the unstamped topics are timed.

    Raises
    ------
    InputError
        If the bag is missing, is not a complete bag, cannot be decoded, lacks a required
        topic (the message names the missing ones), holds a contract topic with another type or
        frame, holds fewer than two complete states, or its tether node count changes.
    """
    with BagReader(path) as bag:
        optional = _check_topics(bag, OPTIONAL_TOPICS if with_nodes else ())
        topics = REQUIRED_TOPICS + optional
        values = _read_states(bag, topics)  # a damaged bag: InputError from the reader
        real_time_factor, missed_commands = _summary_values(bag)
        orbit_records = _read_orbit_records(bag)
    stamps = sorted(set.intersection(*(set(values[t.name]) for t in topics)))
    if len(stamps) < 2:
        raise InputError(f"{path}: {len(stamps)} complete state(s) (a stamp on every one of "
                         f"{', '.join(t.name for t in topics)}); the analysis needs at least 2")

    def column(topic, dtype=np.float64):
        return np.array([values[topic.name][s] for s in stamps], dtype=dtype)

    libration = column(LIBRATION)
    com = column(COM)
    nodes = None
    if any(t.name == TETHER_NODES.name for t in optional):
        shapes = {values[TETHER_NODES.name][s].shape for s in stamps}
        if len(shapes) != 1:
            raise InputError(f"{path}: {TETHER_NODES.name} changes its node count "
                             f"({sorted(s[0] for s in shapes)}); one tether per bag")
        nodes = column(TETHER_NODES)
    torque = (column(LORENTZ_TORQUE) if any(t.name == LORENTZ_TORQUE.name for t in optional)
              else None)
    return RunSeries(
        source=str(path),
        t_s=np.array([convert.ns_to_seconds(s) for s in stamps]),
        in_plane_rad=libration[:, 0], out_of_plane_rad=libration[:, 1], paper_rad=libration[:, 2],
        current_a=column(CURRENT), force_closed_eci_n=column(LORENTZ_FORCE),
        switch_closed=column(SWITCH_STATE, bool),
        r_com_eci_m=com[:, :3], v_com_eci_mps=com[:, 3:], nodes_eci_m=nodes,
        torque_closed_eci_nm=torque, real_time_factor=real_time_factor, missed_commands=missed_commands,
        orbit_records=orbit_records)
