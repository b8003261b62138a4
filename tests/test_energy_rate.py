"""The energy-rate law in the dumbbell model, in closed loop in-process; the libration energy.

Oracles (all computed here, from the simulated node positions and velocities, independently of
edt_controller_ros.laws.libration):

- the libration Hamiltonian H of MODEL.md "Libration energy and energy-rate switching", written
  out below, checked as a conservation law with no Lorentz force (the Jacobi integral of a rigid
  rod in a circular orbit);
- the equilibrium tilt of a constant current, sin 2 theta_eq = 2 Q / (3 I n^2), with Q the
  generalised pitch moment of the nodal Lorentz forces the simulation applied and
  I = m_main m_sub / (m_main + m_sub) L^2;
- the uncontrolled run (switch open) for the oscillation the law must reduce.

The closed loop is the project's (edt_sim_ros.closed_loop: the contract's messages, converted and
assembled exactly as the controller node does); a wrapper around the law records the true state
at each command. Case 1 captured at the main satellite (libration 2.3 deg), the dumbbell, 1 s
control period, 3 orbits.
"""

import math

import numpy as np
import pytest

from edt_controller_ros.laws import AlwaysOnLaw, EnergyRateLaw, LibrationDamperLaw, PassiveLaw
from edt_sim_ros.loop.in_process import InProcessTransport
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

ORBITS = 3


def case1_dumbbell(*overrides):
    return load("case1", ["model=dumbbell", "capture.node=main", *overrides])


def masses_kg(sim):
    """End masses of the dumbbell as the simulation holds them (the capture included), kg."""
    return np.asarray(sim.mechanics.point_mass, dtype=float)


def cross(a, b):
    """a x b of two 3-vectors, or row by row of two (N, 3) arrays: np.cross's formula without
    its per-call overhead (ten times the arithmetic; called at every state of four 3-orbit runs)."""
    a0, a1, a2 = a.T
    b0, b1, b2 = b.T
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)).T


def libration_truth(pos, vel, masses):
    """Pitch, roll, their rates relative to LVLH, n and H of the line main -> sub.

    Returns
    -------
    dict
        theta, phi (rad), theta_dot, phi_dot (rad/s), n (rad/s), H (1/s^2), the line e and the
        LVLH frame R (columns r_hat, a_hat, h_hat), the centre of mass r_g.
    """
    r_g = masses @ pos / masses.sum()
    v_g = masses @ vel / masses.sum()
    h = cross(r_g, v_g)
    r_hat = r_g / np.linalg.norm(r_g)
    h_hat = h / np.linalg.norm(h)
    frame = np.column_stack((r_hat, cross(h_hat, r_hat), h_hat))
    omega_lvlh = h / np.dot(r_g, r_g)
    d, d_dot = pos[-1] - pos[0], vel[-1] - vel[0]
    length = np.linalg.norm(d)
    e = d / length
    e_dot = (d_dot - np.dot(e, d_dot) * e) / length
    c = frame.T @ e  # LVLH components of e and of its rate seen in LVLH
    c_dot = frame.T @ (e_dot - cross(omega_lvlh, e))
    theta = math.atan2(c[1], -c[0])
    theta_dot = (-c[0] * c_dot[1] + c[1] * c_dot[0]) / (c[0] ** 2 + c[1] ** 2)
    phi = math.asin(c[2])
    phi_dot = c_dot[2] / math.sqrt(1.0 - c[2] ** 2)
    n = np.linalg.norm(omega_lvlh)
    cp2 = math.cos(phi) ** 2
    energy = (0.5 * (theta_dot ** 2 * cp2 + phi_dot ** 2) + 0.5 * n ** 2 * math.sin(phi) ** 2
              + 1.5 * n ** 2 * (1.0 - math.cos(theta) ** 2 * cp2))
    return dict(theta=theta, phi=phi, theta_dot=theta_dot, phi_dot=phi_dot, n=n, H=energy, e=e,
                frame=frame, r_g=r_g)


def pitch_moment(truth, pos, nodal_force):
    """Q_theta = tau . (e x de/dtheta), N m: the generalised pitch moment of nodal forces."""
    theta, phi = truth["theta"], truth["phi"]
    de_dtheta = truth["frame"] @ np.array([math.cos(phi) * math.sin(theta),
                                           math.cos(phi) * math.cos(theta), 0.0])
    tau = cross(pos - truth["r_g"], nodal_force).sum(axis=0)
    return float(np.dot(tau, cross(truth["e"], de_dtheta)))


class Recorder:
    """Wraps a law; at each command records the true libration and the moment just applied."""

    def __init__(self, law, sim):
        self.law, self.sim = law, sim
        self.rows = []  # (t, theta, phi, H, n, commanded closed)
        self.q_applied = []  # Q of the force applied over each period, N m (aligned with rows)
        self._previous = None  # (truth, positions) at the previous command

    def command(self, state):
        sim = self.sim
        assert abs(state.time_s - sim.time_s) < 1e-6  # the state of this instant
        masses = masses_kg(sim)
        truth = libration_truth(sim.pos_eci_m, sim.vel_eci_m_s, masses)
        if self._previous is not None:  # the force applied since: computed at that state
            self.q_applied.append(pitch_moment(*self._previous, sim.applied_force_eci_n))
        self._previous = (truth, sim.pos_eci_m.copy())
        closed = self.law.command(state)
        self.rows.append((sim.time_s, truth["theta"], truth["phi"], truth["H"], truth["n"],
                          closed))
        return closed


