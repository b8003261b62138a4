"""A modulated current that damps the libration: u = clip(u0 - k sigma / (n |tau_perp|), 0, 1).

MODEL.md "Libration energy and energy-rate switching". For a rigid tether in the LVLH frame of
G, with a fraction u in [0, 1] of the closed circuit's current (the sim's ``switch_fraction``,
PWM of the switch within the control period: the moment is u tau, the closed circuit's), the
libration Hamiltonian per unit inertia I obeys

    dH/dt = u sigma / I,    sigma = tau . omega_rel = Q_theta theta_dot + Q_phi phi_dot,

sigma the power of the closed-circuit moment tau about G on the libration (rates relative to
LVLH; :func:`~edt_controller_ros.laws.libration.libration_power`).

Design
------
The bang-bang law (u = 1 when sigma < 0: ``libration_damper``, ``energy_rate``) makes H
non-increasing but, with a one-signed moment whose static tilt |theta_eq| exceeds the libration
amplitude, it enters a sliding mode at theta_dot ~ 0 and parks the tether with H constant (MODEL.md,
"Caution"). Here u is continuous in the rate and vanishes with it when u0 = 0:

    u = clip(u0 - k s, 0, 1),    s = sigma / (n |tau_perp|),

tau_perp the moment's part normal to the line, n the orbital rate of G. s is the libration rate
along the moment's axis in units of n (dimensionless), so the gain k (dimensionless) does not
depend on the current's size. With u0 = 0 and no saturation, dH/dt = -k sigma^2 / (n |tau_perp| I)
<= 0 on the half swing where sigma < 0, and zero on the other half: no sliding mode (at
theta_dot = 0 the commanded current is zero, so gravity gradient swings the tether back).

Rate of decay (small pure pitch libration theta = A cos(w t), w = sqrt(3) n, moment Q = tau .
b_theta of one sign): sigma^2 / |Q| = |Q| theta_dot^2, whose mean over the half swings where
sigma < 0 is |Q| w^2 A^2 / 4 per cycle; with H = w^2 A^2 / 2 this gives

    dH/dt = -lambda H,    lambda = k |Q| / (2 n I) = (3/2) k n |sin 2 theta_eq| / 2,

(sin 2 theta_eq = 2 Q / (3 I n^2)). For the paper's Cases (|theta_eq| = 6.2 deg with the
current always on) lambda ~ 0.16 k n: H falls by a factor exp(-2 pi 0.16 k) ~ exp(-k) per
orbit. The mean duty (the deorbit rate against always-on's) is then
k <max(0, -s)> ~ k sqrt(3) A / pi, which falls with the amplitude.

With u0 > 0 the law also deorbits at about u0 of always-on's rate; the mean moment u0 tau
tilts the equilibrium to about u0 theta_eq (MODEL.md: sin 2 theta_eq = 2 u0 Q / (3 I n^2)),
about which the same term -k s damps the oscillation (while unsaturated, on both half swings).
H about the local vertical then falls to its floor at that tilt, 3/2 n^2 sin^2(u0 theta_eq).

Roll: in an equatorial orbit the closed circuit's moment lies nearly along the orbit normal, so
Q_phi is small and the roll is barely controllable; ``roll_weight`` scales the roll's share of
sigma (sigma_w = Q_theta theta_dot + w Q_phi phi_dot) to give it more of the duty. With w != 1,
dH/dt = u sigma / I is no longer sign-definite: w = 1 (the default) keeps the guarantee.

State estimate: as ``energy_rate`` (:func:`~edt_controller_ros.laws.energy_rate.
estimate_libration`): the mean rotation of all nodes about G over the last control period (not
the end-to-end chord, which follows the ANCF's string modes), pitch and roll of the mean line.

Output: with ``sigma_delta`` (the default) the law answers the switch, a bool per control
period, by first-order sigma-delta modulation of u: it closes when the closed time owed,
c + u, reaches one period, and carries the rest (c <- c + u - 1 when closed, c + u when open).
This is what ``Simulation.switch_fraction = u`` does on an integrator grid of one step per
control period (generalized-alpha and the dumbbell at 1 s), so the two give the same run (a
test checks it); it works with any loop that carries a switch. Without it the law answers u
itself (a float), for a loop that sets ``Simulation.switch_fraction``.

First state, and a state whose time does not advance past the previous one: 0 (no rate known),
and the law restarts from that state.
"""

import math

import numpy as np

