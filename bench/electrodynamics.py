"""Benchmark of the coupled electrodynamics: one orbit of the reference system with the
Lorentz force recomputed at every RK4 step, and the error of a held force (update period).

Cases: the shipped ``reference`` scenario with ``electro.enabled=true`` (switch closed), ANCF
at N = 20 elements (automatic step, about 0.034 s, so 165,000 OML solves per orbit) and the
dumbbell (1 s step).  Every timed run builds a fresh :class:`Simulation` and times only
``sim.advance(sim.orbital_period_s)``, after a short warm-up that compiles or loads the numba
cache; the reported time is the median over the runs.

The accuracy case runs one orbit of ANCF N = 20 sampled every second (``core.run.run``) with
``electro.update_period_s`` = 0 (every step) and = 1 s (the force held for a second, about 30
steps) and reports the relative difference of the orbit's mean current and of its libration
amplitude (the largest paper angle over the orbit), in percent.

Run from the repository root: ``python -m bench.electrodynamics`` (or through ``python -m
bench.run``).
"""

import statistics
import time

from bench.common import Target
from edt_sim_ros.core.run import run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

SCENARIO = "reference"
ON = ["electro.enabled=true"]
# (label, overrides, timed runs, limit in s per orbit: the budget)
CASES = (
    ("ANCF N = 20", ["model=ancf", "tether.elements=20"], 3, 4.0),
    ("dumbbell", ["model=dumbbell"], 5, 1.0),
)
UPDATE_PERIOD_S = 1.0
LIMIT_ERROR_PERCENT = 1.0


def _orbit_wall_s(overrides, runs):
    Simulation(load(SCENARIO, ON + overrides)).advance(5.0)  # compile or load the cache
    times = []
    steps = 0
    for _ in range(runs):
        sim = Simulation(load(SCENARIO, ON + overrides))
        start = time.perf_counter()
        sim.advance(sim.orbital_period_s)
        times.append(time.perf_counter() - start)
        steps = sim.steps
    return statistics.median(times), steps


def _orbit_summary(update_period_s):
    sim = Simulation(load(SCENARIO, ON + ["model=ancf", "tether.elements=20",
                                          f"electro.update_period_s={update_period_s}"]))
    return run_simulation(sim, sim.orbital_period_s, sample_s=1.0), sim.electro_integrals()


def run():
    """Print the tables and return the electrodynamics targets."""
    targets = []
    print("| case | steps per orbit | wall per orbit, s | us per step |")
    print("|---|---|---|---|")
    for label, overrides, runs, limit in CASES:
        wall_s, steps = _orbit_wall_s(overrides, runs)
        print(f"| {label} | {steps} | {wall_s:.3f} | {wall_s / steps * 1e6:.2f} |")
        targets.append(Target(f"one orbit with electrodynamics every step, {label}", wall_s,
                              "s", limit))
    print()
    every, every_integrals = _orbit_summary(0.0)
    held, held_integrals = _orbit_summary(UPDATE_PERIOD_S)
    print("| ANCF N = 20, one orbit | OML solves | mean current, A | mean force, N | "
          "libration amplitude, deg | wall, s |")
    print("|---|---|---|---|---|---|")
    for label, summary, integrals in (("every step", every, every_integrals),
                                      (f"every {UPDATE_PERIOD_S:g} s", held, held_integrals)):
        print(f"| {label} | {integrals['updates']} | {summary.current_mean_a:.6f} | "
              f"{summary.force_mean_n:.6f} | {summary.libration_deg_max:.4f} | "
              f"{summary.wall_time_s:.2f} |")
    current_error = abs(held.current_mean_a / every.current_mean_a - 1) * 100
    libration_error = abs(held.libration_deg_max / every.libration_deg_max - 1) * 100
    targets.append(Target(f"mean current, update period {UPDATE_PERIOD_S:g} s vs every step",
                          current_error, "%", LIMIT_ERROR_PERCENT))
    targets.append(Target(f"libration amplitude, update period {UPDATE_PERIOD_S:g} s vs every "
                          "step", libration_error, "%", LIMIT_ERROR_PERCENT))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
