"""The analytic tangent of the ANCF tether's forces: the Newton matrix S = M + c_v C + c_q K.

K = -dF/dq and C = -dF/dv of :func:`edt_sim_ros.core.mechanics.ancf_forces` (MODEL.md "Tether
discretisation"), assembled as a block-tridiagonal matrix of 3x3 blocks (node k couples to
nodes k - 1 and k + 1 only), together with the consistent mass M (m_ij I3).

* Axial force of element e (nodes e, e + 1, r' = (r_(e+1) - r_e)/l_e, v' likewise):
  F_e = T r', F_(e+1) = -T r', T = E A (eps + alpha eps_dot), eps = (r'.r' - 1)/2,
  eps_dot = r'.v'.  With G = (1/l_e) [T I + E A r' r'^T + E A alpha r' v'^T] and
  D = (E A alpha / l_e) r' r'^T the element adds [[G, -G], [-G, G]] to K and [[D, -D], [-D, D]]
  to C.  While the slack clip holds (``slack`` and T < 0) the force is 0 and so are G and D:
  the element's stiffness drops out.
* Gravity, -mu m x/|x|^3 at a point x with mass m (a point mass, or a Gauss point of weight
  (l_e/2) w_q rho A with shape values n_a, n_b): H = (mu m/|x|^3) (I - 3 x x^T/|x|^2) added to K
  as n_a n_b H (the gravity-gradient tensor).
* External forces (the Lorentz force, held over a step) do not depend on the state.
* J2 (``gravity.j2``): its force is in the residual (:func:`~edt_sim_ros.core.mechanics.
  ancf_forces`) but its gradient, about J2 = 1e-3 of the point-mass gravity gradient above, is
  left out of K.  Newton still converges: the reference tether, i = 0.9 rad, 3000 steps of
  1 s took 6448 iterations with J2 against 6442 without (measured 2026-12-18), and
  tests/test_j2.py runs generalized-alpha with J2 and checks that the energy is conserved.
"""

import math

from edt_sim_ros.core.jit import kernel


@kernel
def _add_gravity_gradient(diag, lower, upper, k, n1, n2, x0, x1, x2, scale):
    """Add scale (I - 3 x x^T / |x|^2) / |x|^3 with shape factors n1, n2 on nodes k, k + 1."""
    r2 = x0 * x0 + x1 * x1 + x2 * x2
    s = scale / (r2 * math.sqrt(r2))
    x = (x0, x1, x2)
    for i in range(3):
        for j in range(3):
            h = -3.0 * s * x[i] * x[j] / r2
            if i == j:
                h += s
            diag[k, i, j] += n1 * n1 * h
            if n2 != 0.0:
                diag[k + 1, i, j] += n2 * n2 * h
                upper[k, i, j] += n1 * n2 * h
                lower[k + 1, i, j] += n1 * n2 * h


@kernel
def newton_matrix(mech, pos, vel, c_v, c_q, diag, lower, upper):
    """Assemble S = M + c_v C + c_q K at the state (pos, vel) into the blocks, in place.

    Parameters
    ----------
    mech : mechanics.Mechanics
        The ANCF tether.
    pos, vel : ndarray, shape (n_nodes, 3)
        Node positions (m) and velocities (m/s), ECI.
    c_v : float
        Weight of the damping matrix C = -dF/dv, s (generalized-alpha: gamma' h).
    c_q : float
        Weight of the stiffness matrix K = -dF/dq, s^2 (generalized-alpha: beta' h^2).
    diag, lower, upper : ndarray, shape (n_nodes, 3, 3)
        Blocks (k, k), (k, k - 1) and (k, k + 1) of S, kg (overwritten).
    """
    n = pos.shape[0]
    for k in range(n):
        for i in range(3):
            for j in range(3):
                diag[k, i, j] = 0.0
                lower[k, i, j] = 0.0
                upper[k, i, j] = 0.0
        for i in range(3):
            diag[k, i, i] = mech.mass_diag[k]
            if k > 0:
                lower[k, i, i] = mech.mass_off
            if k < n - 1:
                upper[k, i, i] = mech.mass_off
    for k in range(n):
        m = mech.point_mass[k]
        if m != 0.0:
            _add_gravity_gradient(diag, lower, upper, k, 1.0, 0.0, pos[k, 0], pos[k, 1],
                                  pos[k, 2], c_q * mech.mu * m)
    inv_l = 1.0 / mech.element_length
    ea = mech.axial_stiffness
    ea_alpha = mech.axial_damping
    gravity_scale = c_q * mech.mu * mech.line_density * 0.5 * mech.element_length
    for e in range(n - 1):
        rp = ((pos[e + 1, 0] - pos[e, 0]) * inv_l, (pos[e + 1, 1] - pos[e, 1]) * inv_l,
              (pos[e + 1, 2] - pos[e, 2]) * inv_l)
        vp = ((vel[e + 1, 0] - vel[e, 0]) * inv_l, (vel[e + 1, 1] - vel[e, 1]) * inv_l,
              (vel[e + 1, 2] - vel[e, 2]) * inv_l)
        rp_rp = rp[0] * rp[0] + rp[1] * rp[1] + rp[2] * rp[2]
        rp_vp = rp[0] * vp[0] + rp[1] * vp[1] + rp[2] * vp[2]
        tension = ea * 0.5 * (rp_rp - 1.0) + ea_alpha * rp_vp
        if not (mech.slack and tension < 0.0):
            for i in range(3):
                for j in range(3):
                    b = (c_q * inv_l * (ea * rp[i] * rp[j] + ea_alpha * rp[i] * vp[j])
                         + c_v * inv_l * ea_alpha * rp[i] * rp[j])
                    if i == j:
                        b += c_q * inv_l * tension
                    diag[e, i, j] += b
                    diag[e + 1, i, j] += b
                    upper[e, i, j] -= b
                    lower[e + 1, i, j] -= b
        for q in range(mech.gauss_xi.shape[0]):
            n1 = 0.5 * (1.0 - mech.gauss_xi[q])
            n2 = 0.5 * (1.0 + mech.gauss_xi[q])
            _add_gravity_gradient(diag, lower, upper, e, n1, n2,
                                  n1 * pos[e, 0] + n2 * pos[e + 1, 0],
                                  n1 * pos[e, 1] + n2 * pos[e + 1, 1],
                                  n1 * pos[e, 2] + n2 * pos[e + 1, 2],
                                  gravity_scale * mech.gauss_w[q])
