"""Benchmark of generalized-alpha (issue 9) against RK4 and Exudyn, side by side in one run.

Cases (every timed run builds a fresh Simulation and times ``advance`` over one orbit only,
median of repeats, after a warm-up that compiles or loads the numba cache):

* the reference system, ANCF N = 20, 5 deg in-plane tilt, electrodynamics on: RK4 at its
  automatic step against generalized_alpha at its automatic step; the ratio and the time;
* the same tether and tilt, mechanics alone: ours against Exudyn's generalized-alpha solver
  (exudyn pinned in bench/requirements.txt) at h = 1 s on the same chain: N + 1 = 21 mass
  points (our consistent mass's row sums) joined by spring-dampers of stiffness E A / l_e and
  damping E A alpha / l_e, point-mass gravity on every point, rho_inf = our default, in the
  fastest set-up Exudyn offers (:func:`exudyn_orbit`: gravity as a symbolic user function
  evaluated in C++); then the physics check: both codes on the same lumped chain against fine
  RK4 runs (Exudyn's own RK44 among them), which separates the model (lumped or consistent
  mass, Hooke or Green-Lagrange) from the schemes' errors;
* where generalized_alpha evaluates the Lorentz force (its predicted end of the step, the
  default, or the step's start): the error against RK4 over h, and the cost above;
* generalized_alpha with electrodynamics at N = 10, 20, 50, 100: the time per orbit and the
  fitted exponent p of cost per orbit ~ N^p (the step no longer falls with l_e).

Run: ``python -m bench.generalized_alpha`` (or ``python -m bench.run --only generalized_alpha``).
"""

import math
import statistics
import sys
import time

import numpy as np

from bench.common import Target
from edt_sim_ros.core.diagnostics import center_of_mass, libration_angles, node_masses
from edt_sim_ros.core.guards import FINITE
from edt_sim_ros.core.mechanics import build_ancf
from edt_sim_ros.core.run import run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.core.stepping import propagate, stepper
from edt_sim_ros.scenarios import load

TILT = [f"initial.in_plane_offset_rad={math.radians(5.0)!r}"]
ELECTRO = TILT + ["electro.enabled=true"]
MECHANICS = TILT + ["electro.enabled=false"]
GA = ["integrator.method=generalized_alpha"]
SCALING_N = (10, 20, 50, 100)
LIMIT_RATIO = 10.0
LIMIT_ORBIT_S = 0.15
LIMIT_EXUDYN_RATIO = 3.0
LIMIT_N100_S = 1.0
LIMIT_EXPONENT = 1.15
AT_STEP_START = "integrator.generalized_alpha_lorentz_force_at=step_start"
FORCE_TIMING_STEPS_S = (0.5, 1.0, 2.0)  # halving, and dividing the sampling period
FORCE_TIMING_SAMPLE_S = 10.0
FORCE_TIMING_RHO = (0.0, 0.8)  # the default, and one that damps the libration less
CHECK_RK4_STEP_S = 0.02  # the fine RK4 runs of the physics check (lumped chain limit ~0.07 s)


def orbit_wall_s(overrides, runs):
    """Median wall time of ``advance(one orbit)`` over ``runs`` fresh simulations; steps."""
    Simulation(load("reference", overrides)).advance(5.0)  # compile or load the cache
    times = []
    for _ in range(runs):
        sim = Simulation(load("reference", overrides))
        start = time.perf_counter()
        sim.advance(sim.orbital_period_s)
        times.append(time.perf_counter() - start)
    return statistics.median(times), sim


def _libration_and_current(overrides):
    """In-plane libration sampled every 10 s (rad) and the mean current (A) over one orbit."""
    sim = Simulation(load("reference", overrides))
    rows = []
    summary = run_simulation(sim, sim.orbital_period_s, FORCE_TIMING_SAMPLE_S, rows.append)
    return np.array(rows)[:, 2], summary.current_mean_a


