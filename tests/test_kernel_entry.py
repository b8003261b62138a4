"""The simulation calls its kernels through entry points typed once (core/jit.entry_point).

Oracle: invariance. A kernel typed for one array layout misreads another, so a simulation
whose public arrays are replaced by arrays of another layout (the same values) must retype its
kernels and run exactly as one whose arrays were only written in place.
"""

import numpy as np

from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def sim_of():
    return Simulation(load("case1", ["model=dumbbell", "capture.enabled=false",
                                     "electro.enabled=false"]))


def test_a_replaced_force_array_of_another_layout_is_applied_as_given():
    force = np.array([[0.0, 2.0e-3, 1.0e-3], [0.0, -5.0e-3, 3.0e-3]])  # N, along-track / normal
    in_place, replaced = sim_of(), sim_of()
    for sim in (in_place, replaced):
        sim.advance(10.0)  # the kernels are typed with the C-ordered zeros
    in_place.nodal_force_eci_n[:] = force
    replaced.nodal_force_eci_n = np.asfortranarray(force)
    assert not replaced.nodal_force_eci_n.flags.c_contiguous
    for sim in (in_place, replaced):
        sim.advance(100.0)
    np.testing.assert_array_equal(replaced.pos_eci_m, in_place.pos_eci_m)
    np.testing.assert_array_equal(replaced.vel_eci_m_s, in_place.vel_eci_m_s)
    assert not np.array_equal(in_place.pos_eci_m, sim_of().pos_eci_m)  # the force did something


def test_replaced_state_arrays_are_read_as_given():
    reference, replaced = sim_of(), sim_of()
    for sim in (reference, replaced):
        sim.advance(10.0)
    replaced.pos_eci_m = np.asfortranarray(replaced.pos_eci_m)
    replaced.vel_eci_m_s = np.asfortranarray(replaced.vel_eci_m_s)
    assert replaced.libration_angles() == reference.libration_angles()
    assert replaced.energy_j() == reference.energy_j()
    for sim in (reference, replaced):
        sim.advance(100.0)
    np.testing.assert_array_equal(np.asarray(replaced.pos_eci_m), reference.pos_eci_m)
