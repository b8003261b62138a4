"""The per-orbit record and the stop at altitude (core/orbit_record.py; issue 18).

Oracles: the two-body orbit (Kepler's period of the record's own mean a, the elements the
scenario starts from), J2's nodal regression (-3/2 n J2 (R_E/p)^2 cos i per unit time), the
energy balance of a rigid dumbbell (the change of its total energy over an orbit is the work of
the Lorentz force plus the drag's: nothing else acts on it), the libration Hamiltonian's
conservation (a free rigid pitch libration of amplitude A from rest has H = 3/2 n^2 sin^2 A
throughout), and rosbags decoding the bag's ``/edt/orbit``.
"""

import json
import math
import subprocess

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from conftest import EDT
from edt_msgs_py.topics import CURRENT_CMD, LIBRATION, ORBIT
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS, AltitudeStop, OrbitAverager, OrbitRecord
from edt_sim_ros.core.run import run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

#: a short dumbbell (100 m: the coupling of its attitude to its orbit, ~(L/r)^2, is 2e-10)
#: alone in a Keplerian orbit
KEPLER = ["model=dumbbell", "electro.enabled=false", "capture.enabled=false",
          "tether.length_m=100", "orbit.eccentricity=0.01", "orbit.inclination_rad=0.5",
          "orbit.raan_rad=1.0", "orbit.argument_of_perigee_rad=0.3"]


def _records(overrides, orbits, step_s, scenario="reference"):
    """Feed an averager every ``step_s`` until ``orbits`` records; (sim, records, times,
    energies) with the energy at every state."""
    sim = Simulation(load(scenario, overrides))
    averager = OrbitAverager(sim)
    times, energies = [sim.time_s], [sim.energy_j()]
    while len(averager.records) < orbits:
        sim.advance(step_s)
        averager.add(sim)
        times.append(sim.time_s)
        energies.append(sim.energy_j())
    return sim, averager.records, np.array(times), np.array(energies)


def test_a_keplerian_orbit_gives_its_elements_and_keplers_period():
    sim, records, _, _ = _records(KEPLER, 3, 10.0)
    mu = sim.scenario.earth.mu_m3_s2
    r0, v0 = Simulation(sim.scenario).center_of_mass()
    a0 = 1.0 / (2.0 / np.linalg.norm(r0) - v0 @ v0 / mu)
    for record in records:
        assert record.semi_major_axis_m == pytest.approx(a0, rel=1e-9)
        assert record.eccentricity == pytest.approx(0.01, abs=1e-6)
        assert record.inclination_rad == pytest.approx(0.5, abs=1e-9)
        assert record.raan_rad == pytest.approx(1.0, abs=1e-9)
        period = 2.0 * math.pi * math.sqrt(record.semi_major_axis_m ** 3 / mu)
        assert record.t_end_s - record.t_start_s == pytest.approx(period, abs=1e-3)
        radius = sim.scenario.earth.equatorial_radius_m
        assert record.perigee_altitude_m == pytest.approx(a0 * 0.99 - radius, abs=0.01)
        assert record.apogee_altitude_m == pytest.approx(a0 * 1.01 - radius, abs=0.01)
    assert [r.orbit for r in records] == [1, 2, 3]
    assert records[0].t_start_s == 0.0
    assert all(b.t_start_s == a.t_end_s for a, b in zip(records, records[1:]))


def test_an_orbit_ends_at_the_same_time_whatever_the_step():
    """The interval that straddles the end is split where the swept angle reaches 2 pi: the end
    is that of the orbit, not of a sample (7 s and 10 s steps agree to far below a step)."""
    _, coarse, _, _ = _records(KEPLER, 2, 10.0)
    _, fine, _, _ = _records(KEPLER, 2, 7.0)
    for a, b in zip(coarse, fine):
        assert a.t_end_s == pytest.approx(b.t_end_s, abs=1e-3)
        assert a.semi_major_axis_m == pytest.approx(b.semi_major_axis_m, rel=1e-9)


