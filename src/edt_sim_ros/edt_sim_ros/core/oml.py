"""Current and potential along a bare electrodynamic tether (OML theory).

MODEL.md, "EMF, current and Lorentz force"; Sanmartin, Martinez-Sanchez and Ahedo (1993),
"Bare wire anodes for electrodynamic tethers", J. Propulsion and Power 9(3).  Along the arc
length s from the anode A (s = 0, main satellite) to the cathode C (s = L, emitter):

    dI/ds   =        e N_e d sqrt(2 e Phi / m_e)     for Phi > 0 (electron collection)
    dI/ds   = -mu_i  e N_e d sqrt(2 e |Phi| / m_e)   for Phi < 0 (ion collection)
    dPhi/ds = I / (sigma_c A) - E_m(s),   A = pi d^2 / 4,   mu_i = sqrt(m_e / m_i)

with I(0) = 0 and Phi(L) = -(V_CC + Z_T I(L)).  :func:`solve_oml` shoots on the anode
potential Phi(0) with secant steps from the guess, then Brent's bracketing method; each shot
is a classical RK4 integration.
"""

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.jit import kernel
from edt_validation.validators import (count, finite_non_negative, finite_number,
                                       finite_positive, positive_or_infinite, require)

__all__ = [
    "ALUMINIUM_CONDUCTIVITY_S_M", "DEFAULT_STEPS", "ELECTRON_MASS_KG", "ELEMENTARY_CHARGE_C",
    "ION_MASS_O_PLUS_KG", "OmlStatus", "StraightTetherSolution", "check_count", "check_finite",
    "check_non_negative", "check_positive", "raise_for_status", "solve_oml", "solve_oml_profile",
    "solve_straight_tether",
]

ELEMENTARY_CHARGE_C = 1.602176634e-19  # e (MODEL.md, Constants)
ELECTRON_MASS_KG = 9.1093837e-31  # m_e (MODEL.md, Constants)
ION_MASS_O_PLUS_KG = 2.6567e-26  # m_i = 16 u, O+ (MODEL.md, Constants, choice)
ALUMINIUM_CONDUCTIVITY_S_M = 3.5e7  # sigma_c (MODEL.md, Reference system, choice)

# RK4 steps along the whole tether; each element gets ceil(DEFAULT_STEPS l_e / L) >= 1 of them.
# Convergence study (tests/test_oml.py::test_resolution_converges): see solve_oml's Notes.
DEFAULT_STEPS = 160

_TOL_REL = 1e-9  # tolerance on Phi(0) and on the boundary residual, relative to EMF+
_MAX_SECANT = 6  # secant shots after the first before the doubling steps (solve_oml's Notes)
_REACH = 2.0  # the first secant step: at most this times the last guess's error (Notes)
_MAX_EXPAND = 60  # bracketing shots before giving up
_MAX_ITER = 100  # Brent iterations before giving up (a bisection bound is about 40)
_EPS = 2.220446049250313e-16  # float64 machine epsilon
_SQRT_2E_ME = math.sqrt(2.0 * ELEMENTARY_CHARGE_C / ELECTRON_MASS_KG)  # sqrt(2 e / m_e)


class OmlStatus(IntEnum):
    """Outcome of :func:`solve_oml` (the kernel returns the plain int)."""

    OK = 0
    NO_BRACKET = 1  # no sign change of the boundary residual found from the start value
    NOT_CONVERGED = 2  # Brent's method used all its iterations
    NON_FINITE = 3  # a non-finite input or a shot that overflowed


@kernel
def _rate(phi, k_e, k_i):
    """OML collection per unit length dI/ds (A/m) at the potential ``phi`` (V)."""
    if phi > 0.0:
        return k_e * math.sqrt(phi)
    return -k_i * math.sqrt(-phi)