from edt_controller_ros.laws.energy_rate import check_non_negative_finite
from edt_controller_ros.laws.libration import (LibrationRate, lvlh_axes, mean_line_direction,
                                               orbital_rate_vector, pitch_roll, rate_axes)


def check_fraction(value, what):
    """``value`` as a float if it is in [0, 1].

    Raises
    ------
    ValueError
        Otherwise (the message names ``what`` and the value).
    """
    value = float(value)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{what} must be in [0, 1], got {value}")
    return value


def normalised_power(state, omega_rel_eci, roll_weight=1.0):
    """s = (Q_theta theta_dot + w Q_phi phi_dot) / (n |tau_perp|), dimensionless.

    Parameters
    ----------
    state : ControllerState
    omega_rel_eci : ndarray (3,)
        Angular velocity of the tether relative to LVLH, rad/s, ECI.
    roll_weight : float
        w, the weight of the roll's power.

    Returns
    -------
    float
        s; 0 when the moment normal to the line vanishes.
    """
    axes = lvlh_axes(state.r_com_eci_m, state.v_com_eci_mps)
    e = mean_line_direction(state.r_nodes_eci_m - state.r_com_eci_m)
    theta, phi = pitch_roll(e, axes)
    b_theta, b_phi = rate_axes(theta, phi, axes)  # orthogonal, |b_theta| = cos phi, |b_phi| = 1
    tau = state.tau_lorentz_closed_eci_nm
    tau_perp = float(np.linalg.norm(tau - np.dot(tau, e) * e))
    n = float(np.linalg.norm(orbital_rate_vector(state.r_com_eci_m, state.v_com_eci_mps)))
    if not tau_perp > 0.0:
        return 0.0
    pitch_part = np.dot(tau, b_theta) * np.dot(omega_rel_eci, b_theta) / max(
        float(np.dot(b_theta, b_theta)), 1e-300)
    roll_part = np.dot(tau, b_phi) * np.dot(omega_rel_eci, b_phi)
    return float(pitch_part + roll_weight * roll_part) / (n * tau_perp)


class LibrationModulatorLaw:
    """A fraction of the current, u = clip(u0 - k sigma / (n |tau_perp|), 0, 1): damps H.

    Parameters
    ----------
    gain : float
        k, duty per unit of the libration rate along the moment in units of the orbital rate
        (>= 0); ~1 takes H down by about e per orbit (module docstring).
    base_fraction : float
        u0, the fraction commanded at zero libration rate (>= 0): the deorbit share, about
        u0 of always-on's rate, at a tilt of about u0 times always-on's.
    roll_weight : float
        w, the weight of the roll's power in sigma (>= 0); 1 keeps dH/dt <= 0 guaranteed.
    sigma_delta : bool
        True: answer a bool, the sigma-delta modulation of u over the control periods; False:
        answer u (a float in [0, 1]).

    Attributes
    ----------
    last_power : float or None
        s of the latest state (None for a first state).
    last_fraction : float
        u of the latest state.

    Raises
    ------
    ValueError
        If a parameter is negative or not finite, or base_fraction > 1.
    """

    name = "libration_modulator"

    def __init__(self, gain=1.0, base_fraction=0.0, roll_weight=1.0, sigma_delta=True):
        self.gain = check_non_negative_finite(gain, "gain")
        self.base_fraction = check_fraction(base_fraction, "base_fraction")
        self.roll_weight = check_non_negative_finite(roll_weight, "roll_weight")
        self.sigma_delta = bool(sigma_delta)
        self._rate = LibrationRate()
        self.reset()

    def reset(self):
        """Forget the previous state: the next state is treated as the first."""
        self._rate.reset()
        self.last_power = None
        self.last_fraction = 0.0  # u of the latest state
        self._owed = 0.0  # closed time owed by the sigma-delta modulation, periods, in [0, 1)

    def fraction(self, state):
        """u of ``state`` (0 for a first state); updates the rate memory and ``last_power``."""
        omega_rel = self._rate.update(state)
        if omega_rel is None:
            self.last_power = None
            return 0.0
        self.last_power = normalised_power(state, omega_rel, self.roll_weight)
        return min(1.0, max(0.0, self.base_fraction - self.gain * self.last_power))

    def command(self, state):
        u = self.last_fraction = self.fraction(state)
        if not self.sigma_delta:
            return u
        wanted = self._owed + u
        closed = wanted >= 1.0
        self._owed = wanted - 1.0 if closed else wanted
        return closed
