"""An orbit-averaged deorbit: the Gauss equation of a circular orbit under the mean Lorentz and
drag forces (the "circular deorbiting model" of BETsMA v2, Sanchez-Arriaga et al., Acta
Astronautica 198 (2022) 471-481), independent of the simulator's dynamics.

The simulator steps the tether's libration and the orbit second by second. This model keeps
none of that: the state is the semi-major axis a of the centre of mass G on a circular orbit
(and, for an inclined orbit, the angle psi of its ascending node from the local noon, which J2
and the Sun's apparent motion turn slowly). Its rate is Gauss's variational equation for a
circular orbit (Vallado, Fundamentals of Astrodynamics and Applications, 4th ed., eq. 9-24 with
e = 0; Battin, eq. 10.41),

    da/dt = 2 a^2 / mu  v . F / m = 2 F_t / (n m),

F the external force on the whole system (m its mass, after the capture), F_t its along-track
part, n = sqrt(mu / a^3), averaged over the orbit and over the Earth's rotation. What is shared
with the simulator is the environment and the current, not the motion: the project's kernels
give B (IGRF), N_e (IRI), the neutral density (MSIS) and the OML current
(:func:`~edt_sim_ros.core.electrodynamics.closed_circuit_force` on two points).

Assumptions (each a difference from the full simulation that the deorbit report discusses):

* the tether is rigid, straight and along the local vertical (no libration): main satellite
  above G at L m_sub / m, sub-satellite below at L m_main / m; every point moves with the
  rigid rotation of the local vertical, v = n r along-track (MODEL.md "Initial state"). A tilt
  theta from the vertical lowers E_m by cos theta and turns the force, so a librating tether
  loses about cos^2 theta of the along-track force (~1 - theta^2 for small theta);
* the orbit stays circular: the eccentricity that J2 and the initial state give the full run is
  left out, and so is the difference between the mean perigee (the run's stop) and a - R_E
  (this model's);
* the force is the closed circuit's times the mean switch fraction u of the run (always-on
  u = 1, off u = 0, a law its mean u): a law that closes the switch where the force is largest
  does better than its mean u says, and one that closes it where it is smallest worse;
* averages: over the argument of latitude (``u_samples`` points) and over one day of universal
  time at a fixed psi (``ut_samples`` points: the node's longitude turns with the Earth, the
  local time of the node stays). Both are exact in the limit of a deorbit of many days: the
  orbit's 15-16 revolutions per day are not commensurate with the day, so a long run fills the
  (argument of latitude, UT) torus; psi moves by J2 (-3/2 n J2 (R_E/a)^2 cos i) and by the
  Sun's apparent motion, and it is integrated with a, so the local time of the orbit plane is
  followed, not averaged. An equatorial orbit passes through every local time each revolution:
  its rate does not depend on psi;
* the IRI and MSIS grids of the run's epoch day repeat every day, as in the simulator
  (core/ionosphere.py, core/atmosphere.py): the Sun's apparent motion is then omega_E - 2 pi /
  day in right ascension, which this model uses for psi;
* drag: -1/2 rho C_D A |v_rel| v_rel on both bodies (their own densities) and the cross-flow
  on the vertical tether, integrated along it in ``tether_points`` segments (its velocity
  relative to the co-rotating air is all normal to it), from the scenario's areas and
  coefficients.
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from edt_sim_ros.core import atmosphere as atm
from edt_sim_ros.core.electrodynamics import closed_circuit_force, workspace
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import gmst_rad, parse_epoch
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.oml import OmlStatus
from edt_sim_ros.core.simulation import build_atmosphere, build_electro, build_mechanics

__all__ = ["DeorbitCurve", "RateTable", "angle_mean_factor", "deorbit_curve",
           "planar_angle_weights", "psi_at_start", "psi_of", "rate_m_s", "rate_table",
           "start_semi_major_axis_m", "system_masses", "tilt_factors"]

#: the simulator's grids repeat one day of universal time, s
DAY_S = 86400.0
#: default sampling of the averages (module docstring): argument of latitude, UT, tether
U_SAMPLES = 36
UT_SAMPLES = 12
TETHER_POINTS = 8


class RateTable(NamedTuple):
    """Orbit-averaged rates of the semi-major axis on an (altitude, psi) grid."""

    altitude_m: np.ndarray  #: (n_alt,) a - R_E, ascending, m
    psi_rad: np.ndarray  #: (n_psi,) node angle from local noon, rad, uniform over [0, 2 pi)
    lorentz_m_s: np.ndarray  #: (n_alt, n_psi) da/dt of the closed circuit's force, m/s
    drag_m_s: np.ndarray  #: (n_alt, n_psi) da/dt of the drag, m/s (<= 0)
    current_a: np.ndarray  #: (n_alt, n_psi) mean I_av of the closed circuit, A
    psi_rate_rad_s: np.ndarray  #: (n_alt,) d psi / dt, rad/s


class DeorbitCurve(NamedTuple):
    """One integration of the averaged model (:func:`deorbit_curve`)."""

    t_s: np.ndarray  #: (K,) time since the start, s
    altitude_m: np.ndarray  #: (K,) a - R_E, m
    psi_rad: np.ndarray  #: (K,) node angle from local noon, rad
    deorbit_time_s: float  #: time a - R_E reaches the stop altitude, s (nan: not in the horizon)
    switch_fraction: float  #: u the Lorentz part was scaled by


def system_masses(scenario):
    """(main, sub) masses after the capture, kg (the debris joins ``capture.node``)."""
    main, sub = scenario.main.mass_kg, scenario.sub.mass_kg
    if scenario.capture.enabled:
        if scenario.capture.node == "main":
            main += scenario.capture.mass_kg
        else:
            sub += scenario.capture.mass_kg
    return main, sub


def start_semi_major_axis_m(scenario):
    """a of G at the start of a circular orbit: R_E + orbit.altitude_m (the main satellite's)
    minus the main satellite's height above G, m."""
    main, sub = system_masses(scenario)
    return (scenario.earth.equatorial_radius_m + scenario.orbit.altitude_m
            - scenario.tether.length_m * sub / (main + sub))


def _noon_right_ascension(gmst_epoch_rad, omega_rad_s, epoch_ut_h, t_s):
    """Right ascension of local noon at time t, rad: GMST(t) + (12 h - UT(t)) in angle."""
    ut_h = epoch_ut_h + t_s / 3600.0
    return gmst_epoch_rad + omega_rad_s * t_s + (12.0 - ut_h) * math.pi / 12.0


def psi_of(scenario, raan_rad, t_s):
    """psi of an orbit plane of right ascension of the node ``raan_rad`` at time ``t_s``: the
    RAAN minus the right ascension of local noon in the simulator's frozen-day environment, rad
    in [0, 2 pi)."""
    epoch = parse_epoch(scenario.electro.epoch, "electro.epoch")
    ut_h = epoch.hour + epoch.minute / 60.0 + (epoch.second + epoch.microsecond * 1e-6) / 3600.0
    noon = _noon_right_ascension(gmst_rad(epoch), scenario.earth.rotation_rate_rad_s, ut_h, t_s)
    return (raan_rad - noon) % (2 * math.pi)


def psi_at_start(scenario):
    """psi of the scenario's orbit at t = 0, rad (:func:`psi_of`)."""
    return psi_of(scenario, scenario.orbit.raan_rad, 0.0)


@kernel
def _body_drag_along(atmosphere, x, y, z, vx, vy, vz, t_s, drag_area_m2, ax, ay, az):
    """Along-track part of -1/2 rho C_D A |v_rel| v_rel at one point, N."""
    omega = atmosphere.earth_rotation_rad_s
    rx = vx + omega * y
    ry = vy - omega * x
    rz = vz
    rho = atm.density(atmosphere, x, y, z, t_s)
    speed = math.sqrt(rx * rx + ry * ry + rz * rz)
    return -0.5 * rho * drag_area_m2 * speed * (rx * ax + ry * ay + rz * az)


@kernel
def _mean_rates(ed, atmosphere, mu, a_m, inc_rad, psi_rad, above_m, below_m, length_m,
                mass_kg, u_samples, ut_samples, tether_points, tilt_rad, work, pos, vel, force,
                total):
    """Orbit- and day-averaged (da/dt Lorentz, da/dt drag, I_av, worst OML status).

    ``tilt_rad``: the tether turned in the orbit plane by this angle from the local vertical
    (the main satellite's end towards the flight direction for a positive angle), every point
    in the rigid rotation of the orbit frame (v = n h x r, no spin of its own); 0 is the
    model's vertical tether."""
    n = math.sqrt(mu / a_m ** 3)
    gain = 2.0 / (n * mass_kg)  # Gauss, circular: da/dt = 2 F_t / (n m)
    ci = math.cos(inc_rad)
    si = math.sin(inc_rad)
    omega = ed.earth_rotation_rad_s
    ct = math.cos(tilt_rad)
    st = math.sin(tilt_rad)
    lorentz = 0.0
    drag = 0.0
    current = 0.0
    worst = 0
    width = atmosphere.tether_drag_width_m
    has_air = atmosphere.model != atm.NONE
    for j in range(ut_samples):
        t = DAY_S * j / ut_samples
        ut_h = ed.epoch_ut_h + t / 3600.0
        node = (ed.gmst_epoch_rad + omega * t + (12.0 - ut_h) * math.pi / 12.0) + psi_rad
        co = math.cos(node)
        so = math.sin(node)
        for k in range(u_samples):
            u = 2.0 * math.pi * (k + 0.5) / u_samples
            cu = math.cos(u)
            su = math.sin(u)
            rx, ry, rz = co * cu - so * ci * su, so * cu + co * ci * su, si * su
            tx, ty, tz = -co * su - so * ci * cu, -so * su + co * ci * cu, si * cu
            # the ends at (x r + y t) from the centre of the Earth, moving at n (x t - y r)
            for e in range(2):
                x = a_m + above_m * ct if e == 0 else a_m - below_m * ct
                y = above_m * st if e == 0 else -below_m * st
                pos[e, 0], pos[e, 1], pos[e, 2] = x * rx + y * tx, x * ry + y * ty, x * rz + y * tz
                vel[e, 0] = n * (x * tx - y * rx)
                vel[e, 1] = n * (x * ty - y * ry)
                vel[e, 2] = n * (x * tz - y * rz)
            work.plasma_due_s[0] = math.nan  # N_e at this point, not one held from another
            status, _, _, _, mean_a = closed_circuit_force(ed, pos, vel, t, work, force, total)
            if status != 0:
                worst = status
            lorentz += gain * (total[0] * tx + total[1] * ty + total[2] * tz)
            current += mean_a if status == 0 else 0.0
            if has_air:
                f = _body_drag_along(atmosphere, pos[0, 0], pos[0, 1], pos[0, 2], vel[0, 0],
                                     vel[0, 1], vel[0, 2], t, atmosphere.body_drag_area_m2[0],
                                     tx, ty, tz)
                f += _body_drag_along(atmosphere, pos[1, 0], pos[1, 1], pos[1, 2], vel[1, 0],
                                      vel[1, 1], vel[1, 2], t, atmosphere.body_drag_area_m2[1],
                                      tx, ty, tz)
                if width > 0.0 and tilt_rad == 0.0:  # the cross-flow of the vertical tether
                    ds = length_m / tether_points
                    for p in range(tether_points):
                        r = a_m + above_m - (p + 0.5) * ds
                        f += _body_drag_along(atmosphere, r * rx, r * ry, r * rz, n * r * tx,
                                              n * r * ty, n * r * tz, t, width * ds, tx, ty, tz)
                drag += gain * f
    count = u_samples * ut_samples
    return lorentz / count, drag / count, current / count, worst


def _electrodynamics(scenario):
    dumbbell = dataclasses.replace(scenario, model="dumbbell")
    return build_electro(dumbbell, build_mechanics(dumbbell))


def rate_table(scenario, altitudes_m, psi_samples=None, u_samples=U_SAMPLES,
               ut_samples=UT_SAMPLES, tether_points=TETHER_POINTS, tilt_rad=0.0):
    """The averaged rates of ``scenario`` (module docstring) at the altitudes of G.

    Parameters
    ----------
    scenario : Scenario
        Its tether, masses (after the capture), orbit inclination, environment, field and
        epoch; its model (ANCF or dumbbell) and the dynamics' settings are not used.
    altitudes_m : array_like
        a - R_E, m, ascending (at least 2).
    psi_samples : int, optional
        Points of psi over [0, 2 pi); default 1 for an equatorial orbit, 8 otherwise.
    u_samples, ut_samples, tether_points : int
        The averages' sampling (module docstring).
    tilt_rad : float
        The tether turned in the orbit plane by this angle from the vertical, rad (0: the
        model's; :func:`tilt_factors`). A tilted table's drag is the bodies' only (the
        tether's cross-flow is the vertical tether's alone): use its Lorentz part.

    Returns
    -------
    RateTable

    Raises
    ------
    InputError
        Altitudes not ascending, a sample count below 1, or an OML solve that failed.
    """
    altitudes = np.asarray(altitudes_m, dtype=float)
    if altitudes.ndim != 1 or altitudes.size < 2 or np.any(np.diff(altitudes) <= 0):
        raise InputError(f"altitudes_m = {altitudes_m!r}: must be at least 2 ascending values")
    inclination = scenario.orbit.inclination_rad
    if psi_samples is None:
        psi_samples = 1 if abs(math.sin(inclination)) < 1e-12 else 8
    for name, value in (("psi_samples", psi_samples), ("u_samples", u_samples),
                        ("ut_samples", ut_samples), ("tether_points", tether_points)):
        if int(value) != value or value < 1:
            raise InputError(f"{name} = {value!r}: must be an integer >= 1")
    ed = _electrodynamics(scenario)
    air = build_atmosphere(scenario) or atm.NO_ATMOSPHERE
    main, sub = system_masses(scenario)
    mass = main + sub
    length = scenario.tether.length_m
    mu = scenario.earth.mu_m3_s2
    radius = scenario.earth.equatorial_radius_m
    psi = 2 * math.pi * np.arange(psi_samples) / psi_samples
    shape = (altitudes.size, psi.size)
    lorentz, drag, current = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    work = workspace(2)
    pos, vel, force, total = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), np.zeros(3)
    for i, h in enumerate(altitudes):
        for j, p in enumerate(psi):
            lorentz[i, j], drag[i, j], current[i, j], status = _mean_rates(
                ed, air, mu, radius + h, inclination, p, length * sub / mass,
                length * main / mass, length, mass, int(u_samples), int(ut_samples),
                int(tether_points), float(tilt_rad), work, pos, vel, force, total)
            if status:
                raise InputError(f"averaged deorbit: the OML solve failed ({OmlStatus(status)}) "
                                 f"at altitude {h / 1e3:g} km, psi {math.degrees(p):g} deg")
    if not scenario.electro.enabled:
        lorentz[:] = 0.0
        current[:] = 0.0
    return RateTable(altitudes, psi, lorentz, drag, current,
                     _psi_rate(scenario, radius + altitudes))


