"""Generalized-alpha time integration of the ANCF tether, implicit, second order (issue 9).

The scheme is Chung & Hulbert's (J. Appl. Mech. 60 (1993) 371-375) in the form of Arnold &
Bruls (Multibody Syst. Dyn. 18 (2007) 185-202, "Convergence of the generalized-alpha scheme for
constrained mechanical systems", Eqs. 4-6): dynamic equilibrium at t_(n+1),

    M a_(n+1) = F(q_(n+1), v_(n+1)) + f_ext
    (1 - alpha_m) abar_(n+1) + alpha_m abar_n = (1 - alpha_f) a_(n+1) + alpha_f a_n
    q_(n+1) = q_n + h v_n + h^2 (1/2 - beta) abar_n + h^2 beta abar_(n+1)
    v_(n+1) = v_n + h (1 - gamma) abar_n + h gamma abar_(n+1)

with the "acceleration-like" variable abar and Chung-Hulbert's parameters from the spectral
radius at infinite frequency rho_inf in [0, 1] (:func:`parameters`):
alpha_m = (2 rho_inf - 1)/(rho_inf + 1), alpha_f = rho_inf/(rho_inf + 1),
gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4.  It is second order in
q and v (Arnold & Bruls, Theorem 1; tests/test_generalized_alpha.py measures the ratio 4 when
h halves), unconditionally stable for linear systems, and damps a mode of angular frequency
omega only through omega h: as omega h -> infinity its amplitude is multiplied by rho_inf per
step, while for omega h << 1 the damping ratio is O((omega h)^3) (:func:`amplification`).
rho_inf = 1 is the trapezoidal rule (no damping).

Each step solves the residual r(a) = M a - F - f_ext = 0 for a_(n+1) by simplified Newton:
dq/da = beta' h^2, dv/da = gamma' h with beta' = beta (1 - alpha_f)/(1 - alpha_m),
gamma' = gamma (1 - alpha_f)/(1 - alpha_m), so the Newton matrix is
S = M + gamma' h C + beta' h^2 K (:func:`edt_sim_ros.core.tangent.newton_matrix`), block
tridiagonal, factored in O(N) (:mod:`edt_sim_ros.core.block_tridiagonal`).  The factors are kept
across iterations and steps and refactored when the contraction theta = |dq_k|/|dq_(k-1)|
exceeds ``refactor_ratio`` (or the step changes).  The stopping test is Hairer & Wanner's
(Solving ODEs II, 2nd ed., Sec. IV.8, Eq. 8.10-8.11): stop when eta |dq_k| <= tolerance with
eta = theta/(1 - theta), the estimated distance to the solution of a linearly converging
iteration (eta of the previous step, to the power 0.8, for the first iteration).  The slack
clip makes F non-smooth (an element's stiffness drops out while it is slack): a change of the
slack set shows as a large theta, which refactors at the present iterate.  A step whose
iteration does not converge within ``max_iterations`` (a tether snapping taut within the step:
interior nodes move by more than an element in the first iterates) is split into halves, down
to h / 2^MAX_HALVINGS (:func:`ga_advance`); only then does it return NEWTON_FAILED, the state
left as it was.

Error control (:func:`set_step_control`, ``integrator.step_control: adaptive``): the step
given to :func:`ga_advance` is covered by steps sized so that the estimated local position
error :func:`local_error_m` stays within a tolerance (rejected and retried smaller when not,
grown up to the whole step after), the last ones fitted to end at exactly its end
(:func:`_advance_controlled`; docs/model.md "Error-controlled steps").

The scheme starts (a_n = M^-1 (F + f_ext), abar_n from :func:`start`) at the first step
and whenever the state given to a step is not the one the previous step ended in (a capture's
impulse, a caller's kick) or :func:`request_restart` was called (a capture changes the mass
matrix): :func:`needs_start`.  A force held over a step (the Lorentz force, the switch) enters
the equilibrium at t_(n+1); :func:`predict` gives the state a caller may evaluate such a force
at (:mod:`edt_sim_ros.core.coupling`).
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.block_tridiagonal import factor, solve
from edt_sim_ros.core.guards import FINITE, INFO_ITERATIONS, INFO_STRAIN, NEWTON_FAILED
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.mechanics import ancf_forces, mass_times, solve_mass
from edt_sim_ros.core.tangent import newton_matrix

# Indices into Workspace.state
RESTART = 0  # 1: start the scheme at the next step
FACTOR_STEP_S = 1  # step h the stored factors were computed for, s (nan: none)
ETA = 2  # Hairer-Wanner eta of the last step
STEPS = 3  # steps taken
ITERATIONS = 4  # Newton iterations (force evaluations) done
FACTORIZATIONS = 5  # Newton matrices assembled and factored
HALVINGS = 6  # times a step was split because Newton did not converge
STEP_TOLERANCE_M = 7  # error control: local error allowed per step, m (0: fixed steps)
MIN_STEP_S = 8  # error control: smallest step, s
NEXT_STEP_S = 9  # error control: the step the controller proposes next, s (nan: none yet)
ACC_LIKE_STEP_S = 10  # error control: the step abar_n belongs to, s (nan: none yet)
REJECTIONS = 11  # error control: steps rejected (error above the tolerance, or Newton failed)
_N_STATE = 12

# A step whose Newton iteration does not converge is split in two, each half again if needed,
# down to pieces of h / 2^MAX_HALVINGS (h/64: at h = 1 s the stiffest element mode of N = 10,
# 33 rad/s, is then resolved, omega h/64 = 0.5).
MAX_HALVINGS = 6

_UNIT_ROUNDOFF = 2.220446049250313e-16


def parameters(spectral_radius):
    """Chung & Hulbert's (1993, Eqs. 25 and 17) alpha_m, alpha_f, gamma, beta from rho_inf.

    Parameters
    ----------
    spectral_radius : float
        rho_inf, the spectral radius at infinite frequency, in [0, 1].

    Returns
    -------
    tuple of float
        (alpha_m, alpha_f, gamma, beta).
    """
    rho = spectral_radius
    alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
    alpha_f = rho / (rho + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return alpha_m, alpha_f, gamma, beta


def error_constant(spectral_radius):
    """C of the local position error C h^3 (da/dt) of one step, with rho_inf.

    On a motion of constant jerk, a = a_n + j (t - t_n), from exact q_n, v_n, a_n and
    abar_n = a(t_n + Delta h) (Delta = alpha_m - alpha_f, :func:`start`), the scheme's
    equations give q_(n+1) - q(t_n + h) = C j h^3 with
    C = (1/2 - beta) Delta + beta (1 - alpha_f - alpha_m Delta) / (1 - alpha_m) - 1/6
    (1/12 for rho_inf = 1, the trapezoidal rule's; 1/3 for rho_inf = 0); v_(n+1) is exact there.
    """
    alpha_m, alpha_f, _, beta = parameters(spectral_radius)
    delta = alpha_m - alpha_f
    return ((0.5 - beta) * delta + beta * (1.0 - alpha_f - alpha_m * delta) / (1.0 - alpha_m)
            - 1.0 / 6.0)


def amplification(omega_h, spectral_radius):
    """Amplification matrix of one step on the undamped oscillator a = -omega^2 q.

    The state is (q, h v, h^2 a, h^2 abar) at t_n; the matrix maps it to t_(n+1).  Its
    eigenvalues of largest modulus give the per-step amplitude factor of the mode; their
    modulus tends to rho_inf as omega h -> infinity (Chung & Hulbert 1993, Sec. 3).

    Parameters
    ----------
    omega_h : float
        omega h, the mode's angular frequency times the step.
    spectral_radius : float
        rho_inf in [0, 1].

    Returns
    -------
    ndarray, shape (4, 4)
    """
    alpha_m, alpha_f, gamma, beta = parameters(spectral_radius)
    w2 = omega_h ** 2
    # unknowns x = (q1, hv1, h2a1, h2abar1); equations, in the order of the module docstring
    lhs = np.array([[w2, 0.0, 1.0, 0.0],
                    [0.0, 0.0, -(1.0 - alpha_f), 1.0 - alpha_m],
                    [1.0, 0.0, 0.0, -beta],
                    [0.0, 1.0, 0.0, -gamma]])
    rhs = np.array([[0.0, 0.0, 0.0, 0.0],
                    [0.0, 0.0, alpha_f, -alpha_m],
                    [1.0, 1.0, 0.0, 0.5 - beta],
                    [0.0, 1.0, 0.0, 1.0 - gamma]])
    return np.linalg.solve(lhs, rhs)


class Workspace(NamedTuple):
    """Parameters, scheme state and scratch of :func:`ga_step` for one tether (SI units)."""

    alpha_m: float
    alpha_f: float
    gamma: float
    beta: float
    tolerance_m: float  # Newton stops when the estimated position error is below this, m
    max_iterations: int  # Newton iterations allowed per step
    refactor_ratio: float  # refactor when the contraction theta exceeds this (0: every time)
    error_constant: float  # C of the local error C h^3 (da/dt) (:func:`error_constant`)
    acc: np.ndarray  # (n, 3) a_n, m/s^2
    acc_like: np.ndarray  # (n, 3) abar_n, m/s^2
    end_pos: np.ndarray  # (n, 3) positions the last step ended in, m
    end_vel: np.ndarray  # (n, 3) velocities the last step ended in, m/s
    trial_pos: np.ndarray  # (n, 3) Newton iterate q_(n+1), m
    trial_vel: np.ndarray  # (n, 3) Newton iterate v_(n+1), m/s
    trial_acc: np.ndarray  # (n, 3) Newton iterate a_(n+1), m/s^2
    force: np.ndarray  # (n, 3) scratch: F + f_ext, N
    residual: np.ndarray  # (n, 3) scratch: -r, then the increment of a
    diag: np.ndarray  # (n, 3, 3) Newton matrix blocks, then pivots
    lower: np.ndarray  # (n, 3, 3)
    upper: np.ndarray  # (n, 3, 3)
    inv_pivot: np.ndarray  # (n, 3, 3) block LU factors
    multiplier: np.ndarray  # (n, 3, 3)
    state: np.ndarray  # (_N_STATE,) see the index constants


# Refactor when one iteration reduces the increment by less than this factor (measured:
# bench/generalized_alpha.py, "modified Newton"; 0 gives full Newton).
DEFAULT_REFACTOR_RATIO = 0.1


def workspace(n_nodes, spectral_radius, tolerance_m, max_iterations,
              refactor_ratio=DEFAULT_REFACTOR_RATIO):
    """A :class:`Workspace` for ``n_nodes`` nodes; the first step starts the scheme.

    Parameters
    ----------
    n_nodes : int
    spectral_radius : float
        rho_inf in [0, 1].
    tolerance_m : float
        Newton's position tolerance, m.
    max_iterations : int
        Newton iterations allowed per step.
    refactor_ratio : float
        Contraction above which the Newton matrix is refactored (0: full Newton).
    """
    alpha_m, alpha_f, gamma, beta = parameters(spectral_radius)

    def vectors():
        return np.zeros((n_nodes, 3))

    def blocks():
        return np.zeros((n_nodes, 3, 3))

    state = np.zeros(_N_STATE)
    state[RESTART] = 1.0
    state[FACTOR_STEP_S] = math.nan
    state[ETA] = 1.0
    state[NEXT_STEP_S] = math.nan
    state[ACC_LIKE_STEP_S] = math.nan
    return Workspace(alpha_m, alpha_f, gamma, beta, float(tolerance_m), int(max_iterations),
                     float(refactor_ratio), error_constant(spectral_radius), vectors(),
                     vectors(), vectors(), vectors(), vectors(), vectors(), vectors(), vectors(),
                     vectors(), blocks(), blocks(), blocks(), blocks(), blocks(), state)


def request_restart(ga):
    """Start the scheme afresh at the next step (the mass matrix or the state changed)."""
    ga.state[RESTART] = 1.0
    ga.state[FACTOR_STEP_S] = math.nan


def set_step_control(ga, tolerance_m, min_step_s):
    """Error-controlled steps (``tolerance_m`` > 0) or fixed ones (0) from the next step on.

    Parameters
    ----------
    ga : Workspace
    tolerance_m : float
        Local position error allowed per step (:func:`local_error_m`), m; 0: fixed steps.
    min_step_s : float
        Smallest step the controller takes, s (a step there is kept whatever its error).
    """
    ga.state[STEP_TOLERANCE_M] = float(tolerance_m)
    ga.state[MIN_STEP_S] = float(min_step_s)
    ga.state[NEXT_STEP_S] = math.nan


@kernel
def _same_state(a, b):
    for k in range(a.shape[0]):
        for j in range(3):
            if a[k, j] != b[k, j]:
                return False
    return True


@kernel
def needs_start(ga, pos, vel):
    """True when the next step must start the scheme: :func:`request_restart` was called, or
    the state (``pos``, ``vel``) is not the one the last step ended in."""
    if ga.state[RESTART] != 0.0:
        return True
    return not (_same_state(pos, ga.end_pos) and _same_state(vel, ga.end_vel))


@kernel
def start(ga, mech, pos, vel, f_ext, h):
    """a_n = M^-1 (F(q_n, v_n) + f_ext) and abar_n = a(t_n + (alpha_m - alpha_f) h) to O(h^2).

    Arnold & Bruls (2007, Sec. 3) need abar_0 = a(t_0 + Delta h) + O(h^2), Delta = alpha_m -
    alpha_f, for second-order errors from the first step on; abar_0 = a_0 is only O(h) and
    costs the orbit an energy error of ~1.5e-8 at h = 1 s.  The acceleration is evaluated at
    the Euler-predicted state (q_n + Delta h v_n, v_n + Delta h a_n).
    """
    ancf_forces(mech, pos, vel, f_ext, ga.force)
    solve_mass(mech, ga.force, ga.acc)
    shift = (ga.alpha_m - ga.alpha_f) * h
    for k in range(pos.shape[0]):
        for j in range(3):
            ga.trial_pos[k, j] = pos[k, j] + shift * vel[k, j]
            ga.trial_vel[k, j] = vel[k, j] + shift * ga.acc[k, j]
    ancf_forces(mech, ga.trial_pos, ga.trial_vel, f_ext, ga.force)
    solve_mass(mech, ga.force, ga.acc_like)
    ga.state[RESTART] = 0.0
    ga.state[ETA] = 1.0
    ga.state[ACC_LIKE_STEP_S] = h


@kernel
def predict(ga, pos, vel, h):
    """Newton's starting point for a step of ``h`` s from (``pos``, ``vel``), the scheme started:
    a_(n+1) = a_n and the q_(n+1), v_(n+1) it implies, into ``ga.trial_acc``, ``ga.trial_pos``
    (m) and ``ga.trial_vel`` (m/s).  Their errors are O(h^3) in q and O(h^2) in v (the
    increments of the scheme's equations times a_(n+1) - a_n = O(h))."""
    alpha_m, alpha_f, gamma, beta = ga.alpha_m, ga.alpha_f, ga.gamma, ga.beta
    acc, acc_like = ga.acc, ga.acc_like
    q, v, a = ga.trial_pos, ga.trial_vel, ga.trial_acc
    h2 = h * h
    for k in range(pos.shape[0]):
        for j in range(3):
            a[k, j] = acc[k, j]
            abar = (alpha_f * acc[k, j] - alpha_m * acc_like[k, j]
                    + (1.0 - alpha_f) * a[k, j]) / (1.0 - alpha_m)
            q[k, j] = pos[k, j] + h * vel[k, j] + h2 * ((0.5 - beta) * acc_like[k, j] + beta * abar)
            v[k, j] = vel[k, j] + h * ((1.0 - gamma) * acc_like[k, j] + gamma * abar)


@kernel
def solve_step(ga, mech, pos, vel, f_ext, h, info):
    """Newton's iteration of one step of ``h`` s from (``pos``, ``vel``): the solution into
    ``ga.trial_pos``, ``trial_vel``, ``trial_acc``, the state and the scheme left as they were
    (:func:`commit_step` takes the step).  Returns FINITE, or NEWTON_FAILED with ``info``."""
    state = ga.state
    n = pos.shape[0]
    if needs_start(ga, pos, vel):
        start(ga, mech, pos, vel, f_ext, h)
    scale = (1.0 - ga.alpha_f) / (1.0 - ga.alpha_m)
    c_q = ga.beta * scale * h * h
    c_v = ga.gamma * scale * h
    if state[FACTOR_STEP_S] != h:
        state[FACTOR_STEP_S] = math.nan
    q, v, a = ga.trial_pos, ga.trial_vel, ga.trial_acc
    predict(ga, pos, vel, h)
    eta = max(state[ETA], _UNIT_ROUNDOFF) ** 0.8
    previous = math.inf
    theta = 0.0
    converged = False
    increment = math.inf
    iterations = 0
    residual = ga.residual
    for iteration in range(ga.max_iterations):
        iterations = iteration + 1
        ancf_forces(mech, q, v, f_ext, ga.force)
        mass_times(mech, a, residual)
        for k in range(n):
            for j in range(3):
                residual[k, j] = ga.force[k, j] - residual[k, j]
        refactor = state[FACTOR_STEP_S] != h or (iteration > 0 and (
            theta > ga.refactor_ratio or ga.refactor_ratio <= 0.0))
        if refactor:
            newton_matrix(mech, q, v, c_v, c_q, ga.diag, ga.lower, ga.upper)
            state[FACTORIZATIONS] += 1.0
            if not factor(ga.diag, ga.lower, ga.upper, ga.inv_pivot, ga.multiplier):
                state[FACTOR_STEP_S] = math.nan
                break
            state[FACTOR_STEP_S] = h
        solve(ga.inv_pivot, ga.multiplier, ga.upper, residual, residual)
        increment = 0.0
        for k in range(n):
            for j in range(3):
                da = residual[k, j]
                a[k, j] += da
                q[k, j] += c_q * da
                v[k, j] += c_v * da
                increment = max(increment, abs(c_q * da))
        if not math.isfinite(increment):
            break
        if iteration > 0:
            theta = increment / previous
            # contracting: the distance to the solution is about theta/(1 - theta) |dq|
            eta = theta / (1.0 - theta) if theta < 1.0 else math.inf
        if eta * increment <= ga.tolerance_m or increment == 0.0:
            converged = True
            break
        previous = increment
    state[ITERATIONS] += iterations
    if not converged:
        state[FACTOR_STEP_S] = math.nan
        info[INFO_ITERATIONS] = iterations
        info[INFO_STRAIN] = increment
        return NEWTON_FAILED
    state[ETA] = eta
    if theta > ga.refactor_ratio or ga.refactor_ratio <= 0.0:
        state[FACTOR_STEP_S] = math.nan  # slow convergence: a fresh matrix for the next step
    return FINITE


@kernel
def commit_step(ga, pos, vel, h):
    """Take the step :func:`solve_step` found: abar_(n+1), a_(n+1), q_(n+1), v_(n+1)."""
    alpha_m, alpha_f = ga.alpha_m, ga.alpha_f
    acc, acc_like = ga.acc, ga.acc_like
    q, v, a = ga.trial_pos, ga.trial_vel, ga.trial_acc
    ga.state[STEPS] += 1.0
    ga.state[ACC_LIKE_STEP_S] = h
    for k in range(pos.shape[0]):
        for j in range(3):
            acc_like[k, j] = (alpha_f * acc[k, j] - alpha_m * acc_like[k, j]
                              + (1.0 - alpha_f) * a[k, j]) / (1.0 - alpha_m)
            acc[k, j] = a[k, j]
            pos[k, j] = q[k, j]
            vel[k, j] = v[k, j]
            ga.end_pos[k, j] = q[k, j]
            ga.end_vel[k, j] = v[k, j]


@kernel
def ga_step(ga, mech, pos, vel, f_ext, h, info):
    """One generalized-alpha step of ``h`` seconds of the ANCF tether, in place.

    Parameters
    ----------
    ga : Workspace
    mech : mechanics.Mechanics
        The ANCF tether.
    pos, vel : ndarray, shape (n_nodes, 3)
        Node positions (m) and velocities (m/s), ECI; advanced on success only.
    f_ext : ndarray, shape (n_nodes, 3)
        External generalised nodal force held over the step, N.
    h : float
        Step, s.
    info : ndarray
        On NEWTON_FAILED: ``info[INFO_ITERATIONS]`` the iterations done,
        ``info[INFO_STRAIN]`` the last position increment, m.

    Returns
    -------
    int
        FINITE, or NEWTON_FAILED (state unchanged).
    """
    status = solve_step(ga, mech, pos, vel, f_ext, h, info)
    if status == FINITE:
        commit_step(ga, pos, vel, h)
    return status


@kernel
def local_error_m(ga, h):
    """Estimated local position error of the step :func:`solve_step` just found, m.

    |C| h^2 max_k |a_k,(n+1) - a_k,n|: the leading term C h^3 (da/dt) of the step's error
    (:func:`error_constant`), with h (da/dt) estimated by the change of the acceleration over
    the step (Zienkiewicz & Xie, Earthq. Eng. Struct. Dyn. 20 (1991) 871-887, for Newmark's
    method), the largest over the nodes.
    """
    largest = 0.0
    for k in range(ga.acc.shape[0]):
        change = 0.0
        for j in range(3):
            change += (ga.trial_acc[k, j] - ga.acc[k, j]) ** 2
        largest = max(largest, change)
    return abs(ga.error_constant) * h * h * math.sqrt(largest)


@kernel
def _rescale_acc_like(ga, h):
    """abar_n for a step of ``h`` after one of h_old: abar = a(t_n + Delta h) + O(h^2) gives
    abar - a_n = Delta h (da/dt) + O(h^2), so a_n + (h / h_old)(abar_n - a_n) keeps the relation
    start() establishes (Arnold & Bruls 2007, Sec. 3) across a change of the step."""
    old = ga.state[ACC_LIKE_STEP_S]
    if not (old > 0.0) or old == h:
        return
    ratio = h / old
    for k in range(ga.acc.shape[0]):
        for j in range(3):
            ga.acc_like[k, j] = ga.acc[k, j] + ratio * (ga.acc_like[k, j] - ga.acc[k, j])
    ga.state[ACC_LIKE_STEP_S] = h


# Error control (:func:`_advance_controlled`): the next step is h (SAFETY tol / err)^(1/3),
# within [SHRINK h, GROW h] (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed., Sec. II.4,
# Eq. 4.13: facmin, facmax, fac; their usual values).  A step whose Newton iteration fails is
# retried at SHRINK h.
SAFETY = 0.9
SHRINK = 0.2
GROW = 2.0


@kernel
def _advance_controlled(ga, mech, pos, vel, f_ext, h, info):
    """:func:`ga_advance` with error control: steps sized so that :func:`local_error_m` stays
    within ``state[STEP_TOLERANCE_M]``, the last ones fitted to end at exactly ``h``."""
    state = ga.state
    tolerance = state[STEP_TOLERANCE_M]
    smallest = min(state[MIN_STEP_S], h)
    trial = state[NEXT_STEP_S]
    if not (trial > 0.0) or trial > h:
        trial = h
    done = 0.0
    while h - done > 1e-12 * h:
        remaining = h - done
        # equal steps to the end of the interval, none longer than the trial step
        step = remaining / math.ceil(remaining / trial - 1e-9)
        _rescale_acc_like(ga, step)  # (a start in solve_step sets abar for this step anew)
        status = solve_step(ga, mech, pos, vel, f_ext, step, info)
        floor = step <= smallest * (1.0 + 1e-9)
        if status != FINITE:
            if floor:
                return NEWTON_FAILED
            state[REJECTIONS] += 1.0
            trial = max(smallest, SHRINK * step)
            continue
        error = local_error_m(ga, step)
        factor = GROW if error == 0.0 else min(GROW, max(
            SHRINK, SAFETY * (tolerance / error) ** (1.0 / 3.0)))
        if error > tolerance and not floor:
            state[REJECTIONS] += 1.0
            trial = max(smallest, factor * step)
            continue
        commit_step(ga, pos, vel, step)
        done += step
        trial = max(smallest, factor * step)
    state[NEXT_STEP_S] = trial
    return FINITE


@kernel
def ga_advance(ga, mech, pos, vel, f_ext, h, info):
    """Advance by ``h`` seconds under the held force ``f_ext`` (N).

    Fixed steps (``state[STEP_TOLERANCE_M]`` = 0): one :func:`ga_step`, or halves of it where
    Newton fails: a piece that fails is split in two (down to h / 2^MAX_HALVINGS); after two
    halves succeed the piece size doubles again.  Error control (:func:`set_step_control`):
    steps sized by the local error estimate (:func:`_advance_controlled`).  Returns FINITE, or
    NEWTON_FAILED (``info`` from the last attempt; the state is then the one at the start of
    the failed piece: the caller restores the step's start,
    :func:`edt_sim_ros.core.stepping.take_step`).
    """
    if ga.state[STEP_TOLERANCE_M] > 0.0:
        return _advance_controlled(ga, mech, pos, vel, f_ext, h, info)
    pieces = 1 << MAX_HALVINGS
    done = 0
    level = 0
    while done < pieces:
        size = pieces >> level
        if ga_step(ga, mech, pos, vel, f_ext, h * size / pieces, info) == FINITE:
            done += size
            if level > 0 and done % (2 * size) == 0:
                level -= 1
        elif level == MAX_HALVINGS:
            return NEWTON_FAILED
        else:
            level += 1
            ga.state[HALVINGS] += 1.0
    return FINITE
