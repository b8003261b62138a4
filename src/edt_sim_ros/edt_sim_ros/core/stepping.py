"""One step of the chosen integrator, checked, and the loop over steps (both integrators).

:func:`take_step` saves the state, takes one RK4 step (:func:`edt_sim_ros.core.rk4.rk4_step`)
or one generalized-alpha step (:func:`edt_sim_ros.core.generalized_alpha.ga_advance`) and checks
the result (:func:`edt_sim_ros.core.guards.check_step`: non-finite state, strain above
``max_strain``).  :func:`propagate` (the mechanics alone) and
:func:`edt_sim_ros.core.coupling.propagate_electrodynamic` (with the Lorentz force) both loop
over it, so the two integrators share every loop body.  Everything lives in a caller-owned
:class:`Stepper`; nothing is allocated per step.

Drag (``environment.atmosphere``, :mod:`edt_sim_ros.core.atmosphere`) is evaluated by
:func:`take_step` at the state and time of the step's start and held through the step, as the
Lorentz force is for RK4 (its direction turns by n h ~ 1e-3 rad over a 1 s step), and then
for ``environment.update_period_s`` (0: recomputed every step); the stepper's ``clock`` holds
the time of the state, set by the caller before a loop, and the time the drag is next due.
"""

from typing import NamedTuple

import numpy as np

from edt_sim_ros.core import generalized_alpha as ga
from edt_sim_ros.core import rk4
from edt_sim_ros.core.atmosphere import NONE, drag_forces, no_atmosphere
from edt_sim_ros.core.guards import FINITE, INFO_SIZE, check_step, restore_state, save_state
from edt_sim_ros.core.jit import kernel

RK4 = 0
GENERALIZED_ALPHA = 1
#: integrator.method -> kernel constant (scenario.INTEGRATOR_METHODS spells the same names)
METHODS = {"rk4": RK4, "generalized_alpha": GENERALIZED_ALPHA}


class Stepper(NamedTuple):
    """The integrator of one simulation and its scratch (see :func:`stepper`)."""

    method: int  # RK4 or GENERALIZED_ALPHA
    max_strain: float  # a step that strains an element beyond this stops the run
    rk4_work: np.ndarray  # rk4.workspace
    ga: ga.Workspace  # generalized-alpha state and scratch
    last_pos: np.ndarray  # (n, 3) the state before the step, m
    last_vel: np.ndarray  # (n, 3) m/s
    info: np.ndarray  # (guards.INFO_SIZE,) what stopped a step (guards.INFO_*)
    atmosphere: object  # atmosphere.Atmosphere: the drag (model NONE: none)
    clock: np.ndarray  # (2,) time of the state since the epoch, s (advanced by take_step),
    #                    and the time the drag is next due, s
    drag_eci: np.ndarray  # (n, 3) drag of the last step, N
    step_force: np.ndarray  # (n, 3) scratch: the held force plus the drag, N


def stepper(method, n_nodes, max_strain, spectral_radius, tolerance_m, max_iterations,
            refactor_ratio=ga.DEFAULT_REFACTOR_RATIO, atmosphere=None):
    """A :class:`Stepper` for ``n_nodes`` nodes.

    Parameters
    ----------
    method : str
        A key of :data:`METHODS`.
    n_nodes : int
    max_strain : float
        Largest Green-Lagrange strain of any element after a step.
    spectral_radius, tolerance_m, max_iterations, refactor_ratio
        Generalized-alpha's rho_inf, Newton position tolerance (m), iteration limit and
        refactoring threshold (:func:`edt_sim_ros.core.generalized_alpha.workspace`).
    atmosphere : atmosphere.Atmosphere or None
        The drag model; None: no drag.
    """
    return Stepper(METHODS[method], float(max_strain), rk4.workspace(n_nodes),
                   ga.workspace(n_nodes, spectral_radius, tolerance_m, max_iterations,
                                refactor_ratio),
                   np.zeros((n_nodes, 3)), np.zeros((n_nodes, 3)), np.zeros(INFO_SIZE),
                   no_atmosphere() if atmosphere is None else atmosphere, np.zeros(2),
                   np.zeros((n_nodes, 3)), np.zeros((n_nodes, 3)))


@kernel
def take_step(stepper, mech, pos, vel, force, dt):
    """Advance the state by one step of ``dt`` seconds under ``force`` (N, held), in place.

    Returns the :mod:`~edt_sim_ros.core.guards` status; on anything but FINITE the state is the
    one before the step.
    """
    save_state(pos, vel, stepper.last_pos, stepper.last_vel)
    if stepper.atmosphere.model != NONE:
        if stepper.clock[0] >= stepper.clock[1] - 1e-9:  # due (environment.update_period_s)
            drag_forces(stepper.atmosphere, pos, vel, stepper.clock[0], stepper.drag_eci)
            stepper.clock[1] = stepper.clock[0] + stepper.atmosphere.update_period_s
        for k in range(pos.shape[0]):
            for j in range(3):
                stepper.step_force[k, j] = force[k, j] + stepper.drag_eci[k, j]
        force = stepper.step_force
    if stepper.method == GENERALIZED_ALPHA:
        status = ga.ga_advance(stepper.ga, mech, pos, vel, force, dt, stepper.info)
        if status != FINITE:  # the pieces that converged are undone too
            restore_state(pos, vel, stepper.last_pos, stepper.last_vel)
            return status
    else:
        rk4.rk4_step(mech, pos, vel, force, dt, stepper.rk4_work)
    status = check_step(pos, vel, stepper.last_pos, stepper.last_vel, mech.element_length,
                        stepper.max_strain, stepper.info)
    if status == FINITE:
        stepper.clock[0] += dt
    return status


@kernel
def propagate(stepper, mech, pos, vel, f_ext, dt, steps):
    """Take ``steps`` steps of ``dt`` seconds in place under the held force ``f_ext`` (N).

    Returns ``(completed, status)``: ``(steps, FINITE)``, or the steps completed before the
    one that failed and its status, the state kept at the last good step.
    """
    for step in range(steps):
        status = take_step(stepper, mech, pos, vel, f_ext, dt)
        if status != FINITE:
            return step, status
    return steps, FINITE