@kernel
def _shoot(phi_a, em_v_m, length_m, steps_per_m, density_m3, collection_width_m, ion_ratio, g,
           i_mean_a, i_first_a, i_node_a, phi_node_v):
    """Integrate from the anode with Phi(0) = ``phi_a`` (V); fill the outputs.

    Element e collects electrons at dI/ds = k_e sqrt(Phi),
    k_e = N_e[e] e (p / pi) sqrt(2 e / m_e) (A m^-1 V^-1/2, ``collection_width_m`` = p / pi),
    and ions at k_i = ``ion_ratio`` k_e (mu_i); ``g`` = 1/(sigma_c A) (ohm/m).  The element
    moments are RK4 quadratures on the same stages.
    Returns I(L) (A), Phi(L) (V) and s_B (m), -1 if Phi stays positive.
    """
    current = 0.0
    phi = phi_a
    s = 0.0  # arc length from the anode (m)
    s_b = 0.0 if phi_a <= 0.0 else -1.0
    i_node_a[0] = 0.0
    phi_node_v[0] = phi_a
    for e in range(em_v_m.size):
        l_e = length_m[e]
        em = em_v_m[e]
        k_e = density_m3[e] * ELEMENTARY_CHARGE_C * collection_width_m * _SQRT_2E_ME
        k_i = k_e * ion_ratio
        n_sub = max(1, int(math.ceil(steps_per_m * l_e)))
        h = l_e / n_sub
        half = 0.5 * h
        sixth = h / 6.0
        dx = 1.0 / n_sub  # step in the element coordinate (s - s_e)/l_e
        q0 = 0.0
        q1 = 0.0
        for j in range(n_sub):
            r1 = _rate(phi, k_e, k_i)
            c2 = current + half * r1
            p2 = phi + half * (g * current - em)
            r2 = _rate(p2, k_e, k_i)
            c3 = current + half * r2
            p3 = phi + half * (g * c2 - em)
            r3 = _rate(p3, k_e, k_i)
            c4 = current + h * r3
            p4 = phi + h * (g * c3 - em)
            r4 = _rate(p4, k_e, k_i)
            dq = sixth * (current + 2.0 * (c2 + c3) + c4)  # Int I ds over the step
            x0 = j * dx
            q0 += dq
            q1 += sixth * (current * x0 + (c2 + c3) * (2.0 * x0 + dx) + c4 * (x0 + dx))
            new_phi = phi + g * dq - h * em  # RK4 for dPhi/ds, linear in the current stages
            if s_b < 0.0 and new_phi <= 0.0:
                s_b = s + h * phi / (phi - new_phi)
            current += sixth * (r1 + 2.0 * (r2 + r3) + r4)
            phi = new_phi
            s += h
        i_mean_a[e] = q0 / l_e
        i_first_a[e] = q1 / l_e
        i_node_a[e + 1] = current
        phi_node_v[e + 1] = phi
    return current, phi, s_b


@kernel
def _residual(phi_a, em_v_m, length_m, steps_per_m, density_m3, collection_width_m, ion_ratio,
              g, cathode_drop_v, emitter_impedance_ohm, i_mean_a, i_first_a, i_node_a,
              phi_node_v, shot_count):
    """One shot (:func:`_shoot`) and its boundary residual F = Phi(L) + V_CC + Z_T I(L) (V).

    Returns F, I(L) (A) and s_B (m); ``shot_count`` (float64[1] or None) counts the shot.
    """
    if shot_count is not None:
        shot_count[0] += 1.0
    cur, phi, s_b = _shoot(phi_a, em_v_m, length_m, steps_per_m, density_m3,
                           collection_width_m, ion_ratio, g, i_mean_a, i_first_a, i_node_a,
                           phi_node_v)
    return phi + cathode_drop_v + emitter_impedance_ohm * cur, cur, s_b


