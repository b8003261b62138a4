"""The live Foxglove view (issue 19) against a real WebSocket client, loopback only.

The client is the ``websockets`` package speaking the subprotocol the Foxglove app speaks; its
oracle is the bag of the same run, read with rosbags (messages) and mcap (schemas). Run these
inside ``tools/isolated`` (own network namespace): every server listens on 127.0.0.1, port 0.
"""

import asyncio
import json
import os
import resource
import struct
import subprocess
import time

import pytest
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from conftest import EDT, SWITCHING_LAW_FILE
from test_bag import plain
from test_closed_loop import states_by_topic

from edt_msgs_py.topics import ALL_TOPICS, CLOCK, LIBRATION, SCENARIO, TETHER_NODES
from edt_sim_ros.bag import BagReader
from edt_sim_ros.cli.main import build_parser, main
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.foxglove_endpoint import foxglove_endpoint, split_endpoint
from edt_sim_ros.nodes.foxglove_view import STOP_TIMEOUT_S, FoxgloveView
from edt_sim_ros.scenarios import load

websockets = pytest.importorskip("websockets")

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # binary opcode of a server's message (ws-protocol spec)
TIMEOUT_S = 10.0
STATES = 12  # simulated seconds (control period 1 s) of the recorded run


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """A short recorded run: the scenario, then STATES + 1 states and the commands."""
    path = tmp_path_factory.mktemp("foxglove") / "run.mcap"
    run_in_process(load("reference", ["tether.elements=4"]), "on_off", float(STATES), 1.0, path)
    return path


def bag_messages(path):
    """``[(topic, log time ns, cdr bytes), ...]`` of the bag, in log-time order."""
    with BagReader(path) as reader:
        return [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages()]


async def handshake(url, **connect_options):
    """Connect; return (connection, server info, {topic: advertised channel})."""
    ws = await websockets.connect(url, subprotocols=[SUBPROTOCOL], **connect_options)
    assert ws.subprotocol == SUBPROTOCOL
    info, channels = None, {}
    while info is None or len(channels) < len(ALL_TOPICS):
        frame = json.loads(await asyncio.wait_for(ws.recv(), TIMEOUT_S))
        if frame["op"] == "serverInfo":
            info = frame
        elif frame["op"] == "advertise":
            channels.update({c["topic"]: c for c in frame["channels"]})
    return ws, info, channels


async def subscribe(ws, channels, topics):
    """Subscribe to ``topics``; return {subscription id: topic}."""
    ids = {k + 1: name for k, name in enumerate(topics)}
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": k, "channelId": channels[name]["id"]} for k, name in ids.items()]}))
    return ids


async def receive(ws, ids, count):
    """The first ``count`` message-data frames: ``[(topic, log time ns, payload), ...]``."""
    got = []
    while len(got) < count:
        frame = await asyncio.wait_for(ws.recv(), TIMEOUT_S)
        if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
            subscription, log_time_ns = struct.unpack_from("<IQ", frame, 1)
            got.append((ids[subscription], log_time_ns, frame[13:]))
    return got


async def until(condition):
    deadline = time.monotonic() + TIMEOUT_S
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        await asyncio.sleep(0.01)


def feed(view, messages):
    for topic, log_time_ns, data in messages:
        assert view.send(topic, data, log_time_ns)