def _psi_rate(scenario, a_m):
    """d psi / dt = dRAAN/dt of J2 minus the Sun's apparent motion in right ascension, rad/s."""
    mu = scenario.earth.mu_m3_s2
    n = np.sqrt(mu / a_m ** 3)
    nodal = np.zeros_like(a_m)
    if scenario.gravity.j2:
        nodal = (-1.5 * n * scenario.gravity.j2_coefficient
                 * (scenario.earth.equatorial_radius_m / a_m) ** 2
                 * math.cos(scenario.orbit.inclination_rad))
    return nodal - (scenario.earth.rotation_rate_rad_s - 2 * math.pi / DAY_S)


def _interpolate(table, values, altitude_m, psi_rad, log=False):
    """Linear in altitude (in ln(-value) when ``log``), periodic linear in psi."""
    h = table.altitude_m
    i = int(np.clip(np.searchsorted(h, altitude_m) - 1, 0, h.size - 2))
    w = (altitude_m - h[i]) / (h[i + 1] - h[i])
    n_psi = table.psi_rad.size
    f = (psi_rad % (2 * math.pi)) / (2 * math.pi) * n_psi
    j = int(f) % n_psi
    v = f - int(f)

    def column(k):
        lo, hi = values[i, k], values[i + 1, k]
        if log:
            return -math.exp((1 - w) * math.log(-lo) + w * math.log(-hi))
        return (1 - w) * lo + w * hi

    if n_psi == 1:
        return column(0)
    return (1 - v) * column(j) + v * column((j + 1) % n_psi)