@kernel
def _no_current(i_mean_a, i_first_a, i_node_a, phi_node_v):
    """Zero every output: the status-OK answer when the emitter cannot drive current."""
    i_mean_a[:] = 0.0
    i_first_a[:] = 0.0
    i_node_a[:] = 0.0
    phi_node_v[:] = 0.0
    return OmlStatus.OK.value, 0.0, 0.0, 0.0, 0.0


@kernel
def solve_oml_profile(em_v_m, length_m, density_m3, collection_width_m, resistance_ohm_m,
                      ion_mass_kg, cathode_drop_v, emitter_impedance_ohm, steps,
                      anode_potential_guess_v, i_mean_a, i_first_a, i_node_a, phi_node_v,
                      guess_memory=None, shot_count=None):
    """:func:`solve_oml` with a plasma density per element and any cross-section.

    The OML equations with the perimeter p of the section and its area A (issue 18, tape
    tethers; Sanmartin et al. 1993 for the round wire, whose p / pi is its diameter):

        dI/ds = e N_e(s) (p / pi) sqrt(2 e Phi / m_e)  (Phi > 0; ions: times -mu_i),
        dPhi/ds = I / (sigma_c A) - E_m(s).

    Parameters
    ----------
    em_v_m, length_m : float64[n_elem]
        As :func:`solve_oml`: E_m (V/m) and l_e (m) per element, from the anode.
    density_m3 : float64[n_elem]
        Plasma density N_e of each element (m^-3), > 0.
    collection_width_m : float
        p / pi (m): the diameter d of a round wire, 2 (w + t) / pi of a tape w x t.
    resistance_ohm_m : float
        1 / (sigma_c A) (ohm/m): 4 / (sigma_c pi d^2) of a round wire, 1 / (sigma_c w t) of
        a tape.
    ion_mass_kg, cathode_drop_v, emitter_impedance_ohm, steps, anode_potential_guess_v
        As :func:`solve_oml`.
    i_mean_a, i_first_a, i_node_a, phi_node_v
        Out, as :func:`solve_oml`.
    guess_memory : float64[2] or None
        In and out, a warm start's memory (None: none): [the secant slope
        |F(guess)| / |Phi(0) - guess| (V/V), the error |Phi(0) - guess| (V)] of the previous
        warm solve (nan: none), replaced by this one's.  The first secant step from the guess
        is F / slope (the slope taken no smaller than 1, the bound of :func:`solve_oml`'s
        Notes) instead of F, and no longer than 2 times that error or the tolerance, the
        larger (an error below the tolerance is not known better than that):
        where dF/dPhi(0) >> 1 (a dense plasma: about 12 at N_e = 2e11 m^-3 on Case 1's
        10 km, 1 mm tether) a step of F lands that factor beyond the root, and where F jumps
        at the root (an ideal emitter on a long tether, l = L/L* > 4: ~100 V over 1e-6 V of
        Phi(0) at N_e = 1.4e12 m^-3) no slope predicts the step, while the guess's error
        changes little from one solve of a sequence to the next.
    shot_count : float64[1] or None
        In and out: incremented by the shots (RK4 integrations along the tether) this solve
        takes, the solver's cost (bench/oml.py).

    Returns
    -------
    status, anode_potential_v, current_cathode_a, zero_potential_m, current_mean_a
        As :func:`solve_oml`.
    """
    k_e = ELEMENTARY_CHARGE_C * collection_width_m * _SQRT_2E_ME  # per unit N_e, for the check
    ion_ratio = math.sqrt(ELECTRON_MASS_KG / ion_mass_kg)
    g = resistance_ohm_m
    total_m = 0.0
    emf_v = 0.0
    emf_pos_v = 0.0
    densities = 0.0
    for e in range(em_v_m.size):
        total_m += length_m[e]
        emf_v += em_v_m[e] * length_m[e]
        emf_pos_v += max(em_v_m[e], 0.0) * length_m[e]
        densities += density_m3[e]
    if not math.isfinite(emf_v + k_e * densities + ion_ratio + g + total_m):
        return OmlStatus.NON_FINITE.value, 0.0, 0.0, 0.0, 0.0
    if emf_pos_v <= 0.0:
        return _no_current(i_mean_a, i_first_a, i_node_a, phi_node_v)
    steps_per_m = steps / total_m

    tol_v = _TOL_REL * emf_pos_v
    warm = not math.isnan(anode_potential_guess_v)
    b = anode_potential_guess_v if warm else emf_pos_v
    fb, cur, s_b = _residual(b, em_v_m, length_m, steps_per_m, density_m3, collection_width_m,
                             ion_ratio, g, cathode_drop_v, emitter_impedance_ohm, i_mean_a,
                             i_first_a, i_node_a, phi_node_v, shot_count)
    last = b  # the outputs hold the shot at ``last``
    guess_f = fb
    # Secant phase (Notes): a, fa the previous shot; x_neg/x_pos the largest shot with F < 0 and
    # the smallest with F > 0 (the observed bracket); [low, high] the interval that must hold
    # the root by dF/dPhi(0) >= 1.
    a, fa = b, fb
    x_neg, f_neg, x_pos, f_pos = -math.inf, math.nan, math.inf, math.nan
    low, high = -math.inf, math.inf
    slope = 1.0
    reach = math.inf  # the longest first step (V)
    if guess_memory is not None:
        if warm and guess_memory[0] > 1.0:  # nan compares false: none
            slope = guess_memory[0]
        if warm and guess_memory[1] >= 0.0:
            reach = _REACH * max(guess_memory[1], tol_v)
    converged = False
    bracketed = False
    for shot in range(_MAX_SECANT + 1):
        if not math.isfinite(fb):
            return OmlStatus.NON_FINITE.value, 0.0, 0.0, 0.0, 0.0
        if abs(fb) <= tol_v:
            converged = True
            break
        if fb > 0.0:
            if b < x_pos:
                x_pos, f_pos = b, fb
            high = min(high, b)
            low = max(low, b - fb)
        else:
            if b > x_neg:
                x_neg, f_neg = b, fb
            low = max(low, b)
            high = min(high, b - fb)
        if x_pos < math.inf and x_neg > -math.inf:  # Brent stops at once if it is narrow
            bracketed = True
            break
        if shot == _MAX_SECANT:
            break
        if shot > 0:
            slope = 1.0
            if b != a and (fb - fa) / (b - a) > 1.0:  # dF/dPhi(0) >= 1
                slope = (fb - fa) / (b - a)
        step = -fb / slope
        if shot == 0:
            step = max(-reach, min(step, reach))
        a, fa = b, fb
        b = min(max(b + step, low), high)
        fb, cur, s_b = _residual(b, em_v_m, length_m, steps_per_m, density_m3,
                                 collection_width_m, ion_ratio, g, cathode_drop_v,
                                 emitter_impedance_ohm, i_mean_a, i_first_a, i_node_a,
                                 phi_node_v, shot_count)
        last = b
    if bracketed:  # Brent from the observed bracket: b the last shot, a its other end
        if fb > 0.0:
            a, fa = x_neg, f_neg
        else:
            a, fa = x_pos, f_pos
    elif not converged:  # no bracket: from the last shot, steps of F, doubled (Notes)
        factor = 1.0
        for expansion in range(_MAX_EXPAND + 1):
            if not math.isfinite(fb):
                return OmlStatus.NON_FINITE.value, 0.0, 0.0, 0.0, 0.0
            if abs(fb) <= tol_v or (fa < 0.0) != (fb < 0.0):
                break
            if expansion == _MAX_EXPAND:
                return OmlStatus.NO_BRACKET.value, 0.0, 0.0, 0.0, 0.0
            a, fa = b, fb
            b = a - factor * fa  # dF/dPhi(0) >= 1, so the root lies within |F| of the shot
            factor *= 2.0
            fb, cur, s_b = _residual(b, em_v_m, length_m, steps_per_m, density_m3,
                                     collection_width_m, ion_ratio, g, cathode_drop_v,
                                     emitter_impedance_ohm, i_mean_a, i_first_a, i_node_a,
                                     phi_node_v, shot_count)
            last = b

    # Brent's method (zeroin, as in Numerical Recipes' zbrent): b is the best end, c the other.
    c, fc = a, fa
    d = e_step = b - a
    for _ in range(0 if converged else _MAX_ITER):
        if (fb > 0.0 and fc > 0.0) or (fb < 0.0 and fc < 0.0):
            c, fc = a, fa
            d = e_step = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * _EPS * abs(b) + 0.5 * tol_v
        xm = 0.5 * (c - b)
        if abs(xm) <= tol or abs(fb) <= tol_v:
            converged = True
            break
        if abs(e_step) >= tol and abs(fa) > abs(fb):
            r_s = fb / fa
            if a == c:
                p = 2.0 * xm * r_s
                q = 1.0 - r_s
            else:
                q = fa / fc
                r = fb / fc
                p = r_s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (r_s - 1.0)
            if p > 0.0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol * q), abs(e_step * q)):
                e_step = d
                d = p / q
            else:
                d = xm
                e_step = d
        else:
            d = xm
            e_step = d
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, xm)
        fb, cur, s_b = _residual(b, em_v_m, length_m, steps_per_m, density_m3,
                                 collection_width_m, ion_ratio, g, cathode_drop_v,
                                 emitter_impedance_ohm, i_mean_a, i_first_a, i_node_a,
                                 phi_node_v, shot_count)
        last = b
        if not math.isfinite(fb):
            return OmlStatus.NON_FINITE.value, 0.0, 0.0, 0.0, 0.0
    if not converged:
        return OmlStatus.NOT_CONVERGED.value, 0.0, 0.0, 0.0, 0.0
    if guess_memory is not None:
        if warm and b != anode_potential_guess_v:
            guess_memory[0] = abs(guess_f / (b - anode_potential_guess_v))
        if warm:
            guess_memory[1] = abs(b - anode_potential_guess_v)
    if last != b:
        fb, cur, s_b = _residual(b, em_v_m, length_m, steps_per_m, density_m3,
                                 collection_width_m, ion_ratio, g, cathode_drop_v,
                                 emitter_impedance_ohm, i_mean_a, i_first_a, i_node_a,
                                 phi_node_v, shot_count)
    if cur <= 0.0:
        return _no_current(i_mean_a, i_first_a, i_node_a, phi_node_v)
    current_length = 0.0  # Int_0^L I ds (A m)
    for e in range(em_v_m.size):
        current_length += i_mean_a[e] * length_m[e]
    return (OmlStatus.OK.value, b, cur, total_m if s_b < 0.0 else s_b,
            current_length / total_m)


