"""Take messages straight from a node's subscriptions, without an rclpy executor.

The lockstep round trip (sim publishes a state, a controller answers it) is dominated by the
Python of rclpy's default executor, which rebuilds a wait set over every entity of the node on
each ``spin_once`` (measured ~0.5 ms per call here).  :class:`SubscriptionWaiter` does what
``rclpy.wait_for_message`` does, with the wait set built once: wait on the given subscriptions,
the node's services and the SIGINT guard condition only, then take what is ready.

The node's services (rclpy's parameter services, ``get_type_description``) and the
subscriptions' middleware events (rclpy's ``EventHandler`` waitables of
``SubscriptionEventCallbacks``: liveliness changed, incompatible QoS, ...) are looked at at
least every :data:`SERVE_PERIOD_S` of wall clock: the waits for messages within that period of
the last look wait on the subscriptions (and the SIGINT guard condition) alone, and are cut
short at its end; the next wait, or a call that finds messages without waiting, looks at them
(a request is answered, an event's callback runs).  A wait set's cost grows with its entities
(rmw attaches and detaches each one on every wait: here ~30 us of the ~60 us of a wait on a
controller's 6 subscriptions, 7 services and 12 events), and a lockstep controller waits a few
times per control period, so ``ros2 param`` gets its answer within about SERVE_PERIOD_S while
the node runs, and an event's callback runs within about as long (the sim counts its live
controllers that way), at no cost to the round trip.  :meth:`SubscriptionWaiter.wait_until`
waits for a condition on the events without taking messages, looking at the events and
services on every wake-up.  Timers are not run; the sim and the controllers have none.
"""

import time

from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import ReliabilityPolicy
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.utilities import timeout_sec_to_nsec

#: most wall clock between two looks at the services and the events while waiting for
#: messages (or while they come without a wait), s
SERVE_PERIOD_S = 0.1


class SubscriptionWaiter:
    """Wait on a fixed set of subscriptions (and the node's services); take messages in batches.

    Parameters
    ----------
    node : rclpy.node.Node
        Its services at construction are the ones answered.
    subscriptions : iterable of rclpy.subscription.Subscription
    """

    def __init__(self, node, subscriptions):
        self._subscriptions = list(subscriptions)
        self._services = list(node.services)
        self._events = [handler for sub in self._subscriptions for handler in sub.event_handlers]
        self._context = node.context
        self._sigint = SignalHandlerGuardCondition(context=node.context)
        self._wait_set = _rclpy.WaitSet(len(self._subscriptions), 1, 0, 0, len(self._services),
                                        len(self._events), node.context.handle)
        self.requests_served = 0  #: service requests answered so far
        self._looked_at = time.monotonic()  # the last look at the services and the events

    def take(self):
        """``[(subscription, message), ...]`` of everything received and not yet taken."""
        taken = []
        for sub in self._subscriptions:
            while (item := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                taken.append((sub, item[0]))
        return taken

    def serve(self):
        """Answer every service request that has arrived (rclpy executor's way: callback, send)."""
        for srv in self._services:
            while True:
                with srv.handle:
                    request, header = srv.handle.service_take_request(srv.srv_type.Request)
                if header is None:
                    break
                srv.send_response(srv.callback(request, srv.srv_type.Response()), header)
                self.requests_served += 1

    def wait(self, timeout_s=None):
        """Messages received within ``timeout_s`` of wall clock (None: wait until one comes).

        Returns an empty list on timeout (``timeout_s`` 0: what is there now).  Service
        requests that arrive meanwhile are answered (see the module's doc).

        Raises
        ------
        ExternalShutdownException
            On SIGINT or a shutdown of the context.
        """
        taken = self.take()
        if time.monotonic() - self._looked_at >= SERVE_PERIOD_S:  # also when nothing will wait
            self._wait_once(0.0, with_messages=False)  # a look at the services and events
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while not taken:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                break
            self._wait_once(remaining, with_messages=True)
            taken = self.take()
        return taken

    def wait_until(self, condition, timeout_s, period_s=0.05):
        """Wait up to ``timeout_s`` (wall clock) until ``condition()`` is true; its value.

        Events (their callbacks run) and service requests wake the wait; messages are left
        where they are, for the next :meth:`wait` or :meth:`take`.  ``condition`` is checked
        after every wake-up and at least every ``period_s`` (for conditions no event signals).

        Raises
        ------
        ExternalShutdownException
            On SIGINT or a shutdown of the context.
        """
        deadline = time.monotonic() + timeout_s
        while not (met := condition()):
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            self._wait_once(min(remaining, period_s), with_messages=False)
        return met

    def _wait_once(self, timeout_s, with_messages):
        """One wait on the wait set (None: no timeout).  Messages are only waited on
        ``with_messages``; the services and events when not, or when SERVE_PERIOD_S has passed
        since the last look at them (else the wait ends, at the latest, when it has): then the
        requests that are ready are answered and the ready events' callbacks run."""
        if not self._context.ok():
            raise ExternalShutdownException()
        until_look_s = SERVE_PERIOD_S - (time.monotonic() - self._looked_at)
        look = not with_messages or until_look_s <= 0
        if not look:
            timeout_s = until_look_s if timeout_s is None else min(timeout_s, until_look_s)
        wait_set = self._wait_set
        wait_set.clear_entities()
        if with_messages:
            for sub in self._subscriptions:
                wait_set.add_subscription(sub.handle)
        if look:
            for srv in self._services:
                wait_set.add_service(srv.handle)
            for handler in self._events:
                handler.add_to_wait_set(wait_set)
        wait_set.add_guard_condition(self._sigint.handle)
        wait_set.wait(-1 if timeout_s is None else timeout_sec_to_nsec(timeout_s))
        if self._sigint.handle.pointer in wait_set.get_ready_entities("guard_condition"):
            raise ExternalShutdownException()
        if not look:
            return
        self._looked_at = time.monotonic()
        if wait_set.get_ready_entities("service"):
            self.serve()
        for handler in self._events:
            if handler.is_ready(wait_set):
                status = handler.take_data()
                if status is not None:
                    handler.callback(status)

    def spin(self):
        """Run each subscription's callback on its messages until SIGINT or shutdown."""
        while True:
            for sub, msg in self.wait():
                sub.callback(msg)


def wait_for_acks(publishers, timeout_s, ok=lambda: True):
    """Wait until every matched subscriber has acknowledged what each RELIABLE publisher of
    ``publishers`` sent, at most ``timeout_s`` of wall clock in all (while ``ok()``): a process
    that exits right after its last publish otherwise drops what DDS has not delivered yet."""
    deadline = time.monotonic() + timeout_s
    for publisher in publishers:
        remaining = deadline - time.monotonic()
        if remaining > 0 and ok() and \
                publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE:
            publisher.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))