def test_the_node_regresses_at_j2s_rate():
    inclination = math.radians(51.6)
    sim, records, _, _ = _records(KEPLER[:-3] + ["gravity.j2=true", "orbit.eccentricity=0",
                                                 f"orbit.inclination_rad={inclination}"], 4, 10.0)
    earth, j2 = sim.scenario.earth, sim.scenario.gravity.j2_coefficient
    a = np.mean([r.semi_major_axis_m for r in records])
    n = math.sqrt(earth.mu_m3_s2 / a ** 3)
    rate = -1.5 * n * j2 * (earth.equatorial_radius_m / a) ** 2 * math.cos(inclination)
    mids = np.array([r.mid_time_s for r in records])
    raan = np.unwrap([r.raan_rad for r in records])
    measured = np.polyfit(mids, raan, 1)[0]
    # first-order theory with the mean a: J2^2 terms and the mean-vs-osculating a are ~1e-3
    assert measured == pytest.approx(rate, rel=5e-3)
    assert records[0].inclination_rad == pytest.approx(inclination, abs=1e-3)


def test_the_works_balance_the_dumbbells_energy_over_each_orbit():
    """Rigid dumbbell, Lorentz force and a dense exponential drag: over each orbit its total
    energy changes by the Lorentz work plus the drag work, both from the record."""
    overrides = ["model=dumbbell", "capture.enabled=false", "environment.atmosphere=exponential",
                 "environment.exponential_density_kg_m3=1e-10", "main.drag_area_m2=10",
                 "sub.drag_area_m2=1"]
    _, records, times, energies = _records(overrides, 2, 10.0, scenario="case1")
    for record in records:
        change = np.interp(record.t_end_s, times, energies) - np.interp(record.t_start_s, times,
                                                                          energies)
        assert record.drag_work_j < 0.0 and record.lorentz_work_j < 0.0
        assert abs(record.drag_work_j) > 0.1 * abs(record.lorentz_work_j)  # both matter
        # the drag is held 1 s (environment.update_period_s) and the power is sampled every
        # 10 s: the work is good to the power's variation over a step (~1e-3 of it)
        assert record.lorentz_work_j + record.drag_work_j == pytest.approx(change, rel=2e-3)


def test_a_free_pitch_libration_keeps_its_hamiltonian():
    amplitude = 0.2
    sim, records, _, _ = _records(["model=dumbbell", "electro.enabled=false",
                                   "capture.enabled=false",
                                   f"initial.in_plane_offset_rad={amplitude}"], 2, 10.0)
    n = sim.orbit_rate_rad_s
    expected = 1.5 * n ** 2 * math.sin(amplitude) ** 2
    for record in records:
        # the angle is taken at the main satellite's vertical, not G's (L/r ~ 1e-3 of it), and
        # the rates are differences over 10 s of a libration of ~3,240 s
        assert record.libration_energy_s2 == pytest.approx(expected, rel=1e-2)
        assert record.angle_from_vertical_max_deg == pytest.approx(math.degrees(amplitude),
                                                                   abs=0.05)
        assert record.switch_on_fraction == 0.0 or not sim.electro_enabled


def _record(orbit, perigee_m, start_s):
    values = dict.fromkeys(ORBIT_FIELDS, 0.0)
    values.update(orbit=orbit, t_start_s=start_s, t_end_s=start_s + 100.0,
                  perigee_altitude_m=perigee_m)
    return OrbitRecord(**values)


def test_the_stop_interpolates_the_crossing_between_the_orbits_middles():
    stop = AltitudeStop(250e3)
    assert not stop.reached(_record(1, 252e3, 0.0))
    assert not stop.reached(_record(2, 251e3, 100.0))
    assert stop.reached(_record(3, 249e3, 200.0))
    # 251 km at t = 150 s, 249 km at 250 s: 250 km at 200 s
    assert stop.deorbit_time_s == pytest.approx(200.0, abs=1e-9)
    never = AltitudeStop(0.0)
    assert not never.reached(_record(1, -1e6, 0.0)) and never.deorbit_time_s is None


def test_simulate_stops_at_altitude_and_writes_the_orbit_trace(tmp_path):
    start = load("reference", KEPLER).orbit.altitude_m  # the main satellite's, at perigee
    trace = tmp_path / "orbits.csv"
    result = subprocess.run(
        [EDT, "simulate", "reference", *[a for o in KEPLER for a in ("--set", o)], "--orbits", "5",
         "--sample-s", "10", "--until-altitude-m", str(start + 10e3),
         "--orbit-trace", str(trace), "--json"], capture_output=True, text=True, check=True)
    summary = json.loads(result.stdout)
    assert summary["stop_reason"] == "altitude" and summary["orbits_completed"] == 1
    rows = np.genfromtxt(trace, delimiter=",", names=True)
    assert tuple(rows.dtype.names) == ORBIT_FIELDS and rows.size == 1
    assert summary["deorbit_time_s"] == pytest.approx(0.5 * float(rows["t_end_s"]))
    assert summary["sim_time_s"] == pytest.approx(float(rows["t_end_s"]), abs=10.0)
    result = subprocess.run(
        [EDT, "simulate", "reference", *[a for o in KEPLER for a in ("--set", o)], "--orbits",
         "1.5", "--sample-s", "10", "--json"], capture_output=True, text=True, check=True)
    summary = json.loads(result.stdout)
    assert (summary["stop_reason"], summary["deorbit_time_s"]) == ("duration", None)


