"""A run stops at the end of its field model's span (IGRF-14: 2030.0), saying so.

Oracle: the calendar. From an epoch one hour before 2030-01-01T00:00:00Z a run asked for two
hours ends after exactly 3600 s of simulated time with stop_reason "field_range", in both
loops (core.run.run and the closed loop); a run that ends before the span's end is untouched.
"""

import pytest

from edt_controller_ros.laws import LAWS
from edt_sim_ros.core import run as core_run
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.loop.in_process import InProcessTransport
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.scenarios import load

ONE_HOUR_BEFORE = ("model=dumbbell", "field.model=igrf14", "electro.epoch=2029-12-31T23:00:00Z")


def _scenario(*more):
    return load("case1", ONE_HOUR_BEFORE + more)


def test_field_range_end_from_the_calendar():
    assert core_run.field_range_end_s(_scenario()) == 3600.0
    assert core_run.field_range_end_s(_scenario("electro.epoch=2027-03-01T00:00:00Z")) == \
        (306 + 366 + 365) * 86400.0  # 2027-03-01 to 2028-01-01: 306 days; 2028 leap; 2029
    assert core_run.field_range_end_s(_scenario("electro.enabled=false")) == float("inf")


def test_core_run_stops_at_the_span_end():
    sim = Simulation(_scenario())
    summary = core_run.run(sim, 7200.0, sample_s=60.0)
    assert summary.stop_reason == "field_range"
    assert sim.time_s == pytest.approx(3600.0, abs=1e-6)
    sim = Simulation(_scenario())
    assert core_run.run(sim, 1800.0, sample_s=60.0).stop_reason == "duration"


def test_closed_loop_stops_at_the_span_end():
    sim = Simulation(_scenario())
    loop = ClosedLoop(sim, InProcessTransport(LAWS["always_on"]()),
                      LoopSettings(duration_s=7200.0, control_period_s=60.0))
    summary = loop.run()
    assert summary["stop_reason"] == "field_range" and summary["error"] is None
    assert sim.time_s == pytest.approx(3600.0, abs=1e-6)
