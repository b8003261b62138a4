"""A Foxglove WebSocket server that shows a run live: it observes, it never steers.

:class:`FoxgloveView` owns a server of the registry's ``foxglove-sdk`` (its server runs in the
SDK's native core, on threads of its own, and negotiates the subprotocol ``foxglove.sdk.v1``
that the Foxglove app speaks). It advertises every topic of the contract
(:data:`edt_msgs_py.topics.ALL_TOPICS`) with message encoding ``cdr`` and the ``ros2msg`` schema
a bag stores for its type (:func:`edt_sim_ros.bag.definitions.message_definition`: the same
text, so a layout that works on a bag works live), and sends what it is handed: the CDR bytes
the loop already serialized for the bag, with the sim time as the message's log time.

Observe, never steer
--------------------
* :meth:`FoxgloveView.send` only hands the bytes to the SDK, which queues them per client and
  returns: nothing waits for a client. Each client's queue holds at most
  :data:`MESSAGE_BACKLOG` messages; when it is full the SDK drops the OLDEST data message (its
  ``message_backlog_size``), so a client that reads slowly, or not at all, sees gaps and costs
  the run a bounded amount of memory; a client that falls so far behind that its control queue
  fills too is disconnected by the SDK.
* A message nobody subscribed to is not copied at all (``Channel.has_sinks``).
* :meth:`send` never raises: a failure (a bad time, a server gone) is counted in
  :attr:`FoxgloveView.errors` and the run goes on.

Latched topics
--------------
A topic the contract offers TRANSIENT_LOCAL (``/edt/scenario``, and ``/rosout``) keeps its last
message here; when a client subscribes to it, that message is sent again (to every subscriber of
the topic: the SDK addresses sinks, not clients, and a repeat of a latched value is harmless), so
a client that connects late still gets the scenario, as a late ROS subscriber does.

``/clock`` is sent like any topic; each ``/clock`` also moves the server's time
(``broadcast_time``, capability ``Time``), so the app's clock is the sim time.

Wiring into a loop
------------------
Where the loop writes a state's serialized messages to the bag, hand the same list over:
``view.send_all(serialized, stamp_ns)`` (``[(Topic, cdr bytes), ...]``); the latched scenario
once, with the bytes the bag gets: ``view.send(SCENARIO.name, data, start_ns)``. Serialize
when there is a bag OR a view, never twice. Create the view (``FoxgloveView(*endpoint)``, a
context manager) after :func:`edt_sim_ros.foxglove_endpoint.foxglove_endpoint` checked the
option and before the run starts; close it after the bag. ``./edt play`` does this.
"""

import contextlib
import sys
import threading

from rclpy.qos import DurabilityPolicy

from edt_msgs_py.topics import ALL_TOPICS, CLOCK
from edt_sim_ros.bag.definitions import message_definition
from edt_sim_ros.core.errors import InputError

#: Where ``--foxglove`` listens when given bare: the Foxglove app's default connection string.
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
#: Messages queued per client before the SDK drops the oldest (its ``message_backlog_size``).
#: 1024 is the SDK's default, about 100 control periods of one state's ten messages: some 1.3 MB
#: per client at most (a 21-node PoseArray is ~1.2 kB), as the ROS graph's KEEP_LAST 100.
MESSAGE_BACKLOG = 1024
#: The message encoding of every channel: the CDR bytes rclpy serializes (and the bag holds).
MESSAGE_ENCODING = "cdr"
#: How long :meth:`FoxgloveView.close` waits for the SDK's server to stop, s (wall clock)
STOP_TIMEOUT_S = 2.0
SERVER_NAME = "edt_sim"


def is_latched(topic):
    """True if ``topic`` (an :class:`edt_msgs_py.topics.Topic`) is offered TRANSIENT_LOCAL."""
    return topic.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL


