"""Ours, beyond the paper: close the circuit only when the Lorentz moment damps the libration.

Each state (SI, ECI):

1. Moment. tau = the published closed-circuit moment about the centre of mass G
   (``state.tau_lorentz_closed_eci_nm``: the nodal forces of the real current profile I(s)).
2. Libration rate. omega_rel = the mean rotation rate of all nodes about G over the last control
   period, relative to G's local-vertical frame (node positions taken in each state's LVLH axes:
   :class:`~edt_controller_ros.laws.libration.LibrationRate`).
3. Decision. P = tau . omega_rel is the power the moment puts into the libration: closed when
   P < 0 (the force takes energy out of the libration), open otherwise (P = 0 included).

First state (no previous positions) and a state whose time does not advance past the previous
one: OPEN (nothing is known about the rate, so the law does not act), and the memory restarts
from that state; the law acts from the second state on.

An earlier version took the rate of the end-to-end chord (main -> sub-satellite) and the moment
of the total force applied at the polyline's centroid (a uniform load). On the flexible tether
it did not damp (ANCF N = 20, Case 1 captured at the main satellite, 3 orbits: pitch oscillation
2.39, 2.98, 2.10 deg per orbit, largest angle 4.8, 7.7, 5.6 deg, against 2.38 deg with the
switch open). The chord's rate was the cause: with the exact moment and the chord's rate,
2.40, 3.26, 3.08 deg; with the uniform-load moment and the exact mass-weighted rate,
1.20, 0.45, 0.38 deg (the straight tether's moment points the same way whatever the load's
centroid, so the lever arm scales the power and does not change its sign). In the dumbbell the
chord is the tether, and both versions give 1.14, 0.44, 0.38 deg.
:mod:`edt_controller_ros.laws.energy_rate` is this law plus the libration energy (a dwell time
and an energy floor); with its default options the two decide the same.
"""

from edt_controller_ros.laws.libration import LibrationRate, libration_power


class LibrationDamperLaw:
    """Closed only when the closed-circuit moment opposes the libration rate (P < 0)."""

    name = "libration_damper"

    def __init__(self):
        self._rate = LibrationRate()

    def reset(self):
        """Forget the previous state (the next state is treated as the first)."""
        self._rate.reset()

    def libration_rate(self, state):
        """omega_rel (rad/s, ECI) from the previous state, or None for a first state.

        Updates the memory to ``state``.
        """
        return self._rate.update(state)

    def command(self, state):
        omega_rel = self.libration_rate(state)
        if omega_rel is None:
            return False
        return libration_power(state.tau_lorentz_closed_eci_nm, omega_rel) < 0.0
