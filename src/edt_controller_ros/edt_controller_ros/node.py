"""The one ROS 2 node every controller shares, and :func:`run_controller` to run a law in it.

The wrapper subscribes to the sim's stamped state topics (``CONTROLLER_STATE_TOPICS`` of
``edt_msgs_py``: nodes, com, lorentz_force, lorentz_torque, tether current, libration). When all
parts of one ``header.stamp`` have arrived it builds a
:class:`~edt_controller_ros.state.ControllerState` (every value of that stamp), calls the law's
``command(state)`` once and publishes exactly one command on ``/edt/current_cmd`` (a
``sensor_msgs/Joy``: axes [u], the switch fraction in [0, 1], buttons [1] if u > 0 else [0];
a law answers a bool, closed or open, or u) stamped with the answered state's
``header.stamp``. It is event-driven (no timer, no clock); each stamp is answered once, in
increasing stamp order (:mod:`edt_controller_ros.assembler` has the rules).

A new run is a new run: when the stamps jump back (a new sim), the law is replaced by a fresh
copy of the law as it was given (``copy.deepcopy`` at start: a law must be deep-copyable), so
one controller process answers consecutive sims, each from its first state. While it waits,
the node answers its parameter services (``ros2 param list`` works on it).

Writing your own controller
---------------------------
A law is any class with ``command(state) -> bool`` (or a fraction u in [0, 1]); it needs no ROS, and the keyword arguments
of its ``__init__`` are its parameters (:mod:`edt_controller_ros.parameters`). Run it from its
file, with a parameter, through the generic executable::

    ros2 run edt_controller_ros controller --ros-args \
        -p law:=examples/calm_on_off.py:CalmOnOff -p max_libration_deg:=2.0
    ./edt run case1 --controller examples/calm_on_off.py:CalmOnOff \
        --controller-param max_libration_deg=2

or give it a name from a package of your own through the entry-point group
``edt_controller_ros.laws`` (:mod:`edt_controller_ros.plugins`); ``./edt controllers`` lists the
laws it finds, with their parameters.  From Python, ``run_controller(MyLaw)`` (a class: its
parameters become the node's) or ``run_controller(MyLaw(...))`` (an object, as it is).
"""

import copy
from functools import partial

from rclpy.node import Node

from edt_controller_ros.assembler import Offer, Part, StateAssembler
from edt_controller_ros.decide import decide
from edt_controller_ros.ros_parameters import law_for_node
from edt_msgs_py.convert import (command_cdr, stamped_current_from_tether_current_cdr,
                                 stamped_libration_from_vector3_stamped_cdr,
                                 stamped_position_velocity_from_odometry_cdr,
                                 stamped_positions_from_pose_array_cdr,
                                 stamped_vector_from_vector3_stamped_cdr)
from edt_msgs_py.session import RosSession
from edt_msgs_py.topics import (COM, CURRENT_CMD, LIBRATION, LORENTZ_FORCE, LORENTZ_TORQUE,
                                TETHER_CURRENT, TETHER_NODES)
from edt_msgs_py.waiting import SubscriptionWaiter

#: part of a state -> (its topic, its CDR bytes -> (stamp ns, SI value)): the node takes the
#: messages raw and reads the values straight from the bytes (no Python message objects)
PART_SOURCES = {
    Part.NODES: (TETHER_NODES, stamped_positions_from_pose_array_cdr),
    Part.COM: (COM, stamped_position_velocity_from_odometry_cdr),
    Part.LORENTZ_FORCE: (LORENTZ_FORCE, stamped_vector_from_vector3_stamped_cdr),
    Part.LORENTZ_TORQUE: (LORENTZ_TORQUE, stamped_vector_from_vector3_stamped_cdr),
    Part.CURRENT: (TETHER_CURRENT, stamped_current_from_tether_current_cdr),
    Part.LIBRATION: (LIBRATION, stamped_libration_from_vector3_stamped_cdr),
}


def answer(law, state):
    """The command answering ``state``, as the CDR bytes of its ``sensor_msgs/Joy``
    (:func:`edt_msgs_py.convert.command_cdr`: no message object is built):
    :func:`~edt_controller_ros.decide.decide`'s switch fraction, stamped with the state's
    stamp."""
    return command_cdr(decide(law, state), state.stamp_ns)


class ControllerNode(Node):
    """Wiring only: subscriptions, one publisher; the logic is the assembler and the law.

    Parameters
    ----------
    law : object with ``command(state) -> bool``, a law class, or None
        The control law (deep-copyable: a copy as given replaces it at each new run); a class is
        built with its parameters declared on this node, None builds the class the node's
        ``law`` parameter names (:func:`~edt_controller_ros.ros_parameters.law_for_node`).
    node_name : str
        ROS node name.
    **node_kwargs
        Passed to ``rclpy.node.Node`` (e.g. ``context``).
    """

    def __init__(self, law, node_name="edt_controller", **node_kwargs):
        super().__init__(node_name, **node_kwargs)
        law = law_for_node(self, law)
        self._pristine = copy.deepcopy(law)  # the law as given, for the next run
        self.law = law
        self.assembler = StateAssembler()
        self._run = self.assembler.runs
        self.commands = 0
        self._cmd_pub = self.create_publisher(CURRENT_CMD.msg_type, CURRENT_CMD.ros_name,
                                              CURRENT_CMD.qos)  # relative: namespaces work
        for part, (topic, read) in PART_SOURCES.items():
            self.create_subscription(topic.msg_type, topic.ros_name,
                                     partial(self._on_part, part, topic, read), topic.qos,
                                     raw=True)
        names = (self.resolve_topic_name(t.ros_name) for t, _ in PART_SOURCES.values())
        self.get_logger().info(f"controller {type(law).__name__} waiting for states on "
                               f"{', '.join(names)}")

    def _on_part(self, part, topic, read, msg):
        try:
            stamp_ns, value = read(msg)
        except ValueError as exc:
            self.get_logger().error(f"{topic.name}: {exc}; message ignored",
                                    throttle_duration_sec=5.0)
            return
        outcome, state = self.assembler.offer(part, stamp_ns, value)
        if state is None:
            if outcome in (Offer.STALE, Offer.DUPLICATE):
                sec, nanosec = divmod(stamp_ns, 10**9)
                self.get_logger().warning(
                    f"{topic.name}: {outcome.value} stamp {sec}.{nanosec:09d} ignored (each "
                    "state is answered once, in stamp order)", throttle_duration_sec=5.0)
            return
        if self.assembler.runs != self._run:  # the stamps jumped back: a new sim
            self._run = self.assembler.runs
            self.law = copy.deepcopy(self._pristine)
            self.get_logger().info(f"a new run from t = {state.time_s:g} s: law reset")
        self._cmd_pub.publish(answer(self.law, state))
        self.commands += 1


def run_controller(law, *, node_name="edt_controller", args=None):
    """Run ``law`` in a :class:`ControllerNode` until Ctrl-C or an external shutdown.

    Parameters
    ----------
    law : object with ``command(state) -> bool``, a law class, or None
        The control law (see :class:`ControllerNode`).
    node_name : str
        ROS node name.
    args : list of str, optional
        Command line for ``rclpy.init`` (``--ros-args ...``); None: ``sys.argv``.

    SIGINT and SIGTERM stop it quietly (rclpy's handlers wake the wait and shut the context
    down; a publish caught by that shutdown is a stop too, not an error).
    """
    with RosSession(args) as session:
        node = session.node = ControllerNode(law, node_name)
        SubscriptionWaiter(node, node.subscriptions).spin()  # no executor: see its doc
