"""The topics of the graph contract (issue 4's table): the only place a topic name is spelled.

Every node, test and tool takes a topic's name, message class, ROS type string and QoS profile
from here, e.g. ``node.create_publisher(CURRENT_CMD.msg_type, CURRENT_CMD.ros_name,
CURRENT_CMD.qos)``.

Names and namespaces
--------------------
A topic has two spellings.  ``name`` is the absolute name under the default namespace
(``/edt/libration``): the one of the contract table, of every bag the sim writes and of the
analysis.  ``ros_name`` is what the nodes create their publishers and subscriptions with: the
graph's own topics are relative (``edt/libration``), so ``--ros-args -r __ns:=/run7`` moves a
whole graph to ``/run7/edt/libration`` and several graphs share one ROS domain; ``/rosout`` and
``/diagnostics`` stay absolute (they are the ROS-wide log and diagnostics topics that the
standard tools read; a namespaced sim tells itself apart there by its node's full name).
``/clock`` is relative too (``/run7/clock``): two graphs' sim times must not mix.  rclpy's and
rclcpp's time source subscribe to the absolute ``/clock``, so a ``use_sim_time`` node in the
namespace remaps it: ``--ros-args -r __ns:=/run7 -r /clock:=/run7/clock``.
:func:`resolved` gives a topic's name under a namespace.
"""

import enum
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Joy
from std_msgs.msg import Bool, Float64, Float64MultiArray, String
from visualization_msgs.msg import Marker

from edt_msgs_py.qos import (CLOCK_QOS, COMMAND_QOS, DIAGNOSTICS_QOS, LATCHED_QOS, LOCKSTEP_QOS,
                             ROSOUT_QOS, VISUALIZATION_QOS)
from edt_msgs_py.values import CURRENT_CMD_NAME


class Direction(enum.Enum):
    """Who publishes a topic."""

    FROM_SIM = "sim ->"  #: the sim node publishes it
    TO_SIM = "-> sim"  #: a controller publishes it, the sim subscribes


@dataclass(frozen=True)
class Topic:
    """One topic of the contract.

    Attributes
    ----------
    name : str
        Absolute topic name under the default namespace (the contract table's, bags', analysis').
    msg_type : type
        The generated rclpy message class.
    type_string : str
        The ROS type name, ``pkg/msg/Type`` (as in bags and ``ros2 topic info``).
    qos : rclpy.qos.QoSProfile
        The profile both sides use.
    direction : Direction
        Who publishes it.
    stamped : bool
        True when the message has a ``header.stamp``: the simulated time of the state it
        describes (or, for a command, of the state it answers).
    content : str
        What it carries, with units.
    namespaced : bool
        True (the graph's own topics): the nodes use the relative ``ros_name``, resolved under
        their namespace; False (``/rosout``, ``/diagnostics``): absolute everywhere.
    """

    name: str
    msg_type: type
    type_string: str
    qos: QoSProfile
    direction: Direction
    stamped: bool
    content: str
    namespaced: bool = True

    @property
    def ros_name(self):
        """The name nodes create publishers and subscriptions with (relative if namespaced)."""
        return self.name.lstrip("/") if self.namespaced else self.name


def resolved(topic, namespace):
    """The fully qualified name of ``topic`` in a graph under ``namespace`` (e.g. "/run7").

    Parameters
    ----------
    topic : Topic
    namespace : str
        Absolute ROS namespace; "" or "/" is the default namespace (then this is ``topic.name``).
    """
    prefix = namespace.rstrip("/")
    return f"{prefix}{topic.name}" if topic.namespaced else topic.name


CLOCK = Topic("/clock", Clock, "rosgraph_msgs/msg/Clock", CLOCK_QOS, Direction.FROM_SIM, False,
              "simulated time")
TETHER_NODES = Topic(
    "/edt/tether/nodes", PoseArray, "geometry_msgs/msg/PoseArray", LOCKSTEP_QOS,
    Direction.FROM_SIM, True,
    "node positions, ECI (frame 'eci'), m; poses[0] main satellite, poses[-1] sub-satellite; "
    "header.stamp = sim time; each orientation turns x toward the next node (the last pose: "
    "along the last element), so viewers draw the tether")