def force_timing_table():
    """Where generalized_alpha evaluates the Lorentz force: the error against RK4 at its
    automatic step (the issue's reference-system check) over h, for both places."""
    ref_pitch, ref_current = _libration_and_current(ELECTRO)
    amplitude = np.max(np.abs(ref_pitch))
    print("\nWhere generalized_alpha evaluates the Lorentz force, reference system, 5 deg "
          "tilt, one orbit, against RK4 at its automatic step: the largest in-plane libration "
          f"difference, sampled every {FORCE_TIMING_SAMPLE_S:g} s, in % of the amplitude "
          f"({math.degrees(amplitude):.3f} deg), and the mean current's difference "
          "(step start / predicted end):\n")
    for rho_inf in FORCE_TIMING_RHO:
        print(f"| rho_inf = {rho_inf:g}: h (s) | libration (%) | ratio to h/2 | mean current "
              "(%) |")
        print("|---|---|---|---|")
        previous = None
        for step in FORCE_TIMING_STEPS_S:
            errors = []
            for where in ([AT_STEP_START], []):
                pitch, current = _libration_and_current(ELECTRO + GA + where + [
                    f"integrator.step_s={step}", f"integrator.spectral_radius={rho_inf}"])
                errors.append((100 * np.max(np.abs(pitch - ref_pitch)) / amplitude,
                               100 * (current / ref_current - 1)))
            ratio = ("" if previous is None else
                     " / ".join(f"{e[0] / p[0]:.2f}" for e, p in zip(errors, previous)))
            print(f"| {step:g} | {errors[0][0]:.4f} / {errors[1][0]:.4f} | {ratio} | "
                  f"{errors[0][1]:+.5f} / {errors[1][1]:+.5f} |")
            previous = errors
        print()


def lumped_chain(mech):
    """Our ANCF record turned into Exudyn's chain: no distributed mass (line density 0), the
    consistent mass's row sums as point masses on the nodes, point-mass gravity on each (the
    elements stay Green-Lagrange springs with Kelvin-Voigt damping)."""
    return build_ancf(mech.mu, node_masses(mech), mech.element_length * (len(mech.point_mass) - 1),
                      len(mech.point_mass) - 1, mech.axial_stiffness, mech.axial_damping, 0.0,
                      mech.slack, len(mech.gauss_xi))


def own_orbit(mech, start, method, step_s, period):
    """Our integrator on ``mech`` from ``start`` = (pos, vel) over ``period`` s; (wall s, pos,
    vel).  The settings are the scenario defaults (rho_inf, Newton tolerance)."""
    integrator = Simulation(load("reference", MECHANICS)).scenario.integrator
    pos, vel = start[0].copy(), start[1].copy()
    steps = int(round(period / step_s))
    work = stepper(method, pos.shape[0], integrator.max_strain, integrator.spectral_radius,
                   integrator.newton_tolerance_m, integrator.max_newton_iterations)
    begin = time.perf_counter()
    done, status = propagate(work, mech, pos, vel, np.zeros_like(pos), period / steps, steps)
    wall = time.perf_counter() - begin
    if status != FINITE:
        raise RuntimeError(f"{method} on the lumped chain stopped after {done} steps: {status}")
    return wall, pos, vel


def _gravity_spring(mbs, t, item, length, length_t, stiffness, damping, force):
    """Central gravity as the force of a zero-length "spring" from Earth's centre to a mass
    point: mu m / r^2 along the line (stiffness = mu m, length = r).  Exudyn records it as a
    symbolic expression and evaluates it in C++ (no Python call per evaluation)."""
    return stiffness / (length * length)


def _green_lagrange_spring(element_length):
    """The element force of our ANCF element as a spring-damper law of the elongation u
    (stiffness E A / l_e, damping E A alpha / l_e): lambda (k u (1 + u / 2 l_e) + d lambda u_t),
    lambda = 1 + u / l_e (T_e |r'| of core/mechanics.axial_force)."""
    def force(mbs, t, item, u, u_t, stiffness, damping, f0):
        stretch = 1.0 + u / element_length
        return stretch * (stiffness * u * (1.0 + 0.5 * u / element_length)
                          + damping * stretch * u_t)
    return force


