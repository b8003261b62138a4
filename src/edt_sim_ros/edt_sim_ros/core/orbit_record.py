"""One record per orbit of a long run: mean elements, current, libration, work; stop at altitude.

A deorbit runs hundreds of orbits: a bag of every state would hold gigabytes, and the question
("how fast does it come down, and quietly?") is asked orbit by orbit.  :class:`OrbitAverager`
is fed the state after every step of a run (the closed loop's control period, the ``simulate``
driver's sample period) and gives an :class:`OrbitRecord` each time the centre of mass G has
swept 2 pi of angle in its orbit plane (a revolution; defined at every inclination, the
equator included, unlike the nodal period).

What a record holds (the fields of :data:`ORBIT_FIELDS`, SI units):

- ``semi_major_axis_m``, ``eccentricity``, ``perigee_altitude_m``, ``apogee_altitude_m``: the
  orbit's time means of G's osculating two-body elements, a = 1 / (2/r - v^2/mu) and the
  eccentricity vector e = ((v^2 - mu/r) r - (r . v) v) / mu (e = |mean e|); the perigee
  altitude a (1 - e) - R_E and the apogee a (1 + e) - R_E, R_E the equatorial radius.  J2's
  short-period terms of the osculating a and e vector average out over a revolution to first
  order in J2 (their mean over the mean anomaly is zero: (a/r)^3 averages to (1 - e^2)^(-3/2),
  the 2u terms to zero), so these are the mean elements a deorbit is judged by, where a single
  osculating perigee would swing by J2's ~10 km;
- ``inclination_rad``, ``raan_rad``: of the mean angular momentum r x v;
- ``current_mean_a``, ``switch_on_fraction``: the time means of the current flowing and of the
  switch fraction u (exact: from the simulation's own integrals);
- ``libration_energy_s2``: the time mean of the libration Hamiltonian H per unit inertia
  (MODEL.md "Libration energy": H = 1/2 (theta'^2 cos^2 phi + phi'^2) + 1/2 n^2 sin^2 phi +
  3/2 n^2 (1 - cos^2 theta cos^2 phi), with pitch theta and roll phi the in-plane and
  out-of-plane angles and their rates the differences between two states: the rate of the
  interval, at its middle), as the analysis of a bag computes it;
- ``angle_from_vertical_max_deg``: the largest paper angle at the states of the orbit;
- ``lorentz_work_j``: the work of the applied Lorentz force (exact, the coupling's integral);
  ``drag_work_j``: the work of the drag, the power sum_k F_k . v_k at the states integrated by
  the trapezoidal rule (the drag is held for its update period, so this is good to the variation
  of v over one interval).

Time means are trapezoidal over the states; an interval that straddles the end of an orbit is
split where the swept angle reaches 2 pi (linear interpolation), its part before the end going
to the orbit that ends, the rest to the next.  The stop at altitude (:meth:`OrbitAverager.
below`): the run stops at the end of the first orbit whose mean perigee altitude is below the
limit, and the deorbit time is when the mean perigee crossed it, by linear interpolation
between the middles of the last two orbits (the first orbit's middle if it is the first).
"""

import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.coupling import INT_CURRENT_APPLIED_AS, WORK_J
from edt_sim_ros.core.jit import entry_point, kernel

#: The fields of one record, in order (the ``/edt/orbit`` message's data and its layout label).
ORBIT_FIELDS = (
    "orbit", "t_start_s", "t_end_s", "semi_major_axis_m", "eccentricity", "inclination_rad",
    "raan_rad", "perigee_altitude_m", "apogee_altitude_m", "current_mean_a",
    "switch_on_fraction", "libration_energy_s2", "angle_from_vertical_max_deg",
    "lorentz_work_j", "drag_work_j",
)


def record_from_values(values):
    """The :class:`OrbitRecord` of ``{field: value}`` (a decoded ``/edt/orbit`` message).

    Raises
    ------
    ValueError
        If the names are not exactly :data:`ORBIT_FIELDS`, in order.
    """
    if tuple(values) != ORBIT_FIELDS:
        raise ValueError(f"an orbit record names {', '.join(values)}; expected "
                         f"{', '.join(ORBIT_FIELDS)}")
    return OrbitRecord(**{**values, "orbit": int(values["orbit"])})


