"""What stops a run at a step, shared by both integrators (issue 10: "a run whose state turns
non-finite or whose strain passes a physical bound stops at that step with the time and the
cause").

Every step a loop saves the state (:func:`save_state`), takes the step, then calls
:func:`check_step`: a non-finite position or velocity, or an element whose Green-Lagrange strain
eps = (|r_(e+1) - r_e|^2 / l_e^2 - 1) / 2 exceeds ``max_strain``, puts the saved state back and
returns the cause, so that the run stops at the last good step and no NaN reaches an output.
The step statuses are the module's integer constants (numba kernels return ints);
:class:`StepStatus` names them for Python callers.
"""

import enum
import math

from edt_sim_ros.core.jit import kernel

FINITE = 0  # the step is good
NON_FINITE_POSITION = 1  # a node position turned non-finite
NON_FINITE_VELOCITY = 2  # a node velocity turned non-finite
OML_FAILED = 3  # the OML solve at the start of a step failed (core/coupling.py)
STRAIN_EXCEEDED = 4  # an element's strain passed integrator.max_strain
NEWTON_FAILED = 5  # generalized-alpha's Newton did not converge (core/generalized_alpha.py)

# Indices into the caller's ``info`` array (what the stop message names)
INFO_ELEMENT = 0  # STRAIN_EXCEEDED: the element (0 = next to the main satellite)
INFO_STRAIN = 1  # STRAIN_EXCEEDED: its strain; NEWTON_FAILED: the last increment, m
INFO_ITERATIONS = 2  # NEWTON_FAILED: iterations done
INFO_SIZE = 3


class StepStatus(enum.IntEnum):
    """Names of the step statuses the kernels return."""

    FINITE = FINITE
    NON_FINITE_POSITION = NON_FINITE_POSITION
    NON_FINITE_VELOCITY = NON_FINITE_VELOCITY
    OML_FAILED = OML_FAILED
    STRAIN_EXCEEDED = STRAIN_EXCEEDED
    NEWTON_FAILED = NEWTON_FAILED


@kernel
def save_state(pos, vel, last_pos, last_vel):
    """Copy the state into ``last_pos``, ``last_vel``, for :func:`check_step`."""
    for k in range(pos.shape[0]):
        for j in range(3):
            last_pos[k, j] = pos[k, j]
            last_vel[k, j] = vel[k, j]


@kernel
def restore_state(pos, vel, last_pos, last_vel):
    """Put the saved state back into ``pos``, ``vel``."""
    for k in range(pos.shape[0]):
        for j in range(3):
            pos[k, j] = last_pos[k, j]
            vel[k, j] = last_vel[k, j]


@kernel
def check_step(pos, vel, last_pos, last_vel, element_length, max_strain, info):
    """Status of the state just stepped to; on anything but FINITE the saved state is restored.

    Parameters
    ----------
    pos, vel : ndarray, shape (n_nodes, 3)
        State after the step (m, m/s).
    last_pos, last_vel : ndarray, shape (n_nodes, 3)
        State before it (:func:`save_state`).
    element_length : float
        Unstretched length of each pair of consecutive nodes, m (the dumbbell's rod: L).
    max_strain : float
        Largest Green-Lagrange strain allowed.
    info : ndarray, shape (INFO_SIZE,)
        Receives the most strained element and its strain when the bound is exceeded.

    Returns
    -------
    int
        FINITE, NON_FINITE_POSITION, NON_FINITE_VELOCITY or STRAIN_EXCEEDED.
    """
    pos_sum = 0.0
    vel_sum = 0.0
    for k in range(pos.shape[0]):
        for j in range(3):
            pos_sum += pos[k, j]
            vel_sum += vel[k, j]
    if not (math.isfinite(pos_sum) and math.isfinite(vel_sum)):
        restore_state(pos, vel, last_pos, last_vel)
        return NON_FINITE_POSITION if not math.isfinite(pos_sum) else NON_FINITE_VELOCITY
    inv_l2 = 1.0 / (element_length * element_length)
    worst = 0
    worst_strain = -math.inf
    for e in range(pos.shape[0] - 1):
        d2 = 0.0
        for j in range(3):
            d = pos[e + 1, j] - pos[e, j]
            d2 += d * d
        strain = 0.5 * (d2 * inv_l2 - 1.0)
        if strain > worst_strain:
            worst = e
            worst_strain = strain
    if worst_strain > max_strain:
        info[INFO_ELEMENT] = worst
        info[INFO_STRAIN] = worst_strain
        restore_state(pos, vel, last_pos, last_vel)
        return STRAIN_EXCEEDED
    return FINITE
