"""Classical fourth-order Runge-Kutta (the paper's integrator, Section 3) and its step size.

The kernels are allocation-free: the caller owns a :func:`workspace` and passes it in.  The
generalised nodal force ``f_ext`` (the electrodynamics hook) is held constant through the four
stages of a step.
"""

import math

import numpy as np

from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.mechanics import accelerations

_STAGES = 11  # a1..a4, v2..v4, trial positions, force scratch, last finite positions, velocities

FINITE = 0
NON_FINITE_POSITION = 1
NON_FINITE_VELOCITY = 2


def workspace(n_nodes):
    """Scratch memory for :func:`rk4_step` on ``n_nodes`` nodes."""
    return np.zeros((_STAGES, n_nodes, 3))


@kernel
def rk4_step(mech, pos, vel, f_ext, dt, work):
    """Advance positions (m) and velocities (m/s) by one RK4 step of ``dt`` seconds, in place."""
    a1, a2, a3, a4 = work[0], work[1], work[2], work[3]
    v2, v3, v4, x, force = work[4], work[5], work[6], work[7], work[8]
    n = pos.shape[0]
    half = 0.5 * dt
    accelerations(mech, pos, vel, f_ext, force, a1)
    for k in range(n):
        for j in range(3):
            x[k, j] = pos[k, j] + half * vel[k, j]
            v2[k, j] = vel[k, j] + half * a1[k, j]
    accelerations(mech, x, v2, f_ext, force, a2)
    for k in range(n):
        for j in range(3):
            x[k, j] = pos[k, j] + half * v2[k, j]
            v3[k, j] = vel[k, j] + half * a2[k, j]
    accelerations(mech, x, v3, f_ext, force, a3)
    for k in range(n):
        for j in range(3):
            x[k, j] = pos[k, j] + dt * v3[k, j]
            v4[k, j] = vel[k, j] + dt * a3[k, j]
    accelerations(mech, x, v4, f_ext, force, a4)
    sixth = dt / 6.0
    for k in range(n):
        for j in range(3):
            pos[k, j] += sixth * (vel[k, j] + 2.0 * (v2[k, j] + v3[k, j]) + v4[k, j])
            vel[k, j] += sixth * (a1[k, j] + 2.0 * (a2[k, j] + a3[k, j]) + a4[k, j])


@kernel
def propagate(mech, pos, vel, f_ext, dt, steps, work):
    """Take ``steps`` RK4 steps of ``dt`` seconds in place.

    Returns ``(completed, status)``: on success ``(steps, FINITE)``; when a position or
    velocity turns non-finite, the number of steps completed before it, the status
    ``NON_FINITE_POSITION`` or ``NON_FINITE_VELOCITY``, and the state restored to the last
    finite one, so that no NaN ever reaches an output.
    """
    last_pos, last_vel = work[9], work[10]
    for step in range(steps):
        save_state(pos, vel, last_pos, last_vel)
        rk4_step(mech, pos, vel, f_ext, dt, work)
        status = restore_if_non_finite(pos, vel, last_pos, last_vel)
        if status != FINITE:
            return step, status
    return steps, FINITE


@kernel
def save_state(pos, vel, last_pos, last_vel):
    """Copy the state into ``last_pos``, ``last_vel``, for :func:`restore_if_non_finite`."""
    for k in range(pos.shape[0]):
        for j in range(3):
            last_pos[k, j] = pos[k, j]
            last_vel[k, j] = vel[k, j]


@kernel
def restore_if_non_finite(pos, vel, last_pos, last_vel):
    """If a position or velocity is not finite, put back the last state; return the status."""
    pos_sum = 0.0
    vel_sum = 0.0
    for k in range(pos.shape[0]):
        for j in range(3):
            pos_sum += pos[k, j]
            vel_sum += vel[k, j]
    if math.isfinite(pos_sum) and math.isfinite(vel_sum):
        return FINITE
    for k in range(pos.shape[0]):
        for j in range(3):
            pos[k, j] = last_pos[k, j]
            vel[k, j] = last_vel[k, j]
    return NON_FINITE_POSITION if not math.isfinite(pos_sum) else NON_FINITE_VELOCITY


def rk4_amplification(z):
    """RK4's amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (complex z = lambda dt)."""
    return 1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24


def stable_step_kelvin_voigt(omega_max, alpha_s, fraction):
    """Largest RK4 step, s, stable for every mode of a Kelvin-Voigt structure, times ``fraction``.

    A mode of undamped angular frequency omega has the eigenvalues of
    lambda^2 + alpha omega^2 lambda + omega^2 = 0 (stiffness-proportional damping).  The step is
    the largest dt with |R(lambda dt)| <= 1 for all omega in (0, omega_max], found by bisection.

    Parameters
    ----------
    omega_max : float
        Upper bound of the structure's angular frequencies, rad/s.
    alpha_s : float
        Kelvin-Voigt coefficient alpha, s.
    fraction : float
        Safety fraction of the limit, in (0, 1].
    """
    omega = omega_max * np.linspace(1e-3, 1.0, 400)
    disc = np.sqrt((alpha_s * omega ** 2) ** 2 - 4 * omega ** 2 + 0j)
    eigen = np.concatenate([(-alpha_s * omega ** 2 + disc) / 2, (-alpha_s * omega ** 2 - disc) / 2])

    def stable(dt):
        return np.all(np.abs(rk4_amplification(eigen * dt)) <= 1.0 + 1e-12)

    low, high = 0.0, 3.0 / omega_max
    while stable(high):
        high *= 2
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return fraction * low
