"""The graph contract of the EDT simulator, in one place (issue 4).

- :mod:`edt_msgs_py.topics`: a :class:`~edt_msgs_py.topics.Topic` record (name, message class,
  ROS type string, QoS, direction) for every topic, and the sets ``SIM_PUBLISHES``,
  ``SIM_SUBSCRIBES``, ``CONTROLLER_STATE_TOPICS``, ``ALL_TOPICS``; :func:`~edt_msgs_py.topics.resolved`
  gives a topic's name in a namespaced graph (``ros_name`` is what nodes use: relative).
- :mod:`edt_msgs_py.qos`: the named QoS profiles ``LOCKSTEP_QOS``, ``COMMAND_QOS`` (with its
  liveliness lease ``COMMAND_LIVELINESS_LEASE_S``), ``CLOCK_QOS``,
  ``VISUALIZATION_QOS``, ``ROSOUT_QOS``, ``LATCHED_QOS``, ``DIAGNOSTICS_QOS``.
- :mod:`edt_msgs_py.frames`: the frame ids ``ECI_FRAME``, ``COM_FRAME``, ``LVLH_FRAME``.
- :mod:`edt_msgs_py.convert`: messages <-> SI numpy arrays, stamps <-> integer nanoseconds.

Importing it never calls ``rclpy.init``.
"""

from edt_msgs_py.frames import COM_FRAME, ECI_FRAME, LVLH_FRAME
from edt_msgs_py.qos import (CLOCK_QOS, COMMAND_LIVELINESS_LEASE_S, COMMAND_QOS, DIAGNOSTICS_QOS,
                             LATCHED_QOS, LOCKSTEP_DEPTH, LOCKSTEP_QOS, ROSOUT_QOS,
                             VISUALIZATION_QOS)
from edt_msgs_py.topics import (ALL_TOPICS, CLOCK, COM, CONTROLLER_STATE_TOPICS, CURRENT,
                                CURRENT_CMD, DIAGNOSTICS, LIBRATION, LIBRATION_ANGLE,
                                LORENTZ_FORCE, LORENTZ_TORQUE, ROSOUT, SCENARIO, SIM_LATCHED,
                                SIM_LOG, SIM_OPTIONAL, SIM_PUBLISHES, SIM_STATUS, SIM_SUBSCRIBES,
                                SWITCH_STATE, TETHER_CURRENT, TETHER_MARKER, TETHER_NODES,
                                Direction, Topic, resolved, topic_by_name)

__all__ = [
    "ALL_TOPICS", "CLOCK", "CLOCK_QOS", "COM", "COM_FRAME", "COMMAND_LIVELINESS_LEASE_S",
    "COMMAND_QOS", "CONTROLLER_STATE_TOPICS", "CURRENT",
    "CURRENT_CMD", "DIAGNOSTICS", "DIAGNOSTICS_QOS", "Direction", "ECI_FRAME", "LATCHED_QOS",
    "LIBRATION", "LIBRATION_ANGLE", "LOCKSTEP_DEPTH", "LOCKSTEP_QOS", "LORENTZ_FORCE",
    "LORENTZ_TORQUE", "LVLH_FRAME", "ROSOUT", "ROSOUT_QOS", "SCENARIO", "SIM_LATCHED", "SIM_LOG",
    "SIM_OPTIONAL", "SIM_PUBLISHES", "SIM_STATUS", "SIM_SUBSCRIBES", "SWITCH_STATE",
    "TETHER_CURRENT", "TETHER_MARKER", "TETHER_NODES", "Topic", "VISUALIZATION_QOS", "resolved",
    "topic_by_name",
]
