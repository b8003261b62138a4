"""The numbers a run answers with: libration per orbit, settle time, means, altitude change.

Step timing
-----------
The K recorded states at t_0 < ... < t_(K-1) make K - 1 steps; step k runs from t_(k-1) to t_k
(dt_k = t_k - t_(k-1)) and the record's length is T = t_(K-1) - t_0. ``/edt/switch_state`` at
t_k is the switch applied over step k (its contract), u_k in {0, 1}. Time means hold one value
per step (sample and hold) and divide by T:

* ``switch_on_fraction`` = Sum u_k dt_k / T (what the sim itself counts).
* ``force_mean_n`` = Sum |F_(k-1)| u_k dt_k / T: ``/edt/lorentz_force`` is the CLOSED circuit's
  force, published in every state; the force applied over step k is that of the state the step
  starts from, times the switch applied over it (the state's value holds over the step to the
  next).
* ``current_mean_a`` = Sum I_k dt_k / T: ``/edt/current`` at t_k is the current flowing with the
  switch of step k (zero when u_k = 0), so it holds over the step it was computed with (the step
  that ends at t_k). Holding it over the following step instead would credit each step where the
  switch changes with the current of the other switch state; the current available while the
  switch is open is not in the contract, so it cannot be paired with u_(k+1) instead.

Angles: the paper's libration angle is ``/edt/libration`` z (the value the sim also publishes,
unstamped, on ``/edt/libration_angle``); the oscillation is read from its x (in-plane, pitch).

Orbits and the end of the record: :mod:`edt_sim_ros.analysis.orbits`.

Metrics that parking cannot game (issue 16)
-------------------------------------------
* ``libration_energy_per_orbit``: the libration Hamiltonian per unit inertia about the local
  vertical (MODEL.md "Libration energy and energy-rate switching"),
  H = 1/2 (theta_dot^2 cos^2 phi + phi_dot^2) + 1/2 n^2 sin^2 phi
  + 3/2 n^2 (1 - cos^2 theta cos^2 phi), 1/s^2, with theta, phi the recorded pitch and roll
  (``/edt/libration`` x, y), their rates by central differences of the record
  (``numpy.gradient``: second order) and n = |r x v| / |r|^2 of ``/edt/com``; the mean over each
  complete orbit. A tether held at a tilt keeps its H; only removing libration lowers it.
* ``angle_from_vertical_max_deg_per_orbit``: the largest paper angle in each complete orbit
  (``libration_amplitude_deg_per_orbit`` is the same list under its older name).
* ``semi_major_axis_change_m``: the osculating semi-major axis a = 1 / (2/r - v^2/mu) of
  ``/edt/com`` (vis-viva; mu the paper's G M unless given), its mean over the last complete
  orbit minus its mean over the first (None with fewer than two). Unlike the change of |r_com|
  (``altitude_change_m``, kept), it is not moved by the eccentricity a capture leaves.
* ``deorbit_rate_m_per_orbit``: the semi-major axis lost per orbit, m (> 0 when it falls),
  -``semi_major_axis_change_m`` / (orbits - 1).
* ``libration_oscillation_deg_per_orbit`` is half the pitch's peak-to-peak in each orbit: the
  swing about wherever the tether sits. Holding the tether still at a tilt makes it small, so
  it does not measure libration removed.
"""

import math

import numpy as np

from edt_sim_ros.analysis.orbits import orbit_windows
from edt_sim_ros.core.orbit_record import libration_energy_s2
from edt_sim_ros.core.scenario import Earth

#: mu of the paper's G and M, m^3/s^2 (MODEL.md "Constants")
MU_M3_S2 = Earth().mu_m3_s2

#: The libration angle below which a run counts as settled, deg (the paper's Section 4.3).
SETTLE_THRESHOLD_DEG = 1.0

#: The keys :func:`metrics` always returns, in order (JSON: lists, floats, ints or null).
METRIC_KEYS = (
    "libration_amplitude_deg_per_orbit", "libration_oscillation_deg_per_orbit",
    "libration_amplitude_max_deg", "settle_time_s", "current_mean_a", "force_mean_n",
    "switch_on_fraction", "altitude_change_m", "sim_time_s", "real_time_factor",
    "missed_commands", "orbital_period_s", "orbits", "partial_orbit_fraction",
    "libration_energy_per_orbit", "angle_from_vertical_max_deg_per_orbit",
    "semi_major_axis_change_m", "deorbit_rate_m_per_orbit", "recorded_orbits",
    "perigee_altitude_change_m",
)


