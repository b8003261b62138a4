"""Conservation laws and integrator order.

Oracles: with alpha = 0 and no electrodynamics the system is conservative and central, so
the total energy (whose gradient the forces must be, quadrature included) and the angular
momentum about Earth's centre are constants of motion; RK4 is fourth order.
"""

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


def test_slack_tether_is_still_conservative():
    sim = Simulation(load("reference", CONSERVATIVE + ["tether.slack=true", "tether.elements=10"]))
    energy0 = sim.energy_j()
    sim.advance(2000.0)
    assert abs(sim.energy_j() - energy0) / abs(energy0) < 1e-9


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
    pos = sim.pos_eci + rng.normal(scale=0.5, size=sim.pos_eci.shape)  # strained, off-axis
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
        interior = sim.vel_eci[1:-1]
        interior += np.random.default_rng(3).normal(scale=1.0, size=interior.shape)
    sim.advance(duration)
    # relative to the main satellite: the ECI coordinates' round-off would hide the error
    return np.concatenate([(sim.pos_eci - sim.pos_eci[0]).ravel(),
                           (sim.vel_eci - sim.vel_eci[0]).ravel()])


@pytest.mark.parametrize("model, step, duration", [("ancf", 0.015, 20.0), ("dumbbell", 20.0, 2000.0)])
def test_rk4_error_falls_sixteen_fold_when_the_step_halves(model, step, duration):
    overrides = MECHANICS + [f"model={model}", "tether.elements=4", "tether.slack=false",
                 "tether.damping_s=0", "initial.in_plane_offset_rad=0.2"]
    kick = model == "ancf"
    reference = _final_state(overrides, step / 16, duration, kick)
    error_coarse = np.linalg.norm(_final_state(overrides, step, duration, kick) - reference)
    error_fine = np.linalg.norm(_final_state(overrides, step / 2, duration, kick) - reference)
    assert error_coarse / error_fine == pytest.approx(16.0, rel=0.2)