def run_loop(law, orbits=ORBITS):
    sim = Simulation(case1_dumbbell())
    recorder = Recorder(law, sim)
    ClosedLoop(sim, InProcessTransport(recorder),
               LoopSettings(duration_s=math.floor(orbits * sim.orbital_period_s))).run()
    rows = np.array(recorder.rows[1:])  # from t = 1 s: the capture happens in the first period
    period = sim.orbital_period_s
    return dict(t=rows[:, 0], theta=rows[:, 1], phi=rows[:, 2], H=rows[:, 3], n=rows[:, 4],
                closed=rows[:, 5].astype(bool), q=np.array(recorder.q_applied),
                masses=masses_kg(sim), length=sim.scenario.tether.length_m, period=period)


def oscillation_deg_per_orbit(run):
    """Half the peak-to-peak of the pitch in each orbit, deg."""
    orbit = np.floor(run["t"] / run["period"]).astype(int)
    return [math.degrees(np.ptp(run["theta"][orbit == k])) / 2 for k in range(ORBITS)]


@pytest.fixture(scope="module")
def runs():
    passive = run_loop(PassiveLaw())
    masses = passive["masses"]  # after the capture
    inertia = masses.prod() / masses.sum() * passive["length"] ** 2  # I of the rigid dumbbell
    return dict(passive=passive, energy_rate=run_loop(EnergyRateLaw()),
                energy_rate_inertia=run_loop(EnergyRateLaw(inertia_kg_m2=inertia)),
                always_on=run_loop(AlwaysOnLaw()), inertia=inertia)


# --- the energy itself -------------------------------------------------------------------------

def test_libration_energy_is_conserved_without_lorentz_force():
    """H of MODEL.md is the Jacobi integral: with no Lorentz force, on a circular orbit, it stays
    within 0.5 % over two orbits (measured 0.26 %: the rod's gravity beyond the quadratic
    gravity-gradient term, O(L / r) = 1.5e-3; halving the step changes nothing, so it is not the
    integrator). Dropping the roll term 1/2 n^2 sin^2 phi breaks it by far more."""
    sim = Simulation(case1_dumbbell("capture.enabled=false", "electro.enabled=false",
                                    "initial.in_plane_offset_rad=0.04",
                                    "initial.out_of_plane_offset_rad=0.03"))
    masses = masses_kg(sim)
    energies, wrong = [], []
    for _ in range(int(2 * sim.orbital_period_s / 10.0)):
        truth = libration_truth(sim.pos_eci_m, sim.vel_eci_m_s, masses)
        energies.append(truth["H"])
        wrong.append(truth["H"] - 0.5 * truth["n"] ** 2 * math.sin(truth["phi"]) ** 2)
        sim.advance(10.0)
    energies, wrong = np.array(energies), np.array(wrong)
    assert np.ptp(energies) / energies[0] < 5e-3
    assert np.ptp(wrong) / wrong[0] > 0.1


# --- the law in charge -------------------------------------------------------------------------

def test_energy_never_rises_while_the_law_is_in_charge(runs):
    """With the held-period term (inertia given), H never rises above its running minimum by
    more than the amount H is not conserved on this orbit without any Lorentz force: the
    switch-open run's largest |H - H(1 s)| (about 1.9 % of H: the capture leaves the orbit with
    an eccentricity of about 2e-4, so the LVLH frame's rate varies; not an integrator error)."""
    tolerance = np.max(np.abs(runs["passive"]["H"] - runs["passive"]["H"][0]))
    energy = runs["energy_rate_inertia"]["H"]
    rise = energy - np.minimum.accumulate(energy)
    assert tolerance < 0.03 * energy[0]
    assert rise.max() <= tolerance, (rise.max() / energy[0], tolerance / energy[0])
    assert energy[-1] < energy[0]


def test_the_law_damps_the_pitch_oscillation_to_a_third_by_the_third_orbit(runs):
    uncontrolled = oscillation_deg_per_orbit(runs["passive"])
    controlled = oscillation_deg_per_orbit(runs["energy_rate"])
    assert min(uncontrolled) > 2.0  # the capture's 2.3 deg stays without current
    assert controlled[2] <= uncontrolled[2] / 3.0, (controlled, uncontrolled)
    assert 0.05 < runs["energy_rate"]["closed"].mean() < 0.5  # it switches, it is not always on


def test_the_default_law_decides_as_libration_damper():
    """With no dwell, floor or inertia, energy_rate is libration_damper plus bookkeeping."""
    sim = Simulation(case1_dumbbell())
    energy_rate, damper = EnergyRateLaw(), LibrationDamperLaw()
    decisions = []

    class Both:
        def command(self, state):
            decisions.append((energy_rate.command(state), damper.command(state)))
            return decisions[-1][0]

    ClosedLoop(sim, InProcessTransport(Both()), LoopSettings(duration_s=2000.0)).run()
    assert all(a == b for a, b in decisions) and any(a for a, _ in decisions)


