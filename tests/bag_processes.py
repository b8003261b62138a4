"""Helpers of the graph tests (bags, record/play) that start ``./edt`` verbs as processes and talk to them over DDS.

Each test gives its own ROS_DOMAIN_ID (180-189); the children run this checkout's package (the
parent folder of the imported ``edt_sim_ros`` goes first on their PYTHONPATH) through the same
front door as ``./edt`` (``edt_sim_ros.cli.main``).
"""

import contextlib
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions

import edt_sim_ros
from edt_msgs_py.topics import TETHER_NODES, resolved

#: bound on every wait (each returns as soon as its event came): a hang guard, generous for a
#: loaded CI machine where a sim's start and DDS discovery take tens of seconds
TIMEOUT_S = 60.0


def ros_env(domain_id, tmp_path):
    """The environment of a child process: this test's domain, this checkout's package."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_LOG_DIR=str(tmp_path / "ros_log"))
    package_parent = str(Path(edt_sim_ros.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join([package_parent] + (
        [env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def start_module(module, args, domain_id, tmp_path):
    """``python -m MODULE ARGS...`` as a process (stdout, stderr piped, text)."""
    return subprocess.Popen([sys.executable, "-m", module, *map(str, args)],
                            env=ros_env(domain_id, tmp_path), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def start_edt(args, domain_id, tmp_path):
    """``edt ARGS...`` as a process, through the front door ``edt_sim_ros.cli.main``."""
    return start_module("edt_sim_ros.cli.main", args, domain_id, tmp_path)


@contextlib.contextmanager
def killed_at_exit(process):
    """Yield ``process``; kill it at the end if it still runs."""
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()


@contextlib.contextmanager
def ros_node(name, domain_id):
    """A node in its own rclpy context on ``domain_id`` and an executor spinning it on demand."""
    context = Context()
    rclpy.init(context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown(timeout_sec=0)
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def wait_until(predicate, what, executor=None, timeout_s=TIMEOUT_S):
    """Poll ``predicate`` (spinning ``executor`` between polls) until true; fail at the timeout."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        if executor is not None:
            executor.spin_once(timeout_sec=0.05)
        else:
            time.sleep(0.02)


class StateWatch:
    """The stamps of the states a sim publishes, as a node of this test process sees them: the
    sign of life of a run (its states), instead of a guess from the wall clock or a file size.

    The node has its own rclpy context on ``domain_id`` and is spun in a thread, so a test (or a
    law of the test process that blocks its own node) can wait on it.  It subscribes to
    ``/edt/tether/nodes`` of the graph under ``namespace``; it never answers, so the sim does
    not wait for it.  Use as a context manager.
    """

    def __init__(self, domain_id, namespace="/"):
        self.stamps_ns = []
        self._changed = threading.Condition()
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self._node = rclpy.create_node("state_watch", context=self._context)
        self._node.create_subscription(TETHER_NODES.msg_type, resolved(TETHER_NODES, namespace),
                                       self._on_state, TETHER_NODES.qos)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on_state(self, msg):
        with self._changed:
            self.stamps_ns.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
            self._changed.notify_all()

    def _spin(self):
        try:
            while self._context.ok():
                self._executor.spin_once(timeout_sec=0.05)
        except ExternalShutdownException:
            pass
        except _rclpy.RCLError:  # close() shut the context down between the check and the wait
            if self._context.ok():
                raise

    def wait_for(self, stamp_ns, timeout_s=TIMEOUT_S):
        """Wait until a state stamped ``stamp_ns`` or later has been seen; fail at the timeout
        (a bound only, so that a run that never gets there fails instead of hanging)."""
        with self._changed:
            if not self._changed.wait_for(
                    lambda: self.stamps_ns and self.stamps_ns[-1] >= stamp_ns, timeout_s):
                raise AssertionError(f"no state stamped {stamp_ns / 1e9:g} s or later within "
                                     f"{timeout_s} s (last: {self.stamps_ns[-1:]})")

    def close(self):
        self._context.try_shutdown()
        self._thread.join(timeout=10)
        self._node.destroy_node()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
