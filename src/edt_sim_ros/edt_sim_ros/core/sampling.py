"""A run's samples: the trace row of a state, and many samples advanced in one kernel call.

:func:`advance_samples` is what :meth:`~edt_sim_ros.core.simulation.Simulation.advance_samples`
runs: sample after sample, the steps :meth:`~edt_sim_ros.core.simulation.Simulation.advance`
would take for that sample (the same intervals, step counts and clock arithmetic), then the
sample's trace row (:data:`TRACE_COLUMNS`), the libration extremes and the orbit record's
accumulator (:func:`edt_sim_ros.core.orbit_record.add_state`), into a :class:`SampleBatch`.
From Python each sample cost several kernel calls and ~20 us of glue, 3-4 times a dumbbell's
1 s step; here a batch of samples is one call.  It stops early, with a :class:`Stop` saying
why, where Python has work to do: an orbit ended (its record), a capture is due in the next
sample (that sample goes through ``advance``), a row turned non-finite, or a step failed.
"""

import enum
import math
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.atmosphere import NONE
from edt_sim_ros.core.coupling import CURRENT_AVAILABLE_A, propagate_electrodynamic
from edt_sim_ros.core.diagnostics import (LIBRATION_WORK_ROWS, center_of_mass_and_libration_into,
                                          moment_about_into, total_energy)
from edt_sim_ros.core.electrodynamics import closed_circuit_force
from edt_sim_ros.core.guards import FINITE
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.oml import OmlStatus
from edt_sim_ros.core.orbit_record import ENDED, add_state, write_state
from edt_sim_ros.core.stepping import propagate

TRACE_COLUMNS = (
    "t_s", "libration_rad", "libration_in_plane_rad", "libration_out_of_plane_rad", "energy_j",
    "x_main_m", "y_main_m", "z_main_m", "vx_main_mps", "vy_main_mps", "vz_main_mps",
    "x_sub_m", "y_sub_m", "z_sub_m", "vx_sub_mps", "vy_sub_mps", "vz_sub_mps",
    # electrodynamics: I_av flowing and of the closed circuit, the applied total Lorentz force
    # (ECI) from the latest computation (currents and force are zero without electro.enabled),
    # and the switch state (1 = closed)
    "current_a", "current_available_a", "force_x_n", "force_y_n", "force_z_n", "switch",
)

_TIME_TOLERANCE_S = 1e-9  # as Simulation's
#: a capture this close after a sample's end may be applied within it (Simulation._advance_held
#: applies one due within _TIME_TOLERANCE_S of its clock): such a sample goes through advance
_CAPTURE_MARGIN_S = 1e-6


class Stop(enum.IntEnum):
    """Why :func:`advance_samples` returned."""

    DONE = 0  #: the samples asked for are taken
    ORBIT_ENDED = 1  #: the last sample taken ended an orbit: its record is for Python to make
    SINGLE = 2  #: the next sample must go through Simulation.advance (a capture is due in it)
    NON_FINITE = 3  #: the next sample's row has a non-finite entry (column: ``counts[BAD]``)
    FAILED = 4  #: a step of the next sample failed (``counts[STATUS]``, ``[DONE_STEPS]``, dt)
    #: the closed-circuit evaluation of the sample just stepped to failed (its OmlStatus in
    #: ``counts[STATUS]``); the sample is not taken (no row), the clock is at it
    LORENTZ_FAILED = 5


# SampleBatch.counts: the simulation's steps, the samples taken (rows written), and what
# stopped the batch
STEPS, TAKEN, STATUS, DONE_STEPS, BAD = 0, 1, 2, 3, 4
# SampleBatch.clock: the simulation's time, s; the failed interval's step, s
TIME, FAILED_DT = 0, 1


class SampleBatch(NamedTuple):
    """What :func:`advance_samples` writes, and the run's accumulators it raises in place."""

    rows: np.ndarray  #: (capacity, len(TRACE_COLUMNS)) the rows of the samples taken
    extremes: np.ndarray  #: (3,) largest |libration angles| so far, rad (RunTracker's)
    clock: np.ndarray  #: (2,) float64, see TIME, FAILED_DT
    counts: np.ndarray  #: (5,) int64, see STEPS, TAKEN, STATUS, DONE_STEPS, BAD
    com: np.ndarray  #: (2, 3) scratch: r_G (m) and v_G (m/s)
    work: np.ndarray  #: (LIBRATION_WORK_ROWS, 3) scratch of the libration angles
    #: (2, 3) with ``closed_lorentz``: the last sample's closed-circuit total Lorentz force (N)
    #: and its moment about the centre of mass (N m), ECI
    lorentz: np.ndarray
    nodal: np.ndarray  #: (n_nodes, 3) scratch: the closed-circuit nodal forces, N
    acc: np.ndarray  #: the OrbitAverager's arrays (OrbitAverager.arrays), in add_state's order
    orbit_state: np.ndarray
    exact_last: np.ndarray
    exact: np.ndarray
    scratch: np.ndarray
    carried: np.ndarray


def sample_batch(extremes, orbit_arrays, capacity, n_nodes):
    """A :class:`SampleBatch` of ``capacity`` rows for a state of ``n_nodes`` nodes over a
    run's ``extremes`` (3,) and its orbit averager's arrays
    (:meth:`~edt_sim_ros.core.orbit_record.OrbitAverager.arrays`, mu left out)."""
    return SampleBatch(np.zeros((capacity, len(TRACE_COLUMNS))), extremes, np.zeros(2),
                       np.zeros(5, dtype=np.int64), np.zeros((2, 3)),
                       np.zeros((LIBRATION_WORK_ROWS, 3)), np.zeros((2, 3)),
                       np.zeros((n_nodes, 3)), *orbit_arrays[:6])


