"""RK4 with the electrodynamic force recomputed inside the numba loop (issue 3, "Coupling").

:func:`propagate_electrodynamic` takes ``steps`` RK4 steps like :func:`edt_sim_ros.core.rk4.
propagate`, and before each step that is due it evaluates the closed-circuit Lorentz force of
the present state (:func:`edt_sim_ros.core.electrodynamics.closed_circuit_force`: IGRF-13,
motional field, OML current, nodal assembly).  The force applied through the step's four
stages is ``f_ext + s F_closed`` with s = 1 when the switch is closed and 0 when it is open
(MODEL.md "EMF, current and Lorentz force"; paper Section 3: the force is held through a step,
as the mechanics' ``f_ext`` hook always was).

Due means: every step when ``update_period_s`` is 0; otherwise at the first step that starts
at or after the next multiple k T_ed of the update period (the force is then held for T_ed).

The kernel keeps the two force arrays apart in a :class:`Coupling` record: ``closed_force_eci``
(what the closed circuit would give: what a controller needs, MODEL.md "Control law") and
``applied_force_eci`` (zero while the switch is open), and accumulates time integrals over the
steps it takes (left-point rule: exact for quantities held through each step) so that a run
can report time means without sampling.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.electrodynamics import closed_circuit_force
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.oml import OmlStatus
from edt_sim_ros.core.rk4 import FINITE, restore_if_non_finite, rk4_step, save_state

__all__ = ["Coupling", "OML_FAILED", "coupling", "propagate_electrodynamic", "refresh_applied"]

# Status of propagate_electrodynamic beyond rk4's FINITE / NON_FINITE_*: the OML solve failed
# at the start of a step (its OmlStatus is in scalars[OML_STATUS]); the state is that step's.
OML_FAILED = 3

# Indices into Coupling.scalars
NEXT_UPDATE_S = 0  # time of the next due recomputation, s (update_period_s > 0)
CURRENT_AVAILABLE_A = 1  # I_av of the closed circuit, last computation, A
CURRENT_CATHODE_A = 2  # I(L) of the closed circuit, last computation, A
LAST_UPDATE_S = 3  # time of the last computation, s
OML_STATUS = 4  # OmlStatus of the last computation
INT_TIME_S = 5  # Int dt over the steps taken, s
INT_CURRENT_AVAILABLE_AS = 6  # Int I_av(closed) dt, A s
INT_CURRENT_APPLIED_AS = 7  # Int s I_av dt (the current actually flowing), A s
INT_FORCE_NS = 8  # Int |Sum_k F_applied,k| dt, N s
WORK_J = 9  # Sum over steps of Sum_k F_applied,k . (r_k(t + dt) - r_k(t)), J: the work the
#             applied Lorentz force did (it is held through the step, so this is exact for it)
UPDATES = 10  # number of OML solves done
_N_SCALARS = 11

_TIME_TOLERANCE_S = 1e-9


class Coupling(NamedTuple):
    """The electrodynamic state carried between steps (ECI, SI units)."""

    closed_force_eci: np.ndarray  # (n_nodes, 3) nodal Lorentz force of the closed circuit, N
    closed_total_eci: np.ndarray  # (3,) its sum F_l, N
    applied_force_eci: np.ndarray  # (n_nodes, 3) the force applied: s F_closed, N
    step_force_eci: np.ndarray  # (n_nodes, 3) scratch: f_ext + applied, N
    scalars: np.ndarray  # (_N_SCALARS,) see the index constants above


def coupling(n_nodes):
    """A zeroed :class:`Coupling` for ``n_nodes`` nodes (first computation due at t = 0)."""
    scalars = np.zeros(_N_SCALARS)
    scalars[LAST_UPDATE_S] = math.nan
    return Coupling(np.zeros((n_nodes, 3)), np.zeros(3), np.zeros((n_nodes, 3)),
                    np.zeros((n_nodes, 3)), scalars)


@kernel
def refresh_applied(state, switch_closed):
    """applied = closed (switch closed) or 0 (open), in place; returns |Sum_k applied_k|, N."""
    scale = 1.0 if switch_closed else 0.0
    n = state.closed_force_eci.shape[0]
    fx = 0.0
    fy = 0.0
    fz = 0.0
    for k in range(n):
        for j in range(3):
            state.applied_force_eci[k, j] = scale * state.closed_force_eci[k, j]
        fx += state.applied_force_eci[k, 0]
        fy += state.applied_force_eci[k, 1]
        fz += state.applied_force_eci[k, 2]
    return math.sqrt(fx * fx + fy * fy + fz * fz)


@kernel
def update_force(ed, pos, vel, t_s, ed_work, state):
    """Closed-circuit force of the present state into ``state``; returns the OmlStatus int."""
    status, _, cathode_a, _, mean_a = closed_circuit_force(
        ed, pos, vel, t_s, ed_work, state.closed_force_eci, state.closed_total_eci)
    scalars = state.scalars
    scalars[OML_STATUS] = status
    scalars[UPDATES] += 1.0
    if status != OmlStatus.OK.value:
        return status
    scalars[CURRENT_AVAILABLE_A] = mean_a
    scalars[CURRENT_CATHODE_A] = cathode_a
    scalars[LAST_UPDATE_S] = t_s
    return status


@kernel
def propagate_electrodynamic(mech, ed, pos, vel, f_ext, t0_s, dt, steps, update_period_s,
                             switch_closed, work, ed_work, state):
    """Take ``steps`` RK4 steps of ``dt`` seconds in place, with the Lorentz force.

    Parameters
    ----------
    mech : mechanics.Mechanics
    ed : electrodynamics.Electrodynamics
    pos, vel : ndarray, shape (n_nodes, 3)
        Node positions (m) and velocities (m/s), ECI; advanced in place.
    f_ext : ndarray, shape (n_nodes, 3)
        External generalised nodal force added on top of the Lorentz force, N.
    t0_s : float
        Time of the first step's start since the epoch, s.
    dt : float
        Step, s.
    steps : int
        Number of steps.
    update_period_s : float
        T_ed, s; 0 recomputes the force at the start of every step.
    switch_closed : bool
        Switch state for these steps.
    work : ndarray
        :func:`edt_sim_ros.core.rk4.workspace` of ``n_nodes``.
    ed_work : electrodynamics.Workspace
        For ``n_nodes`` (its warm start is carried between calls).
    state : Coupling
        Forces and integrals, updated in place.

    Returns
    -------
    completed : int
        Steps completed.
    status : int
        ``rk4.FINITE``; ``rk4.NON_FINITE_POSITION`` or ``NON_FINITE_VELOCITY`` (state
        restored to the last finite one, as in :func:`~edt_sim_ros.core.rk4.propagate`); or
        :data:`OML_FAILED` (the OML status is ``state.scalars[OML_STATUS]``; the state is the
        one at the start of the failed step, t0_s + completed dt).
    """
    n = pos.shape[0]
    last_pos, last_vel = work[9], work[10]
    scalars = state.scalars
    applied = state.applied_force_eci
    force = state.step_force_eci
    magnitude = refresh_applied(state, switch_closed)
    scale = 1.0 if switch_closed else 0.0
    for step in range(steps):
        t = t0_s + step * dt
        if update_period_s <= 0.0 or t >= scalars[NEXT_UPDATE_S] - _TIME_TOLERANCE_S:
            if update_force(ed, pos, vel, t, ed_work, state) != OmlStatus.OK.value:
                return step, OML_FAILED
            magnitude = refresh_applied(state, switch_closed)
            if update_period_s > 0.0:
                while scalars[NEXT_UPDATE_S] <= t + _TIME_TOLERANCE_S:
                    scalars[NEXT_UPDATE_S] += update_period_s
        for k in range(n):
            for j in range(3):
                force[k, j] = f_ext[k, j] + applied[k, j]
        save_state(pos, vel, last_pos, last_vel)
        rk4_step(mech, pos, vel, force, dt, work)
        status = restore_if_non_finite(pos, vel, last_pos, last_vel)
        if status != FINITE:
            return step, status
        step_work = 0.0
        for k in range(n):
            for j in range(3):
                step_work += applied[k, j] * (pos[k, j] - last_pos[k, j])
        scalars[INT_TIME_S] += dt
        scalars[INT_CURRENT_AVAILABLE_AS] += scalars[CURRENT_AVAILABLE_A] * dt
        scalars[INT_CURRENT_APPLIED_AS] += scale * scalars[CURRENT_AVAILABLE_A] * dt
        scalars[INT_FORCE_NS] += magnitude * dt
        scalars[WORK_J] += step_work
    return steps, FINITE
