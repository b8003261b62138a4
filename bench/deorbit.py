"""Benchmark of issue 18's deorbit targets: Case 1 from 450 to 250 km, in-process, always-on.

The setting is ``src/edt_sim_ros/config/deorbit2027.yaml`` with the debris captured at the
main satellite (the study's), IRI + MSIS + J2 + IGRF-14 at F10.7 = 150, the ``always_on`` law
in the loop at a 10 s control period (:class:`~edt_sim_ros.loop.protocol.ClosedLoop` with the
in-process transport, as ``./edt simulate --controller`` runs it).  Targets: the dumbbell's
deorbit in <= 2 minutes, the ANCF's (generalized-alpha with error control,
``integrator.step_control: adaptive``) in <= 15 minutes.

What is measured and what is projected:

* measured: for each model, :data:`ORBITS` orbits from each start altitude of
  :data:`START_ALTITUDES_KM`, the wall time per orbit and the decay of the orbit-mean semi-major
  axis per orbit from orbit :data:`SETTLED_FROM` on (the loop's per-orbit records,
  :mod:`edt_sim_ros.core.orbit_record`).  Always-on, the libration grows until the tether
  tumbles (from orbit ~5 here) and then decays the orbit more slowly: from a fresh start the
  first three orbits overstate the decay.  The dumbbell's projection from orbits 10-20
  (1,337 orbits at deorbit2027's 1 s steps) is 16 % under its whole deorbit (1,593 orbits,
  101.38 days; docs/benchmarks.md);
* projected: the orbits of the deorbit, the integral of dh / (decay per orbit) from the first
  orbit's mean perigee altitude h (the loop's stop criterion; about 9 km below the 450 km start
  at i = 51.6 deg, J2 making the mean orbit slightly eccentric) down to 250 km, the decay of a
  standing for the perigee's (the mean eccentricity changes little), interpolated linearly in h
  between the measured starts' first-orbit perigees, times the median wall time per orbit;
* measured again, for the models that have ``whole`` set and a projection within
  :data:`WHOLE_RUN_FACTOR` times their target (a near miss is measured, not projected): the
  whole deorbit,
  ``until_altitude_m = 250 km`` (the loop's stop at the end of the first orbit whose mean
  perigee is below it), its wall time and its deorbit time.

What the ANCF's projection stands on (measured 2026-12-18, scripts outside the repository, CPU
time on the shared machine).  Always-on, the libration grows until the tether turns over; the
ANCF can then settle in the inverted gravity-gradient equilibrium (the largest angle from the
vertical 165-180 deg, the libration energy back to ~0.6e-6 s^-2), where the always-on current is
~0 (0.03-0.06 A against 1.2-1.8 A: the motional field points the wrong way for this anode) and
the orbit decays by drag alone (4.5-8 m per orbit at 434-436 km; 464 orbits run from 450 km at
the scenario's ``step_tolerance_m`` of 1 cm, 0.29-0.34 s CPU per orbit there).  That is the
model's physics only in part: RK4 on the ANCF from 350 km turns over at orbit 5 as
generalized-alpha at 1 cm does, but then keeps tumbling (the libration energy growing from 2.5e-5
to 7.2e-5 s^-2 over orbits 12-20, 0.83 A, 140 m per orbit over orbits 10-20), where 1 cm settles
in the inverted equilibrium (0.06 A, 22 m per orbit) and 1 mm tumbles as RK4 does (0.88 A, 159 m
per orbit).  And from 450 km, 1 cm follows RK4 to 1 m in
a for four orbits, then its steps subdivide (5,600 an orbit to 30,000-60,000, rejections from
orbit 5), it departs from RK4 and turns over at orbit ~20, while RK4 and a 1 mm tolerance stay
upright through orbit 26 (largest angle <= 53 deg, 1.1-1.9 A, 250-290 m per orbit; 1 mm within
2 m of RK4's a to orbit 7, 59 m at orbit 26 after 6.1 km of decay).  So the ANCF here is run at
1 mm.  The projection from 20 orbits of three starts stays rough: when the tether turns over
decides the decay, and that is sensitive to anything (the environment held 10 s instead of 1 s,
3e-3 in an orbit's current, turns the 450 km start over within 20 orbits and projects 1,833
orbits against 1,019).  The table shows each start's mean current and largest angle over the
settled orbits so that a turned-over tether is seen.

Run from the repository root: ``python -m bench.deorbit`` (or through ``python -m bench.run``).
"""

import math
import statistics
import time
from pathlib import Path

import numpy as np