def rate_m_s(table, altitude_m, psi_rad, switch_fraction):
    """da/dt at (altitude, psi) for a mean switch fraction u: u Lorentz + drag, m/s."""
    rate = switch_fraction * _interpolate(table, table.lorentz_m_s, altitude_m, psi_rad)
    if np.all(table.drag_m_s < 0):
        rate += _interpolate(table, table.drag_m_s, altitude_m, psi_rad, log=True)
    return rate


def deorbit_curve(table, switch_fraction, start_altitude_m, stop_altitude_m, start_psi_rad=0.0,
                  horizon_s=100 * 365.25 * DAY_S, lorentz_factor=None):
    """Integrate a(t) (and psi(t)) of the averaged model down to ``stop_altitude_m``.

    Parameters
    ----------
    table : RateTable
        Covering [stop_altitude_m, start_altitude_m].
    switch_fraction : float
        Mean u in [0, 1] scaling the Lorentz part.
    start_altitude_m, stop_altitude_m : float
        a - R_E at the start and where the deorbit ends, m.
    start_psi_rad : float
        psi at the start (:func:`psi_at_start`), rad.
    horizon_s : float
        Longest time integrated, s.
    lorentz_factor : callable, optional
        t (s from the start) -> a factor in [0, 1] of the Lorentz part besides u: the tilt's
        (:func:`angle_mean_factor` of a run's libration); None: 1 (the vertical tether).

    Returns
    -------
    DeorbitCurve

    Raises
    ------
    InputError
        u outside [0, 1], or altitudes outside the table.
    """
    if not 0.0 <= switch_fraction <= 1.0:
        raise InputError(f"switch_fraction = {switch_fraction!r}: must be in [0, 1]")
    low, high = table.altitude_m[0], table.altitude_m[-1]
    if not low <= stop_altitude_m < start_altitude_m <= high:
        raise InputError(f"altitudes {stop_altitude_m:g} to {start_altitude_m:g} m: must lie "
                         f"in the table's [{low:g}, {high:g}] m, the stop below the start")

    def rhs(t, y):
        u = switch_fraction if lorentz_factor is None else switch_fraction * lorentz_factor(t)
        return [rate_m_s(table, y[0], y[1], u),
                float(np.interp(y[0], table.altitude_m, table.psi_rate_rad_s))]

    def reached(_t, y):
        return y[0] - stop_altitude_m

    reached.terminal = True
    reached.direction = -1
    solution = solve_ivp(rhs, (0.0, horizon_s), [start_altitude_m, start_psi_rad],
                         method="RK45", rtol=1e-8, atol=[1e-3, 1e-8], events=reached,
                         max_step=DAY_S)
    crossing = solution.t_events[0]
    return DeorbitCurve(solution.t, solution.y[0], solution.y[1] % (2 * math.pi),
                        float(crossing[0]) if crossing.size else math.nan, float(switch_fraction))


