"""Debris capture: a perfectly inelastic impact at one node (MODEL.md "Debris capture").

The debris (mass m_d, velocity v_d) sticks to node k.  With the consistent mass matrix the
exact inelastic update conserves the total momentum: M' v' = M v + m_d v_d e_k with
M' = M + m_d e_k e_k^T, which for a lone point mass is MODEL.md's
v_k <- (m_k v_k + m_d v_d) / (m_k + m_d).  For the dumbbell the rod then transmits the
impulse along itself: the relative velocity along the rod is removed by an internal impulse,
as a rigid rod must.
"""

import numpy as np

from edt_sim_ros.core.mechanics import ANCF, mass_times, refactor_mass, solve_mass


def debris_velocity(node_velocity, speed_mps, speed_frame):
    """Velocity of the debris, m/s, ECI: along the capturing node's velocity direction.

    ``speed_frame`` "inertial": |v_d| = speed; "relative": v_d = v_k + speed * v_k/|v_k|.
    """
    direction = node_velocity / np.linalg.norm(node_velocity)
    if speed_frame == "inertial":
        return speed_mps * direction
    return node_velocity + speed_mps * direction


def apply_capture(mech, pos, vel, node, debris_mass_kg, debris_velocity_eci):
    """Capture the debris at ``node``: masses updated and refactored, ``vel`` updated, in place.

    Parameters
    ----------
    mech : Mechanics
    pos, vel : ndarray
        (n_nodes, 3) positions (m) and velocities (m/s), ECI; ``vel`` is changed.
    node : int
        Index of the capturing node.
    debris_mass_kg : float
    debris_velocity_eci : ndarray
        (3,) debris velocity, m/s.
    """
    momentum = np.zeros_like(vel)
    mass_times(mech, vel, momentum)
    momentum[node] += debris_mass_kg * debris_velocity_eci
    mech.point_mass[node] += debris_mass_kg
    refactor_mass(mech)
    solve_mass(mech, momentum, vel)
    if mech.kind != ANCF:
        rod = pos[1] - pos[0]
        m0, m1 = mech.point_mass
        impulse = rod @ (vel[1] - vel[0]) / (rod @ rod * (1 / m0 + 1 / m1))
        vel[0] += impulse * rod / m0
        vel[1] -= impulse * rod / m1
