"""Energy-rate switching: closed only while the Lorentz moment takes energy out of the libration.

MODEL.md "Libration energy and energy-rate switching"; Williams, "Energy rate feedback for
libration control of electrodynamic tethers", JGCD 29 (2006) 221-223.

For a rigid tether in the LVLH frame of G (pitch theta, roll phi; rates relative to LVLH), the
libration Hamiltonian per unit moment of inertia I is

    H = 1/2 (theta_dot^2 cos^2 phi + phi_dot^2) + 1/2 n^2 sin^2 phi
        + 3/2 n^2 (1 - cos^2 theta cos^2 phi)

(:func:`~edt_controller_ros.laws.libration.libration_hamiltonian`), and with the switch
u in {0, 1}, dH/dt = u sigma / I, where sigma = Q_theta theta_dot + Q_phi phi_dot = tau . omega_rel
is the power of the closed-circuit Lorentz moment tau about G on the libration. Closing only
when sigma < 0 makes H non-increasing, whatever the force does in time.

Each state (SI, ECI):

1. tau: the published closed-circuit moment about G (``state.tau_lorentz_closed_eci_nm``; the
   real current profile, whose load centroid is not the midpoint).
2. omega_rel: the mean rotation rate of all nodes about G over the last control period, in LVLH
   axes (:class:`~edt_controller_ros.laws.libration.LibrationRate`; the module
   :mod:`~edt_controller_ros.laws.libration` says why not the end-to-end chord).
3. theta, phi of the mean line direction about G, theta_dot and phi_dot from omega_rel,
   n = |r_G x v_G| / |r_G|^2, and H.
4. Wanted switch: closed when sigma < 0, or when H < ``energy_floor_s2`` (deorbit priority: a
   libration that small is left alone and the current flows); open otherwise. With
   ``inertia_kg_m2`` set, sigma is replaced by the power held over the coming control period
   (below).
5. Dwell: the switch changes only when at least ``dwell_s`` has passed since its last change
   (1 ns tolerance on the simulated times); until then it keeps its value.

First state, and a state whose time does not advance past the previous one: OPEN, and the law
restarts from that state (rate memory and dwell clock); it acts from the next state on.

With the default options (no dwell, no floor, no inertia) it decides exactly as
``libration_damper``.

Sampled switching
-----------------
The switch is held for a control period dt. Over a held period the moment also changes the rate
it acts on (omega_dot = tau_perp / I for a line body), so the energy change of a closed period is
(sigma dt + |tau_perp|^2 dt^2 / (2 I)) / I, not sigma dt / I: near sigma = 0 (where the law
chatters, e.g. around the equilibrium tilt the current itself creates) every closed period adds
|tau_perp|^2 dt^2 / (2 I^2). In the dumbbell, Case 1 captured at the main satellite, 1 s period,
that drift made H rise by 1.6 % of its start value per orbit (9 % in 6 orbits) while the pitch
oscillation was damped; with ``inertia_kg_m2`` (the law then closes only when
sigma + |tau_perp|^2 dt / (2 I) < 0, dt the last control period) H never rose by more than 0.2 %
of its start value and fell to 0.89 of it in 6 orbits. The inertia is a property of the system
(sum_k m_k |r_k - r_G|^2 about the line's normal), which the contract does not carry.
"""

import math
from typing import NamedTuple

from edt_controller_ros.jit import kernel
from edt_controller_ros.laws.libration import (LibrationRate, components, dot,
                                               libration_hamiltonian, pitch_roll_lvlh,
                                               pitch_roll_rates_lvlh)
from edt_validation.validators import finite_non_negative, refusal, require

_TIME_TOLERANCE_S = 1e-9  # one nanosecond: the resolution of the stamps


def check_non_negative_finite(value, what):
    """``value`` as a float if it is finite and >= 0.

    Raises
    ------
    ValueError
        Otherwise (the message names ``what`` and the value).
    """
    return require(float(value), finite_non_negative, what, ValueError)


def energy_of_pitch_amplitude(amplitude_rad, n_rad_s):
    """H of a pure pitch libration of amplitude A, 3/2 n^2 sin^2 A, 1/s^2 (to pick a floor)."""
    return 1.5 * n_rad_s * n_rad_s * math.sin(amplitude_rad) ** 2


class LibrationEstimate(NamedTuple):
    """What the law estimated from one state (all relative to G's LVLH frame)."""

    theta_rad: float  #: pitch of the mean line, rad
    phi_rad: float  #: roll of the mean line, rad
    theta_dot_rad_s: float  #: pitch rate, rad/s
    phi_dot_rad_s: float  #: roll rate, rad/s
    n_rad_s: float  #: orbital rate of G, rad/s
    energy_s2: float  #: libration Hamiltonian per unit inertia H, 1/s^2
    power_w: float  #: sigma = tau . omega_rel, W (N m rad/s)
    held_power_w: float  #: sigma + |tau_perp|^2 dt / (2 I), W; = sigma without an inertia


