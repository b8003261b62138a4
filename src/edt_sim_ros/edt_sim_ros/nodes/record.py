"""``record``: record any topics of a running graph to an MCAP bag in rosbag2's layout.

    record OUT.mcap --topics /a /b:std_msgs/msg/Float64 [--duration-s S] [--use-sim-time]
           [--overwrite] [--ros-args ...]

Each topic is subscribed raw (the CDR bytes are stored as received, nothing is deserialized)
once a publisher of it shows up in the graph, with its type from the graph unless given as
``TOPIC:TYPE``, and a QoS that hears every publisher (rosbag2's rule, see
:func:`edt_sim_ros.bag.qos.request_for_recording`: transient_local when every publisher offers
it, so a latched message such as ``/edt/scenario``, published before the recorder started, is
recorded too). The publishers' QoS profiles (``get_publishers_info_by_topic``) go into the
bag's ``offered_qos_profiles``, and ``play`` offers the topic with them again.

Times: log_time is the receive time on the node's clock, i.e. wall (system) time, or **sim
time** (the last ``/clock``) when the node runs with ``use_sim_time`` (``--use-sim-time``);
publish_time is the middleware's source timestamp of the sample (system time), as rosbag2 does.
``--duration-s`` counts wall-clock seconds. SIGINT and SIGTERM stop the recording: what is
already queued is still written (for at most 1 s), then the bag is closed, complete.
"""

import signal
import sys
import time
from dataclasses import dataclass
from typing import Optional

from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidTopicNameException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.validate_full_topic_name import validate_full_topic_name

from edt_msgs_py.session import RosSession
from edt_msgs_py.topics import CLOCK, resolved, topic_by_name
from edt_sim_ros.bag import BagWriter, message_class, normalize_type_name, request_for_recording
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.launcher import StopSignals

NODE_NAME = "edt_record"
DISCOVERY_PERIOD_S = 0.1  # how often the graph is searched for the topics not subscribed yet
DRAIN_S = 5.0  # at a stop, take what is still queued for at most this long, s
DRAIN_QUIET_S = 0.25  # ... ending when nothing was written for this long, s


@dataclass(frozen=True)
class TopicRequest:
    """A topic to record and, if the user gave it, its type."""

    topic: str  # fully qualified, e.g. /edt/current
    type: Optional[str] = None  # pkg/msg/Type, or None: take it from the graph


def parse_topic_spec(text):
    """``/a`` or ``/a:pkg/msg/Type`` -> :class:`TopicRequest` (relative names get a ``/``).

    Raises
    ------
    InputError
        If the topic name or the type name is not valid.
    """
    topic, _, type_name = text.partition(":")
    topic = topic if topic.startswith("/") else "/" + topic
    try:
        validate_full_topic_name(topic)
    except InvalidTopicNameException as error:
        raise InputError(f"--topics: {text!r} is not a valid topic name ({error})") from None
    return TopicRequest(topic, normalize_type_name(type_name) if type_name else None)


def parse_topic_specs(texts):
    """The :class:`TopicRequest` s of ``--topics``, each topic once.

    Raises
    ------
    InputError
        If there is none, a name is not valid, or a topic is given with two types.
    """
    requests = {}
    for text in texts:
        request = parse_topic_spec(text)
        previous = requests.setdefault(request.topic, request)
        if previous.type != request.type and None not in (previous.type, request.type):
            raise InputError(f"--topics: {request.topic} is given as {previous.type} and "
                             f"as {request.type}")
        if previous.type is None:
            requests[request.topic] = request
    if not requests:
        raise InputError("--topics: give at least one topic to record")
    return list(requests.values())


