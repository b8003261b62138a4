"""Signs and values of the libration angles on hand-built states (oracle: MODEL.md's words).

MODEL.md "Libration angle": the paper's angle theta = arccos(u_v . e_line) in [0, pi], u_v the
local vertical at the main satellite (toward Earth's centre), e_line the unit vector main ->
sub; the in-plane part (pitch) is positive when the sub-satellite leads along-track, the
out-of-plane part (roll) positive toward the orbit normal h_hat.  Each state here puts the
sub-satellite at a known pitch and roll in the orbit's own frame (radial r_hat, along-track
a_hat, normal h_hat, built from orbital elements, not from ECI axes) and writes the expected
angles down: pitch, roll, and arccos(cos(pitch) cos(roll)).

libration_angles takes h_hat from the centre of mass's r_G x v_G.  With the sub-satellite out
of the orbit plane the centre of mass sits (m_sub / M) L sin(roll) ~ 50 sin(roll) m off it, so
h_hat tilts by about 7e-6 sin(roll) rad: the tolerance is 2e-5 rad.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.diagnostics import libration_angles
from edt_sim_ros.core.mechanics import build_dumbbell
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

MU = 6.673e-11 * 5.979e24
RADIUS = 6828137.0  # 450 km above R_E
LENGTH = 10_000.0
TOLERANCE = 2e-5  # rad


def _orbit_frame(raan, inclination, latitude_argument):
    """(r_hat, a_hat, h_hat) in ECI of a circular orbit, from its elements (rad)."""
    def rot_z(angle):
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def rot_x(angle):
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    to_eci = rot_z(raan) @ rot_x(inclination) @ rot_z(latitude_argument)
    return to_eci[:, 0], to_eci[:, 1], to_eci[:, 2]


def _state(pitch, roll, orbit):
    """Dumbbell record and a state with the sub-satellite at ``pitch`` and ``roll`` (rad)."""
    r_hat, a_hat, h_hat = _orbit_frame(*orbit)
    line = (-math.cos(roll) * math.cos(pitch) * r_hat + math.cos(roll) * math.sin(pitch) * a_hat
            + math.sin(roll) * h_hat)
    main = RADIUS * r_hat
    pos = np.array([main, main + LENGTH * line])
    rate = math.sqrt(MU / RADIUS ** 3)
    vel = np.cross(rate * h_hat, pos)  # rigid rotation with the orbit, prograde about h_hat
    return build_dumbbell(MU, 10_000.0, 50.0, LENGTH, 0.0), pos, vel


ORBITS = {"equatorial": (0.0, 0.0, 0.0), "inclined": (0.7, 0.9, 2.0),
          "retrograde": (-1.2, 2.6, 4.0)}


@pytest.mark.parametrize("orbit", ORBITS.values(), ids=ORBITS.keys())
@pytest.mark.parametrize("pitch, roll, expected", [
    # (pitch, roll) built, then the expected (paper angle, in-plane, out-of-plane), rad
    (0.0, 0.0, (0.0, 0.0, 0.0)),  # along the local vertical, below the main satellite
    (0.3, 0.0, (0.3, 0.3, 0.0)),  # leads along-track: positive pitch
    (-0.3, 0.0, (0.3, -0.3, 0.0)),  # trails: negative pitch, the same (unsigned) paper angle
    (0.0, 0.2, (0.2, 0.0, 0.2)),  # toward h_hat: positive roll
    (0.0, -0.2, (0.2, 0.0, -0.2)),  # away from h_hat: negative roll
    (0.4, -0.25, (math.acos(math.cos(0.4) * math.cos(-0.25)), 0.4, -0.25)),
    (2.5, 0.0, (2.5, 2.5, 0.0)),  # above the main satellite's horizon, ahead
    (-2.5, 0.0, (2.5, -2.5, 0.0)),  # above, behind
    (math.pi, 0.0, (math.pi, math.pi, 0.0)),  # straight above: the paper angle is pi
], ids=["vertical", "ahead", "behind", "toward_normal", "away_from_normal", "both",
        "above_ahead", "above_behind", "inverted"])
def test_libration_angles_of_hand_built_states(pitch, roll, expected, orbit):
    mech, pos, vel = _state(pitch, roll, orbit)
    in_plane, out_of_plane, angle = libration_angles(mech, pos, vel)
    assert angle == pytest.approx(expected[0], abs=TOLERANCE)
    assert out_of_plane == pytest.approx(expected[2], abs=TOLERANCE)
    if abs(expected[1]) == math.pi:  # atan2 may give either sign at +-pi
        assert abs(in_plane) == pytest.approx(math.pi, abs=TOLERANCE)
    else:
        assert in_plane == pytest.approx(expected[1], abs=TOLERANCE)
    assert 0.0 <= angle <= math.pi


def test_libration_angles_use_only_the_end_nodes_of_a_bent_ancf_tether():
    """The paper's angle is the line main -> sub: a bent tether between the same ends has the
    same angles (here 4 elements bowed along-track by 300 m at the middle)."""
    sim = Simulation(load("reference", MECHANICS + ["tether.elements=4",
                                                    "initial.in_plane_offset_rad=0.3"]))
    straight = libration_angles(sim.mechanics, sim.pos_eci_m, sim.vel_eci_m_s)
    along = sim.vel_eci_m_s[0] / np.linalg.norm(sim.vel_eci_m_s[0])
    bent = sim.pos_eci_m.copy()
    bent[1:-1] += np.array([150.0, 300.0, 150.0])[:, None] * along
    angles = libration_angles(sim.mechanics, bent, sim.vel_eci_m_s)
    np.testing.assert_allclose(angles, straight, rtol=0, atol=2e-6)
    assert straight[0] == pytest.approx(0.3, abs=TOLERANCE)  # in-plane


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_scenario_offsets_put_the_sub_satellite_ahead_and_toward_the_orbit_normal(model):
    """Oracle: the geometry of the initial state, read from positions and velocities, for
    initial.in_plane_offset_rad = +0.1 and initial.out_of_plane_offset_rad = +0.05 (the
    schema: + leading, + toward the orbit normal)."""
    sim = Simulation(load("reference", MECHANICS + [
        f"model={model}", "initial.in_plane_offset_rad=0.1",
        "initial.out_of_plane_offset_rad=0.05"]))
    main, sub = sim.pos_eci_m[0], sim.pos_eci_m[-1]
    line = (sub - main) / np.linalg.norm(sub - main)
    along = sim.vel_eci_m_s[0] / np.linalg.norm(sim.vel_eci_m_s[0])
    normal = np.cross(main, sim.vel_eci_m_s[0])
    normal /= np.linalg.norm(normal)
    assert line @ along == pytest.approx(math.cos(0.05) * math.sin(0.1), abs=1e-6)  # ahead
    assert line @ normal == pytest.approx(math.sin(0.05), abs=1e-6)  # toward h_hat
    assert line @ main < 0  # below the main satellite
    in_plane, out_of_plane, angle = sim.libration_angles()
    assert in_plane == pytest.approx(0.1, abs=TOLERANCE)
    assert out_of_plane == pytest.approx(0.05, abs=TOLERANCE)
    assert angle == pytest.approx(math.acos(math.cos(0.1) * math.cos(0.05)), abs=TOLERANCE)
