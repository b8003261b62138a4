"""Benchmark of the bag's chunk size: what a kill -9 can lose against what writing costs.

The sim's own bag of the reference tether (ANCF, 20 elements, electrodynamics on), one state per
control period of 1 s: the messages of 600 states are built once from a real run, then written
with :class:`edt_sim_ros.bag.BagWriter` at each chunk size. A killed writer loses the chunk it
was filling (at most ``chunk size`` bytes of messages: that many states), plus nothing else
(each finished chunk and each Metadata record reaches the OS at once). Smaller chunks compress
worse (zstd per chunk) and cost a little more per message.
Run: ``python -m bench.bag_chunks`` from the repository root.
"""

import tempfile
from pathlib import Path

from bench.common import Target, median_seconds
from edt_msgs_py.topics import SIM_PUBLISHES
from edt_sim_ros.bag import BagWriter
from edt_sim_ros.bag.writer import DEFAULT_CHUNK_SIZE_B
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.loop.sample import sample_of
from edt_sim_ros.nodes.messages import state_messages
from edt_sim_ros.scenarios import load

STATES = 600
CHUNK_SIZES_KIB = (16, 32, 64, 128, 256, 768)
REPEATS = 5
LOSS_LIMIT_STATES = 60  # a kill loses at most a minute of a 1 s control period
COST_LIMIT_US = 60.0  # writing (serialize + chunk + compress) per message, us


def _states():
    """``[[(topic name, message), ...], ...]``: the messages of each state of a real run."""
    sim = Simulation(load("reference"))
    states = []
    for _ in range(STATES):
        states.append([(t.name, m) for t, m in state_messages(sample_of(sim, 1.0))])
        sim.advance(1.0)
    return states


def _write(path, states, chunk_size_b):
    with BagWriter(path, chunk_size_b=chunk_size_b) as bag:
        for topic in SIM_PUBLISHES:
            bag.add_topic(topic.name, topic.type_string, [topic.qos])
        for k, messages in enumerate(states):
            for name, message in messages:
                bag.write(name, message, log_time_ns=(k + 1) * 10**9)


def run():
    """Print a table per chunk size; return the targets of the default chunk size."""
    states = _states()
    messages = sum(len(s) for s in states)
    targets = []
    print(f"{STATES} states of the reference tether (ANCF N = 20), {messages} messages\n")
    print("| chunk KiB | file KiB | zstd ratio | states per chunk (lost at most) "
          "| us per message |")
    print("|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "bench.mcap"
        _write(path, states, 2**40)  # one chunk: the uncompressed size of the messages
        from mcap.reader import make_reader
        with open(path, "rb") as stream:
            (chunk,) = make_reader(stream).get_summary().chunk_indexes
        bytes_per_state = chunk.uncompressed_size / STATES
        for kib in CHUNK_SIZES_KIB:
            seconds = median_seconds(lambda: _write(path, states, kib * 1024), REPEATS)
            with open(path, "rb") as stream:
                chunks = make_reader(stream).get_summary().chunk_indexes
            ratio = sum(c.uncompressed_size for c in chunks) / sum(c.compressed_size
                                                                  for c in chunks)
            lost = kib * 1024 / bytes_per_state
            cost_us = seconds / messages * 1e6
            print(f"| {kib} | {path.stat().st_size / 1024:.0f} | {ratio:.2f} | {lost:.0f} | "
                  f"{cost_us:.1f} |")
            if kib * 1024 == DEFAULT_CHUNK_SIZE_B:
                targets += [Target(f"bag chunk {kib} KiB: states lost at most on a kill", lost,
                                   "states", LOSS_LIMIT_STATES),
                            Target(f"bag chunk {kib} KiB: write cost", cost_us, "us/message",
                                   COST_LIMIT_US)]
    print(f"\n{bytes_per_state:.0f} B of messages per state (uncompressed)\n")
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
