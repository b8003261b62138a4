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

Each integrator is measured with the environment held for the default
``environment.update_period_s`` (1 s: generalized-alpha's whole step, so every step pays the IRI
refresh of 20 midpoints and the drag, ~20 us) and for 10 s (an option: within 3e-3 of the
every-step refresh in an orbit's mean current and works, tests/test_environment_period.py).

What the comparison with MODEL.md's environment also holds (printed, not a target): IRI's plasma
is denser than MODEL.md's 1e11 m^-3 (about 4e11 m^-3 along this orbit), so the current and the
Lorentz force are larger and every OML solve takes more shots and every step more Newton
iterations; the run with the constant plasma at IRI's orbit-mean density separates that cost of
the physics from the cost of evaluating the environment.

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
PERIODS_S = (1.0, 10.0)  # environment.update_period_s: the default, and the 10 s option
IRI_MEAN_DENSITY_M3 = 4.0e11  # IRI's N_e at the tether, mean over the first orbit (3.99e11)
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
    same_density = MODEL_MD + [f"electro.electron_density_m3={IRI_MEAN_DENSITY_M3!r}"]
    for name, integrator in INTEGRATORS.items():
        cases = {"base": MODEL_MD + integrator, "dense": same_density + integrator}
        for period_s in PERIODS_S:
            cases[period_s] = integrator + [f"environment.update_period_s={period_s!r}"]
        times = {case: [] for case in cases}
        for _ in range(REPEATS):
            for case, overrides in cases.items():
                times[case].append(_orbit_cpu_seconds(overrides))
        median = {case: statistics.median(values) for case, values in times.items()}
        base_s = median["base"]
        print(f"one ANCF orbit of {SCENARIO} with electrodynamics, {name}, CPU medians of "
              f"{REPEATS}: {base_s:.3f} s (MODEL.md environment), {median['dense']:.3f} s "
              f"(the same, N_e = {IRI_MEAN_DENSITY_M3:.3g} m^-3), "
              + ", ".join(f"{median[period_s]:.3f} s (IRI + MSIS drag + J2, held {period_s:g} s)"
                          for period_s in PERIODS_S))
        for period_s in PERIODS_S:
            full_s = median[period_s]
            print(f"  held {period_s:g} s: {100.0 * (full_s / median['dense'] - 1.0):.1f} % over "
                  f"the constant plasma of IRI's mean density (not a target)")
            targets.append(Target(
                f"environment (IRI + MSIS drag + J2, held {period_s:g} s) added to an ANCF "
                f"orbit, {name}", 100.0 * (full_s / base_s - 1.0), "%", LIMIT_PERCENT))
    return targets

if __name__ == "__main__":
    for target in run():
        print(target.line())