@kernel
def solve_oml(em_v_m, length_m, diameter_m, conductivity_s_m, electron_density_m3, ion_mass_kg,
              cathode_drop_v, emitter_impedance_ohm, steps, anode_potential_guess_v,
              i_mean_a, i_first_a, i_node_a, phi_node_v):
    """Solve the OML boundary-value problem of a bare tether (MODEL.md, Section 2 of the paper).

    Parameters
    ----------
    em_v_m : float64[n_elem]
        Motional field E_m of each element (V/m), uniform within the element, elements in
        order from the anode (node 0, main satellite) to the cathode (node n_elem).
    length_m : float64[n_elem]
        Element lengths l_e (m), all > 0.
    diameter_m : float
        Tether diameter d (m).
    conductivity_s_m : float
        Conductivity sigma_c (S/m).
    electron_density_m3 : float
        Plasma density N_e (m^-3).
    ion_mass_kg : float
        Ion mass m_i (kg); ``inf`` turns ion collection off (mu_i = 0).
    cathode_drop_v : float
        Emitter voltage drop V_CC (V), >= 0.
    emitter_impedance_ohm : float
        Emitter impedance Z_T (ohm), >= 0.
    steps : int
        RK4 steps along the whole tether (:data:`DEFAULT_STEPS`); element e gets
        ceil(steps l_e / L) of them, at least one.
    anode_potential_guess_v : float
        Previous Phi(0) (V) to warm-start the bracket around, or ``nan`` for a cold start
        from [0, EMF+], EMF+ = sum of max(E_m, 0) l_e.
    i_mean_a, i_first_a : float64[n_elem]
        Out: (1/l_e) Int_e I ds and (1/l_e) Int_e I (s - s_e)/l_e ds (A).  The element's
        Lorentz force goes l_e (i_mean - i_first) e_t x B to node e, l_e i_first e_t x B to
        node e + 1.
    i_node_a, phi_node_v : float64[n_elem + 1]
        Out: current I (A) and potential Phi (V, tether minus plasma) at the nodes.

    Returns
    -------
    status : int
        An :class:`OmlStatus` value; the outputs are meaningful only for ``OK``.
    anode_potential_v : float
        Phi(0) (V).
    current_cathode_a : float
        I(L) (A).
    zero_potential_m : float
        s_B (m from the anode): the first point where Phi falls from positive to <= 0 (linear
        interpolation inside a step), the start of the ion-collecting segment; L if Phi > 0
        on the whole tether, 0 if Phi(0) <= 0 or there is no current.  With an ideal emitter
        Phi(L) = 0, so s_B is L up to round-off, or about 4 L* when l = L/L* > 4 (the
        saturated segment, where Phi ~ 0 and I ~ I_sc).
    current_mean_a : float
        (1/L) Int_0^L I ds (A).

    Notes
    -----
    No current (all outputs zero, status ``OK``) when E_m <= 0 on every element or when the
    solution would need I(L) <= 0, an emitter taking electrons in (MODEL.md: the emitter cannot
    drive current).

    Phi(0) is found on F = Phi(L) + V_CC + Z_T I(L).  For the ODE, dF/dPhi(0) >= 1
    (u = dPhi/dPhi(0), w = dI/dPhi(0) start at 1, 0 and obey u' = w/(sigma_c A),
    w' = (dI/ds)'(Phi) u >= 0), so the root lies within |F(x)| of any shot x, on the side
    F(x) points to.  The first shot is at the guess (cold: EMF+), the next at x - F(x) (with
    a warm start's memory, a step scaled and limited by it: :func:`solve_oml_profile`), then
    up to 6 secant steps through the last two shots (slope no smaller than 1), each kept
    inside the interval the bound leaves for the root, until a shot's |F| is within the
    tolerance or two shots bracket the root.
    From a bracket, Brent's method; from none after the secant steps, the bracketing of
    :func:`solve_oml` before 2026-12-18 from the last shot: steps of F(x), doubled up to 60
    times if round-off defeats the bound.  Both stop when |F| or the bracket is below 1e-9
    EMF+ (so Phi(0) is within that of the root), Brent within 100 iterations, keeping the
    end of smaller |F|.  For an ideal emitter and l = L/L* > 4, F jumps at the root: the
    exact solution follows Phi = 0, I = I_sc from about 4 L* on, a branch shooting reaches
    only as a limit.  The lower end kept dips below Phi = 0 there and collects ions, so its
    mean current is low by O(mu_i^2 (l - 4)^4 / l): 2e-5 at l = 5, 8e-5 at l = 8, 7e-4 at
    l = 16 (O+); the upper end overshoots I_sc by far more, which is why the end of smaller
    |F| is kept.  Shots per solve: 7 cold; warm without a memory, 3 from a guess 1e-6 off,
    5 from the solution of a field 0.1 % weaker, 6 from a guess 6 % off.  Along a sequence
    warm-started as the simulator does (bench/oml.py): 1.7-1.8 per solve at the deorbit's
    plasma, 4.1-4.5 where it is 3.3 times denser (5.6-5.9 with the bracketing steps and the
    linear guess that came before).

    Resolution: RK4 loses order where sqrt|Phi| is singular (Phi crossing zero at s_B, or
    reaching it at an ideal cathode): the error comes from the steps there and falls as
    about h^1.5.  Fixed steps keep F continuous in Phi(0) for Brent.  Convergence
    study, 20 elements, d = 0.5 mm, sigma_c = 3.5e7 S/m, N_e = 1e11 m^-3, E_m = 0.15 V/m,
    l = 0.5 ... 16, ideal and (V_CC, Z_T) = (50 V, 100 ohm), relative error against 20480
    steps: 80 steps: mean current <= 1e-5 (3e-4 at l = 16, ideal), I(L) <= 6e-5 (9e-4);
    160 steps: mean current <= 5e-6 (7e-5), I(L) <= 4e-5 (2e-4), Phi(0) <= 1e-5.  A field
    falling from 0.25 to -0.1 V/m (V_CC = 10 V, Z_T = 50 ohm; small I(L), long ion-collecting
    segment) is the worst case seen: 1.8e-4 in I(L), 1.3e-4 in the mean current.  Against
    the normalised solution of Sanmartin et al. (1993) at l = 0.5 ... 8 the mean current at
    160 steps is within 1e-4.  One solve of that tether with 160 steps takes about 28 us
    cold and 20 us warm from a field 0.1 % weaker (bench/oml.py; about 4 us per shot).
    """
    return solve_oml_profile(
        em_v_m, length_m, np.full(em_v_m.size, electron_density_m3), diameter_m,
        4.0 / (conductivity_s_m * math.pi * diameter_m * diameter_m), ion_mass_kg,
        cathode_drop_v, emitter_impedance_ohm, steps, anode_potential_guess_v, i_mean_a,
        i_first_a, i_node_a, phi_node_v)