class OrbitRecord(NamedTuple):
    """One orbit of a run (module docstring); SI units, angles in rad unless named _deg."""

    orbit: int  #: 1 for the first orbit of the run
    t_start_s: float
    t_end_s: float
    semi_major_axis_m: float
    eccentricity: float
    inclination_rad: float
    raan_rad: float
    perigee_altitude_m: float
    apogee_altitude_m: float
    current_mean_a: float
    switch_on_fraction: float
    libration_energy_s2: float
    angle_from_vertical_max_deg: float
    lorentz_work_j: float
    drag_work_j: float

    @property
    def mid_time_s(self):
        """The middle of the orbit, s."""
        return 0.5 * (self.t_start_s + self.t_end_s)


# the accumulator: the previous state, then the integrals of the orbit in progress
_T, _R, _V, _PITCH, _ROLL, _PAPER, _DRAG_POWER = 0, 1, 4, 7, 8, 9, 10  # the previous state
_SWEPT = 11  # angle swept in this orbit, rad
_T_START = 12
_INT_A, _INT_E, _INT_H, _INT_ENERGY, _INT_DRAG = 13, 14, 17, 20, 21  # Int ... dt
_ANGLE_MAX = 22
_END_FRACTION = 23  # where in the last interval the orbit ended, in (0, 1]
_T_PREVIOUS = 24  # the time of the state before the latest one added, s
_INTEGRALS = slice(_INT_A, _ANGLE_MAX + 1)
_SIZE = 25
# the state :func:`add_state` takes: t, r_G, v_G, the angles, the drag power, u
_IN_T, _IN_R, _IN_V, _IN_PITCH, _IN_ROLL, _IN_PAPER, _IN_DRAG, _IN_U = 0, 1, 4, 7, 8, 9, 10, 11
_IN_SIZE = 12
_TWO_PI = 2.0 * math.pi


@kernel
def _elements(r, v, mu, out):
    """(a, e_x, e_y, e_z, h_x, h_y, h_z) of the osculating orbit of (r, v) into ``out``."""
    rn = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    rv = r[0] * v[0] + r[1] * v[1] + r[2] * v[2]
    out[0] = 1.0 / (2.0 / rn - v2 / mu)
    for k in range(3):
        out[1 + k] = ((v2 - mu / rn) * r[k] - rv * v[k]) / mu
    out[4] = r[1] * v[2] - r[2] * v[1]
    out[5] = r[2] * v[0] - r[0] * v[2]
    out[6] = r[0] * v[1] - r[1] * v[0]


def libration_energy_s2(theta_rad, phi_rad, theta_dot_rad_s, phi_dot_rad_s, n_rad_s):
    """H per unit inertia about the local vertical, 1/s^2 (MODEL.md "Libration energy").

    H = 1/2 (theta_dot^2 cos^2 phi + phi_dot^2) + 1/2 n^2 sin^2 phi
        + 3/2 n^2 (1 - cos^2 theta cos^2 phi); floats or arrays (element-wise), and a kernel
    (:func:`_libration_energy`) for the records.

    Parameters
    ----------
    theta_rad, phi_rad : array_like
        Pitch and roll, rad.
    theta_dot_rad_s, phi_dot_rad_s : array_like
        Their rates relative to LVLH, rad/s.
    n_rad_s : array_like
        Orbital rate, rad/s.
    """
    cp2 = np.cos(phi_rad) ** 2
    n2 = n_rad_s * n_rad_s
    return (0.5 * (theta_dot_rad_s * theta_dot_rad_s * cp2 + phi_dot_rad_s * phi_dot_rad_s)
            + 0.5 * n2 * np.sin(phi_rad) ** 2 + 1.5 * n2 * (1.0 - np.cos(theta_rad) ** 2 * cp2))


_libration_energy = kernel(libration_energy_s2)


@kernel
def _wrapped(angle):
    """``angle`` in (-pi, pi]."""
    return angle - _TWO_PI * math.floor((angle + math.pi) / _TWO_PI)