from bench.common import Target
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.simulation import Simulation, section
from edt_sim_ros.loop.in_process import InProcessTransport, law_from_spec
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.scenarios import load

SCENARIO = str(Path(__file__).resolve().parent.parent / "src" / "edt_sim_ros" / "config"
               / "deorbit2027.yaml")
SETTING = ["capture.node=main"]
# step_tolerance_m = 1 mm, not the scenario's default 1 cm: from 450 km the 1 cm trajectory
# departs from RK4's once the libration passes ~50 deg (orbit 5) and turns over at orbit ~20,
# which RK4 and 1 mm do not; 1 mm follows RK4 (module docstring)
ANCF = ["model=ancf", "integrator.method=generalized_alpha", "integrator.step_control=adaptive",
        "integrator.step_tolerance_m=0.001"]
# (name, overrides, target min, whether to run the whole deorbit when it is projected near the
# target).  The third: the ANCF again with the environment held 10 s (an option: within 3e-3 of
# the every-step refresh over an orbit, tests/test_environment_period.py; generalized-alpha's
# whole step being 1 s and the default hold 1 s), projected only, beside the default's
MODELS = (("dumbbell", ["model=dumbbell"], 2.0, True),
          ("ANCF", ANCF, 15.0, True),
          ("ANCF, environment held 10 s", ANCF + ["environment.update_period_s=10"], 15.0,
           False))
CONTROLLER = "always_on"
CONTROL_PERIOD_S = 10.0
START_KM, END_KM = 450.0, 250.0
START_ALTITUDES_KM = (450.0, 350.0, 260.0)  # measured starts (260: the sub stays above 250)
ORBITS = 20  # per start
SETTLED_FROM = 10  # the decay from this orbit on (tumbling), the orbits before it settle
WHOLE_RUN_FACTOR = 1.5  # run the whole deorbit when projected within this times the target


def _run(overrides, altitude_km, orbits=None, until_altitude_m=0.0, wall_limit_s=math.inf):
    """The closed loop from ``altitude_km``: (wall s, orbits simulated, records, summary, CPU s
    of this process, the simulation at the end).  A run that stops on an error raises, unless
    ``until_altitude_m`` is set (a whole deorbit: its summary says why it stopped).  A run still
    going after ``wall_limit_s`` of wall clock is stopped there (an error in its summary)."""
    scenario = load(SCENARIO, SETTING + overrides + [f"orbit.altitude_m={altitude_km * 1e3!r}"])
    sim = Simulation(scenario)
    duration_s = (orbits or 10_000) * sim.orbital_period_s  # a horizon when stopping at altitude
    settings = LoopSettings(duration_s=duration_s, control_period_s=CONTROL_PERIOD_S,
                            until_altitude_m=until_altitude_m)
    start, cpu_start = time.perf_counter(), time.process_time()

    def stop_at_the_wall_limit(status):  # the loop reports about once a second of wall clock
        if not status.final and time.perf_counter() - start > wall_limit_s:
            raise SimulationError(f"stopped by the bench after {wall_limit_s / 60:g} min of wall "
                                  f"at day {sim.time_s / 86400:.1f}")

    loop = ClosedLoop(sim, InProcessTransport(law_from_spec(CONTROLLER)), settings,
                      report=stop_at_the_wall_limit)
    summary = loop.run()
    wall_s = time.perf_counter() - start
    cpu_s = time.process_time() - cpu_start
    if summary["error"] is not None and not until_altitude_m:
        raise RuntimeError(f"{overrides} from {altitude_km:g} km: {summary['error']}")
    return wall_s, sim.time_s / sim.orbital_period_s, loop.orbits.records, summary, cpu_s, sim


def _whole_run_text(summary, sim):
    """How a whole deorbit ended, and the tether's spin and tension there: always-on, the
    tumbling tether spins up (a bare tether's current flows in one sense along it, so the
    Lorentz torque about the centre of mass keeps one sign while the current flows), and a
    spin of omega needs a tension of about m_red omega^2 L, which the 1 mm tether cannot carry
    long (docs/deorbit.md)."""
    spin = sim.end_to_end_spin_rad_s()
    tension = float(np.max(sim.tensions_n()))
    area = section(sim.scenario.tether)[0]
    why = summary["error"] or summary["stop_reason"]
    ended = (f"down, deorbit time {summary['deorbit_time_s'] / 86400:.2f} days"
             if summary["stop_reason"] == "altitude" else
             f"stopped at day {sim.time_s / 86400:.2f} ({why})")
    return (f"{ended}; at the end the tether spins at {spin:.3f} rad/s and its largest tension is "
            f"{tension:.0f} N ({tension / area / 1e6:.0f} MPa on the section)")


