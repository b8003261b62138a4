"""``play``: republish a bag with ``/clock``, in log-time order, then exit.

    play BAG [--rate R] [--wait-for-subscribers-s S] [--ack-timeout-s S] [--ros-args ...]

BAG: a rosbag2 directory (split or not, MCAP or sqlite3) or one ``.mcap`` or ``.db3`` file
(:class:`edt_sim_ros.bag.BagReader`). Every topic of the bag is published with the QoS its
recorded publishers offered (``offered_qos_profiles``; rosbag2's rule,
:func:`edt_sim_ros.bag.qos.offer_for_replay`: a topic whose publishers were all
transient_local, a latched one, is offered transient_local again)
and its stored CDR bytes. Before each message whose log time is new, ``/clock``
(rosgraph_msgs/msg/Clock) is published with that log time, so nodes with ``use_sim_time`` see
the recorded time; a bag that holds ``/clock`` itself has it republished instead. ``--rate R``:
R = 1 real time, R = 2 twice as fast, R = 0 as fast as possible. At the end it waits (at most
``--ack-timeout-s``, default 0.5 s) until reliable subscribers have acknowledged everything, then
exits. SIGINT and SIGTERM stop it between two messages.
"""

import contextlib
import time
from dataclasses import dataclass

from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions

from edt_msgs_py.session import RosSession
from edt_msgs_py.topics import CLOCK
from edt_msgs_py.waiting import wait_for_acks
from edt_sim_ros.bag import BagReader, message_class, offer_for_replay
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.launcher import StopSignals
from edt_sim_ros.nodes.record import STOP_SIGNALS
from edt_sim_ros.progress import StatusLine
from edt_validation.validators import finite_non_negative, refusal, require

NODE_NAME = "edt_play"
CLOCK_TOPIC = CLOCK.name
CLOCK_TYPE = CLOCK.type_string
CLOCK_QOS = CLOCK.qos  # the contract's: matches BEST_EFFORT TimeSources and RELIABLE recorders
SLEEP_SLICE_S = 0.05  # longest single sleep, so a stop is seen promptly, s
ACK_TIMEOUT_S = 0.5  # default wait at the end for reliable subscribers' acknowledgements, s


def check_rate(rate):
    """``rate`` if it is a finite number >= 0.

    Raises
    ------
    InputError
        Otherwise.
    """
    try:
        value = float(rate)
    except (TypeError, ValueError):
        value = float("nan")  # not a number: refused below
    allowed = finite_non_negative(value)
    if allowed:
        raise InputError(refusal("--rate", rate, f"{allowed} (0: as fast as possible, 1: real "
                                                 "time)"))
    return value


def clock_message(time_ns):
    """A rosgraph_msgs/msg/Clock holding ``time_ns`` (ns)."""
    clock = message_class(CLOCK_TYPE)()
    clock.clock.sec, clock.clock.nanosec = divmod(int(time_ns), 1_000_000_000)
    return clock


@dataclass
class PlayStats:
    """What a playback did."""

    messages: int = 0  # bag messages published
    clock_ticks: int = 0  # synthesized /clock messages published
    stopped: bool = False  # True if a shutdown ended it before the end of the bag


def play_messages(messages, publish, publish_clock, rate, *, ok=lambda: True,
                  monotonic=time.monotonic, sleep=time.sleep, on_published=None):
    """Publish ``messages`` in order, paced by their log times; no ROS in here.

    Parameters
    ----------
    messages : iterable of edt_sim_ros.bag.BagMessage
        In log-time order.
    publish : callable(BagMessage)
    publish_clock : callable(int) or None
        Called with the log time (ns) before each message whose log time is new; None: no clock.
    rate : float
        Playback speed (1: real time), or 0: as fast as possible.
    ok : callable() -> bool
        False stops the playback (e.g. ``context.ok``).
    monotonic, sleep : callable
        The wall clock (s) and sleep (s) used for pacing.
    on_published : callable(PlayStats, BagMessage), optional
        Called after each message is published (the progress line).

    Returns
    -------
    PlayStats
    """
    stats = PlayStats()
    start_wall_s = first_log_ns = last_clock_ns = None
    for message in messages:
        if first_log_ns is None:
            start_wall_s, first_log_ns = monotonic(), message.log_time_ns
        if rate > 0:
            due_s = start_wall_s + (message.log_time_ns - first_log_ns) * 1e-9 / rate
            while ok() and (wait_s := due_s - monotonic()) > 0:
                sleep(min(wait_s, SLEEP_SLICE_S))
        if not ok():
            stats.stopped = True
            return stats
        if publish_clock is not None and message.log_time_ns != last_clock_ns:
            publish_clock(message.log_time_ns)
            last_clock_ns = message.log_time_ns
            stats.clock_ticks += 1
        publish(message)
        stats.messages += 1
        if on_published is not None:
            on_published(stats, message)
    return stats


