"""Benchmark of the mechanics alone: wall time of one orbit, ANCF at N = 10..100 and the dumbbell.

Each case is the shipped ``reference`` scenario with ``tether.elements=N`` (or
``model=dumbbell``), the automatic step, no electrodynamics (zero nodal forces).  Every timed
run builds a fresh :class:`Simulation` and times only ``sim.advance(sim.orbital_period_s)``;
the kernels are compiled (or loaded from the numba cache) by a short warm-up first.  The
reported wall time is the median over the runs; the cost per step is that median divided by
the number of steps.  The exponent p of cost per step ~ N^p is a least-squares fit in log-log
over the ANCF cases.

Run from the repository root: ``python -m bench.mechanics`` (or through ``python -m bench.run``).
"""

import statistics
import time
from dataclasses import dataclass

import numpy as np

from bench.common import Target
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

SCENARIO = "reference"
# (model, elements or None for the dumbbell, timed runs)
CASES = (
    ("ancf", 10, 5),
    ("ancf", 20, 5),
    ("ancf", 50, 3),
    ("ancf", 100, 3),
    ("dumbbell", None, 5),
)
LIMIT_ANCF_20_S = 1.0
LIMIT_DUMBBELL_S = 0.2
LIMIT_EXPONENT = 1.15  # cost per step linear in N


@dataclass(frozen=True)
class Row:
    """One measured case."""

    model: str
    elements: int | None  # None for the dumbbell
    runs: int
    steps: int
    step_s: float
    wall_s: float  # median over the runs
    spread_s: tuple  # (min, max) over the runs

    @property
    def us_per_step(self):
        return self.wall_s / self.steps * 1e6


def _overrides(model, elements):
    mechanics = ["electro.enabled=false"]  # the shipped reference couples the Lorentz force
    if model == "dumbbell":
        return mechanics + ["model=dumbbell"]
    return mechanics + [f"model={model}", f"tether.elements={elements}"]


def _warm_up():
    """Compile the kernels (or load them from the numba cache) on two tiny runs."""
    for model, elements in (("ancf", 4), ("dumbbell", None)):
        Simulation(load(SCENARIO, _overrides(model, elements))).advance(1.0)


def measure_case(model, elements, runs):
    """Time ``runs`` one-orbit advances of fresh simulations; construction is not timed."""
    scenario = load(SCENARIO, _overrides(model, elements))
    times = []
    steps = set()
    for _ in range(runs):
        sim = Simulation(scenario)
        period_s = sim.orbital_period_s
        start = time.perf_counter()
        sim.advance(period_s)
        times.append(time.perf_counter() - start)
        steps.add(sim.steps)
    if len(steps) != 1:
        raise RuntimeError(f"{model} N={elements}: step count changed between runs: {steps}")
    return Row(model, elements, runs, steps.pop(), sim.max_step_s, statistics.median(times),
               (min(times), max(times)))


HEADER = ("| model    |   N |     steps | step (s)  | wall time (s) | min-max (s)     | us/step |\n"
          "|----------|----:|----------:|-----------|--------------:|-----------------|--------:|")


def format_row(row):
    n = "-" if row.elements is None else str(row.elements)
    spread = f"{row.spread_s[0]:.3f}-{row.spread_s[1]:.3f}"
    return (f"| {row.model:<8} | {n:>3} | {row.steps:>9,} | {row.step_s:<9.3g} | "
            f"{row.wall_s:>13.3f} | {spread:<15} | {row.us_per_step:>7.2f} |")


def fit_exponent(rows):
    """Least-squares slope p of log(cost per step) against log(N) over the ANCF rows."""
    ancf = [row for row in rows if row.elements is not None]
    log_n = np.log([row.elements for row in ancf])
    log_cost = np.log([row.us_per_step for row in ancf])
    slope, _ = np.polyfit(log_n, log_cost, 1)
    return float(slope)


def table(rows):
    """The markdown table of ``rows``, with the fitted exponent under it."""
    lines = [HEADER] + [format_row(row) for row in rows]
    ancf = [row for row in rows if row.elements is not None]
    if len(ancf) >= 2:
        lines.append("")
        lines.append(f"cost per step ~ N^p, least squares in log-log over N = "
                     f"{', '.join(str(row.elements) for row in ancf)}: p = {fit_exponent(rows):.3f}")
    return "\n".join(lines)


def measure(show=print):
    """Measure every case; with ``show``, print the table row by row as the cases finish."""
    _warm_up()
    if show:
        show(HEADER)
    rows = []
    for model, elements, runs in CASES:
        row = measure_case(model, elements, runs)
        rows.append(row)
        if show:
            show(format_row(row))
    return rows


def targets(rows):
    by_case = {(row.model, row.elements): row for row in rows}
    p = fit_exponent(rows)
    ancf_n = [row.elements for row in rows if row.elements is not None]
    return [
        Target("ANCF N=20, one orbit", by_case[("ancf", 20)].wall_s, "s", LIMIT_ANCF_20_S),
        Target("dumbbell, one orbit", by_case[("dumbbell", None)].wall_s, "s", LIMIT_DUMBBELL_S),
        Target(f"cost per step ~ N^p, fitted exponent p (ANCF, N = {min(ancf_n)}-{max(ancf_n)})",
               p, "", LIMIT_EXPONENT),
    ]


def run(show=print):
    """Measure, print the table (unless ``show`` is None) and return the targets."""
    rows = measure(show)
    if show:
        ancf_n = ", ".join(str(row.elements) for row in rows if row.elements is not None)
        show("")
        show("wall time: median over the runs (" +
             ", ".join(f"{'dumbbell' if n is None else f'N={n}'}: {runs}" for _, n, runs in CASES) +
             "), advance() only, a fresh Simulation per run")
        show(f"cost per step ~ N^p, least squares in log-log over N = {ancf_n}: "
             f"p = {fit_exponent(rows):.3f}")
    return targets(rows)


if __name__ == "__main__":
    results = run()
    print()
    for target in results:
        print(target.line())