@kernel
def _accumulate(acc, t, r, v, pitch, roll, paper, drag_power, mu, previous, present,
                carried):
    """Add the interval from the previous state to (t, r, v, ...) to the orbit in progress.

    Returns True when the orbit ended in this interval: then ``acc`` holds the ended orbit's
    integrals, ``acc[_END_FRACTION]`` where in the interval it ended, and ``carried`` the
    integrals of the interval's rest (which :func:`_restart` makes the next orbit's start).
    ``previous`` and ``present`` are scratch (7,).
    """
    dt = t - acc[_T]
    _elements(acc[_R:_R + 3], acc[_V:_V + 3], mu, previous)
    _elements(r, v, mu, present)
    # angle swept from the previous position, signed by the sense of the orbit (h)
    cx = acc[_R + 1] * r[2] - acc[_R + 2] * r[1]
    cy = acc[_R + 2] * r[0] - acc[_R] * r[2]
    cz = acc[_R] * r[1] - acc[_R + 1] * r[0]
    sense = cx * present[4] + cy * present[5] + cz * present[6]
    dot = acc[_R] * r[0] + acc[_R + 1] * r[1] + acc[_R + 2] * r[2]
    swept = math.atan2(math.copysign(math.sqrt(cx * cx + cy * cy + cz * cz), sense), dot)
    # the libration energy of the interval, at its middle
    d_pitch = _wrapped(pitch - acc[_PITCH])
    pitch_mid = acc[_PITCH] + 0.5 * d_pitch
    roll_mid = 0.5 * (acc[_ROLL] + roll)
    h2 = present[4] ** 2 + present[5] ** 2 + present[6] ** 2
    n = math.sqrt(h2) / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    energy = _libration_energy(pitch_mid, roll_mid, d_pitch / dt, (roll - acc[_ROLL]) / dt, n)
    fraction = 1.0  # the part of the interval in the orbit in progress
    if acc[_SWEPT] + swept >= _TWO_PI and swept > 0.0:
        fraction = (_TWO_PI - acc[_SWEPT]) / swept
    ended = fraction < 1.0 or acc[_SWEPT] + swept >= _TWO_PI
    # trapezoid over [0, fraction] of the interval; the rest into ``carried``
    for k in range(_ANGLE_MAX - _INT_A + 1):
        carried[k] = 0.0
    for k in range(7):
        split = previous[k] + fraction * (present[k] - previous[k])
        acc[_INT_A + k] += 0.5 * (previous[k] + split) * fraction * dt
        carried[k] = 0.5 * (split + present[k]) * (1.0 - fraction) * dt
    acc[_INT_ENERGY] += energy * fraction * dt
    carried[_INT_ENERGY - _INT_A] = energy * (1.0 - fraction) * dt
    drag_split = acc[_DRAG_POWER] + fraction * (drag_power - acc[_DRAG_POWER])
    acc[_INT_DRAG] += 0.5 * (acc[_DRAG_POWER] + drag_split) * fraction * dt
    carried[_INT_DRAG - _INT_A] = 0.5 * (drag_split + drag_power) * (1.0 - fraction) * dt
    acc[_ANGLE_MAX] = max(acc[_ANGLE_MAX], paper if fraction == 1.0 else acc[_PAPER])
    carried[_ANGLE_MAX - _INT_A] = paper
    acc[_SWEPT] += swept
    acc[_END_FRACTION] = fraction
    acc[_T] = t
    for k in range(3):
        acc[_R + k] = r[k]
        acc[_V + k] = v[k]
    acc[_PITCH], acc[_ROLL], acc[_PAPER], acc[_DRAG_POWER] = pitch, roll, paper, drag_power
    return ended


#: what :func:`add_state` did with a state
IGNORED, ADDED, ENDED = -1, 0, 1


