"""The convergence study behind the default N and step (README "Convergence").

Case 1 captured at the main satellite (a libration of a few degrees; at the sub-satellite the
system tumbles), 4000 s: the libration amplitude at N = 5, 10, 20, 40, 80 elements with the
automatic step, and at the default N with half the step.  Run: ``python -m bench.convergence``.
"""

from bench.common import Target
from edt_sim_ros.core.run import run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

CASE = ["electro.enabled=false", "capture.node=main"]  # the mechanics alone
DURATION_S = 4000.0


def amplitude_deg(overrides):
    sim = Simulation(load("case1", CASE + overrides))
    return run_simulation(sim, DURATION_S, 2.0).libration_deg_max, sim.max_step_s


def run():
    default_n = Simulation(load("case1")).scenario.tether.elements
    rows = [(n, *amplitude_deg([f"tether.elements={n}"])) for n in (5, 10, 20, 40, 80)]
    finest = rows[-1][1]
    print("| N | step (s) | libration amplitude (deg) | change vs N=80 |")
    print("|---|---|---|---|")
    for n, amplitude, step in rows:
        print(f"| {n} | {step:.4f} | {amplitude:.5f} | {100 * (amplitude / finest - 1):+.3f}% |")
    default = dict((n, a) for n, a, _ in rows)[default_n]
    half_step = Simulation(load("case1", CASE)).max_step_s / 2
    doubled, _ = amplitude_deg([f"tether.elements={2 * default_n}", f"integrator.step_s={half_step}"])
    change = 100 * abs(doubled / default - 1)
    print(f"default N={default_n}: doubling N and halving the step changes the amplitude by {change:.3f}%")
    return [Target(f"amplitude change, N={default_n} -> {2 * default_n} and step / 2", change, "%", 1.0)]


if __name__ == "__main__":
    for target in run():
        print(target.line())
