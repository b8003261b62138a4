"""Take messages straight from a node's subscriptions, without an rclpy executor.

The lockstep round trip (sim publishes a state, a controller answers it) is dominated by the
Python of rclpy's default executor, which rebuilds a wait set over every entity of the node on
each ``spin_once`` (measured ~0.5 ms per call here).  :class:`SubscriptionWaiter` does what
``rclpy.wait_for_message`` does, with the wait set built once: wait on the given subscriptions
and the SIGINT guard condition only, then take what is ready.  Callbacks of other entities
(timers, services) are not run; the sim and the controllers have none that matter.
"""

import time

from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.utilities import timeout_sec_to_nsec


class SubscriptionWaiter:
    """Wait on a fixed set of subscriptions and take their messages in arrival batches."""

    def __init__(self, node, subscriptions):
        self._subscriptions = list(subscriptions)
        self._context = node.context
        self._sigint = SignalHandlerGuardCondition(context=node.context)
        self._wait_set = _rclpy.WaitSet(len(self._subscriptions), 1, 0, 0, 0, 0,
                                        node.context.handle)

    def take(self):
        """``[(subscription, message), ...]`` of everything received and not yet taken."""
        taken = []
        for sub in self._subscriptions:
            while (item := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                taken.append((sub, item[0]))
        return taken

    def wait(self, timeout_s=None):
        """Messages received within ``timeout_s`` of wall clock (None: wait until one comes).

        Returns an empty list on timeout.

        Raises
        ------
        ExternalShutdownException
            On SIGINT or a shutdown of the context.
        """
        taken = self.take()
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while not taken:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                break
            if not self._context.ok():
                raise ExternalShutdownException()
            self._wait_set.clear_entities()
            for sub in self._subscriptions:
                self._wait_set.add_subscription(sub.handle)
            self._wait_set.add_guard_condition(self._sigint.handle)
            self._wait_set.wait(-1 if remaining is None else timeout_sec_to_nsec(remaining))
            if self._sigint.handle.pointer in self._wait_set.get_ready_entities("guard_condition"):
                raise ExternalShutdownException()
            taken = self.take()
        return taken

    def spin(self):
        """Run each subscription's callback on its messages until SIGINT or shutdown."""
        while True:
            for sub, msg in self.wait():
                sub.callback(msg)