#: the tilts of :func:`tilt_factors`, rad: a full turn in the orbit plane
TILTS_RAD = 2 * math.pi * np.arange(36) / 36


def tilt_factors(scenario, altitudes_m, tilts_rad=TILTS_RAD, psi_samples=None):
    """The Lorentz part's da/dt of a tether turned in the orbit plane by each tilt, over the
    vertical tether's: (n_alt, n_tilt), psi-averaged (:func:`rate_table` with ``tilt_rad``).

    From the OML current of the tilted tether (E_m and the force turn with it; beyond 90 deg
    the emitter end is above and the bias reverses), not from a closed form. The limits: short
    against L* (I ~ E_m^(1/2)) cos^(3/2) of the tilt, long (ohmic, I = sigma A E_m) cos^2, both
    zero past 90 deg (tests/test_averaged_deorbit.py); their means over a uniform turn are
    0.278 and 0.250.
    """
    tilts = np.asarray(tilts_rad, float)
    vertical = rate_table(scenario, altitudes_m, psi_samples).lorentz_m_s.mean(axis=1)
    out = np.empty((len(altitudes_m), tilts.size))
    for k, tilt in enumerate(tilts):
        tilted = rate_table(scenario, altitudes_m, psi_samples, tilt_rad=float(tilt))
        out[:, k] = tilted.lorentz_m_s.mean(axis=1) / vertical
    return out