def exudyn_orbit(sim, masses, runs, step_s=1.0, solver="GeneralizedAlpha", green_lagrange=False):
    """Exudyn on the same chain; (median wall s, final positions, final velocities).

    The fastest set-up Exudyn 1.13.6 offers for this model: mass points joined by its built-in
    ObjectConnectorSpringDamper (Hooke, no user function), gravity from a zero-length
    spring-damper to a ground marker at Earth's centre whose force law is a symbolic user
    function (exudyn.symbolic: evaluated in C++), the "fast" module without range checks
    (``sys.exudynFast``), the sparse linear solver, modified Newton and Exudyn's own Newton
    tolerances.  ``green_lagrange`` replaces Hooke by our element law (a symbolic user
    function too: the model check, not timed against ours).
    """
    sys.exudynFast = True  # read when exudyn is first imported
    import exudyn as exu
    from exudyn.itemInterface import (MarkerBodyPosition, MarkerNodePosition, MassPoint,
                                      NodePoint, ObjectConnectorSpringDamper, ObjectGround)
    from exudyn.utilities import CreateSymbolicUserFunction

    mech = sim.mechanics
    length = mech.element_length
    period = sim.orbital_period_s

    def build():
        system = exu.SystemContainer()
        mbs = system.AddSystem()
        earth = mbs.AddMarker(MarkerBodyPosition(
            bodyNumber=mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0])),
            localPosition=[0.0, 0.0, 0.0]))
        nodes, markers = [], []
        for k in range(sim.pos_eci_m.shape[0]):
            node = mbs.AddNode(NodePoint(referenceCoordinates=list(sim.pos_eci_m[k]),
                                         initialVelocities=list(sim.vel_eci_m_s[k])))
            mbs.AddObject(MassPoint(physicsMass=float(masses[k]), nodeNumber=node))
            nodes.append(node)
            markers.append(mbs.AddMarker(MarkerNodePosition(nodeNumber=node)))
        elements = [mbs.AddObject(ObjectConnectorSpringDamper(
            markerNumbers=[markers[e], markers[e + 1]], referenceLength=length,
            stiffness=mech.axial_stiffness / length, damping=mech.axial_damping / length))
            for e in range(len(nodes) - 1)]
        gravity = [mbs.AddObject(ObjectConnectorSpringDamper(
            markerNumbers=[earth, marker], referenceLength=0.0, stiffness=mech.mu * float(mass),
            damping=0.0)) for marker, mass in zip(markers, masses)]
        laws = [(CreateSymbolicUserFunction(mbs, _gravity_spring, "springForceUserFunction",
                                            gravity[0]), gravity)]
        if green_lagrange:
            laws.append((CreateSymbolicUserFunction(mbs, _green_lagrange_spring(length),
                                                    "springForceUserFunction", elements[0]),
                         elements))
        for law, items in laws:
            for item in items:
                mbs.SetObjectParameter(item, "springForceUserFunction", law)
        mbs.Assemble()
        settings = exu.SimulationSettings()
        settings.timeIntegration.numberOfSteps = int(round(period / step_s))
        settings.timeIntegration.endTime = period
        settings.timeIntegration.generalizedAlpha.spectralRadius = (
            sim.scenario.integrator.spectral_radius)
        settings.timeIntegration.verboseMode = 0
        settings.solution.file.write = False
        settings.linearSolverType = exu.LinearSolverType.EigenSparse
        return system, mbs, nodes, settings, laws  # the symbolic laws must outlive the solve

    times = []
    for _ in range(runs):
        system, mbs, nodes, settings, laws = build()
        start = time.perf_counter()
        mbs.SolveDynamic(settings, solverType=getattr(exu.DynamicSolverType, solver))
        times.append(time.perf_counter() - start)
    final = [np.array([mbs.GetNodeOutput(node, output) for node in nodes])
             for output in (exu.OutputVariableType.Position, exu.OutputVariableType.Velocity)]
    return statistics.median(times), final[0], final[1]


