"""The nodes' wait without an executor (edt_msgs_py.waiting): the node's services are answered
within about SERVE_PERIOD_S while it waits for messages, whether it is blocked in a wait or
polls without waiting (the waits for messages in between leave the services out).

Oracle: rclpy's own service client, in a context of its own, answered within its timeout.
"""

import threading
import time

import pytest
import rclpy
from rcl_interfaces.srv import ListParameters
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64

from edt_msgs_py.waiting import SERVE_PERIOD_S, SubscriptionWaiter

pytestmark = pytest.mark.graph

DOMAIN_ID = 171
TOPIC = "waiting_test"
ANSWER_S = 5.0  # a service call's timeout: SERVE_PERIOD_S and a loaded machine's margin


def _context():
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID,
               signal_handler_options=SignalHandlerOptions.NO)
    return context


def _list_parameters(client_node, executor, name):
    client = client_node.create_client(ListParameters, f"/{name}/list_parameters")
    assert client.wait_for_service(timeout_sec=ANSWER_S)
    future = client.call_async(ListParameters.Request())
    executor.spin_until_future_complete(future, timeout_sec=ANSWER_S)
    assert future.done(), f"/{name} did not answer within {ANSWER_S} s"
    return future.result()


@pytest.mark.parametrize("timeout_s", [0.5, 0.0])
def test_a_waiting_node_answers_its_services(timeout_s):
    """Blocked in waits for messages that do not come (the lockstep sim and a controller between
    states), and polling with zero timeouts (the free-run sim: no wait at all), the node answers
    ``list_parameters`` every time."""
    served, client_context = _context(), _context()
    stop = threading.Event()
    taker = None
    try:
        node = rclpy.create_node("waiting_served", context=served)
        node.declare_parameter("answer_me", 1.0)
        sub = node.create_subscription(Float64, TOPIC, lambda _m: None, QoSProfile(depth=1),
                                       raw=True)
        waiter = SubscriptionWaiter(node, [sub])
        taken = []

        def take_until_stopped():
            while not stop.is_set():
                taken.extend(waiter.wait(timeout_s))
                if not timeout_s:
                    time.sleep(SERVE_PERIOD_S / 100)

        taker = threading.Thread(target=take_until_stopped, daemon=True)
        taker.start()
        client_node = rclpy.create_node("waiting_client", context=client_context)
        executor = SingleThreadedExecutor(context=client_context)
        executor.add_node(client_node)
        for _ in range(3):
            names = _list_parameters(client_node, executor, "waiting_served").result.names
            assert "answer_me" in names
            time.sleep(SERVE_PERIOD_S)
        assert taken == [] and waiter.requests_served >= 3
    finally:
        stop.set()
        client_context.try_shutdown()
        if taker is not None:
            taker.join(timeout=5)
        served.try_shutdown()
