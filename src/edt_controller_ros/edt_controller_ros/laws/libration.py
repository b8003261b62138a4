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

Kernels
-------
The helpers are numba kernels of 3-tuples of floats, called once per control period: numpy on
3-vectors cost most of a period (``np.cross`` ~10 us, ``eigh`` ~10 us; issue 15). The public
functions take and return arrays as before and call the same kernels. :class:`LibrationRate`
keeps each state's :class:`LvlhView` (its positions about G in LVLH components, their second
moment, the chord), so a law reads the line and the rates without a second pass. The line's
principal axis is a power iteration from the chord (a tether's lateral spread is far below its
length, so it converges in a few steps), with numpy's ``eigh`` behind it.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_controller_ros.jit import kernel

#: power iterations for the line's principal axis before falling back to a full eigensolve
_MAX_POWER_ITERATIONS = 64
#: change of the unit axis between two power iterations below which it has converged
_AXIS_TOLERANCE = 1e-15


@kernel
def dot(a, b):
    """a . b of two 3-tuples (or arrays (3,)) of floats."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def _scaled(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@kernel
def _lvlh(r, v):
    """(r_hat, a_hat, h_hat) of G as 3-tuples, and r x v, from 3-tuples r, v."""
    r_hat = _scaled(r, 1.0 / math.sqrt(dot(r, r)))
    h = _cross(r, v)
    h_hat = _scaled(h, 1.0 / math.sqrt(dot(h, h)))
    return (r_hat, _cross(h_hat, r_hat), h_hat), h


def _triple(vector):
    """A 3-vector (array or sequence) as a 3-tuple of floats, what the kernels take."""
    x, y, z = np.asarray(vector, dtype=np.float64).tolist()
    return x, y, z


def orbital_rate_vector(r_com_eci_m, v_com_eci_mps):
    """n h_hat = r_G x v_G / |r_G|^2, rad/s, ECI: the angular velocity of G's LVLH frame."""
    r = _triple(r_com_eci_m)
    return np.array(_scaled(_cross(r, _triple(v_com_eci_mps)), 1.0 / dot(r, r)))


def lvlh_axes(r_com_eci_m, v_com_eci_mps):
    """(r_hat, a_hat, h_hat) of G, unit vectors in ECI (MODEL.md "Frames and time")."""
    axes, _ = _lvlh(_triple(r_com_eci_m), _triple(v_com_eci_mps))
    return tuple(np.array(axis) for axis in axes)


@kernel
def _mean_rotation_rate(rho_prev_m, rho_now_m, dt_s):
    """:func:`mean_rotation_rate` as a 3-tuple (in the points' own components)."""
    wx = wy = wz = 0.0
    mid_square = 0.0
    for k in range(rho_now_m.shape[0]):
        p = (rho_prev_m[k, 0], rho_prev_m[k, 1], rho_prev_m[k, 2])
        q = (rho_now_m[k, 0], rho_now_m[k, 1], rho_now_m[k, 2])
        c = _cross(p, q)
        wx += c[0]
        wy += c[1]
        wz += c[2]
        for j in range(3):
            mid = 0.5 * (p[j] + q[j])
            mid_square += mid * mid
    return _scaled((wx, wy, wz), 1.0 / (dt_s * mid_square))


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
    return np.array(_mean_rotation_rate(np.ascontiguousarray(rho_prev_m, dtype=np.float64),
                                        np.ascontiguousarray(rho_now_m, dtype=np.float64),
                                        float(dt_s)))


@kernel
def _power_iteration(moment, chord):
    """Unit eigenvector of the largest eigenvalue of the symmetric 3 x 3 ``moment`` (nested
    3-tuples) by power iteration from ``chord``, on its side, and whether it converged."""
    v = chord
    for _ in range(_MAX_POWER_ITERATIONS):
        w = (dot(moment[0], v), dot(moment[1], v), dot(moment[2], v))
        size = math.sqrt(dot(w, w))
        if not 0.0 < size < math.inf:
            break
        w = _scaled(w, 1.0 / size)
        if max(abs(w[0] - v[0]), abs(w[1] - v[1]), abs(w[2] - v[2])) <= _AXIS_TOLERANCE:
            return (w if dot(w, chord) > 0.0 else _scaled(w, -1.0)), True
        v = w
    return v, False


