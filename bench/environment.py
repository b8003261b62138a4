"""Benchmark: what the environment of issue 18 adds to an orbit of the ANCF with
electrodynamics (target <= 20 %).

The reference ANCF tether (20 elements, RK4 at its automatic step, the Lorentz force every
step) at i = 0.9 rad for one orbit, with MODEL.md's environment (constant N_e, no drag, no
J2) and with IRI + NRLMSIS drag + J2 (environment.update_period_s = 1 s, the default), the
runs interleaved, the fastest of three each.  The IRI and MSIS grids are computed (or read
from the cache) before the clock starts.  Run: ``python -m bench.environment``.
"""

import time

from bench.common import Target
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

REPEATS = 3
LIMIT_PERCENT = 20.0  # issue 18
BASE = ["orbit.inclination_rad=0.9"]
FULL = BASE + ["environment.plasma=iri", "environment.atmosphere=msis", "gravity.j2=true"]


def _orbit_seconds(overrides):
    sim = Simulation(load("reference", overrides))
    sim.advance(5.0)  # compiles or loads the cache
    start = time.perf_counter()
    sim.advance(sim.orbital_period_s)
    return time.perf_counter() - start


def run():
    """Return the target: the environment's extra wall time on one orbit, percent."""
    base, full = [], []
    for _ in range(REPEATS):
        base.append(_orbit_seconds(BASE))
        full.append(_orbit_seconds(FULL))
    print(f"one ANCF orbit with electrodynamics: {min(base):.2f} s (MODEL.md environment), "
          f"{min(full):.2f} s (IRI + MSIS drag + J2)")
    return [Target("environment (IRI + MSIS drag + J2) added to an ANCF orbit",
                   100.0 * (min(full) / min(base) - 1.0), "%", LIMIT_PERCENT)]


if __name__ == "__main__":
    for target in run():
        print(target.line())