@kernel
def write_state(state, t, r, v, pitch, roll, paper, drag_power, switch_fraction):
    """The state :func:`add_state` takes into ``state`` (the ``_IN_*`` layout), from a kernel
    (:mod:`edt_sim_ros.core.sampling`; :meth:`OrbitAverager.add` writes the same from Python):
    t (s), r_G (m), v_G (m/s), the angles (rad), the drag power (W), the switch fraction u."""
    state[_IN_T] = t
    for k in range(3):
        state[_IN_R + k] = r[k]
        state[_IN_V + k] = v[k]
    state[_IN_PITCH], state[_IN_ROLL], state[_IN_PAPER] = pitch, roll, paper
    state[_IN_DRAG], state[_IN_U] = drag_power, switch_fraction


@kernel
def add_state(acc, state, integrals, exact_last, exact, scratch, carried, mu):
    """One state (``state``, the ``_IN_*`` layout) into the orbit in progress: the work of
    :meth:`OrbitAverager.add`, for kernels too.

    :func:`_accumulate` the state and write its exact integrals, Int I dt (A s), Int u dt (s)
    and the Lorentz work (J), into ``exact``: the first and last from the simulation's
    ``integrals`` (the coupling's scalars), Int u dt from ``exact_last``'s with u held since the
    previous state.  Returns IGNORED (the state is not after the previous one: nothing
    changes), ADDED (``exact`` copied into ``exact_last``) or ENDED: the orbit ended in this
    interval; ``exact_last`` still holds the previous state's integrals, for
    :meth:`OrbitAverager.end_orbit`.
    """
    t = state[_IN_T]
    t_previous = acc[_T]
    if not t > t_previous:
        return IGNORED
    acc[_T_PREVIOUS] = t_previous
    exact[0] = integrals[INT_CURRENT_APPLIED_AS]
    exact[1] = exact_last[1] + state[_IN_U] * (t - t_previous)
    exact[2] = integrals[WORK_J]
    if _accumulate(acc, t, state[_IN_R:_IN_R + 3], state[_IN_V:_IN_V + 3], state[_IN_PITCH],
                   state[_IN_ROLL], state[_IN_PAPER], state[_IN_DRAG], mu, scratch[0],
                   scratch[1], carried):
        return ENDED
    exact_last[:] = exact
    return ADDED