CURRENT = Topic("/edt/current", Float64, "std_msgs/msg/Float64", LOCKSTEP_QOS, Direction.FROM_SIM,
                False, "mean tether current actually flowing, A (for plots and bags; a "
                "controller takes the stamped /edt/tether/current)")
TETHER_CURRENT = Topic(
    "/edt/tether/current", Vector3Stamped, "geometry_msgs/msg/Vector3Stamped", LOCKSTEP_QOS,
    Direction.FROM_SIM, True,
    "x the mean tether current actually flowing, A (the value of /edt/current), y and z 0; "
    "frame '' (a stamped scalar, as /edt/libration's angles are stamped numbers: it puts the "
    "current into the controller's state of one stamp)")
LIBRATION_ANGLE = Topic("/edt/libration_angle", Float64, "std_msgs/msg/Float64", LOCKSTEP_QOS,
                        Direction.FROM_SIM, False, "the paper's libration angle, rad")
LIBRATION = Topic(
    "/edt/libration", Vector3Stamped, "geometry_msgs/msg/Vector3Stamped", LOCKSTEP_QOS,
    Direction.FROM_SIM, True,
    "x in-plane (pitch), y out-of-plane (roll), z the paper's angle, rad (frame 'lvlh')")
COM = Topic("/edt/com", Odometry, "nav_msgs/msg/Odometry", LOCKSTEP_QOS, Direction.FROM_SIM, True,
            "centre of mass position (m) and velocity (m/s), ECI; frame 'eci', child frame 'com'")
LORENTZ_FORCE = Topic(
    "/edt/lorentz_force", Vector3Stamped, "geometry_msgs/msg/Vector3Stamped", LOCKSTEP_QOS,
    Direction.FROM_SIM, True,
    "total force the CLOSED circuit gives in this state (also while the switch is open), N, ECI")
LORENTZ_TORQUE = Topic(
    "/edt/lorentz_torque", Vector3Stamped, "geometry_msgs/msg/Vector3Stamped", LOCKSTEP_QOS,
    Direction.FROM_SIM, True,
    "moment about the centre of mass of the CLOSED circuit's nodal Lorentz forces, "
    "sum_k (r_k - r_G) x F_k (exact for linear shape functions; also while the switch is open), "
    "N m, ECI")
SWITCH_STATE = Topic("/edt/switch_state", Bool, "std_msgs/msg/Bool", LOCKSTEP_QOS,
                     Direction.FROM_SIM, False,
                     "the switch state applied over the step just taken, true = current on (switch "
                     "fraction u > 0)")
#: sensor_msgs/Joy is the shipped stamped message of a command (std_msgs has no stamped Bool):
#: header + int32 buttons + float32 axes, read by every ROS tool and bag reader.  The command is
#: a switch fraction u in [0, 1] (1 closed, 0 open; an on-off law gives only those): buttons =
#: [1] if u > 0 else [0] (what on-off commands always were), axes = [u]; a reader takes axes[0]
#: when there is one, else the button (``convert.command`` / ``convert.command_from_joy``).  Its QoS has a
#: liveliness lease (COMMAND_QOS): the sim tells a dead controller within a lease.
CURRENT_CMD = Topic(
    CURRENT_CMD_NAME, Joy, "sensor_msgs/msg/Joy", COMMAND_QOS, Direction.TO_SIM, True,
    "controller command: header.stamp = the stamp of the state it answers; axes = [u], the "
    "switch fraction in [0, 1] (1 closed, 0 open); buttons = [1] if u > 0 else [0] (a command "
    "without axes is read from its button); frame ''")
TETHER_MARKER = Topic(
    "/edt/tether/marker", Marker, "visualization_msgs/msg/Marker", VISUALIZATION_QOS,
    Direction.FROM_SIM, True,
    "LINE_STRIP of the tether, frame 'com', m; with a state every marker_period_s of sim time "
    "(sim parameter, default 10; 0 = off)")