def test_the_bag_holds_each_orbit_as_the_loop_saw_it(tmp_path):
    from edt_sim_ros.closed_loop import run_in_process

    scenario = load("reference", KEPLER)
    bag = tmp_path / "run.mcap"
    summary = run_in_process(scenario, "always_on", orbits=2.2, control_period_s=10.0, bag=bag)
    sim = Simulation(scenario)
    expected = []
    run_simulation(sim, summary["sim_time_s"], 10.0, on_orbit=expected.append)
    assert summary["orbits_completed"] == len(expected) == 2
    with AnyReader([bag]) as reader:  # rosbags: its own CDR decoder and the bag's definition
        connections = [c for c in reader.connections if c.topic == ORBIT.name]
        assert connections[0].msgtype == "std_msgs/msg/Float64MultiArray"
        decoded = [reader.deserialize(raw, c.msgtype)
                   for c, _, raw in reader.messages(connections=connections)]
    assert [m.layout.dim[0].label for m in decoded] == [",".join(ORBIT_FIELDS)] * 2
    assert [tuple(m.data) for m in decoded] == [tuple(map(float, r)) for r in expected]


def _stamps_and_data(bag, topic):
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(stamp, bytes(raw)) for _, stamp, raw in reader.messages(connections=connections)]


def test_a_decimated_bag_keeps_every_record_period_the_same_states(tmp_path):
    """--record-period-s: a state every 60 s of a 10 s loop (the first and last always), the
    commands answering those, every orbit record; each kept state bit for bit the full bag's."""
    from edt_sim_ros.analysis import analyze_bag
    from edt_sim_ros.closed_loop import run_in_process

    scenario = load("case1", ["model=dumbbell", "capture.node=main"])
    full, thin = tmp_path / "full.mcap", tmp_path / "thin.mcap"
    run = dict(orbits=2.1, control_period_s=10.0)
    summary = run_in_process(scenario, "always_on", bag=full, **run)
    run_in_process(scenario, "always_on", bag=thin, record_period_s=60.0, **run)
    every = _stamps_and_data(full, LIBRATION.name)
    kept = _stamps_and_data(thin, LIBRATION.name)
    stamps = [stamp for stamp, _ in kept]
    assert stamps[0] == every[0][0] and stamps[-1] == every[-1][0]
    assert set(np.diff(stamps[:-1])) == {60 * 10**9}
    assert set(kept) <= set(every)  # the same bytes at the same stamps
    commands = _stamps_and_data(thin, CURRENT_CMD.name)
    assert [stamp for stamp, _ in commands] == stamps[:len(commands)]
    assert len(commands) >= len(stamps) - 1
    assert _stamps_and_data(thin, ORBIT.name) == _stamps_and_data(full, ORBIT.name)
    assert thin.stat().st_size < full.stat().st_size / 3
    analysis = analyze_bag(thin)
    assert analysis["recorded_orbits"] == summary["orbits_completed"] == 2
    assert analysis["deorbit_rate_m_per_orbit"] == pytest.approx(
        analyze_bag(full)["deorbit_rate_m_per_orbit"], rel=0.05)


def test_the_orbit_bytes_are_rclpys_message_with_zero_padding():
    from rclpy.serialization import deserialize_message, serialize_message

    from edt_msgs_py import convert

    values = [float(k) + 0.25 for k in range(len(ORBIT_FIELDS))]
    ours = convert.labelled_values_cdr(ORBIT_FIELDS, values)
    decoded = deserialize_message(ours, ORBIT.msg_type)
    assert list(decoded.data) == values
    assert decoded.layout.dim[0].label == ",".join(ORBIT_FIELDS)
    rclpys = serialize_message(convert.labelled_values(ORBIT_FIELDS, values))
    assert len(ours) == len(rclpys)
    differing = [k for k in range(len(ours)) if ours[k] != rclpys[k]]
    assert all(ours[k] == 0 for k in differing)  # only rclpy's uninitialised padding differs
