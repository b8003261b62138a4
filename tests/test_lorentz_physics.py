"""Physics of the coupled Lorentz force on the reference system (issue 3, MODEL.md Section 2).

Oracles, named per test: the drag of a passive tether in a prograde orbit (MODEL.md: "this
force opposes the motion"); the work-energy theorem dE/dt = Sum_k F_k . v_k (the mechanics
with alpha = 0 is conservative, tests/test_conservation.py, so the applied Lorentz force is
the only source of energy change); self-consistency of the two models (ANCF and dumbbell run
the same OML solver on nearly the same straight tether, so their orbit-mean currents agree, as
the paper's Figure 5 also shows); trends (mean current and force increase with tether length,
the force faster since F ~ I_av L, and with diameter: the direction of the paper's Figure 9
and 11 sweeps, not their values).  None of these compares with the paper's numbers.
"""

import numpy as np
import pytest

from edt_sim_ros.core.run import TRACE_COLUMNS, run
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

ON = ["electro.enabled=true"]
COLUMN = {name: index for index, name in enumerate(TRACE_COLUMNS)}


def sim_of(*overrides):
    return Simulation(load("reference", [*ON, *overrides]))


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_lorentz_force_opposes_the_motion_of_a_prograde_equatorial_system(model):
    """Oracle: MODEL.md, a passive tether is a drag; e_t (up) x B (north) points against
    the prograde velocity.  Checked on F_applied . v_G of the centre of mass, sampled."""
    sim = sim_of(f"model={model}")
    power = []

    def sample(row):
        _, v_g = sim.center_of_mass()
        power.append(row[[COLUMN["force_x_n"], COLUMN["force_y_n"], COLUMN["force_z_n"]]] @ v_g)

    run(sim, 300.0, 5.0, sample)
    power = np.array(power)
    assert power.mean() < 0
    assert (power < 0).all()
    # the drag is most of the force: |F . v_G| / (|F| |v_G|) close to 1
    force = np.linalg.norm(sim.applied_total_force_eci_n)
    assert -power[-1] / (force * np.linalg.norm(sim.center_of_mass()[1])) > 0.9
    assert sim.electro_integrals()["work_j"] < 0


@pytest.mark.parametrize("model, extra", [("ancf", ["tether.damping_s=0"]), ("dumbbell", [])])
def test_energy_falls_at_the_rate_of_the_lorentz_power(model, extra):
    """Oracle: the work-energy theorem, E(t) - E(0) = Int Sum_k F_k . v_k dt, the integral
    taken in Python step by step (the force held through each step, trapezoid in v)."""
    sim = sim_of(f"model={model}", *extra)
    energy0 = sim.energy_j()
    dt = sim.max_step_s
    work = 0.0
    for _ in range(int(round(100.0 / dt))):
        v_start = sim.vel_eci_m_s.copy()
        sim.advance(dt)
        force = sim.applied_force_eci_n  # the force computed at this step's start, held
        work += 0.5 * dt * float(np.sum(force * (v_start + sim.vel_eci_m_s)))
    change = sim.energy_j() - energy0
    assert work < -5e4  # about -900 W over 100 s
    assert change == pytest.approx(work, rel=1e-5)  # measured 6e-9 (ANCF), 1e-7 (dumbbell)
    assert sim.electro_integrals()["work_j"] == pytest.approx(change, rel=1e-5)


@pytest.mark.slow
def test_ancf_and_dumbbell_share_the_mean_current_of_one_oml_solver():
    """Oracle: self-consistency, not the paper.  Both models solve the same OML problem on a
    nearly straight tether in the same orbit, so their orbit-mean currents must agree (the
    paper's Figure 5 shows the same agreement; its values are not checked here).  Issue 3
    allowed 10 %; measured 2e-6 (0.5507 A both; one orbit of ANCF N = 20 takes about 1.6 s)."""
    means = {}
    for model in ("ancf", "dumbbell"):
        sim = sim_of(f"model={model}")
        summary = run(sim, sim.orbital_period_s, sample_s=60.0)
        means[model] = summary.current_mean_a
    assert means["dumbbell"] > 0.1
    assert means["ancf"] == pytest.approx(means["dumbbell"], rel=0.10)
    assert means["ancf"] == pytest.approx(means["dumbbell"], rel=1e-3)  # what we measure


def _short_run(*overrides):
    sim = sim_of(*overrides)
    return run(sim, 300.0, sample_s=10.0)


