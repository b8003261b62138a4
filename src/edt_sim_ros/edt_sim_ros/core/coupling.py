"""The integrators with the electrodynamic force recomputed inside the numba loop (issue 3,
"Coupling"; issue 9: either integrator).

:func:`propagate_electrodynamic` takes ``steps`` steps like :func:`edt_sim_ros.core.stepping.
propagate` (RK4 or generalized-alpha, :func:`edt_sim_ros.core.stepping.take_step`), and before
each step that is due it evaluates the closed-circuit Lorentz force once
(:func:`edt_sim_ros.core.electrodynamics.closed_circuit_force`: IGRF-13, motional field, OML
current, nodal assembly).  The force applied through the step (RK4's four stages; the
generalized-alpha equilibrium at the step's end) is ``f_ext + s F_closed`` with s = 1 when the
switch is closed and 0 when it is open (MODEL.md "EMF, current and Lorentz force"; paper
Section 3: the force is held through a step, as the mechanics' ``f_ext`` hook always was).

Where it is evaluated: RK4, at the state and time of the step's start (a lag of h/2 behind
the stages' mean time: second-order coupling, as RK4 always did).  generalized_alpha, by
default (``integrator.generalized_alpha_lorentz_force_at: predicted_end``): at the scheme's
predictor of the step's end, q_(n+1), v_(n+1) at t + dt
(:func:`edt_sim_ros.core.generalized_alpha.predict`), where its equilibrium is written, so the
held force is off by O(h^2) (the predictor's error in v) instead of the step start's O(h):
second order in the coupled run, at the same one OML solve per step (README, "Where the
Lorentz force is evaluated").  A (re)start of the scheme (the first step, after a capture or a
kick) first evaluates the force at the present state for a_n: one extra solve.
``step_start`` gives generalized_alpha RK4's rule (to compare).  With ``update_period_s`` > 0
the force is evaluated so at the step where it falls due.

Due means: every step when ``update_period_s`` is 0; otherwise at the first step that starts
at or after the next multiple k T_ed of the update period (the force is then held for T_ed).

The kernel keeps the two force arrays apart in a :class:`Coupling` record: ``closed_force_eci_n``
(what the closed circuit would give: what a controller needs, MODEL.md "Control law") and
``applied_force_eci_n`` (zero while the switch is open), and accumulates time integrals over the
steps it takes (each step's held value times dt: exact for the force and current the step
applies, wherever they were evaluated) so that a run can report time means without sampling.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core import generalized_alpha as ga
from edt_sim_ros.core.electrodynamics import closed_circuit_force
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.oml import OmlStatus
from edt_sim_ros.core.guards import FINITE, OML_FAILED
from edt_sim_ros.core.stepping import GENERALIZED_ALPHA, take_step

__all__ = ["Coupling", "OML_FAILED", "coupling", "propagate_electrodynamic", "refresh_applied"]

# OML_FAILED (core/guards.py): the OML solve failed at the start of a step (its OmlStatus is in
# scalars[OML_STATUS]); the state is that step's.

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

    closed_force_eci_n: np.ndarray  # (n_nodes, 3) nodal Lorentz force of the closed circuit, N
    closed_total_eci: np.ndarray  # (3,) its sum F_l, N
    applied_force_eci_n: np.ndarray  # (n_nodes, 3) the force applied: s F_closed, N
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
    n = state.closed_force_eci_n.shape[0]
    fx = 0.0
    fy = 0.0
    fz = 0.0
    for k in range(n):
        for j in range(3):
            state.applied_force_eci_n[k, j] = scale * state.closed_force_eci_n[k, j]
        fx += state.applied_force_eci_n[k, 0]
        fy += state.applied_force_eci_n[k, 1]
        fz += state.applied_force_eci_n[k, 2]
    return math.sqrt(fx * fx + fy * fy + fz * fz)


@kernel
def update_force(ed, pos, vel, t_s, ed_work, state):
    """Closed-circuit force of the present state into ``state``; returns the OmlStatus int."""
    status, _, cathode_a, _, mean_a = closed_circuit_force(
        ed, pos, vel, t_s, ed_work, state.closed_force_eci_n, state.closed_total_eci)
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
def _add(a, b, out):
    for k in range(a.shape[0]):
        for j in range(3):
            out[k, j] = a[k, j] + b[k, j]


@kernel
def propagate_electrodynamic(stepper, mech, ed, pos, vel, f_ext, t0_s, dt, steps,
                             update_period_s, switch_closed, ed_work, state, predicted_end):
    """Take ``steps`` steps of ``dt`` seconds in place, with the Lorentz force.

    Parameters
    ----------
    stepper : stepping.Stepper
        The integrator and its scratch.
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
    ed_work : electrodynamics.Workspace
        For ``n_nodes`` (its warm start is carried between calls).
    state : Coupling
        Forces and integrals, updated in place.
    predicted_end : bool
        generalized_alpha only: evaluate the force at the scheme's predicted end of the step
        (``predict``: q_(n+1), v_(n+1), t + dt) instead of at its start (module docstring).

    Returns
    -------
    completed : int
        Steps completed.
    status : int
        A :mod:`~edt_sim_ros.core.guards` status: FINITE; a status of
        :func:`~edt_sim_ros.core.stepping.take_step` (the state kept at the last good step); or
        OML_FAILED (the OML status is ``state.scalars[OML_STATUS]``; the state is the one at
        the start of the failed step, t0_s + completed dt).
    """
    n = pos.shape[0]
    last_pos = stepper.last_pos
    scalars = state.scalars
    applied = state.applied_force_eci_n
    force = state.step_force_eci
    magnitude = refresh_applied(state, switch_closed)
    scale = 1.0 if switch_closed else 0.0
    at_end = predicted_end and stepper.method == GENERALIZED_ALPHA
    scheme = stepper.ga
    for step in range(steps):
        t = t0_s + step * dt
        if update_period_s <= 0.0 or t >= scalars[NEXT_UPDATE_S] - _TIME_TOLERANCE_S:
            if at_end and ga.needs_start(scheme, pos, vel):
                # a_n of a (re)start is the acceleration under the force of the present state
                if update_force(ed, pos, vel, t, ed_work, state) != OmlStatus.OK.value:
                    return step, OML_FAILED
                refresh_applied(state, switch_closed)
                _add(f_ext, applied, force)
                ga.start(scheme, mech, pos, vel, force, dt)
            if at_end:
                ga.predict(scheme, pos, vel, dt)
                status = update_force(ed, scheme.trial_pos, scheme.trial_vel, t + dt, ed_work,
                                      state)
            else:
                status = update_force(ed, pos, vel, t, ed_work, state)
            if status != OmlStatus.OK.value:
                return step, OML_FAILED
            magnitude = refresh_applied(state, switch_closed)
            if update_period_s > 0.0:
                while scalars[NEXT_UPDATE_S] <= t + _TIME_TOLERANCE_S:
                    scalars[NEXT_UPDATE_S] += update_period_s
        _add(f_ext, applied, force)
        status = take_step(stepper, mech, pos, vel, force, dt)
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
