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
and numba loading are not counted).  :data:`RUNS` runs (one orbit takes 6-7 s here),
interleaved with measurements of the floor; the ratio is the median run's over the median
floor.

On a shared machine the wall clock is also other people's work, so the CPU time of the sim and
the controller processes is given beside it (read from ``/proc`` while they run), less that of a
run of one control period (their start-up and shutdown), per control period; and the floor's
two processes' CPU per round.

Run from the repository root: ``python -m bench.closed_loop`` (or through ``python -m
bench.run``).
"""

import json
import os
import statistics
import subprocess
import tempfile
import threading
import time
from pathlib import Path

from bench.common import Target
from bench.dds_floor import process_cpu_s, round_trip_s

EDT = Path(__file__).resolve().parent.parent / "edt"
SCENARIO = "case1"
CONTROLLER = "on_off"
ROS_DOMAIN_ID = "90"  # a domain no test uses, so a running test cannot answer our sim
#: runs of the orbit, interleaved with measurements of the floor (one before the first run and
#: one after each); medians of each.  On a quiet machine within one hour the ratio of one run to
#: one floor moved between 3.4x and 4.4x, and a floor measured right after a run took up to
#: 1.5 times one measured alone (408 against 251-273 us)
RUNS = 3
LIMIT_WALL_S = 15.0
LIMIT_REAL_TIME_FACTOR = 370.0
LIMIT_FLOOR_RATIO = 4.0
FLOOR_ROUNDS = 2000
#: the run's processes (their executables), whose CPU time is measured
PROCESSES = ("sim", "controller")
CPU_POLL_S = 0.02  # how often their CPU time is read while they run; the last read counts
LABEL = (f"closed loop, one orbit of {SCENARIO} (ANCF N=20, ED every step, {CONTROLLER}, "
         "lockstep 1 s, recording)")


def _children(pid):
    """``{executable name: pid}`` of the processes whose parent is ``pid``."""
    found = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat") as stream:
                parent = int(stream.read().rpartition(")")[2].split()[1])
            with open(f"/proc/{entry.name}/cmdline", "rb") as stream:
                argv = stream.read().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
        if parent == pid:
            for arg in argv[:2]:  # the executable, or the script python runs
                name = os.path.basename(arg.decode(errors="replace"))
                if name in PROCESSES:
                    found[name] = int(entry.name)
    return found


class CpuWatch(threading.Thread):
    """Reads the CPU time of ``./edt run``'s sim and controller every CPU_POLL_S while they run;
    :attr:`cpu_s` holds the last value read of each (at most CPU_POLL_S before its exit)."""

    def __init__(self, process):
        super().__init__(daemon=True)
        self.process = process
        self.cpu_s = dict.fromkeys(PROCESSES, 0.0)
        self._pids = {}

    def run(self):
        while self.process.poll() is None:
            if len(self._pids) < len(PROCESSES):
                self._pids.update(_children(self.process.pid))
            for name, pid in self._pids.items():
                try:
                    self.cpu_s[name] = process_cpu_s(pid)
                except (OSError, ValueError):
                    pass  # it has exited: its last value stays
            time.sleep(CPU_POLL_S)


def _one_run(length_args):
    """Run the closed loop once; the sim node's summary and ``{process: CPU seconds}``."""
    env = dict(os.environ, ROS_DOMAIN_ID=ROS_DOMAIN_ID)
    with tempfile.TemporaryDirectory(prefix="edt-bench-") as scratch:
        bag = Path(scratch) / "bench.mcap"
        process = subprocess.Popen(
            [str(EDT), "run", SCENARIO, "--controller", CONTROLLER, *length_args,
             "--bag", str(bag), "--json"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        watch = CpuWatch(process)
        watch.start()
        stdout, stderr = process.communicate()
        watch.join()
        if process.returncode != 0:
            raise RuntimeError(f"./edt run exited with status {process.returncode}:\n"
                               f"{stderr.strip()}")
    for line in reversed(stdout.splitlines()):  # the summary is the last JSON line
        if line.startswith("{"):
            return json.loads(line), watch.cpu_s
    raise RuntimeError(f"./edt run printed no JSON summary:\n{stdout.strip()}")


def _median(summaries, key):
    return statistics.median(summary[key] for summary in summaries)


def run():
    """Print the table and return the closed-loop targets."""
    base, base_cpu = _one_run(["--duration-s", "1"])  # start-up and shutdown: one period
    floor_env = dict(os.environ, ROS_DOMAIN_ID=ROS_DOMAIN_ID)
    runs, floors = [], [round_trip_s(FLOOR_ROUNDS, floor_env)]
    for _ in range(RUNS):  # interleaved: a floor before the first run and after each
        runs.append(_one_run(["--orbits", "1"]))
        floors.append(round_trip_s(FLOOR_ROUNDS, floor_env))
    summaries = [summary for summary, _ in runs]
    wall_s = _median(summaries, "wall_time_s")
    rtf = _median(summaries, "real_time_factor")
    shares = {part: _median(summaries, f"wall_{part}_s") / wall_s * 100
              for part in ("physics", "ros", "recording")}
    periods = _median(summaries, "commands") + 1  # states sent: one more than applied
    loop_periods = periods - (base["commands"] + 1)
    cpu_us = {name: statistics.median(cpu[name] - base_cpu[name] for _, cpu in runs)
              / loop_periods * 1e6 for name in PROCESSES}
    round_s, ping_cpu_s, answer_cpu_s = (statistics.median(floor[k] for floor in floors)
                                         for k in range(3))
    floor_s = round_s * periods
    count = "a single run" if RUNS == 1 else f"median of {RUNS} runs"
    print(f"One orbit of {SCENARIO}, {CONTROLLER} in its own process, lockstep 1 s, recorded "
          f"to MCAP ({count}).  ROS = sampling, encoding, publishing and waiting for the "
          "controller.")
    print()
    print("| wall, s | real-time factor | commands | missed | late | physics, % | ROS, % | "
          "recording, % |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| {wall_s:.2f} | {rtf:.0f} | {_median(summaries, 'commands'):.0f} | "
          f"{_median(summaries, 'missed_commands'):.0f} | "
          f"{_median(summaries, 'late_commands'):.0f} | {shares['physics']:.1f} | "
          f"{shares['ros']:.1f} | {shares['recording']:.1f} |")
    print()
    print("Per control period (the graph run) and per round (the DDS floor, python -m "
          f"bench.dds_floor --ping {FLOOR_ROUNDS}), us; CPU of the graph's processes less that "
          "of a one-period run:")
    print()
    print("| | wall | CPU, sim side | CPU, controller side |")
    print("|---|---:|---:|---:|")
    print(f"| graph run | {wall_s / periods * 1e6:.0f} | {cpu_us['sim']:.0f} | "
          f"{cpu_us['controller']:.0f} |")
    print(f"| DDS floor | {round_s * 1e6:.0f} | {ping_cpu_s * 1e6:.0f} | "
          f"{answer_cpu_s * 1e6:.0f} |")
    print(f"\nDDS floor: {floor_s:.2f} s for {periods:.0f} control periods; the run is "
          f"{wall_s / floor_s:.2f} times that (CPU: "
          f"{(cpu_us['sim'] + cpu_us['controller']) / (ping_cpu_s + answer_cpu_s) / 1e6:.2f} "
          "times).")
    return [
        Target("closed loop through the graph / the DDS floor", wall_s / floor_s, "x",
               LIMIT_FLOOR_RATIO),
        Target(LABEL, wall_s, "s", LIMIT_WALL_S),
        Target("closed loop real-time factor", rtf, "x", LIMIT_REAL_TIME_FACTOR, at_least=True),
    ]


if __name__ == "__main__":
    for target in run():
        print(target.line())
