"""The batched driver (core/sampling.py, core/run.py) against one ``advance`` per sample.

Oracle: the per-sample semantics the driver had before it was batched, written out here: a fresh
:class:`Simulation` advanced by ``Simulation.advance(min(sample_s, end - t))`` once per sample,
each sample's row from :meth:`RunTracker.sample` and its orbit record from
:meth:`OrbitAverager.add`, the stop at altitude after the record that reaches it.  The batched
run must give the same rows, records, summary (but the wall time), final state and error, bit
for bit, across batch boundaries (the batch is cut to a few rows here), a capture inside a
sample, the drag, an orbit that ends inside a batch, a failed step and the pulse-width
modulation (which is left to ``advance``).
"""

import dataclasses
import math

import numpy as np
import pytest

from edt_sim_ros.core import run as run_module
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.orbit_record import AltitudeStop, OrbitAverager
from edt_sim_ros.core.run import RunTracker, run
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

#: Case 1 on the dumbbell, the Lorentz force on, the capture at a time inside a sample, drag
DUMBBELL = ("case1", ["model=dumbbell", "electro.switch=true", "capture.time_s=1234.5678",
                      "environment.atmosphere=exponential"])
#: the ANCF with generalized-alpha: strained beyond integrator.max_strain at t = 164 s
ANCF_FAILS = ("case1", ["model=ancf", "integrator.method=generalized_alpha"])


def per_sample(scenario, duration_s, sample_s, until_altitude_m=0.0, switch_fraction=None):
    """(rows, records, summary, sim, error) of one ``advance`` per sample (module docstring)."""
    sim = Simulation(load(*scenario))
    if switch_fraction is not None:
        sim.switch_fraction = switch_fraction
    tracker, orbits = RunTracker(sim), OrbitAverager(sim)
    stop, stop_reason = AltitudeStop(until_altitude_m), "duration"
    rows, records = [], []
    end = sim.time_s + duration_s
    try:
        for index in range(max(1, math.ceil(duration_s / sample_s - 1e-9)) + 1):
            if index:
                sim.advance(min(sample_s, end - sim.time_s))
            rows.append(tracker.sample(sim))
            record = orbits.add(sim, sim.libration_angles()) if index else None
            if record is not None:
                records.append(record)
                if stop.reached(record):
                    stop_reason = "altitude"
                    break
    except SimulationError as error:
        return rows, records, None, sim, str(error)
    summary = tracker.summary(sim, len(orbits.records), stop_reason, stop.deorbit_time_s)
    return rows, records, summary, sim, None


def batched(scenario, duration_s, sample_s, until_altitude_m=0.0, switch_fraction=None):
    """The same as :func:`per_sample` from :func:`core.run.run`, and the ``advance`` calls it
    made."""
    sim = Simulation(load(*scenario))
    if switch_fraction is not None:
        sim.switch_fraction = switch_fraction
    rows, records, advances = [], [], []
    advance = sim.advance
    sim.advance = lambda duration: advances.append(duration) or advance(duration)
    try:
        summary = run(sim, duration_s, sample_s, rows.append, until_altitude_m, records.append)
    except SimulationError as error:
        return (rows, records, None, sim, str(error)), advances
    return (rows, records, summary, sim, None), advances


def assert_identical(expected, got):
    rows, records, summary, sim, error = expected
    got_rows, got_records, got_summary, got_sim, got_error = got
    assert len(got_rows) == len(rows)
    assert np.array_equal(np.array(got_rows), np.array(rows))
    assert got_records == records
    assert got_error == error
    if summary is not None:
        wall = {"wall_time_s": 0.0}
        assert dataclasses.replace(got_summary, **wall) == dataclasses.replace(summary, **wall)
    assert got_sim.time_s == sim.time_s and got_sim.steps == sim.steps
    assert np.array_equal(got_sim.pos_eci_m, sim.pos_eci_m)
    assert np.array_equal(got_sim.vel_eci_m_s, sim.vel_eci_m_s)
    assert got_sim.electro_integrals() == sim.electro_integrals()


@pytest.fixture
def small_batches(monkeypatch):
    """Batches of 7 rows: many batch boundaries, orbits that end inside a batch."""
    monkeypatch.setattr(run_module, "BATCH_SAMPLES", 7)


def test_a_batched_run_gives_the_samples_of_one_advance_per_sample(small_batches):
    """Two orbits of the dumbbell (two records), a capture at t = 1234.5678 s inside the
    sample from 1232.5 s, drag, samples of 2.5 s; only the capture's sample goes through
    ``advance``."""
    scenario, duration, sample = DUMBBELL, 2 * 5700.0, 2.5
    expected = per_sample(scenario, duration, sample)
    got, advances = batched(scenario, duration, sample)
    assert len(expected[1]) == 2 and expected[2].captured
    assert_identical(expected, got)
    assert advances == [2.5]


def test_the_last_sample_is_cut_at_the_end_and_generalized_alpha_steps_alike():
    scenario = ("reference", ["model=ancf", "integrator.method=generalized_alpha"])
    assert_identical(per_sample(scenario, 100.5, 7.0), batched(scenario, 100.5, 7.0)[0])


def test_the_stop_at_altitude_ends_the_run_where_one_advance_per_sample_ends_it(small_batches):
    scenario = ("case1", ["model=dumbbell", "electro.switch=true"])
    expected = per_sample(scenario, 3 * 5700.0, 1.0, until_altitude_m=1e7)
    assert expected[2].stop_reason == "altitude" and expected[2].orbits_completed == 1
    assert_identical(expected, batched(scenario, 3 * 5700.0, 1.0, until_altitude_m=1e7)[0])


def test_a_failed_step_stops_the_run_with_the_same_rows_state_and_error(small_batches):
    expected = per_sample(ANCF_FAILS, 300.0, 3.0)
    assert expected[4].startswith("the strain of element")
    assert_identical(expected, batched(ANCF_FAILS, 300.0, 3.0)[0])


def test_pulse_width_modulation_is_left_to_advance():
    scenario = ("case1", ["model=dumbbell", "electro.switch=true", "capture.enabled=false"])
    expected = per_sample(scenario, 50.0, 1.0, switch_fraction=0.4)
    got, advances = batched(scenario, 50.0, 1.0, switch_fraction=0.4)
    assert_identical(expected, got)
    assert len(advances) == 50
