"""Classical fourth-order Runge-Kutta (the paper's integrator, Section 3) and its step size.

The kernels are allocation-free: the caller owns a :func:`workspace` and passes it in.  The
generalised nodal force ``f_ext`` (the electrodynamics hook) is held constant through the four
stages of a step.  The loops over steps and the checks after each step are shared with
generalized-alpha: :mod:`edt_sim_ros.core.stepping`, :mod:`edt_sim_ros.core.guards`.
"""

import numpy as np

from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.mechanics import accelerations

_STAGES = 9  # a1..a4, v2..v4, trial positions, force scratch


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