def semi_major_axis_m(r_eci_m, v_eci_mps, mu_m3_s2=MU_M3_S2):
    """Osculating semi-major axis, m: a = 1 / (2/|r| - |v|^2/mu) (vis-viva), row by row."""
    r = np.linalg.norm(r_eci_m, axis=-1)
    v2 = np.sum(np.square(v_eci_mps), axis=-1)
    return 1.0 / (2.0 / r - v2 / mu_m3_s2)


def orbital_rate_rad_s(r_eci_m, v_eci_mps):
    """n = |r x v| / |r|^2, rad/s, row by row."""
    return (np.linalg.norm(np.cross(r_eci_m, v_eci_mps), axis=-1)
            / np.sum(np.square(r_eci_m), axis=-1))


def _local_maxima(values):
    """Indices of the local maxima of a sampled signal, the ends included where they may be one.

    Interior sample k is a maximum when values[k-1] < values[k] >= values[k+1] (a plateau counts
    once, at its first sample). The first sample counts when values[0] >= values[1] (the record
    may start on a fall); the last when values[-1] >= values[-2] (it may end on a rise).
    """
    v = np.asarray(values, dtype=np.float64)
    interior = np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])) + 1
    first = [0] if v[0] >= v[1] else []
    last = [v.size - 1] if v[-1] >= v[-2] else []
    return np.concatenate([first, interior, last]).astype(int)


def settle_time_s(t_s, angle_deg, threshold_deg=SETTLE_THRESHOLD_DEG):
    """The first time after which every local maximum of the angle is below the threshold.

    Parameters
    ----------
    t_s : ndarray (K,)
        Sample times, s, K >= 2.
    angle_deg : ndarray (K,)
        The libration angle (the paper's, >= 0), deg.
    threshold_deg : float
        Settled means every later local maximum < threshold_deg, deg.

    Returns
    -------
    float or None
        Time since the record's start, s, of the last local maximum >= threshold_deg (the maxima
        of :func:`_local_maxima`, so the ends count as described there): after it every maximum
        is below the threshold. 0.0 when no maximum reaches the threshold. None (never settled
        within the record) when the last such maximum is the last sample (the angle is still
        rising at the end) or no interior local maximum follows it (the record ends before the
        next swing shows it stays below the threshold).
    """
    t_s = np.asarray(t_s, dtype=np.float64)
    maxima = _local_maxima(angle_deg)
    high = maxima[np.asarray(angle_deg)[maxima] >= threshold_deg]
    if high.size == 0:
        return 0.0
    last = int(high[-1])
    later = maxima[(maxima > last) & (maxima < t_s.size - 1)]
    if last == t_s.size - 1 or later.size == 0:
        return None
    return float(t_s[last] - t_s[0])


def _step_mean(values_per_step, dt_s):
    """Sample-and-hold time mean: Sum value_k dt_k / Sum dt_k."""
    return float(np.dot(values_per_step, dt_s) / dt_s.sum())


