"""One way for a process to run a ROS node: :class:`RosSession` (every node's ``main``).

ros2/demos' Jazzy idiom (``rclpy.init()``, ``try: ... except (KeyboardInterrupt,
ExternalShutdownException): pass finally: node.destroy_node(); rclpy.try_shutdown()``) in one
place, for the sim, the controllers, ``record`` and ``play``.  A stop is quiet: SIGINT, an
external shutdown, and whatever a call raises once the context is shut down (rclpy's handler
of SIGTERM shuts it down under a publish, which then fails): :attr:`RosSession.stopped` says
so.  Any other exception leaves the session (after the cleanup) for the caller.
"""

import rclpy
from rclpy.executors import ExternalShutdownException


class RosSession:
    """``with RosSession(args) as session: session.node = MyNode(); ...``.

    Parameters
    ----------
    args : list of str, optional
        The command line for ``rclpy.init`` (None: ``sys.argv``).
    **init_kwargs
        For ``rclpy.init`` (e.g. ``signal_handler_options``).

    Attributes
    ----------
    node : rclpy.node.Node or None
        Set it to the node the session destroys at the end.
    stopped : bool
        After the block: it ended on a stop (SIGINT, SIGTERM, an external shutdown).
    """

    def __init__(self, args=None, **init_kwargs):
        self.args, self.init_kwargs = args, init_kwargs
        self.node = None
        self.stopped = False

    def __enter__(self):
        rclpy.init(args=self.args, **self.init_kwargs)
        return self

    def __exit__(self, exc_type, exc, traceback):
        self.stopped = exc_type is not None and (
            issubclass(exc_type, (KeyboardInterrupt, ExternalShutdownException))
            or (issubclass(exc_type, Exception) and not rclpy.ok()))
        if self.node is not None:
            self.node.destroy_node()
        rclpy.try_shutdown()
        return self.stopped