def choose_type(request, graph_types):
    """The type to subscribe ``request.topic`` with, given the types its publishers use.

    Returns
    -------
    tuple of (str or None, str or None)
        The type (None: not yet decidable) and a warning to log once (or None).
    """
    if request.type is not None:
        if graph_types and request.type not in graph_types:
            return request.type, (f"{request.topic}: recording as {request.type}, but its "
                                  f"publishers use {', '.join(graph_types)}")
        return request.type, None
    if len(graph_types) == 1:
        return graph_types[0], None
    if len(graph_types) > 1:
        return None, (f"{request.topic} has publishers of several types "
                      f"({', '.join(graph_types)}); give one as {request.topic}:TYPE")
    return None, None


def graph_name(topic, namespace):
    """The name ``topic`` (as it is to be recorded) has in a graph under ``namespace``.

    A contract topic resolves as the nodes resolve it (:func:`edt_msgs_py.topics.resolved`:
    /rosout and /diagnostics stay absolute); any other absolute name gets the namespace prefix.
    """
    if not namespace or namespace == "/":
        return topic
    try:
        return resolved(topic_by_name(topic), namespace)
    except KeyError:
        return namespace.rstrip("/") + topic


class RecordNode(Node):
    """Wiring only: a wall-clock discovery timer and one raw subscription per found topic.

    Each message is written with log_time = receive time on this node's clock (sim time if
    the node has ``use_sim_time``, else system time) and publish_time = the middleware's source
    timestamp (system time).

    Parameters
    ----------
    writer : edt_sim_ros.bag.BagWriter
        The open bag; the caller closes it after destroying this node.
    requests : list of TopicRequest
    namespace : str
        Record a graph running under this ROS namespace: each topic is subscribed under its name
        there (:func:`graph_name`) and recorded under the name requested (the contract's).
    discovery_period_s : float
        Period of the graph search for topics not subscribed yet, s (wall clock).
    **node_kwargs
        Passed to ``rclpy.node.Node`` (e.g. ``context``, ``parameter_overrides``).
    """

    def __init__(self, writer, requests, *, namespace="", discovery_period_s=DISCOVERY_PERIOD_S,
                 **node_kwargs):
        super().__init__(node_kwargs.pop("node_name", NODE_NAME), **node_kwargs)
        self.writer = writer
        self.pending = {r.topic: r for r in requests}
        self.graph_names = {r.topic: graph_name(r.topic, namespace) for r in requests}
        self.recording = {}  # topic -> subscription
        self._warned = set()
        self._discovery = self.create_timer(
            discovery_period_s, self.discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.discover()

    def _warn_once(self, text):
        if text and text not in self._warned:
            self._warned.add(text)
            self.get_logger().warning(text)

    def discover(self):
        """Subscribe every pending topic that has a publisher now."""
        if not self.pending:
            return
        graph = dict(self.get_topic_names_and_types())
        for topic, request in list(self.pending.items()):
            name = self.graph_names[topic]
            publishers = self.get_publishers_info_by_topic(name)
            if not publishers:
                continue
            type_name, warning = choose_type(request, [normalize_type_name(t)
                                                       for t in graph.get(name, [])])
            self._warn_once(warning)
            if type_name is None:
                continue
            try:
                msg_class = message_class(type_name)
                profiles = [p.qos_profile for p in publishers]
                self.writer.add_topic(topic, type_name, profiles)
            except InputError as error:
                self._warn_once(f"{topic}: not recorded: {error}")
                del self.pending[topic]
                continue
            qos = request_for_recording(profiles)
            self.recording[topic] = self.create_subscription(
                msg_class, name, self._callback_for(topic), qos, raw=True)
            del self.pending[topic]
            self.get_logger().info(
                f"recording {name}" + (f" as {topic}" if name != topic else "") + f" ({type_name}, {qos.reliability.name.lower()}, "
                f"{qos.durability.name.lower()}, depth {qos.depth})")

    def _callback_for(self, topic):
        def on_message(data, info):
            log_time_ns = self.get_clock().now().nanoseconds
            self.writer.write(topic, data, log_time_ns,
                              publish_time_ns=info.get("source_timestamp") or log_time_ns,
                              sequence=info.get("publication_sequence_number"))
        return on_message


#: the signals that stop ``record`` and ``play`` (between two callbacks: a bag write is never cut)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def spin_until_stopped(node, executor, stop, duration_s=None, *, drain_s=DRAIN_S):
    """Spin until a signal, a shutdown or ``duration_s`` of wall time, then drain.

    Draining spins on while callbacks still write (DRAIN_QUIET_S without a write ends it;
    ``drain_s`` at most), so samples already received are not lost at a stop.  Quiet is measured
    in time, not in spins: a spin that runs another callback (the discovery timer) or that a
    loaded machine delays does not end it while messages are still queued.
    """
    deadline = None if duration_s is None else time.monotonic() + duration_s
    while node.context.ok() and stop.signum is None:
        remaining = None if deadline is None else deadline - time.monotonic()
        if remaining is not None and remaining <= 0:
            break
        executor.spin_once(timeout_sec=0.1 if remaining is None else min(0.1, remaining))
    last_write = time.monotonic()
    end = last_write + drain_s
    count = node.writer.message_count
    while node.context.ok() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if node.writer.message_count != count:
            count, last_write = node.writer.message_count, now
        elif now - last_write >= DRAIN_QUIET_S:
            break


def record(output, topics, *, duration_s=None, use_sim_time=False, overwrite=False,
           namespace="", ros_args=None, log=print):
    """Record ``topics`` to the bag ``output`` until SIGINT/SIGTERM or ``duration_s``.

    Parameters
    ----------
    output : str or os.PathLike
        The ``.mcap`` file to write.
    topics : iterable of str
        ``TOPIC`` or ``TOPIC:pkg/msg/Type``.
    duration_s : float, optional
        Stop after this wall-clock time, s (default: run until stopped).
    use_sim_time : bool
        Run the node on sim time, so that log times are sim times.
    overwrite : bool
        Replace an existing ``output``.
    namespace : str
        The ROS namespace of the graph to record ("" the default one): its topics are recorded
        under the contract's names, the namespace goes into the bag's ``graph`` metadata record
        (as the sim's own bag has it), and with ``use_sim_time`` the node runs on that graph's
        clock.
    ros_args : list of str, optional
        Arguments for ``rclpy.init`` (``--ros-args ...``).
    log : callable
        Where the closing summary line goes.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    InputError
        If a topic or type is not valid, or ``output`` exists and ``overwrite`` is False.
    """
    requests = parse_topic_specs(topics)
    if duration_s is not None and not duration_s > 0:
        raise InputError(f"--duration-s {duration_s} must be > 0")
    for request in requests:
        if request.type is not None:
            message_class(request.type)  # InputError now rather than a warning later
    namespace = "" if namespace == "/" else namespace
    init_args = ros_args
    if namespace and use_sim_time:  # the graph's own clock
        init_args = list(ros_args if ros_args is not None else sys.argv[:1]) + [
            "--ros-args", "-r", f"{CLOCK.name}:={resolved(CLOCK, namespace)}"]
    with StopSignals(STOP_SIGNALS) as stop, BagWriter(output, overwrite=overwrite) as writer:
        if namespace:
            writer.add_metadata("graph", {"namespace": namespace})
        executor = None
        with RosSession(init_args, signal_handler_options=SignalHandlerOptions.NO) as session:
            overrides = [Parameter("use_sim_time", Parameter.Type.BOOL, True)] \
                if use_sim_time else []
            node = session.node = RecordNode(writer, requests, namespace=namespace,
                                             parameter_overrides=overrides)
            executor = SingleThreadedExecutor(context=node.context)
            executor.add_node(node)
            try:
                spin_until_stopped(node, executor, stop, duration_s)
            finally:
                executor.shutdown(timeout_sec=0)
        counts = ", ".join(f"{t} {n}" for t, n in sorted(writer.message_counts.items()))
        log(f"record: {writer.message_count} messages in {output}"
            + (f" ({counts})" if counts else " (no publisher of the topics appeared)"))
    return 0
