"""The initial state: a straight tether in a circular orbit (MODEL.md "Initial state").

The main satellite is at ``orbit.altitude_m`` above R_E on the ascending node (+X of ECI); the
tether leaves it along the local vertical, tilted by the scenario's in-plane and out-of-plane
offsets; every point moves as a rigid rotation at the orbital rate of the centre of mass,
v0(s) = omega x r(s) with omega = sqrt(mu / r_c^3) about the orbit normal (paper Eq. 32).
"""

import math

import numpy as np

from edt_sim_ros.core.diagnostics import center_of_mass
from edt_sim_ros.core.mechanics import ANCF, ancf_forces, mass_times


def orbit_triad(inclination_rad):
    """Unit vectors (radial, along-track, normal) of the initial orbit at its ascending node, ECI."""
    s, c = math.sin(inclination_rad), math.cos(inclination_rad)
    return np.array([1.0, 0.0, 0.0]), np.array([0.0, c, s]), np.array([0.0, -s, c])


def tether_direction(in_plane_rad, out_of_plane_rad, radial, along, normal):
    """Unit vector from the main satellite toward the sub-satellite for the given offsets."""
    return (-math.cos(out_of_plane_rad) * math.cos(in_plane_rad) * radial
            + math.cos(out_of_plane_rad) * math.sin(in_plane_rad) * along
            + math.sin(out_of_plane_rad) * normal)


def initial_state(scenario, mech):
    """Positions (m) and velocities (m/s) of the nodes, ECI, and the orbital rate (rad/s).

    With ``initial.prestretch`` (ANCF only) each element starts at the stretch that balances
    gravity, the centrifugal load of the rigid rotation and the tension below it, so that no
    axial oscillation is excited.
    """
    radial, along, normal = orbit_triad(scenario.orbit.inclination_rad)
    line = tether_direction(scenario.initial.in_plane_offset_rad,
                            scenario.initial.out_of_plane_offset_rad, radial, along, normal)
    n_nodes = mech.point_mass.shape[0]
    r_main = (scenario.earth.equatorial_radius_m + scenario.orbit.altitude_m) * radial
    stretch = np.ones(n_nodes - 1)
    pos = _place_nodes(r_main, line, mech.element_length, stretch)
    if mech.kind == ANCF and scenario.initial.prestretch:
        for _ in range(6):
            stretch = _static_stretch(mech, pos, line, _orbit_rate(mech, pos), normal)
            pos = _place_nodes(r_main, line, mech.element_length, stretch)
    rate = _orbit_rate(mech, pos)
    vel = np.cross(rate * normal, pos)
    return pos, vel, rate


def _place_nodes(r_main, line, element_length, stretch):
    offsets = np.concatenate([[0.0], np.cumsum(stretch * element_length)])
    return r_main + offsets[:, None] * line


def _orbit_rate(mech, pos):
    r_c, _ = center_of_mass(mech, pos, np.zeros_like(pos))
    return math.sqrt(mech.mu / np.linalg.norm(r_c) ** 3)


def _static_stretch(mech, pos, line, rate, normal):
    """Stretch of each element in quasi-static balance along ``line`` (Newton per element)."""
    gravity_only = mech._replace(axial_stiffness=0.0, axial_damping=0.0)
    loads = np.zeros_like(pos)
    zeros = np.zeros_like(pos)
    ancf_forces(gravity_only, pos, zeros, zeros, loads)
    in_plane = pos - np.outer(pos @ normal, normal)
    centrifugal = np.zeros_like(pos)
    mass_times(mech, in_plane, centrifugal)
    loads += rate ** 2 * centrifugal
    # T_e lambda_e = sum of the loads below element e, projected on the tether line
    below = np.cumsum((loads @ line)[::-1])[::-1][1:]
    stretch = np.ones_like(below)
    ea = mech.axial_stiffness
    for e, load in enumerate(below):
        if load <= 0.0 and mech.slack:
            continue
        lam = 1.0
        for _ in range(20):
            lam -= (0.5 * ea * (lam ** 3 - lam) - load) / (0.5 * ea * (3 * lam ** 2 - 1))
        stretch[e] = lam
    return stretch
