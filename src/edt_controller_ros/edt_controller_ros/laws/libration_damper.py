"""Ours, beyond the paper: close the circuit only when the Lorentz force damps the libration.

Each state (SI, ECI):

1. Point of action. The state carries only the total closed-circuit force F. Taken uniform per
   unit length (exact for the dumbbell, MODEL.md "Dumbbell model"), its resultant acts at the
   length-weighted centroid r_c of the node polyline (the midpoint of a straight tether); its
   torque about the centre of mass G is tau = (r_c - r_G) x F.
2. Line rate. e = (r_sub - r_main)/|r_sub - r_main|. omega_line is the rotation that takes the
   previous state's e_prev to e over dt: axis e_prev x e / |e_prev x e|, angle
   atan2(|e_prev x e|, e_prev . e), omega_line = axis * angle / dt. Exact for a constant-rate
   rotation about a fixed axis normal to e (any in-plane motion); otherwise a backward difference
   (the rate near t - dt/2). The spin about e is not observable and does not matter: for a
   straight tether tau is normal to e.
3. Libration rate. omega_lib = omega_line - n h, with n h = r_G x v_G / |r_G|^2 the angular
   velocity of G's orbit (the rate the local vertical turns at).
4. Decision. P = tau . omega_lib is the power the torque puts into the libration: closed when
   P < 0 (the force takes energy out of the libration), open otherwise (P = 0 included).

First state (no previous line direction) and a state whose time does not advance past the
previous one: OPEN (nothing is known about the rate, so the law does not act), and the memory
restarts from that state; the law acts from the second state on.
"""

import math

import numpy as np


def line_direction(r_nodes_eci_m):
    """Unit vector from the main satellite (row 0) to the sub-satellite (row -1)."""
    d = r_nodes_eci_m[-1] - r_nodes_eci_m[0]
    return d / np.linalg.norm(d)


def force_centroid(r_nodes_eci_m):
    """Length-weighted centroid of the node polyline, m (the resultant's point, uniform load)."""
    seg = np.diff(r_nodes_eci_m, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    mids = 0.5 * (r_nodes_eci_m[1:] + r_nodes_eci_m[:-1])
    return (lengths[:, None] * mids).sum(axis=0) / lengths.sum()


def line_angular_velocity(e_prev, e_now, dt_s):
    """Angular velocity (rad/s) of the rotation taking unit vector e_prev to e_now in dt_s."""
    axis = np.cross(e_prev, e_now)
    sin_angle = np.linalg.norm(axis)
    if sin_angle == 0.0:
        return np.zeros(3)
    angle = math.atan2(sin_angle, float(np.dot(e_prev, e_now)))
    return axis * (angle / (sin_angle * dt_s))


def orbital_rate_vector(r_com_eci_m, v_com_eci_mps):
    """n h = r_G x v_G / |r_G|^2, rad/s: the angular velocity of the centre of mass's orbit."""
    return np.cross(r_com_eci_m, v_com_eci_mps) / np.dot(r_com_eci_m, r_com_eci_m)


def libration_power(state, omega_lib):
    """P = ((r_c - r_G) x F) . omega_lib, W: the closed-circuit force's power on the libration."""
    tau = np.cross(force_centroid(state.r_nodes_eci_m) - state.r_com_eci_m,
                   state.f_lorentz_closed_eci_n)
    return float(np.dot(tau, omega_lib))


class LibrationDamperLaw:
    """Closed only when the closed-circuit torque opposes the libration rate (P < 0)."""

    name = "libration_damper"

    def __init__(self):
        self._prev = None  # (time_s, line direction) of the previous state

    def reset(self):
        """Forget the previous state (the next state is treated as the first)."""
        self._prev = None

    def libration_rate(self, state):
        """omega_lib (rad/s, ECI) from the previous state, or None for a first state.

        Updates the memory to ``state``.
        """
        e_now = line_direction(state.r_nodes_eci_m)
        prev, self._prev = self._prev, (state.time_s, e_now)
        if prev is None or not state.time_s > prev[0]:
            return None
        omega_line = line_angular_velocity(prev[1], e_now, state.time_s - prev[0])
        return omega_line - orbital_rate_vector(state.r_com_eci_m, state.v_com_eci_mps)

    def command(self, state):
        omega_lib = self.libration_rate(state)
        if omega_lib is None:
            return False
        return libration_power(state, omega_lib) < 0.0