def _distances(mech, state, reference):
    """Largest node distance, largest distance in the frame of node 0 (the tether's shape),
    centre-of-mass distance (m) and in-plane libration difference (deg) between two states."""
    (pos, vel), (ref_pos, ref_vel) = state, reference
    node = np.max(np.linalg.norm(pos - ref_pos, axis=1))
    shape = np.max(np.linalg.norm((pos - pos[0]) - (ref_pos - ref_pos[0]), axis=1))
    com = np.linalg.norm(center_of_mass(mech, pos, vel)[0] - center_of_mass(mech, ref_pos,
                                                                            ref_vel)[0])
    pitch = libration_angles(mech, pos, vel)[0] - libration_angles(mech, ref_pos, ref_vel)[0]
    return node, shape, com, math.degrees(pitch)


def mechanics_against_exudyn(targets):
    """The mechanics-alone comparison with Exudyn: timing and the physics check."""
    sim = Simulation(load("reference", MECHANICS))
    mech, period = sim.mechanics, sim.orbital_period_s
    masses = node_masses(mech)
    lumped = lumped_chain(mech)
    start = (sim.pos_eci_m, sim.vel_eci_m_s)
    ours_s, ours = orbit_wall_s(MECHANICS + GA, 5)
    own_orbit(lumped, start, "generalized_alpha", 1.0, period)  # compile or load the cache
    lumped_s, *lumped_ga = own_orbit(lumped, start, "generalized_alpha", 1.0, period)
    exudyn_s, *exudyn_ga = exudyn_orbit(sim, masses, 5)
    print("\nMechanics alone, same tether and tilt, one orbit, h = 1 s, generalized-alpha "
          f"(rho_inf = {sim.scenario.integrator.spectral_radius:g}):\n")
    print("| solver | model | wall per orbit (s) |")
    print("|---|---|---|")
    print(f"| ours | ANCF N = 20, consistent mass, Gauss-point gravity | {ours_s:.3f} |")
    print(f"| ours | Exudyn's chain (below), Green-Lagrange elements | {lumped_s:.3f} |")
    print(f"| Exudyn {sys.modules['exudyn'].__version__} | mass points, Hooke spring-dampers, "
          f"gravity as a symbolic spring to Earth's centre | {exudyn_s:.3f} |")
    print("\nExudyn's set-up: 21 mass points (our consistent mass's row sums), built-in "
          "spring-dampers E A / l_e and E A alpha / l_e (Hooke), and gravity on each point as a "
          "zero-length spring-damper from a ground marker at Earth's centre whose force law "
          "mu m / r^2 is a symbolic user function (exudyn.symbolic, evaluated in C++, no Python "
          "callback); the fast module (sys.exudynFast), the sparse solver, modified Newton, "
          "Exudyn's default Newton tolerances.")
    targets.append(Target("mechanics alone, Exudyn / ours (ratio)", exudyn_s / ours_s, "x",
                          LIMIT_EXUDYN_RATIO, at_least=True))

    # The physics check: the same lumped chain in both codes, against fine RK4 solutions.
    reference = own_orbit(lumped, start, "rk4", CHECK_RK4_STEP_S, period)[1:]
    _, *exudyn_rk = exudyn_orbit(sim, masses, 1, CHECK_RK4_STEP_S, "RK44", green_lagrange=True)
    _, *ancf_rk4 = own_orbit(mech, start, "rk4", CHECK_RK4_STEP_S, period)
    print(f"\nThe physics, one orbit: each final state against our RK4 on the lumped chain at "
          f"h = {CHECK_RK4_STEP_S} s (largest node distance; largest in the frame of the main "
          "satellite, i.e. the tether's shape; centre of mass; in-plane libration angle at the "
          "end):\n")
    print("| run | node (m) | shape (m) | centre of mass (m) | in-plane (deg) |")
    print("|---|---|---|---|---|")
    rows = [(f"Exudyn RK44, h = {CHECK_RK4_STEP_S} s, lumped chain with our Green-Lagrange "
             "element law", exudyn_rk),
            (f"ours RK4, h = {CHECK_RK4_STEP_S} s, ANCF (consistent mass)", ancf_rk4),
            ("ours generalized-alpha, h = 1 s, lumped chain", lumped_ga),
            ("ours generalized-alpha, h = 1 s, ANCF", (ours.pos_eci_m, ours.vel_eci_m_s)),
            ("Exudyn generalized-alpha, h = 1 s, lumped chain, Hooke (the timed run)",
             exudyn_ga)]
    for label, state in rows:
        node, shape, com, pitch = _distances(lumped, state, reference)
        print(f"| {label} | {node:.3g} | {shape:.3g} | {com:.3g} | {pitch:+.2e} |")
    node, shape, com, pitch = _distances(lumped, exudyn_ga, (ours.pos_eci_m, ours.vel_eci_m_s))
    print(f"\nExudyn's generalized-alpha against ours (ANCF), h = 1 s: nodes {node:.2f} m apart, "
          f"the centre of mass {com:.2f} m, the shape {shape:.4f} m, the in-plane angle "
          f"{pitch:+.2e} deg (amplitude 5 deg): the gap is the two schemes' orbit (phase) "
          "errors at h = 1 s, not the tether's physics.")


