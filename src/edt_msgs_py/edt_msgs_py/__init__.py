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
- :mod:`edt_msgs_py.values`: stamps (integer ns) and the command fraction, without ROS.

Importing it never calls ``rclpy.init``, and imports no ROS module until a name of the
contract is used: the package's names are loaded on first use, so the ROS-free closed loop
(``edt_sim_ros.loop``) can take :mod:`edt_msgs_py.values` without rclpy.
"""

import importlib

#: where each exported name lives (imported on first use: see the module docstring)
_HOMES = {
    **dict.fromkeys(("COM_FRAME", "ECI_FRAME", "LVLH_FRAME"), "frames"),
    **dict.fromkeys(("CLOCK_QOS", "COMMAND_LIVELINESS_LEASE_S", "COMMAND_QOS", "DIAGNOSTICS_QOS",
                     "LATCHED_QOS", "LOCKSTEP_DEPTH", "LOCKSTEP_QOS", "ROSOUT_QOS",
                     "VISUALIZATION_QOS"), "qos"),
    **dict.fromkeys(("ALL_TOPICS", "CLOCK", "COM", "CONTROLLER_STATE_TOPICS", "CURRENT",
                     "CURRENT_CMD", "DIAGNOSTICS", "LIBRATION", "LIBRATION_ANGLE",
                     "LORENTZ_FORCE", "LORENTZ_TORQUE", "ORBIT", "ROSOUT", "SCENARIO", "SIM_LATCHED",
                     "SIM_LOG", "SIM_OPTIONAL", "SIM_PER_ORBIT", "SIM_PUBLISHES", "SIM_STATUS", "SIM_SUBSCRIBES",
                     "SWITCH_STATE", "TETHER_CURRENT", "TETHER_MARKER", "TETHER_NODES",
                     "Direction", "Topic", "resolved", "topic_by_name"), "topics"),
}


def __getattr__(name):
    """The exported ``name`` from its module, imported on first use (PEP 562)."""
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_HOMES[name]}"), name)
    globals()[name] = value
    return value


__all__ = sorted(_HOMES)