def test_a_constant_current_centres_the_oscillation_on_theta_eq(runs):
    """Always closed: the mean pitch over 3 orbits equals the mean of theta_eq(t),
    sin 2 theta_eq = 2 Q / (3 I n^2), Q and I computed here. Tolerance 0.6 deg: a free oscillation
    of amplitude A (about 9 deg here) averaged over a window W moves the mean by at most
    2 A / (sqrt(3) n W) = 0.55 deg for W = 3 orbits."""
    run = runs["always_on"]
    q = run["q"]
    n = run["n"][:len(q)]
    theta_eq = 0.5 * np.arcsin(2.0 * q / (3.0 * runs["inertia"] * n ** 2))
    centre = math.degrees(run["theta"][:len(q)].mean())
    expected = math.degrees(theta_eq.mean())
    assert abs(expected) > 3.0  # far from the switch-open centre (0): the test can tell
    assert abs(centre - expected) < 0.6, (centre, expected)


# --- the paper's law is always-on ------------------------------------------------------------
class CheckedAlwaysOn:
    """Always closed; at every state records on_off's decision, F_l . v_G and F_l . v_rel,G."""

    def __init__(self, omega_e_rad_s):
        self.omega_e = np.array([0.0, 0.0, omega_e_rad_s])
        self.rows = []  # (on_off's command, F . v_G, F . v_rel, |F|, sin(omega_E x r_G, v_G))

    def command(self, state):
        from edt_controller_ros.laws import OnOffLaw
        force, r, v = state.f_lorentz_closed_eci_n, state.r_com_eci_m, state.v_com_eci_mps
        rotation = np.cross(self.omega_e, r)  # the co-rotating plasma's velocity at G
        sine = np.linalg.norm(np.cross(rotation, v)) / (np.linalg.norm(rotation)
                                                        * np.linalg.norm(v))
        self.rows.append((OnOffLaw().command(state), float(force @ v),
                          float(force @ (v - rotation)), float(np.linalg.norm(force)), sine))
        return True


def one_orbit_of(scenario):
    from edt_sim_ros.reproduce.driver import run_law
    law = CheckedAlwaysOn(scenario.earth.rotation_rate_rad_s)
    run = run_law(scenario, law, 2 * math.pi / 1.1195e-3)
    assert run.error == ""
    return run, np.array(law.rows)


GA = "integrator.method=generalized_alpha"


@pytest.mark.parametrize("name, overrides", [
    ("reference", ["model=dumbbell"]), ("reference", ["model=ancf", GA]),
    *[(case, [f"model={model}", "capture.node=main", *([GA] if model == "ancf" else [])])
      for case in ("case1", "case2", "case3") for model in ("dumbbell", "ancf")]])
def test_the_papers_law_is_always_on_and_why(name, overrides):
    """Oracle: the sign of the Lorentz power. For a straight tether F = I_av L e_t x B, so
    F . v_rel = -I_av L (v_rel x B) . e_t = -I_av L E_m < 0 whenever current flows (E_m > 0);
    and in an equatorial orbit omega_E x r_G lies along v_G (to the eccentricity), so
    F . v_G = F . v_rel / (1 - omega_E / n) has the same sign: on_off never opens. The
    reference system and each Case captured at the main satellite (the reading that does not
    tumble), one orbit, every 1 s state."""
    _, rows = one_orbit_of(load(name, ["electro.update_period_s=1", *overrides]))
    assert rows[:, 0].all()  # on_off closed at every state: its run is always-on's
    flowing = rows[:, 3] > 1e-6  # N: current flows (with E_m <= 0 the force is zero)
    assert flowing.all()
    assert (rows[:, 2] < 0.0).all() and (rows[:, 1] < 0.0).all()
    assert rows[:, 4].max() < 1e-2  # omega_E x r_G parallel to v_G


@pytest.mark.parametrize("name", ["case1", "case2", "case3"])
def test_the_papers_law_opens_only_on_a_tumbling_tether(name):
    """The Cases as shipped (captured at the sub-satellite) tumble; then the identity above
    fails: a spinning tether's own rotation adds to v_rel along it, E_m varies along s and
    is not that of G, and F . v_G turns positive at a few states (measured, dumbbell, one
    orbit: 8, 12, 16 of 5613), where on_off opens; with the current off (E_m <= 0) half the
    time the force is zero and on_off stays closed."""
    run, rows = one_orbit_of(load(name, ["model=dumbbell", "electro.update_period_s=1"]))
    assert np.degrees(run.angle_rad).max() > 90.0  # it tumbles
    opened = ~rows[:, 0].astype(bool)
    assert 0 < opened.sum() < 0.01 * rows.shape[0]
    assert (rows[opened, 1] > 0.0).all() and (rows[opened, 2] > 0.0).all()