def estimate_libration(view, omega_lvlh, tau_eci_nm, period_s=0.0, inertia_kg_m2=math.inf):
    """:class:`LibrationEstimate` of a state given its libration rate omega_rel.

    Parameters
    ----------
    view : LvlhView
        The state in its LVLH frame (:func:`~edt_controller_ros.laws.libration.lvlh_view`).
    omega_lvlh : tuple of float
        Angular velocity of the tether relative to LVLH, rad/s, LVLH components.
    tau_eci_nm : ndarray (3,)
        The closed-circuit moment about G, N m, ECI.
    period_s : float
        Control period the switch will be held for, s (for ``held_power_w``).
    inertia_kg_m2 : float
        Moment of inertia about G normal to the line, kg m^2; inf: no held-period term.
    """
    return LibrationEstimate(*_estimate(view.axes, view.n_rad_s, view.line(), omega_lvlh,
                                        tau_eci_nm, float(period_s), float(inertia_kg_m2)))


@kernel
def _estimate(axes, n, e, omega, tau_eci, period_s, inertia_kg_m2):
    """The fields of :class:`LibrationEstimate` from LVLH ``axes``, the orbital rate ``n``, the
    unit line ``e`` and omega_rel (LVLH components), and the moment ``tau_eci`` (ECI)."""
    theta, phi = pitch_roll_lvlh(e)
    theta_dot, phi_dot = pitch_roll_rates_lvlh(omega, theta, phi)
    tau = components(tau_eci, axes)
    power = dot(tau, omega)
    along = dot(tau, e)
    tau_perp = (tau[0] - along * e[0], tau[1] - along * e[1], tau[2] - along * e[2])
    held = power + dot(tau_perp, tau_perp) * period_s / (2.0 * inertia_kg_m2)
    return (theta, phi, theta_dot, phi_dot, n,
            libration_hamiltonian(theta, phi, theta_dot, phi_dot, n), power, held)


class EnergyRateLaw:
    """Closed only while the closed-circuit moment takes energy out of the libration (sigma < 0).

    Parameters
    ----------
    dwell_s : float
        Least time between two changes of the switch, s (>= 0; 0: it may change every control
        period). Limits chattering; while it holds, H may rise.
    energy_floor_s2 : float
        Libration energy per unit inertia H, 1/s^2 (>= 0), below which the circuit stays closed
        whatever sigma (deorbit priority); 0 disables it. A pitch libration of amplitude A has
        H = 3/2 n^2 sin^2 A (:func:`energy_of_pitch_amplitude`): 5.7e-10 s^-2 for 1 deg at
        450 km. Note that the current itself tilts the equilibrium to theta_eq
        (sin 2 theta_eq = 2 Q / (3 I n^2), MODEL.md), where H = 3/2 n^2 sin^2 theta_eq.
    inertia_kg_m2 : float or None
        Moment of inertia of the tether system about G, normal to the line, kg m^2 (> 0);
        None: the held-period term is left out (module docstring, "Sampled switching").

    Attributes
    ----------
    last_estimate : LibrationEstimate or None
        The estimate of the latest state (None for a first state).

    Raises
    ------
    ValueError
        If an option is negative or not finite, or the inertia is not > 0.
    """

    name = "energy_rate"

    def __init__(self, dwell_s=0.0, energy_floor_s2=0.0, inertia_kg_m2=None):
        self.dwell_s = check_non_negative_finite(dwell_s, "dwell_s")
        self.energy_floor_s2 = check_non_negative_finite(energy_floor_s2, "energy_floor_s2")
        self.inertia_kg_m2 = None
        if inertia_kg_m2 is not None:
            self.inertia_kg_m2 = check_non_negative_finite(inertia_kg_m2, "inertia_kg_m2")
            if self.inertia_kg_m2 == 0.0:
                raise ValueError(refusal("inertia_kg_m2", 0.0, "must be > 0 (None leaves the "
                                                                "term out)"))
        self._rate = LibrationRate()
        self.reset()

    def reset(self):
        """Forget the previous state: the next state is treated as the first."""
        self._rate.reset()
        self._closed = False  # the switch last commanded
        self._changed_s = -math.inf  # time of its last change, s
        self._prev_time_s = None  # time of the previous state, s
        self.last_estimate = None

    def wanted(self, estimate):
        """The switch the estimate asks for, before the dwell: True = closed."""
        return estimate.held_power_w < 0.0 or estimate.energy_s2 < self.energy_floor_s2

    def command(self, state):
        omega_rel = self._rate.update(state)  # ECI; the estimate takes its LVLH components
        period_s = 0.0 if self._prev_time_s is None else state.time_s - self._prev_time_s
        self._prev_time_s = state.time_s
        if omega_rel is None:
            self._closed, self._changed_s, self.last_estimate = False, -math.inf, None
            return False
        inertia = math.inf if self.inertia_kg_m2 is None else self.inertia_kg_m2
        self.last_estimate = estimate_libration(self._rate.view, self._rate.omega_lvlh,
                                                state.tau_lorentz_closed_eci_nm, period_s,
                                                inertia)
        want = self.wanted(self.last_estimate)
        if want != self._closed and (state.time_s - self._changed_s
                                     >= self.dwell_s - _TIME_TOLERANCE_S):
            self._closed, self._changed_s = want, state.time_s
        return self._closed
