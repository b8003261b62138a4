"""The closed loop's control period in one kernel call (``ClosedLoop.step``) against Python.

Oracle: the period as the loop took it before it was fused, written out here on a second,
identical :class:`Simulation`: ``sim.advance(period)``, then :func:`~edt_sim_ros.loop.sample.
sample_of` (the closed-circuit Lorentz force and moment, the centre of mass and the libration
angles, each from its own kernel call), :meth:`RunTracker.sample` and
:meth:`OrbitAverager.add`.  The fused step must give the same sample, orbit records, summary
(but the wall time) and final state, bit for bit: through the switch opening and closing, a
fraction strictly between 0 and 1 and a capture inside a period (both left to ``advance``), the
ionosphere and atmosphere of the deorbit setting, the ANCF, and without electrodynamics.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from edt_sim_ros.core.orbit_record import OrbitAverager
from edt_sim_ros.core.run import RunTracker
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.loop.in_process import InProcessTransport, law_from_spec
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.loop.sample import sample_of
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.scenarios import load

DEORBIT = str(Path(__file__).resolve().parent.parent / "src" / "edt_sim_ros" / "config"
              / "deorbit2027.yaml")
#: (scenario, period s, switch fractions, one per period)
CASES = {
    # an orbit ends (the record), the capture at t = 1234.5678 s inside a period, PWM at 0.5
    "dumbbell": (("case1", ["model=dumbbell", "capture.time_s=1234.5678"]), 60.0,
                 [1.0] * 30 + [0.0, 0.5, 1.0, 0.0] * 5 + [1.0] * 55),
    "deorbit dumbbell": ((DEORBIT, ["capture.node=main", "model=dumbbell"]), 10.0,
                         [1.0, 0.0, 1.0, 1.0] * 10),
    "ancf": (("reference", ["tether.elements=4", "electro.enabled=true"]), 0.5,
             [0.0, 1.0, 1.0, 0.25, 1.0, 0.0]),
    "no electrodynamics": (("reference", ["tether.elements=4"]), 0.5, [1.0, 0.0, 1.0]),
}


def bits(value):
    """A comparable picture of a sample, an orbit record or a summary, exact to the bit."""
    if value is None:
        return None
    fields = value._asdict() if hasattr(value, "_asdict") else dataclasses.asdict(value)
    out = []
    for name, item in fields.items():
        if isinstance(item, np.ndarray):
            item = (item.shape, tuple(float(v).hex() for v in item.ravel()))
        elif isinstance(item, float):
            item = item.hex()
        out.append((name, item))
    return out


@pytest.mark.parametrize("case", CASES)
def test_the_fused_control_period_is_pythons_bit_for_bit(case):
    scenario, period_s, fractions = CASES[case]
    reference = Simulation(load(*scenario))
    tracker, orbits = RunTracker(reference), OrbitAverager(reference)
    fused = Simulation(load(*scenario))
    loop = ClosedLoop(fused, InProcessTransport(law_from_spec("always_on")),
                      LoopSettings(duration_s=period_s * len(fractions), control_period_s=period_s))
    records = 0
    for u in fractions:
        reference.switch_fraction = u
        fused.switch_fraction = u
        reference.advance(period_s)
        expected = sample_of(reference, u)
        tracker.sample(reference, expected.libration_angles)
        expected_record = orbits.add(reference, expected.libration_angles,
                                     (expected.r_com_eci_m, expected.v_com_eci_mps))
        sample, record = loop.step(period_s, u)
        assert bits(sample) == bits(expected), f"t = {reference.time_s} s"
        assert bits(record) == bits(expected_record)
        records += record is not None
        summary = dataclasses.replace(loop.tracker.summary(fused), wall_time_s=0.0)
        assert bits(summary) == bits(dataclasses.replace(tracker.summary(reference),
                                                         wall_time_s=0.0))
    assert np.array_equal(fused.pos_eci_m, reference.pos_eci_m)
    assert np.array_equal(fused.vel_eci_m_s, reference.vel_eci_m_s)
    if case == "dumbbell":
        assert records == 1 and fused.time_s > 1234.5678 and not fused.capture_pending
    if case == "deorbit dumbbell":  # the deorbit setting's plasma is IRI's, not the constant
        assert fused.electrodynamics.plasma_model == 1
    if scenario[1][-1] == "electro.enabled=true":  # there was a current to get wrong
        assert np.any(sample.f_lorentz_closed_eci_n != 0.0)