ORBIT = Topic(
    "/edt/orbit", Float64MultiArray, "std_msgs/msg/Float64MultiArray", LOCKSTEP_QOS,
    Direction.FROM_SIM, False,
    "one record per orbit of the centre of mass (after the state that ends it; in a bag at the "
    "orbit's end time): layout.dim[0].label names the fields, comma-separated, in the order "
    "of data (orbit index, start and end time in s, the orbit's mean elements: semi-major "
    "axis m, eccentricity, inclination and RAAN rad, perigee and apogee altitude m; mean current "
    "A, switch fraction, mean libration energy 1/s^2, largest angle from the vertical deg, "
    "Lorentz and drag work J)")
SCENARIO = Topic(
    "/edt/scenario", String, "std_msgs/msg/String", LATCHED_QOS, Direction.FROM_SIM, False,
    "the scenario YAML as loaded (every key), published once at the start, latched "
    "(TRANSIENT_LOCAL): a late joiner and a recording started later get it")
DIAGNOSTICS = Topic(
    "/diagnostics", DiagnosticArray, "diagnostic_msgs/msg/DiagnosticArray", DIAGNOSTICS_QOS,
    Direction.FROM_SIM, True,
    "about 1 Hz of wall clock and at the end: one status '<node full name>: run' with "
    "real-time factor, controller connected, commands, missed and late commands, energy "
    "drift, integrator method and step (header.stamp = sim time)", namespaced=False)
ROSOUT = Topic(
    "/rosout", Log, "rcl_interfaces/msg/Log", ROSOUT_QOS, Direction.FROM_SIM, False,
    "ROS log (every node publishes it); the sim's bag holds the ERROR that stopped a run "
    "(stamp = sim time of the last state)", namespaced=False)

#: Every topic the sim always publishes, in the order it publishes them each control period:
#: /clock first (a recorder on sim time logs the state's messages at the state's time), then the
#: stamped topics a controller waits for (CONTROLLER_STATE_TOPICS, in its order), so that it
#: works on the state while the sim publishes the unstamped values, which belong to the stamped
#: messages just before them (the analysis reads them so, edt_sim_ros.analysis.series).
#: Publishing the unstamped values before the stamped ones, as before, kept the controller
#: waiting for three more publications every control period.
SIM_PUBLISHES = (CLOCK, TETHER_NODES, COM, LORENTZ_FORCE, LORENTZ_TORQUE, TETHER_CURRENT,
                 LIBRATION, CURRENT, LIBRATION_ANGLE, SWITCH_STATE)
#: Published by the sim with a state every ``marker_period_s`` of sim time (0: never).
SIM_OPTIONAL = (TETHER_MARKER,)
#: Published by the sim once per orbit of the centre of mass (and recorded in its bag).
SIM_PER_ORBIT = (ORBIT,)
#: Published by the sim once, at the start, latched (and the first message of its bag).
SIM_LATCHED = (SCENARIO,)
#: The sim's health, about 1 Hz of wall clock (not recorded in its bag: wall-clock data).
SIM_STATUS = (DIAGNOSTICS,)
#: What the sim subscribes to.
SIM_SUBSCRIBES = (CURRENT_CMD,)
#: The stamped topics that together make one controller state (all with the same header.stamp).
CONTROLLER_STATE_TOPICS = (TETHER_NODES, COM, LORENTZ_FORCE, LORENTZ_TORQUE, TETHER_CURRENT,
                           LIBRATION)
#: Written to the sim's bag when a run stops on an error (the live /rosout is rclpy's).
SIM_LOG = (ROSOUT,)
#: Every topic of the contract.
ALL_TOPICS = SIM_PUBLISHES + SIM_OPTIONAL + SIM_PER_ORBIT + SIM_LATCHED + SIM_STATUS + SIM_SUBSCRIBES + SIM_LOG

_BY_NAME = {t.name: t for t in ALL_TOPICS}


def topic_by_name(name):
    """The contract's topic called ``name``.

    Raises
    ------
    KeyError
        If no topic of the contract has that name (the message lists the known names).
    """
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"{name!r} is not a topic of the contract; known: "
                       f"{', '.join(sorted(_BY_NAME))}") from None