def _decay_per_orbit_m(records):
    a = [record.semi_major_axis_m for record in records]
    return (a[0] - a[-1]) / (len(a) - 1)


def _projected_orbits(altitudes_km, decays_m):
    """Orbits from the first of ``altitudes_km`` down to END_KM: the integral of dh / decay(h),
    decay linear in h between the points (constant beyond them)."""
    order = np.argsort(altitudes_km)
    grid_km = np.linspace(END_KM, altitudes_km[0], 401)
    decay_m = np.interp(grid_km, np.asarray(altitudes_km)[order], np.asarray(decays_m)[order])
    return float(np.trapezoid(1e3 / decay_m, grid_km))


def run():
    targets = []
    print(f"Setting: {Path(SCENARIO).name} with {', '.join(SETTING)}, {CONTROLLER} at a "
          f"{CONTROL_PERIOD_S:g} s control period, in-process; {ORBITS} orbits from each start, "
          f"the decay from orbit {SETTLED_FROM} on.")
    print()
    print("| model | start km | first orbit's mean perigee km | wall s/orbit (measured) | "
          "CPU s/orbit (measured) | decay m/orbit (measured) | mean current A | "
          "largest angle from vertical deg |")
    print("|---|---|---|---|---|---|---|---|")
    projections = []
    for name, overrides, limit_min, whole in MODELS:
        _run(overrides, START_KM, orbits=0.01)  # compile and load the grids: not timed
        walls, cpus, perigees_km, decays = [], [], [], []
        for altitude_km in START_ALTITUDES_KM:
            wall_s, orbits, records, _, cpu_s, _ = _run(overrides, altitude_km, orbits=ORBITS)
            walls.append(wall_s / orbits)
            cpus.append(cpu_s / orbits)
            perigees_km.append(records[0].perigee_altitude_m / 1e3)
            settled = records[SETTLED_FROM - 1:]
            decays.append(_decay_per_orbit_m(settled))
            current_a = statistics.mean(record.current_mean_a for record in settled)
            angle_deg = max(record.angle_from_vertical_max_deg for record in settled)
            print(f"| {name} | {altitude_km:g} | {perigees_km[-1]:.1f} | {walls[-1]:.3f} | "
                  f"{cpus[-1]:.3f} | {decays[-1]:.1f} | {current_a:.2f} | {angle_deg:.0f} |")
        orbits = _projected_orbits(perigees_km, decays)
        projections.append((name, overrides, limit_min, whole, orbits,
                            statistics.median(walls), statistics.median(cpus)))
    print()
    for name, overrides, limit_min, whole, orbits, wall_per_orbit_s, cpu_per_orbit_s in \
            projections:
        projected_s = orbits * wall_per_orbit_s
        print(f"- {name}: projected {orbits:.0f} orbits from {START_KM:g} km to a mean perigee "
              f"of {END_KM:g} km, "
              f"{wall_per_orbit_s:.3f} s per orbit: {projected_s / 60:.1f} min (projected; "
              f"{orbits * cpu_per_orbit_s / 60:.1f} min of CPU at {cpu_per_orbit_s:.3f} s per "
              "orbit)")
        if whole and projected_s <= WHOLE_RUN_FACTOR * limit_min * 60.0:
            wall_s, _, records, summary, cpu_s, sim = _run(
                overrides, START_KM, until_altitude_m=END_KM * 1e3,
                wall_limit_s=WHOLE_RUN_FACTOR * limit_min * 60.0)
            print(f"- {name}: whole deorbit run: {_whole_run_text(summary, sim)} after "
                  f"{len(records)} orbits, {wall_s / 60:.2f} min wall, {cpu_s / 60:.2f} min CPU "
                  "(measured)")
            came_down = summary["stop_reason"] == "altitude"
            targets.append(Target(
                f"{name} deorbit {START_KM:g} -> {END_KM:g} km (measured"
                f"{'' if came_down else ': it did not come down, ' + summary['stop_reason']})",
                wall_s / 60 if came_down else math.inf, "min", limit_min))
        else:
            targets.append(Target(f"{name} deorbit {START_KM:g} -> {END_KM:g} km (projected "
                                  "from the measured orbits)", projected_s / 60, "min",
                                  limit_min))
    return targets


if __name__ == "__main__":
    for target in run():
        print(f"- {target.line()}")