def test_a_client_gets_the_advertisement_and_the_bags_messages_for_the_same_stamps(bag):
    messages = bag_messages(bag)
    wanted = (LIBRATION.name, TETHER_NODES.name)
    expected = [m for m in messages if m[0] in wanted]
    assert len(expected) == 2 * (STATES + 1)

    async def session(view):
        ws, info, channels = await handshake(view.url)
        ids = await subscribe(ws, channels, wanted)
        await until(lambda: all(view.has_subscribers(name) for name in wanted))
        await asyncio.to_thread(feed, view, messages)  # the loop keeps reading meanwhile
        got = await receive(ws, ids, len(expected))
        await ws.close()
        return info, channels, got

    with FoxgloveView("127.0.0.1", 0) as view:
        info, channels, got = asyncio.run(session(view))

    assert info["name"] == "edt_sim" and "time" in info["capabilities"]
    with open(bag, "rb") as stream:  # the bag's own schemas are the oracle of the advertised
        summary = make_reader(stream).get_summary()
    bag_schemas = {s.name: (s.encoding, s.data.decode()) for s in summary.schemas.values()}
    assert set(channels) == {t.name for t in ALL_TOPICS}
    for topic in ALL_TOPICS:
        channel = channels[topic.name]
        assert channel["encoding"] == "cdr" and channel["schemaName"] == topic.type_string
        if topic.type_string in bag_schemas:
            assert (channel["schemaEncoding"], channel["schema"]) == \
                bag_schemas[topic.type_string], topic.name
        else:  # a type this run did not record (/diagnostics): still a full ros2msg text
            assert channel["schemaEncoding"] == "ros2msg" and "MSG: " in channel["schema"]

    assert [(t, s) for t, s, _ in got] == [(t, s) for t, s, _ in expected]
    with AnyReader([bag]) as reader:  # rosbags' CDR deserializer, typed from the bag
        types = {c.topic: c.msgtype for c in reader.connections}
        recorded = {(c.topic, t): reader.deserialize(raw, c.msgtype)
                    for c, t, raw in reader.messages() if c.topic in wanted}
        for topic, stamp_ns, payload in got:
            message = reader.deserialize(payload, types[topic])
            assert message == recorded[(topic, stamp_ns)]
            assert message.header.stamp.sec * 10**9 + message.header.stamp.nanosec == stamp_ns
            # what the app does: decode with nothing but the advertised schema (mcap_ros2)
            channel = channels[topic]
            schema = Schema(id=1, name=channel["schemaName"], encoding=channel["schemaEncoding"],
                            data=channel["schema"].encode())
            assert plain(DecoderFactory().decoder_for("cdr", schema)(payload)) == plain(message)


def test_a_client_that_connects_late_still_gets_the_latched_scenario(bag):
    messages = bag_messages(bag)
    assert messages[0][0] == SCENARIO.name

    async def late_client(view):
        ws, _, channels = await handshake(view.url)
        ids = await subscribe(ws, channels, [SCENARIO.name])
        got = await receive(ws, ids, 1)
        await ws.close()
        return got

    with FoxgloveView("127.0.0.1", 0) as view:
        feed(view, messages)  # the whole run went by before anyone connected
        (got,) = asyncio.run(late_client(view))
    assert got == messages[0]  # the scenario, its time and its bytes


def _rss_mb():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() / 2**20


def test_a_client_that_never_reads_does_not_slow_or_stop_the_run(bag):
    states = [m for m in bag_messages(bag) if m[0] != SCENARIO.name]
    # the run's states, then 50,000 PoseArrays of the size of the reference tether's (21 nodes,
    # 1204 B): 60 MB, far more than a client's queue and the socket's buffers together
    flood = states + [(TETHER_NODES.name, 10**12 + k, bytes(1204)) for k in range(50_000)]
    wanted = [t.name for t in ALL_TOPICS]

    def timed_feed(view):
        start = time.perf_counter()
        feed(view, flood)
        return time.perf_counter() - start

    async def stuck_client(view):
        # max_queue=1, and never a recv(): the client stops reading its socket at once
        ws, _, channels = await handshake(view.url, max_queue=1)
        await subscribe(ws, channels, wanted)
        await until(lambda: all(view.has_subscribers(name) for name in wanted))
        rss_before = _rss_mb()
        seconds = await asyncio.to_thread(timed_feed, view)
        rss_growth = _rss_mb() - rss_before
        # the run goes on: a second client still gets what is sent after the flood
        ws2, _, channels2 = await handshake(view.url)
        ids = await subscribe(ws2, channels2, [LIBRATION.name])
        # the stuck client's subscription already makes has_subscribers true, so the second
        # client's is not seen from here: send until it arrives (at most TIMEOUT_S)
        arrived = asyncio.ensure_future(receive(ws2, ids, 1))
        while not arrived.done():
            view.send(LIBRATION.name, b"\x00\x01\x00\x00", 42)
            await asyncio.sleep(0.05)
        (after,) = arrived.result()
        await ws2.close()
        ws.transport.abort()  # a client that vanishes
        return seconds, rss_growth, after

    with FoxgloveView("127.0.0.1", 0) as view:
        alone_s = timed_feed(view)  # nobody subscribed
        seconds, rss_growth, after = asyncio.run(stuck_client(view))
        assert view.errors == 0
    print(f"flood {len(flood)} messages: {seconds:.3f} s with a stuck client, {alone_s:.3f} s "
          f"alone, RSS +{rss_growth:.1f} MB")
    assert after == (LIBRATION.name, 42, b"\x00\x01\x00\x00")
    # bounded time: a few us a message (the queue copies), far from waiting on the client
    assert seconds < 5.0 + 10 * alone_s, (seconds, alone_s)
    # bounded memory: one client's queue (1024 messages), not the flood's 60 MB
    assert rss_growth < 30, rss_growth