def metrics(series, settle_threshold_deg=SETTLE_THRESHOLD_DEG, mu_m3_s2=MU_M3_S2):
    """The metrics of one run (keys :data:`METRIC_KEYS`; timing in the module docstring).

    Parameters
    ----------
    series : RunSeries
        A run from :func:`edt_sim_ros.analysis.load_run` (or built directly, K >= 2 states).
    settle_threshold_deg : float
        Threshold of ``settle_time_s``, deg (default 1, the paper's).
    mu_m3_s2 : float
        Gravitational parameter of the semi-major axis, m^3/s^2 (default: the paper's G M).

    Returns
    -------
    dict
        JSON-ready: ``libration_amplitude_deg_per_orbit`` (list, the largest paper angle in each
        complete orbit, deg), ``libration_oscillation_deg_per_orbit`` (list, half the in-plane
        angle's peak-to-peak in each complete orbit, deg), ``libration_amplitude_max_deg`` (the
        largest paper angle of the whole record, deg), ``settle_time_s`` (s since the record's
        start, or None: :func:`settle_time_s`), ``current_mean_a`` (A), ``force_mean_n`` (the
        applied force's magnitude, N), ``switch_on_fraction`` (in [0, 1]),
        ``altitude_change_m`` (|r_com| last minus first, m), ``sim_time_s`` (the record's
        length, s), ``real_time_factor`` and ``missed_commands`` (from the sim's summary
        metadata, None when the bag has none), ``orbital_period_s`` (from ``/edt/com``, s),
        ``orbits`` (number of complete orbits, the length of the per-orbit lists) and
        ``partial_orbit_fraction`` (the orbit in progress at the end, left out of the lists);
        ``libration_energy_per_orbit`` (1/s^2), ``angle_from_vertical_max_deg_per_orbit``
        (deg), ``semi_major_axis_change_m`` (m, None with fewer than two complete orbits) and
        ``deorbit_rate_m_per_orbit`` (m per orbit, None likewise): the module docstring;
        ``recorded_orbits`` (the sim's ``/edt/orbit`` records in the bag) and
        ``perigee_altitude_change_m`` (the last record's mean perigee altitude minus the first's,
        m; None with fewer than two records).

    Raises
    ------
    InputError
        If the centre of mass does not orbit
        (:func:`~edt_sim_ros.analysis.orbits.orbit_windows`).
    """
    t = series.t_s
    dt = np.diff(t)
    u_step = series.switch_closed[1:].astype(np.float64)  # u_k, k = 1..K-1
    paper_deg = np.degrees(series.paper_rad)
    in_plane_deg = np.degrees(series.in_plane_rad)
    windows = orbit_windows(t, series.r_com_eci_m, series.v_com_eci_mps)
    masks = windows.masks(t)
    force_n = np.linalg.norm(series.force_closed_eci_n, axis=1)
    radius_m = np.linalg.norm(series.r_com_eci_m, axis=1)
    result = {
        "libration_amplitude_deg_per_orbit": [float(paper_deg[m].max()) for m in masks],
        "libration_oscillation_deg_per_orbit": [float(np.ptp(in_plane_deg[m]) / 2.0)
                                                for m in masks],
        "libration_amplitude_max_deg": float(paper_deg.max()),
        "settle_time_s": settle_time_s(t, paper_deg, settle_threshold_deg),
        "current_mean_a": _step_mean(series.current_a[1:], dt),
        "force_mean_n": _step_mean(force_n[:-1] * u_step, dt),
        "switch_on_fraction": _step_mean(u_step, dt),
        "altitude_change_m": float(radius_m[-1] - radius_m[0]),
        "sim_time_s": float(t[-1] - t[0]),
        "real_time_factor": series.real_time_factor,
        "missed_commands": series.missed_commands,
        "orbital_period_s": windows.period_s,
        "orbits": windows.count,
        "partial_orbit_fraction": windows.partial_fraction,
    }
    energy = libration_energy_s2(series.in_plane_rad, series.out_of_plane_rad,
                                 np.gradient(series.in_plane_rad, t),
                                 np.gradient(series.out_of_plane_rad, t),
                                 orbital_rate_rad_s(series.r_com_eci_m, series.v_com_eci_mps))
    sma = semi_major_axis_m(series.r_com_eci_m, series.v_com_eci_mps, mu_m3_s2)
    sma_per_orbit = [float(sma[m].mean()) for m in masks]
    change = sma_per_orbit[-1] - sma_per_orbit[0] if len(masks) >= 2 else None
    result.update({
        "libration_energy_per_orbit": [float(energy[m].mean()) for m in masks],
        "angle_from_vertical_max_deg_per_orbit": list(result["libration_amplitude_deg_per_orbit"]),
        "semi_major_axis_change_m": change,
        "deorbit_rate_m_per_orbit": None if change is None else -change / (len(masks) - 1),
    })
    records = series.orbit_records
    result.update({
        "recorded_orbits": len(records),
        "perigee_altitude_change_m": (records[-1].perigee_altitude_m - records[0].perigee_altitude_m
                                      if len(records) >= 2 else None),
    })
    for key, value in result.items():  # JSON has no NaN: a non-finite number is "unknown"
        if isinstance(value, float) and not math.isfinite(value):
            result[key] = None
    return result
