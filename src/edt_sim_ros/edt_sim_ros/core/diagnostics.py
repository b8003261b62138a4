"""Diagnostics of a state: centre of mass, momenta, energy, libration angles, tensions.

All take the same arrays as the kernels (positions m, velocities m/s, ECI) and return SI values.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.mechanics import (ANCF, axial_force, dumbbell_accel, kinetic_energy,
                                        mass_times, potential_energy)


class LibrationAngles(NamedTuple):
    """The libration angles of a state, rad (MODEL.md "Libration angle"), in the project's one
    order: that of the ``/edt/libration`` message's x, y, z."""

    in_plane_rad: float  #: pitch, positive when the sub-satellite leads along-track
    out_of_plane_rad: float  #: roll, positive toward the orbit normal
    paper_rad: float  #: the paper's angle from the vertical, in [0, pi]


def node_masses(mech):
    """Row sums of the mass matrix, kg: the mass each node carries in momentum and centre of mass."""
    masses = mech.mass_diag.copy()
    masses[:-1] += mech.mass_off
    masses[1:] += mech.mass_off
    return masses


def center_of_mass(mech, pos, vel):
    """Position (m) and velocity (m/s) of the centre of mass, ECI."""
    r_c = np.zeros(3)
    v_c = np.zeros(3)
    _center_of_mass(mech, pos, vel, r_c, v_c)
    return r_c, v_c


@kernel
def _center_of_mass(mech, pos, vel, r_c, v_c):
    n = pos.shape[0]
    total = 0.0
    for j in range(3):
        r_c[j] = 0.0
        v_c[j] = 0.0
    for k in range(n):
        m = mech.mass_diag[k] + mech.mass_off * ((k > 0) + (k < n - 1))
        total += m
        for j in range(3):
            r_c[j] += m * pos[k, j]
            v_c[j] += m * vel[k, j]
    for j in range(3):
        r_c[j] /= total
        v_c[j] /= total


@kernel
def moment_about(pos, r_c, force):
    """sum_k (r_k - r_c) x F_k, N m: the moment of nodal forces ``force`` (n, 3), N, at the nodes
    ``pos`` (n, 3), m, about the point ``r_c`` (3,), m (ECI)."""
    moment = np.empty(3)
    moment_about_into(pos, r_c, force, moment)
    return moment


@kernel
def moment_about_into(pos, r_c, force, moment):
    """:func:`moment_about` into ``moment`` (3,), N m: allocation-free."""
    moment[:] = 0.0
    for k in range(pos.shape[0]):
        dx, dy, dz = pos[k, 0] - r_c[0], pos[k, 1] - r_c[1], pos[k, 2] - r_c[2]
        fx, fy, fz = force[k, 0], force[k, 1], force[k, 2]
        moment[0] += dy * fz - dz * fy
        moment[1] += dz * fx - dx * fz
        moment[2] += dx * fy - dy * fx


def linear_momentum(mech, vel):
    """Total linear momentum 1^T M v, kg m/s."""
    return node_masses(mech) @ vel


def angular_momentum(mech, pos, vel):
    """Total angular momentum about Earth's centre, Sum_k r_k x (M v)_k, kg m^2/s."""
    momentum = np.zeros_like(vel)
    mass_times(mech, vel, momentum)
    return np.cross(pos, momentum).sum(axis=0)


@kernel
def total_energy(mech, pos, vel):
    """Kinetic + strain + gravitational energy, J (the potential the forces derive from)."""
    return kinetic_energy(mech, vel) + potential_energy(mech, pos)