def test_a_client_still_connected_and_not_reading_does_not_keep_the_run_from_ending():
    """The SDK's server stop waits about 50 s on a client that is still connected with unread
    data (measured on this machine's loopback); the view gives it STOP_TIMEOUT_S, so a run ends
    when it is done whatever its viewers do."""
    async def stuck_at_the_end():
        view = FoxgloveView("127.0.0.1", 0)
        ws, _, channels = await handshake(view.url, max_queue=1)
        await subscribe(ws, channels, [TETHER_NODES.name])
        await until(lambda: view.has_subscribers(TETHER_NODES.name))
        await asyncio.to_thread(feed, view, [(TETHER_NODES.name, 10**12 + k, bytes(1204))
                                             for k in range(50_000)])
        start = time.perf_counter()
        await asyncio.to_thread(view.close)  # the client is still there, its socket full
        seconds = time.perf_counter() - start
        ws.transport.abort()
        return seconds

    assert asyncio.run(stuck_at_the_end()) < STOP_TIMEOUT_S + 1.0


def test_send_all_takes_the_loops_serialized_state_of_topics_and_bytes():
    state = [(CLOCK, b"\x00\x01\x00\x00" + bytes(8)), (LIBRATION, b"\x00\x01\x00\x00" + bytes(48))]

    async def client(view):
        ws, _, channels = await handshake(view.url)
        ids = await subscribe(ws, channels, [LIBRATION.name])
        await until(lambda: view.has_subscribers(LIBRATION.name))
        assert view.send_all(state, 7 * 10**9) == 2
        got = await receive(ws, ids, 1)
        await ws.close()
        return got

    with FoxgloveView("127.0.0.1", 0) as view:
        assert asyncio.run(client(view)) == [(LIBRATION.name, 7 * 10**9, state[1][1])]


def test_send_never_raises_into_the_run():
    with FoxgloveView("127.0.0.1", 0) as view:
        assert view.send("/not/a/contract/topic", b"", 0) is False
        assert view.send(LIBRATION, b"", 0) is False  # a Topic, not its name: unhashable
        assert view.send(CLOCK.name, b"\x00\x01\x00\x00", -1) is False  # a bad time
        assert view.errors == 2
    assert view.send(LIBRATION.name, b"\x00\x01\x00\x00", 1) is False  # after close


# --- --foxglove [HOST:]PORT ---------------------------------------------------------------------

@pytest.mark.parametrize("text, endpoint", [
    ("127.0.0.1:8765", ("127.0.0.1", 8765)), ("8765", ("127.0.0.1", 8765)),
    ("localhost:0", ("localhost", 0)), ("[::1]:9000", ("::1", 9000)), (":80", ("127.0.0.1", 80)),
])
def test_the_option_is_host_and_port(text, endpoint):
    assert split_endpoint(text) == endpoint


def _edt_play(capsys, *args):
    status = main(["play", "no-such-bag.mcap", *args])
    return status, capsys.readouterr().err.splitlines()


def test_a_port_in_use_is_one_line_and_exit_2_before_anything_runs(capsys):
    with FoxgloveView("127.0.0.1", 0) as busy:
        port = busy.port
        status, lines = _edt_play(capsys, "--foxglove", f"127.0.0.1:{port}")
    assert status == 2 and len(lines) == 1  # the bag is not even looked at
    assert lines[0] == (f"edt play: error: --foxglove '127.0.0.1:{port}': port {port} "
                        "on 127.0.0.1 is in use; choose another port, or 0 for a free one")


@pytest.mark.parametrize("text", ["0.0.0.0:8765", "192.0.2.7:8765", "example.com:8765",
                                  "[::]:8765", "8765x", "127.0.0.1:70000", "::1:8765"])
