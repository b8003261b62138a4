"""Benchmark: what the environment of issue 18 adds to an orbit of the ANCF with
electrodynamics (target <= 20 %).

Issue 18's deorbit scenario (``deorbit2027``: paper Case 1 captured at the sub-satellite, 20
elements, the Lorentz force every step) for one orbit with its full environment (IRI plasma,
NRLMSIS drag, J2, IGRF-14; environment.update_period_s = 1 s, the default) and with MODEL.md's
(``environment.plasma=constant``, ``environment.atmosphere=none``, ``gravity.j2=false``).  The
field stays IGRF-14 in both: IGRF-13 ends at 2025.0 and the epoch is in 2027; the generation
changes the coefficients only, not the kernel.  Two integrators: RK4 at its automatic step
(the target), and generalized-alpha at 1 s with the capture off (reported: it does not yet
get through Case 1's capture within the strain bound, issue 18).

The runs are interleaved, the median of three each, and timed in CPU time of this process
(``time.process_time``; the kernels run on one thread): on the shared two-core machine wall
time mostly measures the other jobs.  The IRI and MSIS grids are computed (or read from the
cache) and the kernels compiled before the clock starts.  Run: ``python -m bench.environment``.
"""

import statistics
import time

from bench.common import Target
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

REPEATS = 3
LIMIT_PERCENT = 20.0  # issue 18
SCENARIO = "deorbit2027"
MODEL_MD = ["environment.plasma=constant", "environment.atmosphere=none", "gravity.j2=false"]
INTEGRATORS = {
    "RK4": ["integrator.method=rk4"],
    "generalized-alpha": ["integrator.method=generalized_alpha", "capture.enabled=false"],
}


def _orbit_cpu_seconds(overrides):
    sim = Simulation(load(SCENARIO, overrides))
    sim.advance(5.0)  # compiles or loads the cache; the capture at t = 0 is behind
    start = time.process_time()
    sim.advance(sim.orbital_period_s)
    return time.process_time() - start


def run():
    """Return the targets: the environment's extra CPU time on one orbit, percent."""
    targets = []
    for name, integrator in INTEGRATORS.items():
        base, full = [], []
        for _ in range(REPEATS):
            base.append(_orbit_cpu_seconds(MODEL_MD + integrator))
            full.append(_orbit_cpu_seconds(integrator))
        base_s, full_s = statistics.median(base), statistics.median(full)
        print(f"one ANCF orbit of {SCENARIO} with electrodynamics, {name}: {base_s:.3f} s "
              f"(MODEL.md environment), {full_s:.3f} s (IRI + MSIS drag + J2), CPU medians of "
              f"{REPEATS}")
        targets.append(Target(f"environment (IRI + MSIS drag + J2) added to an ANCF orbit, {name}",
                              100.0 * (full_s / base_s - 1.0), "%", LIMIT_PERCENT))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