_FAILURES = {
    OmlStatus.NO_BRACKET: "no sign change of Phi(L) + V_CC + Z_T I(L) within 60 bracketing shots",
    OmlStatus.NOT_CONVERGED: "Brent's method did not converge within 100 iterations",
    OmlStatus.NON_FINITE: "a non-finite input (E_m, lengths, constants) or an overflowing shot",
}


def raise_for_status(status, where):
    """Raise :class:`SimulationError` unless ``status`` (from :func:`solve_oml`) is ``OK``.

    Parameters
    ----------
    status : int
        The status returned by :func:`solve_oml`.
    where : str
        What was being solved, for the message (for example ``"t = 12.5 s"``).

    Raises
    ------
    SimulationError
        For every status other than ``OmlStatus.OK``.
    """
    status = OmlStatus(status)
    if status is not OmlStatus.OK:
        raise SimulationError(f"{where}: the OML current solution failed ({status.name}): "
                              f"{_FAILURES[status]}")


def check_positive(name, value, allow_infinite=False):
    """Return ``value`` as a float if it is > 0 (and finite unless ``allow_infinite``).

    Raises
    ------
    InputError
        Naming ``name``, the value and what is allowed.
    """
    return require(float(value), positive_or_infinite if allow_infinite else finite_positive,
                   name, InputError)


