"""The initial state: a straight tether in orbit (MODEL.md "Initial state").

The main satellite is at ``orbit.altitude_m`` above R_E, at the argument of latitude
u = omega + nu of an orbit of inclination i and ascending node Omega (the defaults, all zero,
put it on the ascending node at +X of ECI in a circular orbit, the paper's); the tether leaves
it along the local vertical, tilted by the scenario's in-plane and out-of-plane offsets.  Every
point moves with the centre of mass's radial velocity plus a rigid rotation at the rate of the
local vertical, v0(s) = v_r r_hat_c + omega x r(s) (paper Eq. 32 for e = 0), where the centre of
mass, at distance r_c, is on a Kepler orbit of eccentricity e at true anomaly nu:
p = r_c (1 + e cos nu), h = sqrt(mu p), omega = h / r_c^2 = sqrt(mu / r_c^3) sqrt(1 + e cos nu),
v_r = (mu / h) e sin nu (Vallado, Fundamentals of Astrodynamics and Applications, 4th ed.,
eqs. 2-53 and 2-99; Curtis, eqs. 2.31, 2.49).
"""

import dataclasses
import math

import numpy as np

from edt_sim_ros.core.diagnostics import center_of_mass
from edt_sim_ros.core.frames import parse_epoch
from edt_sim_ros.core.mechanics import ANCF, ancf_forces, mass_times


def orbit_triad(orbit):
    """Unit vectors (radial, along-track, normal) at the start, ECI.

    The columns of R3(-Omega) R1(-i) R3(-u), u = omega + nu the argument of latitude
    (Vallado, 4th ed., eq. 2-100, the perifocal-to-ECI rotation with omega replaced by u).

    Parameters
    ----------
    orbit : scenario.Orbit
        ``inclination_rad``, ``raan_rad``, ``argument_of_perigee_rad``, ``true_anomaly_rad``.
    """
    u = orbit.argument_of_perigee_rad + orbit.true_anomaly_rad
    c_o, s_o = math.cos(orbit.raan_rad), math.sin(orbit.raan_rad)
    c_i, s_i = math.cos(orbit.inclination_rad), math.sin(orbit.inclination_rad)
    c_u, s_u = math.cos(u), math.sin(u)
    radial = np.array([c_o * c_u - s_o * c_i * s_u, s_o * c_u + c_o * c_i * s_u, s_i * s_u])
    along = np.array([-c_o * s_u - s_o * c_i * c_u, -s_o * s_u + c_o * c_i * c_u, s_i * c_u])
    normal = np.array([s_o * s_i, -c_o * s_i, c_i])
    return radial, along, normal


def tether_direction(in_plane_rad, out_of_plane_rad, radial, along, normal):
    """Unit vector from the main satellite toward the sub-satellite for the given offsets."""
    return (-math.cos(out_of_plane_rad) * math.cos(in_plane_rad) * radial
            + math.cos(out_of_plane_rad) * math.sin(in_plane_rad) * along
            + math.sin(out_of_plane_rad) * normal)


def resolved_orbit(scenario):
    """The scenario's Orbit, with a TLE's elements at electro.epoch in place of the keys when
    ``orbit.tle_line1`` is set (:func:`edt_sim_ros.core.tle.orbit_from_tle`).

    Raises
    ------
    InputError
        The TLE does not parse or SGP4 fails at the epoch.
    """
    orbit = scenario.orbit
    if not orbit.tle_line1:
        return orbit
    from edt_sim_ros.core.tle import orbit_from_tle

    elements = orbit_from_tle(orbit.tle_line1, orbit.tle_line2,
                              parse_epoch(scenario.electro.epoch, "electro.epoch"),
                              scenario.earth.mu_m3_s2)
    return dataclasses.replace(
        orbit, altitude_m=elements["radius_m"] - scenario.earth.equatorial_radius_m,
        **{key: elements[key] for key in ("eccentricity", "inclination_rad", "raan_rad",
                                         "argument_of_perigee_rad", "true_anomaly_rad")})


def initial_state(scenario, mech):
    """Positions (m) and velocities (m/s) of the nodes, ECI, and the mean motion (rad/s).

    With ``initial.prestretch`` (ANCF only) each element starts at the stretch that balances
    gravity, the centrifugal load of the rigid rotation and the tension below it, so that no
    axial oscillation is excited.  The mean motion is n = sqrt(mu / a^3) of the centre of
    mass's orbit, a = p / (1 - e^2) (the orbital rate sqrt(mu / r_c^3) for e = 0).
    """
    orbit = resolved_orbit(scenario)
    e = orbit.eccentricity
    cos_nu = math.cos(orbit.true_anomaly_rad)
    radial, along, normal = orbit_triad(orbit)
    line = tether_direction(scenario.initial.in_plane_offset_rad,
                            scenario.initial.out_of_plane_offset_rad, radial, along, normal)
    n_nodes = mech.point_mass.shape[0]
    r_main = (scenario.earth.equatorial_radius_m + orbit.altitude_m) * radial
    stretch = np.ones(n_nodes - 1)
    pos = _place_nodes(r_main, line, mech.element_length, stretch)
    if mech.kind == ANCF and scenario.initial.prestretch:
        for _ in range(6):
            rate = _orbit_rate(mech, pos) * math.sqrt(1.0 + e * cos_nu)
            stretch = _static_stretch(mech, pos, line, rate, normal)
            pos = _place_nodes(r_main, line, mech.element_length, stretch)
    circular_rate = _orbit_rate(mech, pos)
    vel = np.cross(circular_rate * math.sqrt(1.0 + e * cos_nu) * normal, pos)
    if e > 0.0:
        r_c, _ = center_of_mass(mech, pos, np.zeros_like(pos))
        distance = np.linalg.norm(r_c)
        semi_latus = distance * (1.0 + e * cos_nu)
        v_radial = mech.mu / math.sqrt(mech.mu * semi_latus) * e * math.sin(
            orbit.true_anomaly_rad)
        vel += v_radial * r_c / distance
        return pos, vel, math.sqrt(mech.mu / (semi_latus / (1.0 - e * e)) ** 3)
    return pos, vel, circular_rate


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
