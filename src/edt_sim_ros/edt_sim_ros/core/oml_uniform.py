"""The OML current of a straight tether in a uniform field and plasma with an ideal emitter, in
closed form: the dumbbell's rod (one element) when V_CC = Z_T = 0.

The equations of :mod:`edt_sim_ros.core.oml` (MODEL.md, "EMF, current and Lorentz force") with
one E_m > 0 and one N_e along the tether, I(0) = 0 and Phi(L) = 0, scaled by the
short-circuit current I_sc = sigma_c A E_m, the length L* = E_m^(1/3) / (k g)^(2/3)
(k = N_e e (p / pi) sqrt(2 e / m_e), g = 1 / (sigma_c A)) and E_m L*:

    i' = sqrt(phi),   phi' = i - 1,   i(0) = 0,   phi(l) = 0,   l = L / L*.

They have the first integral (1 - i)^2 = c + (4/3) phi^(3/2), c = 1 - (4/3) phi_0^(3/2)
(Sanmartin, Martinez-Sanchez and Ahedo 1993, whose L* is (4/3)^(2/3) times this one), so with
y = (4/3) psi^(3/2) and u = y / (c + y) the length and the moment J = Int_0^l phi dxi are
incomplete beta functions B(x; p, q) = Int_0^x u^(p-1) (1-u)^(q-1) du, reduced by
x^p (1-x)^q = (p + q) B(x; p, q+1) - q B(x; p, q) to ones with q > 0 (K = (2/3) (3/4)^(2/3)):

    l(c) = K [6 (1-c)^(2/3) - 3 c^(1/6) B(1-c; 2/3, 5/6)],
    J(c) = (6/5) K (3/4)^(2/3) [(1-c)^(4/3) - (1/2) c^(5/6) B(1-c; 4/3, 1/6)],

and, from i = 1 + phi', Int_0^l i dxi = l - phi_0 and Int_0^l i xi dxi = l^2/2 - J.  c falls
from 1 (l = 0) to 0 at l_c = 6 K = 3.302 (Sanmartin's 4), where phi and i - 1 vanish together;
a longer tether follows that solution to xi = l_c and then phi = 0, i = 1 (the saturated
segment, no collection and no ions).  The ions never enter: phi > 0 before the cathode.
:func:`solve_uniform_ideal` finds c by Newton's method in v = c^(1/6) (l is linear in v at the
saturation, dl/dv = -K [6 v^5 (1-c)^(-1/3) + 3 B(1-c; 2/3, 5/6)]) and evaluates the rest; below
l = 0.3, where l - phi_0 and l^2/2 - J are small differences of those terms (O(l^(5/2)): at
l = 1e-6 the closed form lost every digit), from their series in (4/3) phi_0^(3/2) instead.
Against the shooting of :func:`edt_sim_ros.core.oml.solve_oml_profile` at 20480 steps: within
1e-7 in the mean current where the tether does not saturate (tests/test_oml_uniform.py); where
it saturates the shooting keeps a solution that dips into ion collection, 0.7-1.2e-4 below this
one in the mean current at Sanmartin's l = 7-10 (oml.py's Notes); at the simulator's 40 steps
the shooting is off by up to 7e-4.
"""

import math

import numpy as np

from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.oml import ELECTRON_MASS_KG, ELEMENTARY_CHARGE_C, OmlStatus

__all__ = ["SATURATION_LENGTH", "solve_uniform_ideal", "uniform_ideal_applies"]

_K = (2.0 / 3.0) * 0.75 ** (2.0 / 3.0)
SATURATION_LENGTH = 6.0 * _K  # l_c = L_c / L*: a longer tether has a saturated segment
_PHI0_SATURATED = 0.75 ** (2.0 / 3.0)  # phi_0 at c = 0
_J_SATURATED = 1.2 * _K * 0.75 ** (2.0 / 3.0)  # J at c = 0
# -dl/dv at v = 0: 3 K B(2/3, 5/6), the slope of the line l = l_c - that v near saturation
_SATURATION_SLOPE = 3.0 * _K * math.gamma(2.0 / 3.0) * math.gamma(5.0 / 6.0) / math.gamma(1.5)
_SQRT_2E_ME = math.sqrt(2.0 * ELEMENTARY_CHARGE_C / ELECTRON_MASS_KG)
_CF_EPS = 1e-16  # the continued fraction's relative tolerance
_CF_ITER = 300  # its terms at most
_NEWTON_TOL = 1e-14  # on v
_NEWTON_ITER = 60
# A short tether (l < _SERIES_BELOW): l - phi_0 and l^2/2 - J are small differences of the
# closed form's terms (both O(l^(5/2))), so they come from the series in
# w = (4/3) phi_0^(3/2) = 1 - c <= 0.22 of 1 / sqrt(1 - w (1 - t^(3/2))) under the integrals:
# l = phi_0 sum_k A_k w^k, l - phi_0 = phi_0 sum_(k>=1) A_k w^k, J = phi_0^2 sum_k C_k w^k,
# A_k = a_k I_k, C_k = a_k M_k, a_k = (2k-1)!!/(2k)!!, I_k = Int_0^1 (1 - t^(3/2))^k dt
# = I_(k-1) k / (k + 2/3), M_k = Int_0^1 t (1 - t^(3/2))^k dt = M_(k-1) k / (k + 4/3)
# (I_0 = 1, M_0 = 1/2), and l^2/2 - J = phi_0^2 sum_(n>=1) D_n w^n,
# D_n = (1/2) sum_(j+k=n) A_j A_k - C_n: the terms of order zero cancel exactly.
_SERIES_BELOW = 0.3
_SERIES_TERMS = 40  # 0.22^40 ~ 1e-26


