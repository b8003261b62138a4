"""A whole run of a :class:`~edt_sim_ros.core.simulation.Simulation`, sampled at a fixed period.

:func:`run` advances the simulation sample by sample, hands each sample to an optional
callback (the ``--trace`` writer) and each orbit's record to another
(:mod:`~edt_sim_ros.core.orbit_record`), stops at the end of the duration or, with
``until_altitude_m``, of the first orbit whose mean perigee is below it, and returns a
:class:`RunSummary`.  The samples are taken in batches, many in one kernel call
(:meth:`~edt_sim_ros.core.simulation.Simulation.advance_samples`), each exactly as one
``advance`` per sample followed by :meth:`RunTracker.sample` and
:meth:`~edt_sim_ros.core.orbit_record.OrbitAverager.add` would give it.
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from edt_sim_ros.core.diagnostics import LibrationAngles
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.frames import parse_epoch
from edt_sim_ros.core.igrf import seconds_to_span_end
from edt_sim_ros.core.orbit_record import AltitudeStop, OrbitAverager
from edt_sim_ros.core.sampling import (BAD, TAKEN, TRACE_COLUMNS, Stop, fill_row, sample_batch,
                                       track_row)

#: rows of one batch of samples (a dumbbell's 1 s sample: ~6 us; the ANCF's with RK4: ~0.8 ms)
BATCH_SAMPLES = 512


@dataclass
class RunSummary:
    """What a run did and the extremes it saw (SI units; angles in degrees where named _deg)."""

    model: str
    elements: int
    sim_time_s: float
    wall_time_s: float
    steps: int
    max_step_s: float
    orbital_period_s: float
    libration_deg_max: float
    libration_in_plane_deg_max: float
    libration_out_of_plane_deg_max: float
    energy_rel_drift: float
    angular_momentum_rel_drift: float
    captured: bool
    electro_enabled: bool  # the Lorentz force was coupled (electro.enabled); else mechanics alone
    integrator_method: str  # the integrator used: rk4 or generalized_alpha (dumbbell: rk4)
    current_mean_a: float  # time mean of the tether's I_av actually flowing (0 while open), A
    current_available_mean_a: float  # time mean of the closed-circuit I_av, A
    force_mean_n: float  # time mean of |applied total Lorentz force|, N
    orbits_completed: int  # revolutions of the centre of mass completed (orbit records)
    stop_reason: str  # "duration", "altitude" (the mean perigee fell below the limit),
    #                   "field_range" (the field model's span ended first: field_range_end_s),
    #                   "error"
    deorbit_time_s: float | None  # when the mean perigee crossed the limit, s; None: not reached


def sample_row(sim, libration_angles=None):
    """One trace row of the present state, in the order of :data:`TRACE_COLUMNS`.

    ``libration_angles``: the state's ``sim.libration_angles()`` when the caller has them
    already (the closed loop's sample), else they are computed here.
    """
    in_plane, out_of_plane, paper = (sim.libration_angles() if libration_angles is None
                                     else libration_angles)
    row = np.empty(len(TRACE_COLUMNS))
    fill_row(row, sim.time_s, paper, in_plane, out_of_plane, sim.energy_j(), sim.pos_eci_m,
             sim.vel_eci_m_s, sim.current_a, sim.current_available_a, sim.applied_force_eci_n,
             1.0 if sim.switch_closed else 0.0)
    return row


def raise_non_finite(row, column):
    """Raise the :class:`SimulationError` of a trace ``row`` whose entry ``column`` is not
    finite."""
    raise SimulationError(f"{TRACE_COLUMNS[column]} turned non-finite at t = {row[0]:.6g} s "
                          "(the state diverged); the run stops before writing it")


class RunTracker:
    """Start values, extremes and time means of a run, fed one sample at a time.

    Used by :func:`run` and by the ROS sim node, so both report the same summary.
    """

    def __init__(self, sim):
        self._start_wall = time.perf_counter()
        self._energy0 = sim.energy_j()
        self._momentum0 = sim.angular_momentum()
        self._steps0 = sim.steps
        self._electro0 = sim.electro_integrals()
        self._extremes = np.zeros(3)
        self._n_nodes = sim.pos_eci_m.shape[0]

    def sample(self, sim, libration_angles=None):
        """The trace row of the present state (checked finite); updates the extremes.

        ``libration_angles``: as :func:`sample_row`'s.
        """
        row = sample_row(sim, libration_angles)
        bad = track_row(row, self._extremes)
        if bad >= 0:
            raise_non_finite(row, bad)
        return row

    def batch(self, orbits, capacity):
        """A :class:`~edt_sim_ros.core.sampling.SampleBatch` of ``capacity`` rows that raises
        this tracker's extremes and feeds ``orbits`` (an
        :class:`~edt_sim_ros.core.orbit_record.OrbitAverager`)."""
        return sample_batch(self._extremes, orbits.arrays(), capacity, self._n_nodes)

    def summary(self, sim, orbits_completed=0, stop_reason="duration", deorbit_time_s=None):
        """The :class:`RunSummary` from the start to the present state (the last three fields
        as given)."""
        electro = sim.electro_integrals()
        elapsed = electro["time_s"] - self._electro0["time_s"]

        def time_mean(key):
            return float((electro[key] - self._electro0[key]) / elapsed) if elapsed > 0 else 0.0

        extremes = np.degrees(self._extremes)
        return RunSummary(
            model=sim.scenario.model,
            elements=sim.pos_eci_m.shape[0] - 1,
            sim_time_s=sim.time_s,
            wall_time_s=time.perf_counter() - self._start_wall,
            steps=sim.steps - self._steps0,
            max_step_s=sim.max_step_s,
            orbital_period_s=sim.orbital_period_s,
            libration_deg_max=float(extremes[0]),
            libration_in_plane_deg_max=float(extremes[1]),
            libration_out_of_plane_deg_max=float(extremes[2]),
            energy_rel_drift=(sim.energy_j() - self._energy0) / abs(self._energy0),
            angular_momentum_rel_drift=float(
                np.linalg.norm(sim.angular_momentum() - self._momentum0)
                / np.linalg.norm(self._momentum0)),
            captured=sim.scenario.capture.enabled and not sim.capture_pending,
            electro_enabled=bool(sim.electro_enabled),
            integrator_method=sim.integrator_method,
            current_mean_a=time_mean("current_as"),
            current_available_mean_a=time_mean("current_available_as"),
            force_mean_n=time_mean("force_ns"),
            orbits_completed=orbits_completed,
            stop_reason=stop_reason,
            deorbit_time_s=deorbit_time_s,
        )


def field_range_end_s(scenario):
    """The simulated time at which the scenario's field model stops covering the date, s from
    its epoch (t = 0): IGRF-14 from a 2027 epoch ends at 2030.0.  A run is stopped there
    (``stop_reason`` "field_range"), not carried on with the epoch's coefficients into dates
    the model does not cover.  ``inf`` without electrodynamics (no field)."""
    if not scenario.electro.enabled:
        return math.inf
    return seconds_to_span_end(parse_epoch(scenario.electro.epoch, "electro.epoch"),
                               scenario.field.model)


def run(sim, duration_s, sample_s=1.0, on_sample=None, until_altitude_m=0.0, on_orbit=None):
    """Advance ``sim`` by ``duration_s`` seconds, sampling every ``sample_s`` seconds.

    Parameters
    ----------
    sim : Simulation
    duration_s : float
        Simulated time to run, s (with ``until_altitude_m``: the horizon).
    sample_s : float
        Sampling period of the diagnostics (and of the trace, and of the orbit records), s.
    on_sample : callable, optional
        Called with each row (see :func:`sample_row`), the initial state included.
    until_altitude_m : float
        Stop at the end of the first orbit whose mean perigee altitude is below this, m
        (:class:`~edt_sim_ros.core.orbit_record.AltitudeStop`); 0: run the whole duration.
    on_orbit : callable, optional
        Called with each :class:`~edt_sim_ros.core.orbit_record.OrbitRecord`.

    Returns
    -------
    RunSummary
    """
    tracker = RunTracker(sim)
    orbits = OrbitAverager(sim)
    stop = AltitudeStop(until_altitude_m)
    stop_reason = "duration"
    end = sim.time_s + duration_s
    field_end = field_range_end_s(sim.scenario)
    if field_end < end:
        end, duration_s, stop_reason = field_end, max(field_end - sim.time_s, 0.0), "field_range"
    samples = max(1, math.ceil(duration_s / sample_s - 1e-9))
    row = tracker.sample(sim)
    if on_sample is not None:
        on_sample(row)
    batch = tracker.batch(orbits, min(samples, BATCH_SAMPLES))
    taken = 0
    while taken < samples:
        try:
            count, why = sim.advance_samples(sample_s, end, min(samples - taken,
                                                                len(batch.rows)), batch)
        finally:  # a failed step raises: the rows before it are written first
            if on_sample is not None:
                for row in batch.rows[:batch.counts[TAKEN]].copy():  # the caller may keep them
                    on_sample(row)
        taken += count
        if why == Stop.NON_FINITE:
            raise_non_finite(batch.rows[count], int(batch.counts[BAD]))
        record = orbits.end_orbit() if why == Stop.ORBIT_ENDED else None
        if why == Stop.SINGLE:  # a capture in this sample, or pulse-width modulation
            sim.advance(min(sample_s, end - sim.time_s))
            row = tracker.sample(sim)
            if on_sample is not None:
                on_sample(row)
            # the trace row's angles are columns 1-3: paper, in-plane, out-of-plane
            record = orbits.add(sim, LibrationAngles(row[2], row[3], row[1]))
            taken += 1
        if record is not None:
            if on_orbit is not None:
                on_orbit(record)
            if stop.reached(record):
                stop_reason = "altitude"
                break
    return tracker.summary(sim, len(orbits.records), stop_reason, stop.deorbit_time_s)