class PlayNode(Node):
    """Wiring only: one publisher per topic of the bag, and ``/clock`` unless the bag has it.

    Parameters
    ----------
    topics : dict of str to edt_sim_ros.bag.TopicInfo
        The bag's topics.
    **node_kwargs
        Passed to ``rclpy.node.Node``.
    """

    def __init__(self, topics, **node_kwargs):
        super().__init__(node_kwargs.pop("node_name", NODE_NAME), **node_kwargs)
        self.topic_publishers = {
            name: self.create_publisher(message_class(info.type), name,
                                        offer_for_replay(info.offered_qos_profiles))
            for name, info in topics.items()}
        self.clock_publisher = None if CLOCK_TOPIC in topics else self.create_publisher(
            message_class(CLOCK_TYPE), CLOCK_TOPIC, CLOCK_QOS)

    def all_publishers(self):
        return list(self.topic_publishers.values()) + (
            [self.clock_publisher] if self.clock_publisher is not None else [])


def wait_for_subscribers(node, timeout_s, *, ok=lambda: True, sleep=time.sleep):
    """Wait until every publisher of ``node`` has a subscriber, at most ``timeout_s``.

    Returns
    -------
    list of str
        The topics still without a subscriber.
    """
    deadline = time.monotonic() + timeout_s
    while True:
        lonely = [p.topic_name for p in node.all_publishers() if p.get_subscription_count() == 0]
        if not lonely or time.monotonic() >= deadline or not ok():
            return lonely
        sleep(SLEEP_SLICE_S)


def play(bag_path, *, rate=1.0, wait_for_subscribers_s=0.0, ack_timeout_s=ACK_TIMEOUT_S,
         ros_args=None, log=print, foxglove=None):
    """Republish the bag at ``bag_path``; the Jazzy init/shutdown pattern around it.

    Parameters
    ----------
    bag_path : str or os.PathLike
    rate : float
        1 real time, 0 as fast as possible.
    wait_for_subscribers_s : float
        First wait up to this long for a subscriber on every topic, s (0: start at once).
    ack_timeout_s : float
        At the end, wait up to this long for reliable subscribers to acknowledge everything,
        s, so that the last messages are not lost with the process. (Fast DDS acknowledges on
        its heartbeat, every 3 s by default, so a complete wait can last that long.)
    ros_args : list of str, optional
        Arguments for ``rclpy.init``.
    log : callable
        Where the closing summary line goes.
    foxglove : edt_sim_ros.foxglove_endpoint.Endpoint, optional
        Also serve the messages (the same bytes, log time as message time, and /clock) to the
        Foxglove app there (:class:`edt_sim_ros.nodes.foxglove_view.FoxgloveView`).

    Returns
    -------
    int
        The exit status, 0 (also when SIGINT/SIGTERM stopped it early).

    Raises
    ------
    InputError
        If the bag cannot be read, an option is invalid or a type is not installed.
    """
    from edt_sim_ros.nodes.foxglove_view import FoxgloveView

    rate = check_rate(rate)
    for name, value in (("--wait-for-subscribers-s", wait_for_subscribers_s),
                        ("--ack-timeout-s", ack_timeout_s)):
        require(value, finite_non_negative, name, InputError)
    with StopSignals(STOP_SIGNALS) as stop, BagReader(bag_path) as bag, \
            contextlib.ExitStack() as views:
        for info in bag.topics.values():  # InputErrors before any ROS is started
            if info.message_encoding != "cdr":
                raise InputError(f"{bag_path}: topic {info.name} is encoded as "
                                 f"{info.message_encoding!r}; play republishes cdr only")
            message_class(info.type)
            offer_for_replay(info.offered_qos_profiles)
        view = None if foxglove is None else views.enter_context(FoxgloveView(*foxglove))
        if view is not None:
            log(f"play: Foxglove WebSocket on {view.url}")
        stats = PlayStats()
        progress = StatusLine()  # on a terminal only
        with RosSession(ros_args, signal_handler_options=SignalHandlerOptions.NO) as session, \
                contextlib.closing(progress):
            node = session.node = PlayNode(bag.topics)

            def ok():
                return stop.signum is None and node.context.ok()

            if wait_for_subscribers_s > 0:
                lonely = wait_for_subscribers(node, wait_for_subscribers_s, ok=ok)
                if lonely and ok():
                    node.get_logger().warning(f"no subscriber on {', '.join(lonely)}; "
                                              "playing anyway")

            def publish(message):
                node.topic_publishers[message.topic].publish(message.data)
                if view is not None:
                    view.send(message.topic, message.data, message.log_time_ns)

            def publish_clock(time_ns):
                data = serialize_message(clock_message(time_ns))  # once, for both
                node.clock_publisher.publish(data)
                if view is not None:
                    view.send(CLOCK_TOPIC, data, time_ns)

            def show_progress(stats, message):
                progress.show(f"play: {stats.messages} / {bag.message_count} messages, log time "
                              f"{(message.log_time_ns - bag.start_time_ns) * 1e-9:.1f} s")

            stats = play_messages(
                bag.messages(), publish,
                publish_clock if node.clock_publisher is not None else None, rate, ok=ok,
                on_published=show_progress)
            wait_for_acks(node.all_publishers(), ack_timeout_s, ok)
        stats.stopped = session.stopped or stop.signum is not None
    log(f"play: {stats.messages} of {bag.message_count} messages, {stats.clock_ticks} /clock "
        f"ticks from {bag_path}" + (" (stopped)" if stats.stopped else ""))
    return 0