def test_mean_current_and_force_increase_with_tether_length_the_force_faster():
    """Oracle: a trend, over 5, 10 and 20 km in 300 s runs (the direction of the paper's
    Figure 9 sweep, not its values): longer tethers collect more current, and the force grows
    faster than the current (F ~ I_av L)."""
    runs = [_short_run(f"tether.length_m={length}") for length in (5_000, 10_000, 20_000)]
    currents = np.array([r.current_mean_a for r in runs])
    forces = np.array([r.force_mean_n for r in runs])
    assert np.all(np.diff(currents) > 0) and currents[0] > 0
    assert np.all(np.diff(forces) > 0)
    assert np.all(forces[1:] / forces[:-1] > 1.5 * currents[1:] / currents[:-1])


def test_mean_current_and_force_increase_with_tether_diameter():
    """Oracle: a trend, over 0.5, 1 and 1.5 mm in 300 s runs (the direction of the paper's
    Figure 11 sweep, not its values): a thicker tether collects and conducts more."""
    runs = [_short_run(f"tether.diameter_m={d}") for d in (0.5e-3, 1.0e-3, 1.5e-3)]
    currents = np.array([r.current_mean_a for r in runs])
    forces = np.array([r.force_mean_n for r in runs])
    assert np.all(np.diff(currents) > 0) and currents[0] > 0
    assert np.all(np.diff(forces) > 0)


def test_summary_time_means_match_the_sampled_trace_and_the_switch():
    """Oracle: the trace sampled every second (the kernel integrates the values held through
    each step exactly; sampling differs by the variation within a second, far below 1 %)."""
    rows = []
    sim = sim_of("model=dumbbell")
    summary = run(sim, 200.0, 1.0, rows.append)
    rows = np.array(rows)[1:]  # the value held through each 1 s step is the one after it
    assert summary.current_mean_a == pytest.approx(rows[:, COLUMN["current_a"]].mean(), rel=1e-2)
    assert summary.current_available_mean_a == summary.current_mean_a
    force = np.linalg.norm(rows[:, [COLUMN["force_x_n"], COLUMN["force_y_n"],
                                    COLUMN["force_z_n"]]], axis=1)
    assert summary.force_mean_n == pytest.approx(force.mean(), rel=1e-2)
    assert (rows[:, COLUMN["switch"]] == 1).all()

    open_rows = []
    open_sim = sim_of("model=dumbbell", "electro.switch=false")
    opened = run(open_sim, 200.0, 1.0, open_rows.append)
    open_rows = np.array(open_rows)
    assert opened.current_mean_a == 0.0 and opened.force_mean_n == 0.0
    assert opened.current_available_mean_a == pytest.approx(summary.current_available_mean_a,
                                                            rel=0.05)
    assert not open_rows[:, [COLUMN["current_a"], COLUMN["force_x_n"], COLUMN["switch"]]].any()
    assert (open_rows[:, COLUMN["current_available_a"]] > 0).all()

    mechanics = run(Simulation(load("reference", ["model=dumbbell", "electro.enabled=false"])), 10.0)
    assert (mechanics.current_mean_a, mechanics.current_available_mean_a,
            mechanics.force_mean_n) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_the_closed_circuit_moment_is_that_of_the_nodal_forces_about_the_centre_of_mass(model):
    """Oracle: the definition tau_G = sum_k (r_k - r_G) x F_k (MODEL.md "Libration energy and
    energy-rate switching"), with numpy's cross product, the nodal forces of the closed circuit
    as the coupling computed them for this state (``closed_force_eci_n`` at t = 0) and r_G from
    the node masses; and F_l, their sum."""
    from edt_sim_ros.core.diagnostics import node_masses

    sim = sim_of(f"model={model}", "initial.in_plane_offset_rad=0.3")
    nodal = sim.closed_force_eci_n.copy()
    masses = node_masses(sim.mechanics)
    r_g = masses @ sim.pos_eci_m / masses.sum()
    lorentz = sim.closed_lorentz_now_eci()
    expected = np.cross(sim.pos_eci_m - r_g, nodal).sum(axis=0)
    assert np.linalg.norm(expected) > 0.0
    np.testing.assert_allclose(lorentz.moment_eci_nm, expected, rtol=1e-9,
                               atol=1e-12 * np.linalg.norm(expected))
    np.testing.assert_allclose(lorentz.force_eci_n, nodal.sum(axis=0), rtol=1e-9)
