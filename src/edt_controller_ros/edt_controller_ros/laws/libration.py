"""The libration as a law sees it: rates from node positions, pitch and roll, the energy, the power.

Pure functions of SI arrays (no ROS), shared by ``libration_damper`` and ``energy_rate``.

Frames (MODEL.md "Frames and time"): the LVLH triad of the centre of mass G, r_hat = r_G/|r_G|,
h_hat = (r_G x v_G)/|r_G x v_G|, a_hat = h_hat x r_hat; it turns at n h_hat with
n = |r_G x v_G| / |r_G|^2 (the orbital rate of G).

Pitch theta and roll phi of a unit line direction e pointing from the main satellite toward the
sub-satellite, in LVLH components (r, a, h) (MODEL.md "Libration angle": pitch positive when the
sub-satellite leads along-track, roll positive toward h_hat)::

    e = (-cos(phi) cos(theta), cos(phi) sin(theta), sin(phi))

Rates without velocities
------------------------
The contract carries node positions, not node velocities, so the rate is a backward difference
over one control period. Not of the end-to-end chord: on the flexible tether the chord follows
the sub-satellite's swing in the string modes (period ~450 s for Case 1 at N = 20), and a law
switching on the chord's rate pumps that mode (ANCF N = 20, Case 1 captured at the main
satellite, exact moment, chord rate: pitch oscillation 2.40, 3.26, 3.08 deg per orbit against
2.38 deg with the switch open). The mean rotation rate of all nodes about G,

    omega = sum_k rho_k(t - dt) x rho_k(t) / (dt sum_k |(rho_k(t - dt) + rho_k(t)) / 2|^2),

rho_k = r_k - r_G, every node weighing the same (the nodes are equally spaced along the tether,
so this is the length-weighted rotation of the tether line about G), damps like the exact
mass-weighted rate from velocities (1.24, 0.41, 0.45 against 1.20, 0.45, 0.38 deg). It is taken
in LVLH axes (:class:`LibrationRate`), so it is the rate relative to the local vertical. For a
straight line turning rigidly by an angle da about an axis normal to it, omega = 2 tan(da/2)/dt:
exact to a relative (da)^2/12 (~1e-7 at the orbital rate and dt = 1 s). Its component along the
line is not observable and not used by the power (the moment of the nodal forces of a straight
tether is normal to it).
"""

import math

import numpy as np


def orbital_rate_vector(r_com_eci_m, v_com_eci_mps):
    """n h_hat = r_G x v_G / |r_G|^2, rad/s, ECI: the angular velocity of G's LVLH frame."""
    return np.cross(r_com_eci_m, v_com_eci_mps) / np.dot(r_com_eci_m, r_com_eci_m)


def lvlh_axes(r_com_eci_m, v_com_eci_mps):
    """(r_hat, a_hat, h_hat) of G, unit vectors in ECI (MODEL.md "Frames and time")."""
    r_hat = r_com_eci_m / np.linalg.norm(r_com_eci_m)
    h = np.cross(r_com_eci_m, v_com_eci_mps)
    h_hat = h / np.linalg.norm(h)
    return r_hat, np.cross(h_hat, r_hat), h_hat


def mean_rotation_rate(rho_prev_m, rho_now_m, dt_s):
    """Mean rotation rate of a set of points about the centre of mass, rad/s, inertial.

    Parameters
    ----------
    rho_prev_m, rho_now_m : ndarray (n, 3)
        Node positions relative to G, m, ECI, at t - dt and t.
    dt_s : float
        Time between them, s (> 0).

    Returns
    -------
    ndarray (3,)
        sum_k rho_prev_k x rho_now_k / (dt sum_k |rho_mid_k|^2), rho_mid the mean of the two
        (module docstring: the rate near t - dt/2, equal weights).
    """
    mid = 0.5 * (rho_prev_m + rho_now_m)
    return np.cross(rho_prev_m, rho_now_m).sum(axis=0) / (dt_s * float(np.sum(mid * mid)))


def mean_line_direction(rho_m):
    """Unit direction of the tether line about G, toward the last node (the sub-satellite).

    The principal axis (largest second moment, equal weights) of the node positions relative
    to G; for a straight tether, the line itself.
    """
    _, vectors = np.linalg.eigh(rho_m.T @ rho_m)
    axis = vectors[:, -1]
    return axis if np.dot(axis, rho_m[-1] - rho_m[0]) > 0.0 else -axis


