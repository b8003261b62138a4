"""Conservation laws and integrator order.

Oracles: with alpha = 0 and no electrodynamics the system is conservative and central, so
the total energy (whose gradient the forces must be, quadrature included) and the angular
momentum about Earth's centre are constants of motion; with the slack clip, the energy
with the clipped strain energy changes only by the work of the clipped viscous force; RK4 is
fourth order.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.mechanics import ancf_forces, potential_energy
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

CONSERVATIVE = MECHANICS + ["tether.damping_s=0", "initial.in_plane_offset_rad=0.05",
                "initial.out_of_plane_offset_rad=0.02", "initial.prestretch=false"]


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_energy_and_angular_momentum_are_conserved_over_one_orbit(model):
    overrides = CONSERVATIVE + [f"model={model}", "tether.slack=false",
                                "integrator.constraint_rate_rad_s=0"]
    sim = Simulation(load("reference", overrides))
    energy0, momentum0 = sim.energy_j(), sim.angular_momentum()
    sim.advance(sim.orbital_period_s)
    assert abs(sim.energy_j() - energy0) / abs(energy0) < 1e-9
    assert np.linalg.norm(sim.angular_momentum() - momentum0) / np.linalg.norm(momentum0) < 1e-9


def _strain_and_rate(sim):
    """Green-Lagrange strain eps and its rate r'.r_dot' of every element, from the state."""
    length = sim.scenario.tether.length_m / sim.scenario.tether.elements
    d_pos = np.diff(sim.pos_eci_m, axis=0)
    d_vel = np.diff(sim.vel_eci_m_s, axis=0)
    return (0.5 * (np.sum(d_pos * d_pos, axis=1) / length ** 2 - 1.0),
            np.sum(d_pos * d_vel, axis=1) / length ** 2)


@pytest.mark.slow
@pytest.mark.parametrize("damping_s", [0.0, 0.01])
def test_a_tether_that_goes_slack_clips_its_force_and_its_energy_follows_the_clipped_law(
        damping_s):
    """The sub-satellite is pushed toward the main satellite at 0.3 m/s: the tether goes slack
    (compressed elements, eps down to about -5e-4) and snaps taut again.

    Oracles, with T_e = max(0, E A (eps + alpha eps_dot)) computed here from the state:
    - the clip: every step, the reported force of each element is T_e (0 wherever the
      unclipped force is negative, Hooke plus Kelvin-Voigt elsewhere);
    - the energy: the clipped elastic force is the gradient of the clipped strain energy
      Sum_e l_e E A max(eps, 0)^2 / 2 (what total_energy counts with slack), so the energy
      changes only by the work of the rest of the axial force, the clipped viscous part:
      dE/dt = Sum_e l_e (E A max(eps, 0) - T_e) eps_dot (0 for alpha = 0: conservation),
      integrated here by the trapezoid rule step by step.
    The tolerance is 2 % of the kick's kinetic energy (2.25 J); measured 0.005 J (alpha = 0)
    and 0.006 J (alpha = 0.01, against 0.2 J dissipated), with the clip holding for 42-45 s and
    eps down to -4e-4.  Counting the strain energy of the compressed elements shows up as
    2.2-4.2 J; a relative drift of 1e-9 of the total energy (about 3e11 J) could not see it.
    """
    sim = Simulation(load("reference", MECHANICS + [
        "tether.slack=true", "tether.elements=10", f"tether.damping_s={damping_s}",
        "integrator.stability_fraction=0.1"]))
    kick = 0.3
    chord = sim.pos_eci_m[-1] - sim.pos_eci_m[0]
    line = chord / np.linalg.norm(chord)
    sim.vel_eci_m_s[-1] -= kick * line  # toward the main satellite, before the run starts
    stiffness = sim.scenario.tether.youngs_modulus_pa * math.pi * (
        sim.scenario.tether.diameter_m ** 2) / 4
    length = sim.scenario.tether.length_m / sim.scenario.tether.elements

    def clipped_force_and_power():
        eps, eps_dot = _strain_and_rate(sim)
        unclipped = stiffness * (eps + damping_s * eps_dot)
        force = np.maximum(unclipped, 0.0)
        power = np.sum(length * (stiffness * np.maximum(eps, 0.0) - force) * eps_dot)
        return unclipped, force, power

    energy0 = sim.energy_j()
    dt = sim.max_step_s
    work, slack_steps, min_strain, worst = 0.0, 0, 0.0, 0.0
    _, _, power_start = clipped_force_and_power()
    for _ in range(int(round(100.0 / dt))):
        sim.advance(dt)
        unclipped, force, power_end = clipped_force_and_power()
        work += 0.5 * dt * (power_start + power_end)
        power_start = power_end
        np.testing.assert_allclose(sim.tensions_n(), force, rtol=1e-9, atol=1e-9)
        slack_steps += bool((unclipped < 0).any())
        min_strain = min(min_strain, _strain_and_rate(sim)[0].min())
        worst = max(worst, abs(sim.energy_j() - energy0 - work))
    assert slack_steps * dt > 10.0  # the clip held for more than 10 s of the 100 s
    assert min_strain < -1e-4  # really slack: elements shorter than their rest length
    if damping_s > 0:
        assert work < -0.1  # the viscous force dissipated (J)
    assert worst < 0.02 * 0.5 * sim.scenario.sub.mass_kg * kick ** 2


@pytest.mark.parametrize("part", ["strain", "gravity"])
def test_forces_are_the_exact_gradient_of_the_reported_potential(part):
    """Central differences of potential_energy against ancf_forces, one part at a time.

    Each part is isolated so that the other's large energy does not drown the differences in
    round-off: strain alone (mu = 0), and the tether's gravity alone (E A = 0, no point masses,
    whose -mu m r/|r|^3 is the textbook term).
    """
    sim = Simulation(load("reference", MECHANICS + ["tether.elements=5", "tether.gauss_points=3",
                                        "initial.in_plane_offset_rad=0.3", "tether.slack=false"]))
    if part == "strain":
        mech, h, tolerance = sim.mechanics._replace(mu=0.0), 1e-4, 1e-7
    else:
        mech = sim.mechanics._replace(axial_stiffness=0.0, point_mass=np.zeros_like(
            sim.mechanics.point_mass))
        h, tolerance = 1.0, 1e-5
    rng = np.random.default_rng(1)
    pos = sim.pos_eci_m + rng.normal(scale=0.5, size=sim.pos_eci_m.shape)  # strained, off-axis
    zeros = np.zeros_like(pos)
    force = np.zeros_like(pos)
    ancf_forces(mech, pos, zeros, zeros, force)
    assert np.max(np.abs(force)) > 1.0  # the part under test is not trivially zero
    for k in range(pos.shape[0]):
        for j in range(3):
            plus, minus = pos.copy(), pos.copy()
            plus[k, j] += h
            minus[k, j] -= h
            step = plus[k, j] - minus[k, j]  # as represented next to |r| ~ 7e6 m
            gradient = (potential_energy(mech, plus) - potential_energy(mech, minus)) / step
            assert -gradient == pytest.approx(force[k, j], abs=tolerance, rel=1e-7)


def _final_state(overrides, step, duration, kick=False):
    sim = Simulation(load("reference", overrides + [f"integrator.step_s={step}"]))
    if kick:  # excite the tether's own modes so that their truncation error dominates round-off
        interior = sim.vel_eci_m_s[1:-1]
        interior += np.random.default_rng(3).normal(scale=1.0, size=interior.shape)
    sim.advance(duration)
    # relative to the main satellite: the ECI coordinates' round-off would hide the error
    return np.concatenate([(sim.pos_eci_m - sim.pos_eci_m[0]).ravel(),
                           (sim.vel_eci_m_s - sim.vel_eci_m_s[0]).ravel()])


@pytest.mark.parametrize("model, step, duration", [("ancf", 0.015, 20.0), ("dumbbell", 20.0, 2000.0)])
def test_rk4_error_falls_sixteen_fold_when_the_step_halves(model, step, duration):
    overrides = MECHANICS + [f"model={model}", "tether.elements=4", "tether.slack=false",
                 "tether.damping_s=0", "initial.in_plane_offset_rad=0.2"]
    kick = model == "ancf"
    reference = _final_state(overrides, step / 16, duration, kick)
    error_coarse = np.linalg.norm(_final_state(overrides, step, duration, kick) - reference)
    error_fine = np.linalg.norm(_final_state(overrides, step / 2, duration, kick) - reference)
    assert error_coarse / error_fine == pytest.approx(16.0, rel=0.2)
