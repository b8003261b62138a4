"""Benchmark of the live Foxglove view (issue 19): what one orbit's messages cost the run.

A short in-process run of the reference tether (ANCF, 20 elements, ``on_off``, control period
1 s, recorded) gives the real CDR bytes of its states and the run's wall time per state; one
orbit is ``orbital period / 1 s`` states (5,612). Their messages (each state's ten, restamped)
are sent through :class:`edt_sim_ros.nodes.foxglove_view.FoxgloveView`, paced at
:data:`SPEEDUP` times the run's own speed, first with no client, then with one client (a
separate process, so its reading is not counted) subscribed to every topic. The cost is this
process's CPU time while sending (``time.process_time``: the ``send`` calls and the SDK's native
threads that copy and write to the socket), against the run's wall time for one orbit.

Run: ``python -m bench.foxglove_view`` from the repository root (inside ``isolated`` when other
servers may be listening: it binds 127.0.0.1 on a free port).
"""

import asyncio
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import Target
from edt_msgs_py.topics import ALL_TOPICS, SCENARIO
from edt_sim_ros.bag import BagReader
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.nodes.foxglove_view import FoxgloveView
from edt_sim_ros.scenarios import load

SCENARIO_NAME = "reference"
SAMPLE_S = 60.0  # simulated seconds of the run that gives the states (61 states)
CONTROL_PERIOD_S = 1.0
SPEEDUP = 10.0  # the messages are sent 10x faster than the run makes them
LIMIT_PERCENT = 10.0  # issue 19: one client on every topic costs <= 10 % of an orbit
CLIENT_TIMEOUT_S = 60.0


def _sample():
    """(messages of each state: [[(topic, cdr bytes), ...], ...], run wall time per state s)."""
    scenario = load(SCENARIO_NAME)
    with tempfile.TemporaryDirectory(prefix="edt-bench-") as scratch:
        run_in_process(scenario, "on_off", 5.0, CONTROL_PERIOD_S, Path(scratch) / "warm.mcap")
        bag = Path(scratch) / "sample.mcap"
        summary = run_in_process(scenario, "on_off", SAMPLE_S, CONTROL_PERIOD_S, bag)
        states = {}
        with BagReader(bag) as reader:
            for message in reader.messages():
                if message.topic != SCENARIO.name:
                    states.setdefault(message.log_time_ns, []).append(
                        (message.topic, bytes(message.data)))
    per_state_s = summary["wall_time_s"] / len(states)
    return list(states.values()), per_state_s


def _send_orbit(view, states, count, pause_s):
    """Send ``count`` states (cycling through ``states``), one every ``pause_s``; CPU s, wall s
    of the send calls alone. ``view`` None: the same loop without sending (the baseline)."""
    cpu = time.process_time()
    sending = 0.0
    for k in range(count):
        stamp_ns = (k + 1) * int(CONTROL_PERIOD_S * 1e9)
        start = time.perf_counter()
        for topic, data in states[k % len(states)] if view is not None else ():
            view.send(topic, data, stamp_ns)
        sending += time.perf_counter() - start
        time.sleep(pause_s)
    return time.process_time() - cpu, sending


def client_main(url, expected):
    """The client process: subscribe to every advertised channel, read until ``expected``
    messages arrived or the server closed; print the count (JSON)."""
    import websockets

    async def session():
        received = 0
        async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"],
                                      max_size=None) as ws:
            channels = {}
            while len(channels) < len(ALL_TOPICS):
                frame = json.loads(await ws.recv())
                if frame["op"] == "advertise":
                    channels.update({c["topic"]: c["id"] for c in frame["channels"]})
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": k, "channelId": c} for k, c in enumerate(channels.values())]}))
            print(json.dumps({"subscribed": True}), flush=True)
            try:
                while received < expected:
                    frame = await asyncio.wait_for(ws.recv(), CLIENT_TIMEOUT_S)
                    received += isinstance(frame, bytes) and frame[0] == 0x01
            except (asyncio.TimeoutError, websockets.ConnectionClosed):
                pass
        return received

    print(json.dumps({"received": asyncio.run(session())}), flush=True)


def run():
    """Print the measurements; return the target (CPU per orbit with one client, % of the run)."""
    states, per_state_s = _sample()
    per_orbit = round(Simulation(load(SCENARIO_NAME)).orbital_period_s / CONTROL_PERIOD_S)
    run_orbit_s = per_state_s * per_orbit
    messages = sum(len(states[k % len(states)]) for k in range(per_orbit))
    pause_s = per_state_s / SPEEDUP
    print(f"one orbit of {SCENARIO_NAME}: {per_orbit} states, {messages} messages; the run "
          f"in-process takes {run_orbit_s:.1f} s of wall time per orbit "
          f"({per_state_s * 1e3:.2f} ms a state); sent at {SPEEDUP:g}x its speed")
    print()
    baseline_s, _ = _send_orbit(None, states, per_orbit, pause_s)  # the pacing's own CPU
    print(f"CPU s per orbit: this process's, less the {baseline_s:.3f} s the pacing loop costs "
          "alone")
    print()
    print("| clients | CPU s per orbit | % of the run's orbit | send() wall s | received |")
    print("|---:|---:|---:|---:|---:|")
    with FoxgloveView("127.0.0.1", 0) as view:
        cpu_none, wall_none = _send_orbit(view, states, per_orbit, pause_s)
        cpu_none -= baseline_s
        print(f"| 0 | {cpu_none:.3f} | {100 * cpu_none / run_orbit_s:.2f} | {wall_none:.3f} | - |")
        client = subprocess.Popen(
            [sys.executable, "-m", "bench.foxglove_view", "--client", view.url, str(messages)],
            stdout=subprocess.PIPE, text=True)
        try:
            assert json.loads(client.stdout.readline()) == {"subscribed": True}
            deadline = time.monotonic() + CLIENT_TIMEOUT_S
            while not all(view.has_subscribers(t.name) for t in ALL_TOPICS):
                assert time.monotonic() < deadline, "the client did not subscribe"
                time.sleep(0.01)
            cpu_one, wall_one = _send_orbit(view, states, per_orbit, pause_s)
            cpu_one -= baseline_s
            received = json.loads(client.stdout.readline())["received"]
        finally:
            if client.poll() is None:
                client.kill()
            client.wait()
        percent = 100 * cpu_one / run_orbit_s
        print(f"| 1 | {cpu_one:.3f} | {percent:.2f} | {wall_one:.3f} | {received} of "
              f"{messages} |")
    return [Target("foxglove view, one client on every topic: CPU per orbit, % of the run's "
                   "orbit", percent, "%", LIMIT_PERCENT)]


if __name__ == "__main__":
    if sys.argv[1:2] == ["--client"]:
        client_main(sys.argv[2], int(sys.argv[3]))
    else:
        for target in run():
            print(f"- {target.line()}")
