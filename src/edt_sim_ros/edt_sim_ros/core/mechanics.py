"""The mechanical system as numba kernels see it: one immutable record of flat arrays and floats.

Both models share one state layout: node positions ``pos_eci_m`` and velocities
``vel_eci_m_s``, each an ``(n_nodes, 3)`` float64 array in ECI, m and m/s; node 0 is the main satellite, the last node
the sub-satellite.  The ANCF tether has ``N + 1`` nodes (MODEL.md "Tether discretisation"); the
dumbbell has 2 (MODEL.md "Dumbbell model").

The mass matrix of the ANCF tether is, per Cartesian component, one symmetric tridiagonal
``(N+1) x (N+1)`` matrix: the consistent element mass ``rho A l_e [[1/3, 1/6], [1/6, 1/3]]``
plus the point masses on the diagonal.  Its Thomas factors are stored here and refactored in
place when a capture adds mass to a node.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.jit import kernel

ANCF = 0
DUMBBELL = 1


class Mechanics(NamedTuple):
    """Parameters of the equations of motion (SI units).  Arrays are mutable in place."""

    kind: int  # ANCF or DUMBBELL
    mu: float  # gravitational parameter G M, m^3/s^2
    point_mass: np.ndarray  # (n_nodes,) lumped point masses, kg (end bodies, captured debris)
    element_length: float  # unstretched element length l_e, m (dumbbell: rod length L)
    axial_stiffness: float  # E A, N
    axial_damping: float  # E A alpha, N s
    line_density: float  # rho A, kg/m (0 for the dumbbell's massless rod)
    slack: bool  # clip the axial force at zero
    gauss_xi: np.ndarray  # Gauss-Legendre abscissae on [-1, 1]
    gauss_w: np.ndarray  # Gauss-Legendre weights
    mass_diag: np.ndarray  # (n_nodes,) diagonal of the mass matrix, kg
    mass_off: float  # off-diagonal of the mass matrix rho A l_e / 6, kg
    tri_lower: np.ndarray  # (n_nodes,) Thomas factor: sub-diagonal of L in M = L D L^T
    tri_inv_pivot: np.ndarray  # (n_nodes,) Thomas factor: 1 / pivots
    constraint_rate: float  # dumbbell Baumgarte rate beta, rad/s
    j2_factor: float = 0.0  # (3/2) J2 mu R_E^2, m^5/s^2: the J2 term's strength (0: off)


def build_ancf(mu, point_mass, length_m, elements, axial_stiffness, axial_damping, line_density,
               slack, gauss_points, j2_factor=0.0):
    """Assemble the ANCF tether (MODEL.md "Tether discretisation") and factor its mass matrix.

    Parameters
    ----------
    mu : float
        Gravitational parameter, m^3/s^2.
    point_mass : array_like
        (elements + 1,) point masses on the nodes, kg.
    length_m : float
        Unstretched tether length L, m.
    elements : int
        Number of two-node elements N.
    axial_stiffness, axial_damping : float
        E A (N) and E A alpha (N s).
    line_density : float
        rho A, kg/m.
    slack : bool
        Clip the axial force at zero.
    gauss_points : int
        Gauss-Legendre points per element for the gravity integral.
    j2_factor : float
        (3/2) J2 mu R_E^2, m^5/s^2 (:func:`j2_factor`); 0 (default) is MODEL.md's point-mass
        Earth.
    """
    xi, w = np.polynomial.legendre.leggauss(gauss_points)
    n = elements + 1
    element_length = length_m / elements
    mech = Mechanics(
        kind=ANCF, mu=mu, point_mass=np.array(point_mass, dtype=np.float64),
        element_length=element_length, axial_stiffness=axial_stiffness,
        axial_damping=axial_damping, line_density=line_density, slack=slack,
        gauss_xi=xi, gauss_w=w, mass_diag=np.zeros(n), mass_off=line_density * element_length / 6.0,
        tri_lower=np.zeros(n), tri_inv_pivot=np.zeros(n), constraint_rate=0.0,
        j2_factor=j2_factor)
    refactor_mass(mech)
    return mech


def j2_factor(mu, j2, radius_m):
    """(3/2) J2 mu R^2, m^5/s^2, the factor of the J2 acceleration (:func:`_j2_accel`).

    Parameters
    ----------
    mu : float
        Gravitational parameter, m^3/s^2.
    j2 : float
        J2, dimensionless (Earth: 1.08262668e-3, EGM2008).
    radius_m : float
        The radius J2 refers to, m (Earth's equatorial radius).
    """
    return 1.5 * j2 * mu * radius_m * radius_m


def build_dumbbell(mu, main_mass_kg, sub_mass_kg, length_m, constraint_rate, j2_factor=0.0):
    """Two point masses joined by a massless rigid rod (MODEL.md "Dumbbell model").

    The rod is a holonomic constraint |r_1 - r_0| = L enforced by a Lagrange multiplier with
    Baumgarte stabilisation at ``constraint_rate`` (rad/s); see :func:`dumbbell_accel`.
    ``j2_factor`` (m^5/s^2, :func:`j2_factor`) adds J2 to both masses (0: off).
    """
    mech = Mechanics(
        kind=DUMBBELL, mu=mu, point_mass=np.array([main_mass_kg, sub_mass_kg], dtype=np.float64),
        element_length=length_m, axial_stiffness=0.0, axial_damping=0.0, line_density=0.0,
        slack=False, gauss_xi=np.zeros(0), gauss_w=np.zeros(0), mass_diag=np.zeros(2),
        mass_off=0.0, tri_lower=np.zeros(2), tri_inv_pivot=np.zeros(2),
        constraint_rate=constraint_rate, j2_factor=j2_factor)
    refactor_mass(mech)
    return mech


def refactor_mass(mech):
    """Rebuild the mass diagonal from the point masses and refactor it, in place."""
    _refactor(mech.point_mass, mech.line_density * mech.element_length, mech.mass_off,
              mech.mass_diag, mech.tri_lower, mech.tri_inv_pivot)


@kernel
def _refactor(point_mass, element_mass, mass_off, mass_diag, tri_lower, tri_inv_pivot):
    n = point_mass.shape[0]
    for k in range(n):
        shares = 2.0 if 0 < k < n - 1 else 1.0
        mass_diag[k] = point_mass[k] + shares * element_mass / 3.0
    pivot = mass_diag[0]
    tri_lower[0] = 0.0
    tri_inv_pivot[0] = 1.0 / pivot
    for k in range(1, n):
        tri_lower[k] = mass_off / pivot
        pivot = mass_diag[k] - tri_lower[k] * mass_off
        tri_inv_pivot[k] = 1.0 / pivot


@kernel
def solve_mass(mech, rhs, out):
    """Solve M out = rhs for the three components (Thomas algorithm on the stored factors).

    ``rhs`` and ``out`` are (n_nodes, 3); they may be the same array.
    """
    n = rhs.shape[0]
    c = mech.mass_off
    for j in range(3):
        out[0, j] = rhs[0, j]
    for k in range(1, n):
        lower = mech.tri_lower[k]
        for j in range(3):
            out[k, j] = rhs[k, j] - lower * out[k - 1, j]
    for j in range(3):
        out[n - 1, j] *= mech.tri_inv_pivot[n - 1]
    for k in range(n - 2, -1, -1):
        inv_pivot = mech.tri_inv_pivot[k]
        for j in range(3):
            out[k, j] = (out[k, j] - c * out[k + 1, j]) * inv_pivot


@kernel
def mass_times(mech, x, out):
    """out = M x, the mass matrix applied to a (n_nodes, 3) array (momentum when x = v)."""
    n = x.shape[0]
    c = mech.mass_off
    for k in range(n):
        for j in range(3):
            value = mech.mass_diag[k] * x[k, j]
            if k > 0:
                value += c * x[k - 1, j]
            if k < n - 1:
                value += c * x[k + 1, j]
            out[k, j] = value


@kernel
def _j2_accel(j2_factor, x, y, z):
    """J2 acceleration at (x, y, z) (m, ECI), m/s^2 (Curtis, Orbital Mechanics for Engineering
    Students, 3rd ed., eq. 12.30; -grad of U = (j2_factor / 3) (3 z^2/r^2 - 1) / r^3):

        a = j2_factor / r^4 (x/r (5 z^2/r^2 - 1), y/r (5 z^2/r^2 - 1), z/r (5 z^2/r^2 - 3)).
    """
    r2 = x * x + y * y + z * z
    r = math.sqrt(r2)
    s = j2_factor / (r2 * r2 * r)
    q = 5.0 * z * z / r2
    return s * x * (q - 1.0), s * y * (q - 1.0), s * z * (q - 3.0)


@kernel
def _j2_potential(j2_factor, x, y, z):
    """J2's potential energy per unit mass at (x, y, z) (m, ECI), J/kg (see :func:`_j2_accel`)."""
    r2 = x * x + y * y + z * z
    return j2_factor / 3.0 * (3.0 * z * z / r2 - 1.0) / (r2 * math.sqrt(r2))


@kernel
def _add_point_gravity(mech, pos, force):
    """Point-mass gravity -mu m r/|r|^3 on every node that carries a point mass (MODEL.md),
    plus m times the J2 acceleration when ``mech.j2_factor`` is not 0 (:func:`_j2_accel`)."""
    for k in range(pos.shape[0]):
        m = mech.point_mass[k]
        if m != 0.0:
            r2 = pos[k, 0] ** 2 + pos[k, 1] ** 2 + pos[k, 2] ** 2
            s = mech.mu * m / (r2 * math.sqrt(r2))
            for j in range(3):
                force[k, j] -= s * pos[k, j]
            if mech.j2_factor != 0.0:
                ax, ay, az = _j2_accel(mech.j2_factor, pos[k, 0], pos[k, 1], pos[k, 2])
                force[k, 0] += m * ax
                force[k, 1] += m * ay
                force[k, 2] += m * az


@kernel
def axial_force(mech, pos, vel, e):
    """Axial force T_e = E A (eps + alpha eps_dot) of element e, N (MODEL.md; paper Eq. 3, 5).

    eps = (r'.r' - 1)/2 is the Green-Lagrange strain, eps_dot = r'.r_dot'; with ``slack`` the
    force is clipped at zero (a string cannot push).
    """
    inv_l = 1.0 / mech.element_length
    rp_dot_rp = 0.0
    rp_dot_vp = 0.0
    for j in range(3):
        rp = (pos[e + 1, j] - pos[e, j]) * inv_l
        rp_dot_rp += rp * rp
        rp_dot_vp += rp * (vel[e + 1, j] - vel[e, j]) * inv_l
    tension = mech.axial_stiffness * 0.5 * (rp_dot_rp - 1.0) + mech.axial_damping * rp_dot_vp
    if mech.slack and tension < 0.0:
        tension = 0.0
    return tension


@kernel
def ancf_forces(mech, pos, vel, f_ext, force):
    """Generalised nodal forces of the ANCF tether, N (MODEL.md; paper Eq. 27-31).

    force = f_ext + axial (+T_e r' on node e, -T_e r' on node e+1) + gravity (Gauss quadrature
    of -(l_e/2) Int mu rho A N^T r/|r|^3 dxi on each element, -mu m r/|r|^3 on point masses),
    with the J2 acceleration (:func:`_j2_accel`) in the same quadrature when
    ``mech.j2_factor`` is not 0.
    """
    n = pos.shape[0]
    for k in range(n):
        for j in range(3):
            force[k, j] = f_ext[k, j]
    _add_point_gravity(mech, pos, force)
    inv_l = 1.0 / mech.element_length
    gravity_scale = mech.mu * mech.line_density * 0.5 * mech.element_length
    for e in range(n - 1):
        tension = axial_force(mech, pos, vel, e) * inv_l
        for j in range(3):
            pull = tension * (pos[e + 1, j] - pos[e, j])
            force[e, j] += pull
            force[e + 1, j] -= pull
        for q in range(mech.gauss_xi.shape[0]):
            n1 = 0.5 * (1.0 - mech.gauss_xi[q])
            n2 = 0.5 * (1.0 + mech.gauss_xi[q])
            x = n1 * pos[e, 0] + n2 * pos[e + 1, 0]
            y = n1 * pos[e, 1] + n2 * pos[e + 1, 1]
            z = n1 * pos[e, 2] + n2 * pos[e + 1, 2]
            r2 = x * x + y * y + z * z
            s = gravity_scale * mech.gauss_w[q] / (r2 * math.sqrt(r2))
            force[e, 0] -= s * n1 * x
            force[e, 1] -= s * n1 * y
            force[e, 2] -= s * n1 * z
            force[e + 1, 0] -= s * n2 * x
            force[e + 1, 1] -= s * n2 * y
            force[e + 1, 2] -= s * n2 * z
            if mech.j2_factor != 0.0:
                ax, ay, az = _j2_accel(mech.j2_factor, x, y, z)
                weight = mech.line_density * 0.5 * mech.element_length * mech.gauss_w[q]
                force[e, 0] += weight * n1 * ax
                force[e, 1] += weight * n1 * ay
                force[e, 2] += weight * n1 * az
                force[e + 1, 0] += weight * n2 * ax
                force[e + 1, 1] += weight * n2 * ay
                force[e + 1, 2] += weight * n2 * az


@kernel
def dumbbell_accel(mech, pos, vel, f_ext, acc):
    """Accelerations of the dumbbell's two masses, m/s^2 (MODEL.md "Dumbbell model").

    The rod force is lambda d with d = r_1 - r_0 and lambda chosen so that the constraint
    g = (d.d - L^2)/2 obeys g'' + 2 beta g' + beta^2 g = 0 (Baumgarte).  External and gravity
    forces act on the two masses; the distributed Lorentz load arrives as the generalised forces
    of its two ends (``core/electrodynamics.py``: exact force and moment).
    """
    for k in range(2):
        for j in range(3):
            acc[k, j] = f_ext[k, j]
    _add_point_gravity(mech, pos, acc)
    m0 = mech.point_mass[0]
    m1 = mech.point_mass[1]
    for j in range(3):
        acc[0, j] /= m0
        acc[1, j] /= m1
    d_dot_d = 0.0
    d_dot_v = 0.0
    v_dot_v = 0.0
    d_dot_a = 0.0
    for j in range(3):
        d = pos[1, j] - pos[0, j]
        v = vel[1, j] - vel[0, j]
        d_dot_d += d * d
        d_dot_v += d * v
        v_dot_v += v * v
        d_dot_a += d * (acc[1, j] - acc[0, j])
    beta = mech.constraint_rate
    g = 0.5 * (d_dot_d - mech.element_length ** 2)
    lam = (v_dot_v + d_dot_a + 2.0 * beta * d_dot_v + beta * beta * g) / (
        d_dot_d * (1.0 / m0 + 1.0 / m1))
    for j in range(3):
        d = pos[1, j] - pos[0, j]
        acc[0, j] += lam * d / m0
        acc[1, j] -= lam * d / m1
    return lam * math.sqrt(d_dot_d)


@kernel
def accelerations(mech, pos, vel, f_ext, force, acc):
    """Node accelerations of either model, m/s^2; ``force`` is scratch of the same shape."""
    if mech.kind == ANCF:
        ancf_forces(mech, pos, vel, f_ext, force)
        solve_mass(mech, force, acc)
    else:
        dumbbell_accel(mech, pos, vel, f_ext, acc)


@kernel
def potential_energy(mech, pos):
    """Gravity plus strain energy, J, with the same quadrature as the forces (their potential).

    Strain energy Sum_e l_e E A eps_e^2 / 2 (only eps > 0 with ``slack``); gravity
    -Sum mu m_k/|r_k| - Sum_e (l_e/2) Sum_q w_q mu rho A / |r(xi_q)|, plus J2's potential
    (:func:`_j2_potential`) at the same points when ``mech.j2_factor`` is not 0.
    """
    energy = 0.0
    n = pos.shape[0]
    for k in range(n):
        m = mech.point_mass[k]
        if m != 0.0:
            energy -= mech.mu * m / math.sqrt(pos[k, 0] ** 2 + pos[k, 1] ** 2 + pos[k, 2] ** 2)
            if mech.j2_factor != 0.0:
                energy += m * _j2_potential(mech.j2_factor, pos[k, 0], pos[k, 1], pos[k, 2])
    if mech.kind != ANCF:
        return energy
    inv_l = 1.0 / mech.element_length
    gravity_scale = mech.mu * mech.line_density * 0.5 * mech.element_length
    for e in range(n - 1):
        rp_dot_rp = 0.0
        for j in range(3):
            rp = (pos[e + 1, j] - pos[e, j]) * inv_l
            rp_dot_rp += rp * rp
        eps = 0.5 * (rp_dot_rp - 1.0)
        if eps > 0.0 or not mech.slack:
            energy += 0.5 * mech.axial_stiffness * eps * eps * mech.element_length
        for q in range(mech.gauss_xi.shape[0]):
            n1 = 0.5 * (1.0 - mech.gauss_xi[q])
            n2 = 0.5 * (1.0 + mech.gauss_xi[q])
            r2 = 0.0
            for j in range(3):
                x = n1 * pos[e, j] + n2 * pos[e + 1, j]
                r2 += x * x
            energy -= gravity_scale * mech.gauss_w[q] / math.sqrt(r2)
            if mech.j2_factor != 0.0:
                weight = mech.line_density * 0.5 * mech.element_length * mech.gauss_w[q]
                energy += weight * _j2_potential(
                    mech.j2_factor, n1 * pos[e, 0] + n2 * pos[e + 1, 0],
                    n1 * pos[e, 1] + n2 * pos[e + 1, 1], n1 * pos[e, 2] + n2 * pos[e + 1, 2])
    return energy


@kernel
def kinetic_energy(mech, vel):
    """Kinetic energy v^T M v / 2 with the consistent mass matrix, J."""
    n = vel.shape[0]
    energy = 0.0
    for k in range(n):
        for j in range(3):
            energy += 0.5 * mech.mass_diag[k] * vel[k, j] * vel[k, j]
            if k < n - 1:
                energy += mech.mass_off * vel[k, j] * vel[k + 1, j]
    return energy
