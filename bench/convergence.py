"""The convergence studies behind the defaults (README "Convergence").

Case 1 captured at the main satellite (a libration of a few degrees; at the sub-satellite the
system tumbles), 4000 s (more than one in-plane libration period, ~3240 s):

* mechanics alone: the libration amplitude at N = 5, 10, 20, 40, 80 elements with the automatic
  step, and at the default N with half the step;
* coupled (Lorentz force on, switch closed): the libration amplitude and the mean current when
  one numerical setting at a time moves away from the defaults (N with the automatic step, the
  OML shooting steps, the field model, the force's update period), against a reference with
  every setting at its finest;
* coupled, generalized_alpha (issue 9): the same two quantities over step size x N, against
  the same reference (RK4).

Run: ``python -m bench.convergence``.
"""

from bench.common import Target
from edt_sim_ros.core.run import run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

CASE = ["capture.node=main"]
MECHANICS = ["electro.enabled=false"]
COUPLED = ["electro.enabled=true", "electro.switch=true"]
DURATION_S = 4000.0
# The coupled reference: every numerical setting at its finest value studied here.
FINEST = ["tether.elements=40", "electro.oml_steps=160", "electro.field_model=midpoints",
          "electro.update_period_s=0"]
# One setting at a time away from the defaults (label, overrides).
COUPLED_VARIANTS = [
    ("defaults", []),
    ("N = 5", ["tether.elements=5"]),
    ("N = 10", ["tether.elements=10"]),
    ("N = 40", ["tether.elements=40"]),
    ("OML steps 10", ["electro.oml_steps=10"]),
    ("OML steps 20", ["electro.oml_steps=20"]),
    ("OML steps 160", ["electro.oml_steps=160"]),
    ("field at every midpoint", ["electro.field_model=midpoints"]),
    ("update period 1 s", ["electro.update_period_s=1"]),
    ("update period 10 s", ["electro.update_period_s=10"]),
    ("update period 100 s", ["electro.update_period_s=100"]),
    ("update period 300 s", ["electro.update_period_s=300"]),
]


def simulate(overrides):
    """(libration amplitude deg, mean current A, step s) of Case 1 with these overrides."""
    sim = Simulation(load("case1", CASE + overrides))
    summary = run_simulation(sim, DURATION_S, 2.0)
    return summary.libration_deg_max, summary.current_mean_a, sim.max_step_s


def mechanics_table():
    """The mechanics-only study; returns the change (%) at the default N when N doubles."""
    default_n = Simulation(load("case1")).scenario.tether.elements
    rows = [(n, *simulate(MECHANICS + [f"tether.elements={n}"])) for n in (5, 10, 20, 40, 80)]
    finest = rows[-1][1]
    print("Mechanics alone:")
    print("| N | step (s) | libration amplitude (deg) | change vs N=80 |")
    print("|---|---|---|---|")
    for n, amplitude, _, step in rows:
        print(f"| {n} | {step:.4f} | {amplitude:.5f} | {100 * (amplitude / finest - 1):+.3f}% |")
    default = dict((n, a) for n, a, _, _ in rows)[default_n]
    half_step = Simulation(load("case1", CASE + MECHANICS)).max_step_s / 2
    doubled, _, _ = simulate(MECHANICS + [f"tether.elements={2 * default_n}",
                                          f"integrator.step_s={half_step}"])
    change = 100 * abs(doubled / default - 1)
    print(f"default N={default_n}: doubling N and halving the step changes the amplitude by "
          f"{change:.3f}%")
    return change


GA_STEPS_S = (0.25, 0.5, 1.0, 2.0)  # at most the 2 s sampling interval of simulate()
GA_ELEMENTS = (10, 20, 40)


def generalized_alpha_table(ref_amplitude, ref_current):
    """Step x N for generalized_alpha, coupled; returns the largest change (%) at the automatic
    step and the default N."""
    print("\nCoupled, generalized_alpha (rho_inf default), step x N, against the same reference "
          "(change of the amplitude / of the mean current):")
    print("| step (s) | " + " | ".join(f"N = {n}" for n in GA_ELEMENTS) + " |")
    print("|---|" + "---|" * len(GA_ELEMENTS))
    default_n = Simulation(load("case1")).scenario.tether.elements
    automatic = Simulation(load("case1", ["integrator.method=generalized_alpha"])).max_step_s
    at_default = None
    for step in GA_STEPS_S:
        cells = []
        for n in GA_ELEMENTS:
            amplitude, current, _ = simulate(COUPLED + [
                "integrator.method=generalized_alpha", f"integrator.step_s={step}",
                f"tether.elements={n}"])
            d_amp = 100 * (amplitude / ref_amplitude - 1)
            d_cur = 100 * (current / ref_current - 1)
            cells.append(f"{d_amp:+.3f}% / {d_cur:+.4f}%")
            if step == automatic and n == default_n:
                at_default = max(abs(d_amp), abs(d_cur))
        print(f"| {step:g} | " + " | ".join(cells) + " |")
    return at_default


def coupled_table():
    """The coupled study; returns the largest change (%) of the defaults against the finest,
    for RK4 and for generalized_alpha at its automatic step."""
    ref_amplitude, ref_current, _ = simulate(COUPLED + FINEST)
    print(f"\nCoupled (switch closed), against N = 40, 160 OML steps, field at every midpoint, "
          f"every step: amplitude {ref_amplitude:.5f} deg, mean current {ref_current:.6f} A")
    print("| setting | libration amplitude (deg) | change | mean current (A) | change |")
    print("|---|---|---|---|---|")
    changes = {}
    for label, overrides in COUPLED_VARIANTS:
        amplitude, current, _ = simulate(COUPLED + overrides)
        d_amp = 100 * (amplitude / ref_amplitude - 1)
        d_cur = 100 * (current / ref_current - 1)
        changes[label] = max(abs(d_amp), abs(d_cur))
        print(f"| {label} | {amplitude:.5f} | {d_amp:+.3f}% | {current:.6f} | {d_cur:+.4f}% |")
    return changes["defaults"], generalized_alpha_table(ref_amplitude, ref_current)


def run():
    mechanics = mechanics_table()
    coupled, generalized_alpha = coupled_table()
    return [Target("mechanics: amplitude change, N -> 2 N and step / 2", mechanics, "%", 1.0),
            Target("coupled: defaults against the finest settings (amplitude, current)", coupled,
                   "%", 1.0),
            Target("coupled, generalized_alpha at its automatic step and the default N, against "
                   "the finest settings (amplitude, current)", generalized_alpha, "%", 1.0)]


if __name__ == "__main__":
    for target in run():
        print(target.line())