def pitch_roll(e_eci, axes):
    """(theta, phi), rad: pitch and roll of the unit line e (main -> sub) in LVLH ``axes``."""
    r_hat, a_hat, h_hat = axes
    theta = math.atan2(float(np.dot(e_eci, a_hat)), -float(np.dot(e_eci, r_hat)))
    phi = math.asin(min(1.0, max(-1.0, float(np.dot(e_eci, h_hat)))))
    return theta, phi


def rate_axes(theta, phi, axes):
    """(b_theta, b_phi), ECI: omega_rel = theta_dot b_theta + phi_dot b_phi for the line e.

    b_q = e x de/dq (q = theta, phi), so that the generalised moments of a moment tau about G
    are Q_theta = tau . b_theta and Q_phi = tau . b_phi. |b_theta| = cos(phi), |b_phi| = 1, and
    they are orthogonal.
    """
    r_hat, a_hat, h_hat = axes
    frame = np.column_stack((r_hat, a_hat, h_hat))  # LVLH components -> ECI
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    e = frame @ np.array([-cp * ct, cp * st, sp])
    de_dtheta = frame @ np.array([cp * st, cp * ct, 0.0])
    de_dphi = frame @ np.array([sp * ct, -sp * st, cp])
    return np.cross(e, de_dtheta), np.cross(e, de_dphi)


def pitch_roll_rates(omega_rel_eci, theta, phi, axes):
    """(theta_dot, phi_dot), rad/s, of the line whose angular velocity relative to LVLH is given."""
    b_theta, b_phi = rate_axes(theta, phi, axes)
    return (float(np.dot(omega_rel_eci, b_theta)) / max(math.cos(phi) ** 2, 1e-300),
            float(np.dot(omega_rel_eci, b_phi)))


def libration_hamiltonian(theta, phi, theta_dot, phi_dot, n_rad_s):
    """Libration Hamiltonian of a rigid tether per unit moment of inertia, 1/s^2.

    H = 1/2 (theta_dot^2 cos^2 phi + phi_dot^2) + 1/2 n^2 sin^2 phi
        + 3/2 n^2 (1 - cos^2 theta cos^2 phi)

    (MODEL.md "Libration energy and energy-rate switching"): the Jacobi integral of a rigid rod
    in the LVLH frame of a circular orbit, zero at rest along the local vertical; conserved with
    no Lorentz force (tests/test_energy_rate.py checks it on the dumbbell). A pure pitch
    libration of amplitude A has H = 3/2 n^2 sin^2 A.

    Parameters
    ----------
    theta, phi : float
        Pitch and roll, rad.
    theta_dot, phi_dot : float
        Their rates relative to LVLH, rad/s.
    n_rad_s : float
        Orbital rate, rad/s.
    """
    cp2 = math.cos(phi) ** 2
    n2 = n_rad_s * n_rad_s
    return (0.5 * (theta_dot * theta_dot * cp2 + phi_dot * phi_dot)
            + 0.5 * n2 * math.sin(phi) ** 2 + 1.5 * n2 * (1.0 - math.cos(theta) ** 2 * cp2))


def libration_power(tau_eci_nm, omega_rel_eci):
    """sigma = tau . omega_rel, W: the power of the closed-circuit moment on the libration.

    Equals Q_theta theta_dot + Q_phi phi_dot (:func:`rate_axes`) for omega_rel normal to the
    line; dH/dt = u sigma / I with the switch u in {0, 1} (MODEL.md).
    """
    return float(np.dot(tau_eci_nm, omega_rel_eci))


class LibrationRate:
    """Remembers the previous state's node positions about G; gives omega_rel for the next one.

    ``update(state)`` returns omega_rel, rad/s, ECI: :func:`mean_rotation_rate` of the node
    positions about G taken in each state's own LVLH axes (so the frame's rotation, n h_hat, is
    removed exactly, whatever its component along the line), turned back to ECI with the present
    axes. A tether at rest in LVLH gives exactly zero. None for a first state, one whose time
    does not advance past the previous one, or one with a different node count (the memory then
    restarts from ``state``).
    """

    def __init__(self):
        self._prev = None  # (time_s, rho in LVLH components (n, 3)) of the previous state

    def reset(self):
        """Forget the previous state."""
        self._prev = None

    def update(self, state):
        frame = np.column_stack(lvlh_axes(state.r_com_eci_m, state.v_com_eci_mps))
        rho_lvlh = (state.r_nodes_eci_m - state.r_com_eci_m) @ frame
        prev, self._prev = self._prev, (state.time_s, rho_lvlh)
        if prev is None or not state.time_s > prev[0] or prev[1].shape != rho_lvlh.shape:
            return None
        return frame @ mean_rotation_rate(prev[1], rho_lvlh, state.time_s - prev[0])