def run():
    targets = []
    rk4_s, rk4 = orbit_wall_s(ELECTRO, 3)
    ga_s, ga = orbit_wall_s(ELECTRO + GA, 5)
    start_s, start = orbit_wall_s(ELECTRO + GA + [AT_STEP_START], 5)
    print("One orbit, reference system, ANCF N = 20, 5 deg tilt, electrodynamics on:\n")
    print("| integrator | step (s) | steps | OML solves | wall per orbit (s) | us per step |")
    print("|---|---|---|---|---|---|")
    for label, wall, sim in (("rk4", rk4_s, rk4), ("generalized_alpha", ga_s, ga),
                             ("generalized_alpha, Lorentz force at the step's start", start_s,
                              start)):
        print(f"| {label} | {sim.max_step_s:.4g} | {sim.steps} | "
              f"{sim.electro_integrals()['updates']} | {wall:.3f} | "
              f"{wall / sim.steps * 1e6:.2f} |")
    stats = ga.newton_statistics()
    print(f"\ngeneralized_alpha: {stats['iterations'] / stats['steps']:.2f} Newton iterations "
          f"and {stats['factorizations'] / stats['steps']:.2f} factorizations per step, "
          f"{stats['halvings']} halvings")
    targets.append(Target("generalized_alpha vs RK4, one orbit with electrodynamics (ratio)",
                          rk4_s / ga_s, "x", LIMIT_RATIO, at_least=True))
    targets.append(Target("generalized_alpha, one orbit with electrodynamics, N = 20", ga_s, "s",
                          LIMIT_ORBIT_S))

    force_timing_table()
    mechanics_against_exudyn(targets)

    print("\ngeneralized_alpha with electrodynamics, one orbit, against N:\n")
    print("| N | steps | wall per orbit (s) |")
    print("|---|---|---|")
    walls = []
    for n in SCALING_N:
        wall, sim = orbit_wall_s(ELECTRO + GA + [f"tether.elements={n}"], 3)
        walls.append(wall)
        print(f"| {n} | {sim.steps} | {wall:.3f} |")
    slope = float(np.polyfit(np.log(SCALING_N), np.log(walls), 1)[0])
    print(f"\ncost per orbit ~ N^p, least squares in log-log over N = "
          f"{', '.join(map(str, SCALING_N))}: p = {slope:.3f}")
    targets.append(Target("generalized_alpha, one orbit with electrodynamics, N = 100",
                          walls[SCALING_N.index(100)], "s", LIMIT_N100_S))
    targets.append(Target("cost per orbit ~ N^p, fitted exponent p", slope, "", LIMIT_EXPONENT))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
