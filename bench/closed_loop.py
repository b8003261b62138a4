"""Benchmark of the closed loop (issue 4): one orbit of ``case1`` through the ROS 2 graph.

The run is ``./edt run case1 --controller on_off --orbits 1 --bag <tmp>/bench.mcap --json``:
the reference system with capture Case 1, ANCF at N = 20 elements, the electrodynamics at
every step, the ``on_off`` controller in its own process, lockstep at the default 1 s control
period and the run recorded to MCAP.  Beside it, the DDS floor measured in the same bench run
(:mod:`bench.dds_floor`: a ping-pong of the same state messages and a Joy answer between two
processes, times the run's number of control periods): issue 15 asks the run to stay within
:data:`LIMIT_FLOOR_RATIO` times it.  It runs through the repository's ``./edt`` in a
subprocess with ``ROS_DOMAIN_ID`` set to a domain no test uses, and the figures are the sim
node's own summary (its wall time starts after the controller connects, so process start-up
and numba loading are not counted).  By default it is a single run (one orbit takes some
15-20 s); set ``RUNS`` for a median.

Run from the repository root: ``python -m bench.closed_loop`` (or through ``python -m
bench.run``).
"""

import json
import os
import statistics
import subprocess
import tempfile
from pathlib import Path

from bench.common import Target
from bench.dds_floor import round_trip_s

EDT = Path(__file__).resolve().parent.parent / "edt"
SCENARIO = "case1"
CONTROLLER = "on_off"
ROS_DOMAIN_ID = "90"  # a domain no test uses, so a running test cannot answer our sim
RUNS = 1  # one orbit is some 15-20 s; the median of a single run is that run
LIMIT_WALL_S = 15.0
LIMIT_REAL_TIME_FACTOR = 370.0
LIMIT_FLOOR_RATIO = 4.0
FLOOR_ROUNDS = 2000
LABEL = (f"closed loop, one orbit of {SCENARIO} (ANCF N=20, ED every step, {CONTROLLER}, "
         "lockstep 1 s, recording)")


def _one_run():
    """Run the closed loop once and return the sim node's summary."""
    env = dict(os.environ, ROS_DOMAIN_ID=ROS_DOMAIN_ID)
    with tempfile.TemporaryDirectory(prefix="edt-bench-") as scratch:
        bag = Path(scratch) / "bench.mcap"
        done = subprocess.run(
            [str(EDT), "run", SCENARIO, "--controller", CONTROLLER, "--orbits", "1",
             "--bag", str(bag), "--json"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"./edt run exited with status {done.returncode}:\n"
                               f"{done.stderr.strip()}")
    for line in reversed(done.stdout.splitlines()):  # the summary is the last JSON line
        if line.startswith("{"):
            return json.loads(line)
    raise RuntimeError(f"./edt run printed no JSON summary:\n{done.stdout.strip()}")


def _median(summaries, key):
    return statistics.median(summary[key] for summary in summaries)


def run():
    """Print the table and return the closed-loop targets."""
    summaries = [_one_run() for _ in range(RUNS)]
    wall_s = _median(summaries, "wall_time_s")
    rtf = _median(summaries, "real_time_factor")
    shares = {part: _median(summaries, f"wall_{part}_s") / wall_s * 100
              for part in ("physics", "ros", "recording")}
    periods = _median(summaries, "commands") + 1  # states sent: one more than applied
    floor_s = round_trip_s(FLOOR_ROUNDS, dict(os.environ, ROS_DOMAIN_ID=ROS_DOMAIN_ID)) * periods
    runs = "a single run" if RUNS == 1 else f"median of {RUNS} runs"
    print(f"One orbit of {SCENARIO}, {CONTROLLER} in its own process, lockstep 1 s, recorded "
          f"to MCAP ({runs}).  ROS = publishing and waiting for the controller.")
    print()
    print("| wall, s | real-time factor | commands | missed | late | physics, % | ROS, % | "
          "recording, % |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| {wall_s:.2f} | {rtf:.0f} | {_median(summaries, 'commands'):.0f} | "
          f"{_median(summaries, 'missed_commands'):.0f} | "
          f"{_median(summaries, 'late_commands'):.0f} | {shares['physics']:.1f} | "
          f"{shares['ros']:.1f} | {shares['recording']:.1f} |")
    print(f"\nDDS floor: {floor_s / periods * 1e6:.0f} us per state-and-answer round "
          f"(python -m bench.dds_floor --ping {FLOOR_ROUNDS}), {floor_s:.2f} s for "
          f"{periods:.0f} control periods; the run is {wall_s / floor_s:.2f} times that.")
    return [
        Target("closed loop through the graph / the DDS floor", wall_s / floor_s, "x",
               LIMIT_FLOOR_RATIO),
        Target(LABEL, wall_s, "s", LIMIT_WALL_S),
        Target("closed loop real-time factor", rtf, "x", LIMIT_REAL_TIME_FACTOR, at_least=True),
    ]


if __name__ == "__main__":
    for target in run():
        print(target.line())
