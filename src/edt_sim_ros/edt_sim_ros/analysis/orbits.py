"""Orbits of the centre of mass from its recorded position alone (no mu, no scenario).

The orbit plane is the one of the mean specific angular momentum, h_hat = mean(r x v)/|...|.
The centre of mass's angle in that plane, measured from its first position and unwrapped,
grows by 2 pi per orbit: orbit m (m = 1, 2, ...) ends where it reaches 2 pi m (linear
interpolation between samples), so orbits are consecutive windows of one period from the start.

End of the record: the orbit in progress at the last sample counts as complete when its end falls
before the next sample would have come, i.e. the angle still missing is less than the angle the
last step swept (the end cannot be resolved finer than one sample); its end is then the last
sample. Any other trailing part of an orbit is not an orbit: :func:`orbit_windows` reports its
fraction, and the per-orbit metrics leave it out.
"""

from dataclasses import dataclass

import numpy as np

from edt_sim_ros.core.errors import InputError

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class OrbitWindows:
    """The complete orbits of a record.

    Attributes
    ----------
    bounds_s : ndarray (M + 1,)
        Start of the record, then the end time of each complete orbit, s.
    period_s : float
        Orbital period, s: the mean duration of the complete orbits, or, with none, 2 pi over
        the mean angular rate of the record.
    partial_fraction : float
        The part of an orbit after the last complete one, in [0, 1).
    """

    bounds_s: np.ndarray
    period_s: float
    partial_fraction: float

    @property
    def count(self):
        """Number of complete orbits."""
        return int(self.bounds_s.shape[0] - 1)

    def masks(self, t_s):
        """One boolean mask over ``t_s`` per complete orbit (closed windows [start, end])."""
        return [(t_s >= a) & (t_s <= b) for a, b in zip(self.bounds_s[:-1], self.bounds_s[1:])]


def orbit_angle_rad(r_eci_m, v_eci_mps):
    """Unwrapped angle of r in its mean orbit plane, from the first sample, rad.

    Parameters
    ----------
    r_eci_m : ndarray (K, 3)
        Centre of mass position, m, ECI.
    v_eci_mps : ndarray (K, 3)
        Centre of mass velocity, m/s, ECI (only the sense and plane of the motion are used).

    Raises
    ------
    InputError
        If the centre of mass does not move round the Earth (zero angular momentum).
    """
    h = np.cross(r_eci_m, v_eci_mps).mean(axis=0)
    h_norm = np.linalg.norm(h)
    if not h_norm > 0.0:
        raise InputError("the centre of mass (/edt/com) has no angular momentum about the Earth: "
                         "no orbit to measure")
    h_hat = h / h_norm
    p = r_eci_m[0] - np.dot(r_eci_m[0], h_hat) * h_hat
    p_hat = p / np.linalg.norm(p)
    q_hat = np.cross(h_hat, p_hat)
    return np.unwrap(np.arctan2(r_eci_m @ q_hat, r_eci_m @ p_hat))


def orbit_windows(t_s, r_eci_m, v_eci_mps):
    """The complete orbits of a record and its orbital period (module docstring).

    Parameters
    ----------
    t_s : ndarray (K,)
        Sample times, s, increasing, K >= 2.
    r_eci_m : ndarray (K, 3)
        Centre of mass position, m, ECI.
    v_eci_mps : ndarray (K, 3)
        Centre of mass velocity, m/s, ECI.

    Returns
    -------
    OrbitWindows

    Raises
    ------
    InputError
        As :func:`orbit_angle_rad`, or if the angle does not advance over the record.
    """
    angle = orbit_angle_rad(r_eci_m, v_eci_mps)
    total = angle[-1] - angle[0]
    if not total > 0.0:
        raise InputError("the centre of mass (/edt/com) does not advance along its orbit")
    complete = int(np.floor(total / TWO_PI))
    last_step = angle[-1] - angle[-2]
    if (complete + 1) * TWO_PI - total < last_step:  # the next end falls before a next sample
        complete += 1
    # np.interp clamps an end beyond the last sample (the rounded-up orbit) to that sample
    ends = [float(np.interp(TWO_PI * m, angle - angle[0], t_s)) for m in range(1, complete + 1)]
    bounds = np.array([float(t_s[0])] + ends)
    if complete:
        period = (bounds[-1] - bounds[0]) / complete
    else:
        period = TWO_PI * (t_s[-1] - t_s[0]) / total
    partial = max(0.0, total / TWO_PI - complete)
    return OrbitWindows(bounds_s=bounds, period_s=float(period), partial_fraction=float(partial))