@kernel
def fill_row(row, t_s, paper, in_plane, out_of_plane, energy_j, pos, vel, current_a,
             current_available_a, applied_force, switch):
    """A state's trace row into ``row``, in the order of :data:`TRACE_COLUMNS`; the force is
    the sum of the nodal forces."""
    row[0], row[1], row[2], row[3], row[4] = t_s, paper, in_plane, out_of_plane, energy_j
    last = pos.shape[0] - 1
    for j in range(3):
        row[5 + j] = pos[0, j]
        row[8 + j] = vel[0, j]
        row[11 + j] = pos[last, j]
        row[14 + j] = vel[last, j]
        row[19 + j] = 0.0
    row[17], row[18], row[22] = current_a, current_available_a, switch
    for k in range(pos.shape[0]):
        for j in range(3):
            row[19 + j] += applied_force[k, j]


@kernel
def track_row(row, extremes):
    """The index of the first non-finite entry of ``row``, or -1 after raising ``extremes`` to
    |row[1:4]| (the libration angles)."""
    for i in range(row.shape[0]):
        if not math.isfinite(row[i]):
            return i
    for j in range(3):
        extremes[j] = max(extremes[j], abs(row[1 + j]))
    return -1


@kernel
def advance_samples(stepper, mech, ed, pos, vel, f_ext, ed_work, state, max_step_s,
                    update_period_s, closed, predicted_end, switch_fraction, capture_pending,
                    capture_time_s, sample_s, end_s, count, mu, closed_lorentz, batch):
    """Take up to ``count`` samples of ``sample_s`` seconds (the last one cut at ``end_s``).

    Each sample is ``Simulation.advance(min(sample_s, end_s - t))`` with the switch held
    (``switch_fraction`` 0 or 1; ``closed`` is the switch of the steps) and no capture in it,
    step for step, then observed: its row into ``batch.rows``, the extremes and the orbit
    accumulator raised (:func:`~edt_sim_ros.core.orbit_record.add_state`, the drag power
    sum_k F_k . v_k as ``Simulation.drag_power_w`` computes it).  ``ed`` and ``ed_work`` are
    None without electrodynamics.  ``batch.clock[TIME]`` and ``batch.counts[STEPS]`` are the
    simulation's time (s) and steps, in and out.  With ``closed_lorentz`` each sample also
    gets the closed-circuit Lorentz force and its moment about the centre of mass
    (``Simulation.closed_lorentz_now_eci``'s evaluation: one OML solve on the run's warm start)
    into ``batch.lorentz``, before its row (zeros without electrodynamics): the closed loop's
    sample (:mod:`edt_sim_ros.loop.sample`).

    Returns
    -------
    taken : int
        Samples taken and observed (rows ``batch.rows[:taken]``).
    stop : int
        A :class:`Stop`.
    """
    clock, counts = batch.clock, batch.counts
    t = clock[TIME]
    for i in range(count):
        counts[TAKEN] = i
        end = t + min(sample_s, end_s - t)
        if capture_pending and capture_time_s < end + _CAPTURE_MARGIN_S:
            return i, Stop.SINGLE.value
        while end - t > _TIME_TOLERANCE_S:  # Simulation._advance_held, without a capture
            interval = end - t
            steps = max(1, math.ceil(interval / max_step_s - 1e-9))
            dt = interval / steps
            stepper.clock[0] = t
            if ed is None:
                done, status = propagate(stepper, mech, pos, vel, f_ext, dt, steps)
            else:
                done, status = propagate_electrodynamic(
                    stepper, mech, ed, pos, vel, f_ext, t, dt, steps, update_period_s, closed,
                    ed_work, state, predicted_end)
            counts[STEPS] += done
            if status != FINITE:
                clock[TIME], clock[FAILED_DT] = t, dt
                counts[STATUS], counts[DONE_STEPS] = status, done
                return i, Stop.FAILED.value
            t += interval
        t = max(t, end)
        clock[TIME] = t
        row = batch.rows[i]
        r_com, v_com = batch.com[0], batch.com[1]
        in_plane, out_of_plane, paper = center_of_mass_and_libration_into(mech, pos, vel, r_com,
                                                                          v_com, batch.work)
        if closed_lorentz:
            batch.lorentz[:] = 0.0
            if ed is not None:
                status = closed_circuit_force(ed, pos, vel, t, ed_work, batch.nodal,
                                              batch.lorentz[0])[0]
                if status != OmlStatus.OK.value:
                    counts[STATUS] = status
                    return i, Stop.LORENTZ_FAILED.value
                moment_about_into(pos, r_com, batch.nodal, batch.lorentz[1])
        available = state.scalars[CURRENT_AVAILABLE_A]
        fill_row(row, t, paper, in_plane, out_of_plane, total_energy(mech, pos, vel), pos, vel,
                 switch_fraction * available, available, state.applied_force_eci_n,
                 1.0 if switch_fraction > 0.0 else 0.0)
        bad = track_row(row, batch.extremes)
        if bad >= 0:
            counts[BAD] = bad
            return i, Stop.NON_FINITE.value
        drag_power = 0.0  # without an atmosphere drag_eci stays zero: np.vdot gives +0.0
        if stepper.atmosphere.model != NONE:
            drag_power = np.vdot(stepper.drag_eci.ravel(), vel.ravel())
        write_state(batch.orbit_state, t, r_com, v_com, in_plane, out_of_plane, paper,
                    drag_power, switch_fraction)
        if add_state(batch.acc, batch.orbit_state, state.scalars, batch.exact_last, batch.exact,
                     batch.scratch, batch.carried, mu) == ENDED:
            counts[TAKEN] = i + 1
            return i + 1, Stop.ORBIT_ENDED.value
    counts[TAKEN] = count
    return count, Stop.DONE.value
