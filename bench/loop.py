"""Benchmark of what a run costs outside the physics: the in-process loop and ``simulate``.

Every figure is measured through the entry users run, ``./edt simulate ... --json`` called as
the CLI's ``main`` in this process (the summary's ``wall_time_s``: the run itself, without
Python's start-up and numba's cache loading), beside the kernel's time for the same run (a
fresh :class:`Simulation`, ``advance`` over the whole run in one call).  Medians of
:data:`RUNS` runs, after one warm-up run each.

- The in-process closed loop (``--controller energy_rate``, 1 s control period), one orbit of
  Case 1 captured at the main satellite: the dumbbell, ANCF with generalized-alpha, and ANCF
  with RK4 against the same run with ``--switch on`` and no controller.
- ``./edt simulate`` without a controller against the kernel: the dumbbell with the Lorentz
  force, and generalized-alpha mechanics sampled every 10 s.

Run from the repository root: ``python -m bench.loop`` (or through ``python -m bench.run``).
"""

import contextlib
import io
import json
import statistics
import time

from bench.common import Target
from edt_sim_ros.cli.main import main as edt
from edt_sim_ros.cli.options import scenario_overrides
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

RUNS = 3
CASE1 = ["case1", "--set", "capture.node=main", "--orbits", "1"]
LOOP = ["--controller", "energy_rate", "--control-period-s", "1"]
#: (label, ./edt simulate arguments, limit: seconds, or a ratio to the run named after it)
LOOP_CASES = (
    ("in-process loop, energy_rate, dumbbell", CASE1 + ["--model", "dumbbell"] + LOOP, 0.5),
    ("in-process loop, energy_rate, ANCF generalized-alpha",
     CASE1 + ["--model", "ancf", "--set", "integrator.method=generalized_alpha"] + LOOP, 0.6),
)
RK4_LOOP = CASE1 + ["--model", "ancf"] + LOOP
RK4_OPEN = CASE1 + ["--model", "ancf", "--switch", "on"]
LIMIT_RK4_RATIO = 1.3
RK4_PAIRS = 5
#: (label, ./edt simulate arguments) of runs without a controller, against the kernel
SIMULATE_CASES = (
    ("simulate, dumbbell with electrodynamics", CASE1 + ["--model", "dumbbell", "--switch", "on"]),
    ("simulate, generalized-alpha mechanics, sampled every 10 s",
     ["reference", "--set", "integrator.method=generalized_alpha", "--set",
      "electro.enabled=false", "--sample-s", "10"]),
)
LIMIT_SIMULATE_RATIO = 1.5


def simulate(args):
    """The summary dict of ``./edt simulate ARGS --json``, run as the CLI's ``main``."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = edt(["simulate", *args, "--json"])
    if status != 0:
        raise RuntimeError(f"./edt simulate {' '.join(args)} exited with status {status}")
    return json.loads(out.getvalue().splitlines()[-1])


def _median_run(summaries):
    """The summary of the run with the median ``wall_time_s``."""
    ordered = sorted(summaries, key=lambda summary: summary["wall_time_s"])
    return ordered[len(ordered) // 2]


def median_summary(args):
    """The summary of the run with the median ``wall_time_s`` of :data:`RUNS` (after a warm-up)."""
    simulate(args)
    return _median_run([simulate(args) for _ in range(RUNS)])


def rk4_pairs():
    """The ANCF RK4 loop against the same run with ``--switch on``, :data:`RK4_PAIRS` times one
    right after the other (after a warm-up of each): the median summary of each and the median
    of the pairs' ratios of wall time (the machine's speed drifts between runs minutes apart,
    and each pair sees the same)."""
    simulate(RK4_LOOP)
    simulate(RK4_OPEN)
    pairs = [(simulate(RK4_LOOP), simulate(RK4_OPEN)) for _ in range(RK4_PAIRS)]
    ratios = [loop["wall_time_s"] / open_run["wall_time_s"] for loop, open_run in pairs]
    print(f"ANCF RK4, loop / --switch on, pair by pair: "
          f"{', '.join(f'{ratio:.3f}' for ratio in ratios)}\n")
    ratio = statistics.median(ratios)
    return (_median_run([loop for loop, _ in pairs]),
            _median_run([open_run for _, open_run in pairs]), ratio)


def kernel_s(args):
    """Median wall time of the kernel for the run of ``./edt simulate ARGS``: a fresh simulation
    of the same scenario, ``advance`` over the same duration in one call."""
    from edt_sim_ros.cli.main import build_parser

    parsed = build_parser("simulate").parse_args(["simulate", *args])
    overrides = scenario_overrides(parsed)
    if parsed.switch:
        overrides.append(f"electro.switch={'true' if parsed.switch == 'on' else 'false'}")
    scenario = load(parsed.scenario, overrides)
    times = []
    for _ in range(RUNS + 1):
        sim = Simulation(scenario)
        duration = parsed.duration_s or (parsed.orbits or 1.0) * sim.orbital_period_s
        start = time.perf_counter()
        sim.advance(duration)
        times.append(time.perf_counter() - start)
    return statistics.median(times[1:])


def _row(label, summary, kernel):
    physics = summary.get("wall_physics_s")
    print(f"| {label} | {summary['wall_time_s']:.3f} | "
          f"{'' if physics is None else f'{physics:.3f}'} | {kernel:.3f} | "
          f"{summary['wall_time_s'] / kernel:.2f} | {summary['steps']} |")


def run():
    """Print the table and return the targets."""
    targets = []
    print(f"One orbit unless said; median of {RUNS} runs; wall = the summary's wall_time_s, "
          "physics = its wall_physics_s (time in sim.advance), kernel = one advance over the "
          "whole run, fresh simulation.\n")
    print("| run | wall, s | physics, s | kernel, s | wall / kernel | steps |")
    print("|---|---|---|---|---|---|")
    for label, args, limit in LOOP_CASES:
        summary = median_summary(args)
        _row(label, summary, kernel_s(args[:-len(LOOP)] + ["--switch", "on"]))
        targets.append(Target(f"{label}, one orbit", summary["wall_time_s"], "s", limit))
    loop, open_run, ratio = rk4_pairs()
    kernel = kernel_s(RK4_OPEN)
    _row("in-process loop, energy_rate, ANCF RK4", loop, kernel)
    _row("simulate --switch on (no controller), ANCF RK4", open_run, kernel)
    targets.append(Target(f"in-process loop, energy_rate, ANCF RK4 / the same run with --switch "
                          f"on and no controller (median of {RK4_PAIRS} back-to-back pairs)",
                          ratio, "x", LIMIT_RK4_RATIO))
    for label, args in SIMULATE_CASES:
        summary, kernel = median_summary(args), kernel_s(args)
        _row(label, summary, kernel)
        targets.append(Target(f"{label} / its kernel", summary["wall_time_s"] / kernel, "x",
                              LIMIT_SIMULATE_RATIO))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