class FoxgloveView:
    """A Foxglove WebSocket server advertising the contract's topics; a context manager.

    Parameters
    ----------
    host : str
        Address to listen on (a loopback address: :mod:`edt_sim_ros.foxglove_endpoint`
        checks it), default 127.0.0.1.
    port : int
        TCP port, default 8765; 0: a free port the OS picks (then see :attr:`port`).
    topics : sequence of edt_msgs_py.topics.Topic
        What to advertise, default every topic of the contract.
    message_backlog : int
        Messages queued per client before the oldest is dropped.

    Raises
    ------
    InputError
        If the server cannot listen there (the port is in use, the address is not this
        machine's).

    Examples
    --------
    >>> with FoxgloveView("127.0.0.1", 0) as view:              # doctest: +SKIP
    ...     view.send("/edt/libration", cdr_bytes, log_time_ns=stamp_ns)
    """

    def __init__(self, host=DEFAULT_HOST, port=DEFAULT_PORT, topics=ALL_TOPICS, *,
                 message_backlog=MESSAGE_BACKLOG):
        import foxglove  # the SDK is needed only by a run that asks for the view
        from foxglove import Channel, Schema
        from foxglove.websocket import Capability

        self.errors = 0  #: send() calls that failed (counted, never raised)
        self._lock = threading.Lock()
        self._latched = {}  # topic name -> (cdr bytes, log time ns) of the last message
        self._latched_names = {t.name for t in topics if is_latched(t)}
        self._context = foxglove.Context()  # our own: nothing else logs to this server
        self._channels = {}
        for topic in topics:
            encoding, text = message_definition(topic.type_string)
            self._channels[topic.name] = Channel(
                topic.name, message_encoding=MESSAGE_ENCODING, context=self._context,
                schema=Schema(name=topic.type_string, encoding=encoding,
                              data=text.encode("utf-8")))
        try:
            self._server = foxglove.start_server(
                name=SERVER_NAME, host=host, port=int(port), context=self._context,
                capabilities=[Capability.Time], server_listener=_Listener(self),
                message_backlog_size=int(message_backlog))
        except RuntimeError as error:
            for channel in self._channels.values():
                channel.close()
            raise InputError(f"--foxglove {host}:{port}: cannot listen there ({error}); "
                             "choose a free port on a loopback address") from None
        self.host = host
        self._closed = False

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    @property
    def port(self):
        """The TCP port the server listens on."""
        return self._server.port

    @property
    def url(self):
        """``ws://HOST:PORT`` to open in the Foxglove app."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"ws://{host}:{self.port}"

    @property
    def topics(self):
        """The advertised topic names."""
        return tuple(self._channels)

    def has_subscribers(self, topic_name):
        """True if a client is subscribed to ``topic_name`` (a contract topic's name)."""
        channel = self._channels.get(topic_name)
        return channel is not None and not self._closed and channel.has_sinks()

    def send(self, topic_name, cdr_bytes, log_time_ns):
        """Hand one message to the clients subscribed to ``topic_name``; never raises.

        Parameters
        ----------
        topic_name : str
            A contract topic's name (``/edt/libration``); another name is ignored.
        cdr_bytes : bytes
            The message as serialized for the bag (``rclpy.serialization.serialize_message``).
        log_time_ns : int
            The message's time: the sim time, integer ns.

        Returns
        -------
        bool
            True if it was handed to the SDK (or nobody was subscribed), False if ignored or
            failed (then :attr:`errors` counts it).
        """
        try:
            channel = self._channels.get(topic_name)
            if channel is None or self._closed:
                return False
            if topic_name in self._latched_names:
                with self._lock:
                    self._latched[topic_name] = (bytes(cdr_bytes), int(log_time_ns))
            if topic_name == CLOCK.name:
                self._server.broadcast_time(int(log_time_ns))
            if channel.has_sinks():
                channel.log(bytes(cdr_bytes), log_time=int(log_time_ns))
            return True
        except Exception:  # noqa: BLE001 - a viewer's failure must never stop a run
            self.errors += 1
            return False

    def send_all(self, serialized, log_time_ns):
        """:meth:`send` each of ``serialized``, the loop's state as it goes to the bag.

        Parameters
        ----------
        serialized : iterable of (edt_msgs_py.topics.Topic or str, bytes)
            ``[(topic, cdr bytes), ...]`` (what the closed loop serializes once per state).
        log_time_ns : int
            The state's stamp, ns of sim time.

        Returns
        -------
        int
            How many were handed to the SDK.
        """
        return sum(self.send(getattr(topic, "name", topic), data, log_time_ns)
                   for topic, data in serialized)

    def _resend_latched(self, topic_name):
        """A client subscribed to ``topic_name``: send its latched message again, if any."""
        with self._lock:
            latched = self._latched.get(topic_name)
        if latched is not None and not self._closed:
            try:
                self._channels[topic_name].log(latched[0], log_time=latched[1])
            except Exception:  # noqa: BLE001 - runs on the SDK's thread; never raise there
                self.errors += 1

    def close(self):
        """Stop the server (clients are disconnected) and close the channels; idempotent.

        The SDK's ``stop`` can wait on a client that stopped reading while its socket buffers
        are full (seen on the host's loopback, not in a fresh network namespace, whose buffers
        are smaller): it is given :data:`STOP_TIMEOUT_S` on a thread of its own, then the run
        goes on (counted in :attr:`errors`; the process's exit ends the SDK's threads), so a
        viewer can never keep a finished run from exiting.
        """
        if self._closed:
            return
        self._closed = True
        stopper = threading.Thread(target=self._server.stop, name="foxglove-stop", daemon=True)
        stopper.start()
        stopper.join(STOP_TIMEOUT_S)
        if stopper.is_alive():
            self.errors += 1
            return  # the channels belong to the server that is still stopping
        for channel in self._channels.values():
            channel.close()


@contextlib.contextmanager
def live_view(endpoint):
    """A :class:`FoxgloveView` at ``endpoint`` (``(host, port)``) for a ``with``, its URL on
    stderr; None for no endpoint (a run without ``--foxglove``)."""
    if endpoint is None:
        yield None
        return
    with FoxgloveView(*endpoint) as view:
        print(f"edt: Foxglove WebSocket on {view.url}", file=sys.stderr)
        yield view


class _Listener:
    """The SDK's server listener: re-sends a latched topic to a client that subscribes."""

    def __init__(self, view):
        self._view = view

    def on_subscribe(self, client, channel):
        if channel.topic in self._view._latched_names:
            self._view._resend_latched(channel.topic)

    def on_unsubscribe(self, client, channel):  # the SDK calls it; nothing to do
        return None