def _principal_axis(moment, chord):
    """Unit eigenvector of the largest eigenvalue of the symmetric 3 x 3 ``moment`` (nested
    3-tuples), on the side of ``chord``: power iteration from the chord (a tether's lateral
    spread is far below its length, so a few iterations converge), else a full eigensolve."""
    axis, converged = _power_iteration(moment, chord)
    if converged:
        return axis
    _, vectors = np.linalg.eigh(np.array(moment))
    axis = _triple(vectors[:, -1])
    return axis if dot(axis, chord) > 0.0 else _scaled(axis, -1.0)


@kernel
def _second_moment(rho_m):
    """rho^T rho (nested 3-tuples) and the chord rho_last - rho_first of points (n, 3)."""
    m = np.zeros((3, 3))
    for k in range(rho_m.shape[0]):
        for i in range(3):
            for j in range(3):
                m[i, j] += rho_m[k, i] * rho_m[k, j]
    last = rho_m.shape[0] - 1
    return (((m[0, 0], m[0, 1], m[0, 2]), (m[1, 0], m[1, 1], m[1, 2]),
             (m[2, 0], m[2, 1], m[2, 2])),
            (rho_m[last, 0] - rho_m[0, 0], rho_m[last, 1] - rho_m[0, 1],
             rho_m[last, 2] - rho_m[0, 2]))


def mean_line_direction(rho_m):
    """Unit direction of the tether line about G, toward the last node (the sub-satellite).

    The principal axis (largest second moment, equal weights) of the node positions relative
    to G; for a straight tether, the line itself.
    """
    return np.array(_principal_axis(*_second_moment(np.ascontiguousarray(rho_m,
                                                                          dtype=np.float64))))


@kernel
def pitch_roll_lvlh(e):
    """(theta, phi), rad, of the unit line e in LVLH components (r, a, h)."""
    return math.atan2(e[1], -e[0]), math.asin(min(1.0, max(-1.0, e[2])))


@kernel
def components(v, axes):
    """The components of the ECI 3-vector ``v`` along ``axes`` (a 3-tuple of 3-tuples)."""
    return dot(v, axes[0]), dot(v, axes[1]), dot(v, axes[2])


def pitch_roll(e_eci, axes):
    """(theta, phi), rad: pitch and roll of the unit line e (main -> sub) in LVLH ``axes``."""
    return pitch_roll_lvlh(components(_triple(e_eci), tuple(_triple(axis) for axis in axes)))


@kernel
def rate_axes_lvlh(theta, phi):
    """(b_theta, b_phi) of :func:`rate_axes` in LVLH components (r, a, h)."""
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    e = (-cp * ct, cp * st, sp)
    return _cross(e, (cp * st, cp * ct, 0.0)), _cross(e, (sp * ct, -sp * st, cp))


def rate_axes(theta, phi, axes):
    """(b_theta, b_phi), ECI: omega_rel = theta_dot b_theta + phi_dot b_phi for the line e.

    b_q = e x de/dq (q = theta, phi), so that the generalised moments of a moment tau about G
    are Q_theta = tau . b_theta and Q_phi = tau . b_phi. |b_theta| = cos(phi), |b_phi| = 1, and
    they are orthogonal.
    """
    frame = np.column_stack(axes)  # LVLH components -> ECI
    return tuple(frame @ np.array(b) for b in rate_axes_lvlh(float(theta), float(phi)))


@kernel
def pitch_roll_rates_lvlh(omega, theta, phi):
    """(theta_dot, phi_dot), rad/s, from omega_rel in LVLH components."""
    b_theta, b_phi = rate_axes_lvlh(theta, phi)
    return dot(omega, b_theta) / max(math.cos(phi) ** 2, 1e-300), dot(omega, b_phi)


def pitch_roll_rates(omega_rel_eci, theta, phi, axes):
    """(theta_dot, phi_dot), rad/s, of the line whose angular velocity relative to LVLH is given."""
    return pitch_roll_rates_lvlh(components(_triple(omega_rel_eci),
                                            tuple(_triple(axis) for axis in axes)),
                                 float(theta), float(phi))


@kernel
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