def check_non_negative(name, value):
    """Return ``value`` as a float if it is finite and >= 0.

    Raises
    ------
    InputError
        Naming ``name``, the value and what is allowed.
    """
    return require(float(value), finite_non_negative, name, InputError)


def check_finite(name, value):
    """Return ``value`` as a float if it is finite.

    Raises
    ------
    InputError
        Naming ``name``, the value and what is allowed.
    """
    return require(float(value), finite_number, name, InputError)


def check_count(name, value):
    """Return ``value`` if it is an integer >= 1.

    Raises
    ------
    InputError
        Naming ``name``, the value and what is allowed.
    """
    return int(require(value, count, name, InputError))


@dataclass(frozen=True)
class StraightTetherSolution:
    """OML solution of a straight tether in a uniform field (SI units)."""

    current_mean_a: float  # (1/L) Int_0^L I ds (A)
    current_cathode_a: float  # I(L) (A)
    anode_potential_v: float  # Phi(0) (V)
    zero_potential_m: float  # s_B (m from the anode), see solve_oml
    node_s_m: np.ndarray  # arc length of the nodes from the anode (m), n_elem + 1
    node_current_a: np.ndarray  # I at the nodes (A)
    node_potential_v: np.ndarray  # Phi at the nodes (V)


def solve_straight_tether(length_m, diameter_m, emf_v_m, electron_density_m3,
                          conductivity_s_m=ALUMINIUM_CONDUCTIVITY_S_M, cathode_drop_v=0.0,
                          emitter_impedance_ohm=0.0, ion_mass_kg=ION_MASS_O_PLUS_KG,
                          n_elem=20, steps=DEFAULT_STEPS):
    """Solve the OML problem (MODEL.md, Section 2) of a straight tether in a uniform E_m.

    Parameters
    ----------
    length_m : float
        Tether length L (m), > 0.
    diameter_m : float
        Diameter d (m), > 0.
    emf_v_m : float
        Motional field E_m (V/m), uniform; <= 0 gives no current.
    electron_density_m3 : float
        Plasma density N_e (m^-3), > 0.
    conductivity_s_m : float
        Conductivity sigma_c (S/m), > 0 (default aluminium, MODEL.md).
    cathode_drop_v, emitter_impedance_ohm : float
        Emitter V_CC (V) and Z_T (ohm), >= 0 (default 0: ideal emitter).
    ion_mass_kg : float
        Ion mass m_i (kg), > 0 (default O+); ``inf`` turns ion collection off.
    n_elem : int
        Number of equal elements (sets the nodes reported), >= 1.
    steps : int
        RK4 steps along the tether, >= 1 (see :func:`solve_oml`).

    Returns
    -------
    StraightTetherSolution

    Raises
    ------
    InputError
        If an argument is outside the range given above.
    SimulationError
        If the solver fails (see :func:`raise_for_status`).
    """
    length_m = check_positive("length_m", length_m)
    diameter_m = check_positive("diameter_m", diameter_m)
    emf_v_m = check_finite("emf_v_m", emf_v_m)
    electron_density_m3 = check_positive("electron_density_m3", electron_density_m3)
    conductivity_s_m = check_positive("conductivity_s_m", conductivity_s_m)
    cathode_drop_v = check_non_negative("cathode_drop_v", cathode_drop_v)
    emitter_impedance_ohm = check_non_negative("emitter_impedance_ohm", emitter_impedance_ohm)
    ion_mass_kg = check_positive("ion_mass_kg", ion_mass_kg, allow_infinite=True)
    n_elem = check_count("n_elem", n_elem)
    steps = check_count("steps", steps)

    node_current_a = np.empty(n_elem + 1)
    node_potential_v = np.empty(n_elem + 1)
    status, anode_v, cathode_a, zero_m, mean_a = solve_oml(
        np.full(n_elem, emf_v_m), np.full(n_elem, length_m / n_elem), diameter_m,
        conductivity_s_m, electron_density_m3, ion_mass_kg, cathode_drop_v,
        emitter_impedance_ohm, steps, math.nan, np.empty(n_elem), np.empty(n_elem),
        node_current_a, node_potential_v)
    raise_for_status(status, f"straight tether L = {length_m:g} m, E_m = {emf_v_m:g} V/m")
    return StraightTetherSolution(mean_a, cathode_a, anode_v, zero_m,
                                  np.linspace(0.0, length_m, n_elem + 1),
                                  node_current_a, node_potential_v)