def _series_coefficients(terms):
    """A_k and D_k (D_0 = 0) of the short-tether series (above)."""
    a = np.ones(terms)
    i_k = np.ones(terms)
    m_k = np.full(terms, 0.5)
    for k in range(1, terms):
        a[k] = a[k - 1] * (2 * k - 1) / (2 * k)
        i_k[k] = i_k[k - 1] * k / (k + 2.0 / 3.0)
        m_k[k] = m_k[k - 1] * k / (k + 4.0 / 3.0)
    length = a * i_k
    moment = a * m_k
    diff = np.array([0.5 * np.dot(length[:n + 1], length[n::-1]) - moment[n]
                     for n in range(terms)])
    diff[0] = 0.0
    return length, diff


_SERIES_LENGTH, _SERIES_MOMENT_GAP = _series_coefficients(_SERIES_TERMS)


@kernel
def _beta_fraction(p, q, x):
    """The continued fraction of I_x(p, q) (modified Lentz; Numerical Recipes' betacf)."""
    tiny = 1e-300
    qab = p + q
    qap = p + 1.0
    qam = p - 1.0
    c = 1.0
    d = 1.0 - qab * x / qap
    d = tiny if abs(d) < tiny else d
    d = 1.0 / d
    h = d
    for m in range(1, _CF_ITER + 1):
        m2 = 2 * m
        aa = m * (q - m) * x / ((qam + m2) * (p + m2))
        d = 1.0 + aa * d
        d = tiny if abs(d) < tiny else d
        c = 1.0 + aa / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        h *= d * c
        aa = -(p + m) * (qab + m) * x / ((p + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = tiny if abs(d) < tiny else d
        c = 1.0 + aa / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < _CF_EPS:
            break
    return h


@kernel
def _beta_lower(p, q, x):
    """B(x; p, q) = Int_0^x u^(p-1) (1-u)^(q-1) du for 0 <= x <= 1, p, q > 0."""
    if x <= 0.0:
        return 0.0
    log_complete = math.lgamma(p) + math.lgamma(q) - math.lgamma(p + q)
    if x >= 1.0:
        return math.exp(log_complete)
    front = math.exp(p * math.log(x) + q * math.log1p(-x))
    if x < (p + 1.0) / (p + q + 2.0):
        return front * _beta_fraction(p, q, x) / p
    return math.exp(log_complete) - front * _beta_fraction(q, p, 1.0 - x) / q


@kernel
def _beta_below_one(p, q, c):
    """B(1 - c; p, q) for 0 <= c <= 1, without forming 1 - c where c is small."""
    if c < 0.5:
        return math.exp(math.lgamma(p) + math.lgamma(q) - math.lgamma(p + q)) \
            - _beta_lower(q, p, c)
    return _beta_lower(p, q, 1.0 - c)


@kernel
def _length_and_slope(v):
    """l and dl/dv at v = c^(1/6) (module docstring)."""
    c = v ** 6
    beta = _beta_below_one(2.0 / 3.0, 5.0 / 6.0, c)
    length = _K * (6.0 * (1.0 - c) ** (2.0 / 3.0) - 3.0 * v * beta)
    if c >= 1.0:
        return length, -math.inf
    return length, -_K * (6.0 * v ** 5 * (1.0 - c) ** (-1.0 / 3.0) + 3.0 * beta)


@kernel
def _first_integral(length):
    """c of the solution of length l < l_c (Newton in v from the line at l_c, kept in a
    bracket that it narrows)."""
    low, high = 0.0, 1.0  # l(low) >= length >= l(high): l falls with v
    v = min(max((SATURATION_LENGTH - length) / _SATURATION_SLOPE, 0.0), 1.0)
    for _ in range(_NEWTON_ITER):
        value, slope = _length_and_slope(v)
        error = value - length
        if error == 0.0:
            break
        if error > 0.0:
            low = v
        else:
            high = v
        step = -error / slope if slope < 0.0 and math.isfinite(slope) else math.nan
        if abs(step) <= _NEWTON_TOL:  # converged (a last step this small stays in the bracket)
            v += step
            break
        new_v = v + step
        if not (low < new_v < high):  # outside the bracket (or no slope): bisect it
            new_v = 0.5 * (low + high)
        if high - low <= _NEWTON_TOL:
            v = new_v
            break
        v = new_v
    return v ** 6


@kernel
def _polynomial(coefficients, w, start):
    """sum_(k >= start) coefficients[k] w^k and its derivative in w (Horner)."""
    value = 0.0
    slope = 0.0
    for k in range(coefficients.size - 1, start - 1, -1):
        slope = slope * w + value
        value = value * w + coefficients[k]
    for _ in range(start):
        slope = slope * w + value
        value = value * w
    return value, slope


@kernel
def _short_tether(length):
    """phi_0, l - phi_0, l^2/2 - J and i(l) of a tether with l < _SERIES_BELOW (the series
    above; phi_0 by Newton's method from phi_0 = l)."""
    phi_0 = length
    for _ in range(_NEWTON_ITER):
        w = (4.0 / 3.0) * phi_0 ** 1.5
        sum_w, slope_w = _polynomial(_SERIES_LENGTH, w, 0)
        step = (phi_0 * sum_w - length) / (sum_w + 1.5 * w * slope_w)
        phi_0 -= step
        if abs(step) <= 1e-16 * phi_0:
            break
    w = (4.0 / 3.0) * phi_0 ** 1.5
    excess = phi_0 * _polynomial(_SERIES_LENGTH, w, 1)[0]
    gap = phi_0 * phi_0 * _polynomial(_SERIES_MOMENT_GAP, w, 1)[0]
    return phi_0, excess, gap, w / (1.0 + math.sqrt(1.0 - w))


@kernel
def uniform_ideal_applies(em_v_m, cathode_drop_v, emitter_impedance_ohm):
    """Whether :func:`solve_uniform_ideal` solves this tether: one element, an ideal emitter."""
    return em_v_m.size == 1 and cathode_drop_v == 0.0 and emitter_impedance_ohm == 0.0


@kernel
def solve_uniform_ideal(em_v_m, length_m, density_m3, collection_width_m, resistance_ohm_m,
                        i_mean_a, i_first_a, i_node_a, phi_node_v):
    """The OML solution of a one-element tether with an ideal emitter (module docstring).

    Parameters and returns as :func:`edt_sim_ros.core.oml.solve_oml_profile` for one element
    (its ion mass, emitter, steps, guess and memory do not enter); ``zero_potential_m`` is L,
    or the start of the saturated segment, l_c L*, on a longer tether.
    """
    em = em_v_m[0]
    total_m = length_m[0]
    k_e = density_m3[0] * ELEMENTARY_CHARGE_C * collection_width_m * _SQRT_2E_ME
    g = resistance_ohm_m
    if not math.isfinite(em + total_m + k_e + g):  # L, N_e, p and g > 0: the caller's
        return OmlStatus.NON_FINITE.value, 0.0, 0.0, 0.0, 0.0
    i_mean_a[0] = 0.0
    i_first_a[0] = 0.0
    i_node_a[0] = 0.0
    i_node_a[1] = 0.0
    phi_node_v[0] = 0.0
    phi_node_v[1] = 0.0
    if em <= 0.0:  # the emitter cannot drive current
        return OmlStatus.OK.value, 0.0, 0.0, 0.0, 0.0
    scale_m = em ** (1.0 / 3.0) / (k_e * g) ** (2.0 / 3.0)  # L*
    length = total_m / scale_m
    short_circuit_a = em / g
    zero_m = total_m
    if length < _SERIES_BELOW:
        phi_0, excess, gap, cathode = _short_tether(length)
    else:
        if length >= SATURATION_LENGTH:
            phi_0 = _PHI0_SATURATED
            moment = _J_SATURATED
            cathode = 1.0
            zero_m = SATURATION_LENGTH * scale_m
        else:
            c = _first_integral(length)
            phi_0 = (0.75 * (1.0 - c)) ** (2.0 / 3.0)
            moment = _J_SATURATED * (
                (1.0 - c) ** (4.0 / 3.0)
                - 0.5 * c ** (5.0 / 6.0) * _beta_below_one(4.0 / 3.0, 1.0 / 6.0, c))
            cathode = 1.0 - math.sqrt(c)
        excess = length - phi_0  # Int_0^l i dxi
        gap = 0.5 * length * length - moment  # Int_0^l i xi dxi
    mean_a = short_circuit_a * excess / length
    i_mean_a[0] = mean_a
    i_first_a[0] = short_circuit_a * gap / (length * length)
    i_node_a[1] = short_circuit_a * cathode
    phi_node_v[0] = em * scale_m * phi_0
    return OmlStatus.OK.value, phi_node_v[0], i_node_a[1], zero_m, mean_a
