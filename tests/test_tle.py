"""The initial orbit from a TLE (orbit.tle_line1/2; core/tle.py), against sgp4 2.27 itself.

Oracle: sgp4's ``Satrec.sgp4`` state at the scenario's epoch (TEME, the frame that GMST turns
into ECEF, this simulator's ECI); the TLE checksum rule (the last digit of each line is the
sum of its digits, '-' counting 1, modulo 10).
"""

import subprocess

import numpy as np
import pytest
from sgp4.api import Satrec, jday

from conftest import EDT
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

ISS_1 = "1 25544U 98067A   19343.69339541  .00001764  00000-0  38792-4 0  9991"
ISS_2 = "2 25544  51.6439 211.2001 0007417  17.6667  85.6398 15.50103472202482"
EPOCH = "2019-12-10T06:00:00Z"


def _with_checksum(line):
    return line[:68] + str(sum(int(c) if c.isdigit() else c == "-" for c in line[:68]) % 10)


def _tle(line1=ISS_1, line2=ISS_2):
    return [f"orbit.tle_line1={line1}", f"orbit.tle_line2={line2}", f"electro.epoch={EPOCH}"]


@pytest.mark.parametrize("model", ["dumbbell", "ancf"])
def test_the_main_satellite_starts_at_the_sgp4_state(model):
    sim = Simulation(load("reference", [f"model={model}", "tether.elements=10"] + _tle()))
    code, r_km, v_km_s = Satrec.twoline2rv(ISS_1, ISS_2).sgp4(*jday(2019, 12, 10, 6, 0, 0))
    assert code == 0
    np.testing.assert_allclose(sim.pos_eci_m[0], np.array(r_km) * 1e3, rtol=0, atol=1e-6)
    # the tether hangs below, turning with the local vertical: the main satellite moves with
    # the centre of mass's orbit plus omega x (50 m): within a few cm/s of the TLE's velocity
    assert np.linalg.norm(sim.vel_eci_m_s[0] - np.array(v_km_s) * 1e3) < 0.2


@pytest.mark.parametrize("line2, words", [
    (ISS_2[:-1] + "0", "orbit.tle_line2"),
    ("2 25544", "must be a TLE line 2"),
    (_with_checksum(ISS_2[:26] + "0700000" + ISS_2[33:]), "perigee altitude"),
])
def test_a_bad_tle_or_a_low_perigee_is_one_line_and_exit_2(line2, words):
    with pytest.raises(InputError, match=words):
        load("reference", _tle(line2=line2))
    done = subprocess.run([EDT, "simulate", "reference"]
                          + [x for o in _tle(line2=line2) for x in ("--set", o)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0, done.stderr
    assert words in done.stderr