def planar_angle_weights(energy_s2, n_rad_s, samples=720):
    """Tilts and their shares of time for a rigid tether librating or tumbling in the orbit
    plane with the libration energy H per unit inertia (H = 1/2 theta'^2 + 3/2 n^2 sin^2 theta,
    MODEL.md "Libration energy" without roll): (tilts in [0, 2 pi), weights summing to 1).

    Tumbling (H > 3/2 n^2): theta on a uniform grid, dt ~ d theta / sqrt(2H - 3 n^2 sin^2
    theta). Librating: sin theta = k sin phi, k = sin of the amplitude (k^2 = 2H / (3 n^2)),
    phi on a uniform grid and dt ~ d phi / sqrt(1 - k^2 sin^2 phi) (no turning-point
    singularity).
    """
    grid = 2 * math.pi * (np.arange(samples) + 0.5) / samples
    separatrix = 1.5 * n_rad_s ** 2
    if energy_s2 > separatrix:
        tilts = grid
        weights = 1.0 / np.sqrt(2 * energy_s2 - 3 * n_rad_s ** 2 * np.sin(grid) ** 2)
    else:
        k = math.sqrt(max(energy_s2, 0.0) / separatrix)
        tilts = np.arcsin(k * np.sin(grid)) % (2 * math.pi)
        weights = 1.0 / np.sqrt(1.0 - (k * np.sin(grid)) ** 2)
    return tilts, weights / weights.sum()


def angle_mean_factor(factors, tilts_rad, energy_s2, n_rad_s):
    """The time mean of a tilt factor (one row of :func:`tilt_factors`, periodic linear in the
    tilt) over the planar motion of energy ``energy_s2`` (:func:`planar_angle_weights`)."""
    at, weights = planar_angle_weights(energy_s2, n_rad_s)
    period = 2 * math.pi
    values = np.interp(at, np.append(tilts_rad, period), np.append(factors, factors[0]))
    return float(np.dot(weights, values))