@kernel
def _observe(r_nodes, r_com, v_com, rho_out):
    """LVLH axes, orbital rate, rho in LVLH components (into ``rho_out``), its second moment and
    chord: what :func:`lvlh_view` keeps of a state, in one call."""
    r = (r_com[0], r_com[1], r_com[2])
    axes, h = _lvlh(r, (v_com[0], v_com[1], v_com[2]))
    for k in range(r_nodes.shape[0]):
        d = (r_nodes[k, 0] - r[0], r_nodes[k, 1] - r[1], r_nodes[k, 2] - r[2])
        for i in range(3):
            rho_out[k, i] = dot(d, axes[i])
    moment, chord = _second_moment(rho_out)
    return axes, math.sqrt(dot(h, h)) / dot(r, r), moment, chord


class LvlhView(NamedTuple):
    """One state in the LVLH frame of its centre of mass G (what :class:`LibrationRate` keeps).

    ``axes`` and the vectors are 3-tuples of floats; components (r, a, h) are along
    (r_hat, a_hat, h_hat).
    """

    time_s: float  #: the state's time, s
    axes: tuple  #: (r_hat, a_hat, h_hat), unit vectors, ECI
    n_rad_s: float  #: orbital rate of G, |r_G x v_G| / |r_G|^2, rad/s
    rho_lvlh_m: np.ndarray  #: (n, 3) node positions about G, m, LVLH components
    second_moment_m2: tuple  #: rho^T rho (nested 3-tuples), m^2, LVLH components
    chord_lvlh_m: tuple  #: rho_last - rho_first, m, LVLH components

    def line(self):
        """The unit line e (:func:`mean_line_direction`), LVLH components."""
        return _principal_axis(self.second_moment_m2, self.chord_lvlh_m)


def lvlh_view(state):
    """The :class:`LvlhView` of a ControllerState."""
    rho = np.empty(state.r_nodes_eci_m.shape)
    axes, n, moment, chord = _observe(state.r_nodes_eci_m, state.r_com_eci_m,
                                      state.v_com_eci_mps, rho)
    return LvlhView(state.time_s, axes, n, rho, moment, chord)


class LibrationRate:
    """Remembers the previous state's node positions about G; gives omega_rel for the next one.

    ``update(state)`` returns omega_rel, rad/s, ECI: :func:`mean_rotation_rate` of the node
    positions about G taken in each state's own LVLH axes (so the frame's rotation, n h_hat, is
    removed exactly, whatever its component along the line), turned back to ECI with the present
    axes. A tether at rest in LVLH gives exactly zero. None for a first state, one whose time
    does not advance past the previous one, or one with a different node count (the memory then
    restarts from ``state``).

    Attributes
    ----------
    view : LvlhView or None
        The latest state in its LVLH frame.
    omega_lvlh : tuple or None
        The latest omega_rel in LVLH components (None when ``update`` returned None).
    """

    def __init__(self):
        self.view = None
        self.omega_lvlh = None

    def reset(self):
        """Forget the previous state."""
        self.view = self.omega_lvlh = None

    def update(self, state):
        prev, view = self.view, lvlh_view(state)
        self.view, self.omega_lvlh = view, None
        if prev is None or not view.time_s > prev.time_s \
                or prev.rho_lvlh_m.shape != view.rho_lvlh_m.shape:
            return None
        self.omega_lvlh, omega_eci = _relative_rate(prev.rho_lvlh_m, view.rho_lvlh_m,
                                                    view.time_s - prev.time_s, view.axes)
        return np.array(omega_eci)


@kernel
def _relative_rate(rho_prev_lvlh_m, rho_now_lvlh_m, dt_s, axes):
    """omega_rel in LVLH components (:func:`mean_rotation_rate` of the LVLH positions) and in
    ECI (turned back with the present ``axes``), 3-tuples, rad/s."""
    w = _mean_rotation_rate(rho_prev_lvlh_m, rho_now_lvlh_m, dt_s)
    r_hat, a_hat, h_hat = axes
    return w, (w[0] * r_hat[0] + w[1] * a_hat[0] + w[2] * h_hat[0],
               w[0] * r_hat[1] + w[1] * a_hat[1] + w[2] * h_hat[1],
               w[0] * r_hat[2] + w[1] * a_hat[2] + w[2] * h_hat[2])
