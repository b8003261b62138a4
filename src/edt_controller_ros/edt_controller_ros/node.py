"""The one ROS 2 node every controller shares, and :func:`run_controller` to run a law in it.

The wrapper subscribes to the sim's stamped state topics (``CONTROLLER_STATE_TOPICS`` of
``edt_msgs_py``: nodes, com, lorentz_force, lorentz_torque, libration) and to ``/edt/current``
(the latest value is kept). When all parts of one ``header.stamp`` have arrived it builds a
:class:`~edt_controller_ros.state.ControllerState`, calls the law's ``command(state)`` once and
publishes exactly one ``std_msgs/Bool`` on ``/edt/current_cmd`` (true = circuit closed). It is
event-driven (no timer, no clock); each stamp is answered once, in increasing stamp order
(:mod:`edt_controller_ros.assembler` has the rules).

Writing your own controller
---------------------------
A law is any object with ``command(state) -> bool``; it needs no ROS. Save this as
``my_controller.py`` and run ``python my_controller.py`` in the set-up environment
(``. tools/env.sh``), then start the sim in lockstep (it waits for a controller to connect)::

    import numpy as np

    from edt_controller_ros.node import run_controller


    class DragUnlessTumbling:
        \"\"\"The paper's on-off law, but open while the libration exceeds a limit.\"\"\"

        def __init__(self, max_libration_rad=0.5):
            self.max_libration_rad = max_libration_rad  # rad

        def command(self, state):
            # state: SI values, ECI (edt_controller_ros.state.ControllerState)
            drag = np.dot(state.f_lorentz_closed_eci_n, state.v_com_eci_mps) <= 0.0
            calm = state.libration_rad < self.max_libration_rad
            return bool(drag and calm)  # True = circuit closed


    if __name__ == "__main__":
        run_controller(DragUnlessTumbling(), node_name="drag_unless_tumbling")

To make it a built-in (``./edt run --controller NAME``), put the class in
``edt_controller_ros/laws/``, add it to ``LAWS`` in ``edt_controller_ros/laws/__init__.py`` and add
a console script to ``setup.py``.
"""

from functools import partial

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

from edt_controller_ros.assembler import Offer, Part, StateAssembler
from edt_msgs_py.convert import (boolean, libration_from_vector3_stamped, ns_from_stamp,
                                 position_velocity_from_odometry, positions_from_pose_array,
                                 vector_from_vector3_stamped)
from edt_msgs_py.topics import (COM, CURRENT, CURRENT_CMD, LIBRATION, LORENTZ_FORCE,
                                LORENTZ_TORQUE, TETHER_NODES)
from edt_msgs_py.waiting import SubscriptionWaiter

#: part of a state -> (its topic, message -> SI value)
PART_SOURCES = {
    Part.NODES: (TETHER_NODES, positions_from_pose_array),
    Part.COM: (COM, position_velocity_from_odometry),
    Part.LORENTZ_FORCE: (LORENTZ_FORCE, vector_from_vector3_stamped),
    Part.LORENTZ_TORQUE: (LORENTZ_TORQUE, vector_from_vector3_stamped),
    Part.LIBRATION: (LIBRATION, libration_from_vector3_stamped),
}


def decide(law, state):
    """Call ``law.command(state)`` once and check it answered a bool.

    Raises
    ------
    TypeError
        If the law returned anything but a bool (or numpy bool).
    """
    value = law.command(state)
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{type(law).__name__}.command must return a bool, got "
                        f"{type(value).__name__}: {value!r}")
    return bool(value)


class ControllerNode(Node):
    """Wiring only: subscriptions, one publisher; the logic is the assembler and the law.

    Parameters
    ----------
    law : object with ``command(state) -> bool``
        The control law.
    node_name : str
        ROS node name.
    **node_kwargs
        Passed to ``rclpy.node.Node`` (e.g. ``context``).
    """

    def __init__(self, law, node_name="edt_controller", **node_kwargs):
        super().__init__(node_name, **node_kwargs)
        self.law = law
        self.assembler = StateAssembler()
        self.commands = 0
        self._cmd_pub = self.create_publisher(CURRENT_CMD.msg_type, CURRENT_CMD.name,
                                              CURRENT_CMD.qos)
        for part, (topic, convert) in PART_SOURCES.items():
            self.create_subscription(topic.msg_type, topic.name,
                                     partial(self._on_part, part, topic, convert), topic.qos)
        self.create_subscription(CURRENT.msg_type, CURRENT.name,
                                 lambda msg: self.assembler.set_current(msg.data), CURRENT.qos)
        self.get_logger().info(f"controller {type(law).__name__} waiting for states on "
                               f"{', '.join(t.name for t, _ in PART_SOURCES.values())}")

    def _on_part(self, part, topic, convert, msg):
        try:
            value = convert(msg)
        except ValueError as exc:
            self.get_logger().error(f"{topic.name}: {exc}; message ignored",
                                    throttle_duration_sec=5.0)
            return
        outcome, state = self.assembler.offer(part, ns_from_stamp(msg.header.stamp), value)
        if state is None:
            if outcome in (Offer.STALE, Offer.DUPLICATE):
                self.get_logger().warning(
                    f"{topic.name}: {outcome.value} stamp {msg.header.stamp.sec}."
                    f"{msg.header.stamp.nanosec:09d} ignored (each state is answered once, in "
                    "stamp order)", throttle_duration_sec=5.0)
            return
        self._cmd_pub.publish(boolean(decide(self.law, state)))
        self.commands += 1


def run_controller(law, *, node_name="edt_controller", args=None):
    """Run ``law`` in a :class:`ControllerNode` until Ctrl-C or an external shutdown.

    Parameters
    ----------
    law : object with ``command(state) -> bool``
        The control law.
    node_name : str
        ROS node name.
    args : list of str, optional
        Command line for ``rclpy.init`` (``--ros-args ...``); None: ``sys.argv``.

    SIGINT and SIGTERM stop it quietly (rclpy's handlers wake the wait and shut the context
    down; a publish caught by that shutdown is a stop too, not an error).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = ControllerNode(law, node_name)
        SubscriptionWaiter(node, node.subscriptions).spin()  # no executor: see its doc
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        if node is None or node.context.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