def test_a_host_that_is_not_local_or_a_bad_value_is_one_line_and_exit_2(capsys, text):
    status, lines = _edt_play(capsys, "--foxglove", text)
    assert status == 2 and len(lines) == 1
    assert lines[0].startswith(f"edt play: error: --foxglove {text!r}: ")
    assert "127.0.0.1" in lines[0]  # and what is allowed


def test_a_bare_option_is_the_apps_default_and_is_checked_too():
    args = build_parser("play").parse_args(["play", "b.mcap", "--foxglove"])
    assert args.foxglove == "127.0.0.1:8765"
    assert build_parser("play").parse_args(["play", "b.mcap"]).foxglove is None
    assert foxglove_endpoint("localhost:0") == ("127.0.0.1", 0)
    with pytest.raises(InputError, match="not local"):
        foxglove_endpoint("10.1.2.3:0")


# --- ./edt play --foxglove: the whole path ------------------------------------------------------

def test_edt_play_serves_the_bag_live_with_the_scenario_and_the_clock(bag, tmp_path):
    messages = bag_messages(bag)
    env = dict(os.environ, PYTHONUNBUFFERED="1", ROS_LOG_DIR=str(tmp_path / "ros_log"),
               ROS_DOMAIN_ID="201")  # a domain no other test uses
    play = subprocess.Popen([EDT, "play", str(bag), "--rate", "2", "--foxglove", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        first = play.stdout.readline()  # "play: Foxglove WebSocket on ws://127.0.0.1:PORT"
        assert first.startswith("play: Foxglove WebSocket on ws://127.0.0.1:"), first
        url = first.split()[-1]

        async def client():
            ws, _, channels = await handshake(url)
            ids = await subscribe(ws, channels, [SCENARIO.name, CLOCK.name])
            got = await receive(ws, ids, 4)  # the scenario (latched) and three ticks
            await ws.close()
            return got

        got = asyncio.run(client())
        out, err = play.communicate(timeout=60)
    finally:
        if play.poll() is None:
            play.kill()
            play.wait()
    assert play.returncode == 0, err
    assert (SCENARIO.name, messages[0][1], messages[0][2]) in got
    recorded_clock = {(t, s, d) for t, s, d in messages if t == CLOCK.name}
    ticks = [m for m in got if m[0] == CLOCK.name]
    assert len(ticks) >= 3 and set(ticks) <= recorded_clock  # the bag's own /clock bytes


def run_with_and_without_the_view(tmp_path, verb, *extra, env=None):
    """The same run twice, once with ``--foxglove 127.0.0.1:0``: both bags, and the second run's
    stderr."""
    law = f"{SWITCHING_LAW_FILE}:EveryFewPeriods"
    common = ["reference", "--set", "tether.elements=4", "--controller", law,
              "--duration-s", "30", *extra]
    runs = []
    for name, view in (("plain", []), ("viewed", ["--foxglove", "127.0.0.1:0"])):
        bag = tmp_path / f"{name}.mcap"
        done = subprocess.run([EDT, verb, *common, "--bag", str(bag), *view], env=env,
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        runs.append((bag, done.stderr))
    return runs


def test_simulate_with_the_view_records_the_same_bag_bit_for_bit(tmp_path):
    (plain_bag, _), (viewed_bag, stderr) = run_with_and_without_the_view(tmp_path, "simulate")
    assert "Foxglove WebSocket on ws://127.0.0.1:" in stderr
    # it observes, never steers: every message decoded bit for bit (CDR's padding bytes are not
    # initialised by the serializer, so the raw bytes of equal messages may differ)
    assert states_by_topic(viewed_bag) == states_by_topic(plain_bag)
    assert sum(map(len, states_by_topic(plain_bag).values())) > 30 * 10  # every state, command


@pytest.mark.graph
def test_run_through_the_graph_with_the_view_records_the_same_bag_bit_for_bit(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID="198")  # this test's own
    (plain_bag, _), (viewed_bag, stderr) = run_with_and_without_the_view(tmp_path, "run",
                                                                          env=env)
    assert "Foxglove WebSocket on ws://127.0.0.1:" in stderr
    assert states_by_topic(viewed_bag) == states_by_topic(plain_bag)


def test_simulate_without_a_controller_refuses_the_view_in_one_line():
    done = subprocess.run([EDT, "simulate", "reference", "--foxglove"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0, done.stderr
    assert "--foxglove needs --controller" in done.stderr