class OrbitAverager:
    """Per-orbit records of a run, fed the state after every step (module docstring).

    Parameters
    ----------
    sim : Simulation
        The run's simulation, at the state the first orbit starts from.
    """

    def __init__(self, sim):
        self._mu = sim.scenario.earth.mu_m3_s2
        self._radius_m = sim.scenario.earth.equatorial_radius_m
        self._acc = np.zeros(_SIZE)
        self._scratch = np.zeros((2, 7))
        self._carried = np.zeros(_ANGLE_MAX - _INT_A + 1)
        self._orbit = 1
        self.records = []  #: the records so far, oldest first
        r, v = sim.center_of_mass()
        pitch, roll, paper = sim.libration_angles()
        acc = self._acc
        acc[_T] = acc[_T_START] = sim.time_s
        acc[_R:_R + 3], acc[_V:_V + 3] = r, v
        acc[_PITCH], acc[_ROLL], acc[_PAPER] = pitch, roll, paper
        acc[_DRAG_POWER] = sim.drag_power_w()
        acc[_ANGLE_MAX] = paper
        # Int I dt, Int u dt, Lorentz work: at the previous state, and at the orbit's start
        self._integrals = sim.electro_integral_array
        self._exact_last = np.array([self._integrals[INT_CURRENT_APPLIED_AS], 0.0,
                                     self._integrals[WORK_J]])
        self._exact0 = self._exact_last.copy()
        self._exact = np.zeros(3)  # at the present state (add's scratch)
        self._state = np.zeros(_IN_SIZE)  # the state add takes (_IN_*)
        self._add_state = entry_point(add_state, (
            acc, self._state, self._integrals, self._exact_last, self._exact, self._scratch,
            self._carried, self._mu))

    def arrays(self):
        """The arguments of :func:`add_state` but the simulation's integrals, in its order
        (``acc``, ``state``, ``exact_last``, ``exact``, ``scratch``, ``carried``, ``mu``): for a
        kernel that adds the states itself (:mod:`edt_sim_ros.core.sampling`) and calls
        :meth:`end_orbit` when one ends an orbit."""
        return (self._acc, self._state, self._exact_last, self._exact, self._scratch,
                self._carried, self._mu)

    def add(self, sim, libration_angles=None, com=None):
        """Take the present state of ``sim`` after a step taken with its present
        ``switch_fraction``; the record of the orbit that ended in that step, else None.

        ``libration_angles`` (:class:`LibrationAngles`) and ``com`` (r_G, v_G) when the
        caller has them already for this state, else they are computed here.
        """
        if not sim.time_s > self._acc[_T]:
            return None
        r, v = sim.center_of_mass() if com is None else com
        pitch, roll, paper = (sim.libration_angles() if libration_angles is None
                              else libration_angles)
        state = self._state  # as write_state; one preallocated array: the kernel is typed once
        state[_IN_T] = sim.time_s
        state[_IN_R:_IN_R + 3] = r
        state[_IN_V:_IN_V + 3] = v
        state[_IN_PITCH], state[_IN_ROLL], state[_IN_PAPER] = pitch, roll, paper
        state[_IN_DRAG] = sim.drag_power_w()
        state[_IN_U] = sim.switch_fraction
        added = self._add_state(self._acc, state, self._integrals, self._exact_last,
                                self._exact, self._scratch, self._carried, self._mu)
        return self.end_orbit() if added == ENDED else None

    def end_orbit(self):
        """The record of the orbit that ended in the interval to the state :func:`add_state`
        just added (it returned ENDED); the next orbit starts with the interval's rest."""
        acc = self._acc
        t_previous = acc[_T_PREVIOUS]
        exact = self._exact
        fraction = acc[_END_FRACTION]
        t_end = t_previous + fraction * (acc[_T] - t_previous)
        exact_end = self._exact_last + fraction * (exact - self._exact_last)
        span = exact_end - self._exact0
        duration = t_end - acc[_T_START]
        mean = acc[_INT_A:_INT_A + 7] / duration
        a = float(mean[0])
        e = math.sqrt(mean[1] ** 2 + mean[2] ** 2 + mean[3] ** 2)
        hx, hy, hz = mean[4:7]
        record = OrbitRecord(
            orbit=self._orbit, t_start_s=float(acc[_T_START]), t_end_s=float(t_end),
            semi_major_axis_m=a, eccentricity=e,
            inclination_rad=math.atan2(math.hypot(hx, hy), hz),
            raan_rad=math.atan2(hx, -hy) % _TWO_PI,
            perigee_altitude_m=a * (1.0 - e) - self._radius_m,
            apogee_altitude_m=a * (1.0 + e) - self._radius_m,
            current_mean_a=float(span[0] / duration),
            switch_on_fraction=float(span[1] / duration),
            libration_energy_s2=float(acc[_INT_ENERGY] / duration),
            angle_from_vertical_max_deg=math.degrees(acc[_ANGLE_MAX]),
            lorentz_work_j=float(span[2]), drag_work_j=float(acc[_INT_DRAG]))
        self.records.append(record)
        self._orbit += 1
        acc[_INTEGRALS] = self._carried
        acc[_SWEPT] -= _TWO_PI
        acc[_T_START] = t_end
        self._exact0 = exact_end
        self._exact_last[:] = exact
        return record


class AltitudeStop:
    """The stop at altitude of a run (module docstring): fed each orbit's record.

    Parameters
    ----------
    until_altitude_m : float
        The mean perigee altitude to stop below, m; 0: never stop.
    """

    def __init__(self, until_altitude_m):
        self.until_altitude_m = float(until_altitude_m)
        self.deorbit_time_s = None  #: when the mean perigee crossed the limit, s (None: not yet)
        self._last = None

    def reached(self, record):
        """True when ``record`` ends the run (its mean perigee is below the limit)."""
        last, self._last = self._last, record
        if not self.until_altitude_m > 0.0 or record.perigee_altitude_m >= self.until_altitude_m:
            return False
        if last is None:
            self.deorbit_time_s = record.mid_time_s
        else:
            w = ((last.perigee_altitude_m - self.until_altitude_m)
                 / (last.perigee_altitude_m - record.perigee_altitude_m))
            self.deorbit_time_s = last.mid_time_s + w * (record.mid_time_s - last.mid_time_s)
        return True