@kernel
def libration_angles(mech, pos, vel):
    """The paper's libration angle and its signed in-plane and out-of-plane parts, rad.

    theta = arccos(u_v . e_line) in [0, pi] (computed as atan2(|e x u_v|, e . u_v)), u_v the
    unit local vertical at the main satellite (toward Earth's centre), e_line the unit vector
    main -> sub (MODEL.md "Libration angle"; paper Figure 6).  In-plane (pitch) = atan2(e.a, e.u_v), positive when the sub-satellite
    leads along-track; out-of-plane (roll) = asin(e.h), positive toward the orbit normal h of
    the centre of mass; (u_v, a, h) is the orthonormal triad built from the main satellite's
    radial direction and the centre of mass's orbit normal.

    Returns
    -------
    tuple of float
        (in-plane, out-of-plane, paper angle), rad: the order of :class:`LibrationAngles` and
        of the ``/edt/libration`` message's x, y, z, the one order of the project.
    """
    r_c = np.empty(3)
    v_c = np.empty(3)
    _center_of_mass(mech, pos, vel, r_c, v_c)
    return _libration_angles(pos, r_c, v_c, np.empty((LIBRATION_WORK_ROWS, 3)))


#: rows of the scratch of :func:`center_of_mass_and_libration_into`
LIBRATION_WORK_ROWS = 5


@kernel
def _libration_angles(pos, r_c, v_c, work):
    """:func:`libration_angles` given the centre of mass's position and velocity; ``work``
    (LIBRATION_WORK_ROWS, 3) is scratch (the unit vectors: no array is allocated)."""
    line, radial, along, normal, across = work[0], work[1], work[2], work[3], work[4]
    for j in range(3):
        line[j] = pos[-1, j] - pos[0, j]
        radial[j] = pos[0, j]
    _normalize(line)
    _normalize(radial)
    _cross(r_c, v_c, normal)  # the orbit's angular momentum, scratch here
    _cross(normal, radial, along)
    _normalize(along)
    _cross(radial, along, normal)
    down = -np.dot(line, radial)
    _cross(line, radial, across)
    angle = math.atan2(math.sqrt(np.dot(across, across)), down)  # = arccos(down), accurate near 0
    in_plane = math.atan2(np.dot(line, along), down)
    out_of_plane = math.asin(min(1.0, max(-1.0, np.dot(line, normal))))
    return in_plane, out_of_plane, angle


@kernel
def center_of_mass_and_libration(mech, pos, vel, r_c, v_c):
    """The centre of mass into ``r_c`` (m) and ``v_c`` (m/s), and the libration angles
    (:func:`libration_angles`) of one state in one call."""
    return center_of_mass_and_libration_into(mech, pos, vel, r_c, v_c,
                                             np.empty((LIBRATION_WORK_ROWS, 3)))


@kernel
def center_of_mass_and_libration_into(mech, pos, vel, r_c, v_c, work):
    """:func:`center_of_mass_and_libration` with its scratch ``work`` (LIBRATION_WORK_ROWS, 3)
    given: allocation-free, for a loop of samples (:mod:`edt_sim_ros.core.sampling`)."""
    _center_of_mass(mech, pos, vel, r_c, v_c)
    return _libration_angles(pos, r_c, v_c, work)


@kernel
def moment_about_center_of_mass(mech, pos, vel, force, moment):
    """:func:`moment_about` the centre of mass of ``pos``, ``vel`` into ``moment`` (3,), N m."""
    r_c = np.empty(3)
    v_c = np.empty(3)
    _center_of_mass(mech, pos, vel, r_c, v_c)
    moment_about_into(pos, r_c, force, moment)


@kernel
def _normalize(v):
    """``v`` (3,) divided by its norm, in place."""
    norm = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    for j in range(3):
        v[j] = v[j] / norm


@kernel
def _cross(a, b, out):
    """a x b into ``out`` (3,), which must not be ``a`` or ``b``."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


def tensions(mech, pos, vel, f_ext):
    """Axial force of each element, N (ANCF: one per element; dumbbell: the rod's, one value)."""
    if mech.kind == ANCF:
        return np.array([axial_force(mech, pos, vel, e) for e in range(pos.shape[0] - 1)])
    acc = np.zeros_like(pos)
    return np.array([dumbbell_accel(mech, pos, vel, f_ext, acc)])
