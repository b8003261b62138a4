"""The control laws against hand-built states, and the shared wrapper in a real ROS 2 graph.

Oracles: each law's definition (MODEL.md "Control law" for on_off; the docstrings of
edt_controller_ros.laws.libration_damper and .energy_rate for ours) evaluated on states whose
libration rate is known analytically (a rigidly rotating straight tether), MODEL.md's libration
energy of a tether at rest at a known tilt, and, for the wrapper, the value the law must give for
each synthetic state published by a test node.
"""

import ast
import math
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from edt_controller_ros import laws as laws_pkg
from edt_controller_ros.assembler import Offer, Part, StateAssembler
from edt_controller_ros.laws import (LAWS, AlwaysOnLaw, EnergyRateLaw, LibrationDamperLaw,
                                     OnOffLaw, PassiveLaw, make_law)
from edt_controller_ros.state import ControllerState

REPO = Path(__file__).resolve().parent.parent
PKG = REPO / "src" / "edt_controller_ros"
ROS_MODULES = {"rclpy", "edt_msgs_py", "std_msgs", "geometry_msgs", "nav_msgs", "rosgraph_msgs",
               "sensor_msgs", "rcl_interfaces",
               "visualization_msgs", "builtin_interfaces"}
HANG_S = 60.0  # bound on a wait for a node or an answer (a hang guard)
DOMAIN_ID = 71  # this file's ROS_DOMAIN_ID (71..79 are reserved for the controller tests)

MU = 6.673e-11 * 5.979e24  # MODEL.md constants, m^3/s^2
R_C = 6378.137e3 + 450e3 - 50.0  # centre of mass radius of the reference orbit, m
N_ORBIT = math.sqrt(MU / R_C**3)  # rad/s
LENGTH_M = 10e3
D_G_M = LENGTH_M * 50.0 / 10050.0  # main satellite -> centre of mass along the line (dumbbell), m


def make_state(force=(0.0, 0.0, 0.0), v_com=(0.0, 7600.0, 0.0), time_s=0.0, nodes=None,
               r_com=(R_C, 0.0, 0.0), libration=(0.0, 0.0, 0.0), current_a=math.nan,
               torque=(0.0, 0.0, 0.0)):
    nodes = np.array([[R_C + D_G_M, 0, 0], [R_C + D_G_M - LENGTH_M, 0, 0]]) if nodes is None \
        else nodes
    return ControllerState(stamp_ns=round(time_s * 1e9), time_s=time_s, r_nodes_eci_m=nodes,
                           r_com_eci_m=r_com, v_com_eci_mps=v_com, f_lorentz_closed_eci_n=force,
                           tau_lorentz_closed_eci_nm=torque, libration_in_plane_rad=libration[0],
                           libration_out_of_plane_rad=libration[1], libration_rad=libration[2],
                           current_a=current_a)


# --- the pure laws ----------------------------------------------------------------------------

def test_laws_import_no_ros():
    """The laws, the state and the assembler are pure (STYLE.md): no ROS import, static and live."""
    offenders = []
    src = PKG / "edt_controller_ros"
    for path in [*(src / "laws").glob("*.py"), src / "state.py", src / "assembler.py"]:
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in ROS_MODULES]
    assert not offenders
    code = ("import sys, edt_controller_ros.laws, edt_controller_ros.assembler; "
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(ROS_MODULES)!r}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize("force, v_com, closed", [
    ((-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), True),  # F . v < 0: drag, closed
    ((0.0, -0.2, 0.01), (0.0, 7600.0, 3.0), True),
    ((1.0, 0.0, 0.0), (0.0, 7600.0, 0.0), True),  # F . v = 0 exactly: the boundary is closed
    ((0.0, 0.0, 0.0), (0.0, 7600.0, 0.0), True),
    ((0.0, 1e-300, 0.0), (0.0, 7600.0, 0.0), False),  # the smallest positive power: open
    ((0.3, 0.4, 0.0), (1.0, 1.0, 0.0), False),
])
def test_on_off_closes_exactly_when_the_force_does_not_add_orbital_energy(force, v_com, closed):
    assert OnOffLaw().command(make_state(force, v_com)) is closed


def test_passive_and_always_on_ignore_the_state():
    rng = np.random.default_rng(7)
    for _ in range(20):
        state = make_state(rng.standard_normal(3), rng.standard_normal(3) * 7e3)
        assert PassiveLaw().command(state) is False
        assert AlwaysOnLaw().command(state) is True


def test_registry_and_console_scripts_agree():
    assert set(LAWS) == {"on_off", "passive", "always_on", "libration_damper", "energy_rate",
                         "libration_modulator"}
    assert isinstance(make_law("on_off"), OnOffLaw)
    assert all(isinstance(make_law(n), laws_pkg.ControlLaw) for n in LAWS)
    with pytest.raises(KeyError, match="known: on_off"):
        make_law("pid")
    tree = ast.parse((PKG / "setup.py").read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and any(k.arg == "entry_points" for k in n.keywords))
    scripts = ast.literal_eval(next(k.value for k in call.keywords if k.arg == "entry_points"))
    parsed = dict(s.replace(" ", "").split("=") for s in scripts["console_scripts"])
    assert set(parsed) - {"controller"} == set(LAWS)  # one per law, and the generic one
    import importlib
    for name, target in parsed.items():
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), target


def test_state_is_frozen_and_owns_read_only_arrays():
    force = np.array([1.0, 2.0, 3.0])
    state = make_state(force)
    force[0] = 99.0
    assert state.f_lorentz_closed_eci_n[0] == 1.0
    with pytest.raises(ValueError):
        state.f_lorentz_closed_eci_n[0] = 5.0
    with pytest.raises(AttributeError):
        state.time_s = 1.0
    with pytest.raises(ValueError, match="shape"):
        make_state(force=(1.0, 2.0))
    assert np.array_equal(state.r_sub_eci_m, state.r_nodes_eci_m[-1])


# --- libration_damper on a rigidly rotating straight tether -----------------------------------

def lvlh(t):
    """r_hat, a_hat, h_hat of G on the equatorial circular orbit at time t."""
    c, s = math.cos(N_ORBIT * t), math.sin(N_ORBIT * t)
    return np.array([c, s, 0.0]), np.array([-s, c, 0.0]), np.array([0.0, 0.0, 1.0])


def line_in_lvlh(pitch, roll):
    """Unit line main -> sub in (r, a, h) components: down the vertical, pitched and rolled."""
    return np.array([-math.cos(pitch) * math.cos(roll), math.sin(pitch) * math.cos(roll),
                     math.sin(roll)])


def tether_state(t, pitch0, pitch_rate, roll0, roll_rate, force, n_nodes=11):
    """Straight tether whose pitch and roll change at constant rates, G on a circular orbit.

    ``force`` is the closed-circuit total force, applied at the tether's midpoint for the
    published moment (any moment normal to the line would do: the laws only use the moment).
    Returns the state and the analytic libration rate omega_lib = e x (de/dt seen in LVLH).
    """
    r_hat, a_hat, h_hat = lvlh(t)
    frame = np.column_stack((r_hat, a_hat, h_hat))  # LVLH -> ECI
    pitch, roll = pitch0 + pitch_rate * t, roll0 + roll_rate * t
    e = frame @ line_in_lvlh(pitch, roll)
    de_lvlh = (np.array([math.sin(pitch) * math.cos(roll), math.cos(pitch) * math.cos(roll), 0.0])
               * pitch_rate
               + np.array([math.cos(pitch) * math.sin(roll), -math.sin(pitch) * math.sin(roll),
                           math.cos(roll)]) * roll_rate)
    omega_lib = np.cross(e, frame @ de_lvlh)
    r_com = R_C * r_hat
    s = np.linspace(0.0, LENGTH_M, n_nodes) - D_G_M  # arc length from G, main at -D_G
    nodes = r_com + s[:, None] * e
    torque = np.cross(0.5 * (nodes[0] + nodes[-1]) - r_com, force)
    state = make_state(force, R_C * N_ORBIT * a_hat, t, nodes, r_com, torque=torque)
    return state, omega_lib


def oracle_closed(state, omega_lib):
    """The definition: closed iff tau . omega_lib < 0, tau the published closed-circuit moment."""
    tau = state.tau_lorentz_closed_eci_nm
    power = float(np.dot(tau, omega_lib))
    scale = np.linalg.norm(tau) * np.linalg.norm(omega_lib)
    return power < 0.0, abs(power) / scale if scale else 0.0


def damper_decision(t1, dt, *args, law_class=LibrationDamperLaw):
    law = law_class()
    first, _ = tether_state(t1 - dt, *args)
    assert law.command(first) is False  # first state: open by definition (no rate known yet)
    second, omega_lib = tether_state(t1, *args)
    return law.command(second), second, omega_lib


@pytest.mark.parametrize("law_class", [LibrationDamperLaw, EnergyRateLaw])
def test_damper_in_plane_libration_matches_the_definition_exactly(law_class):
    """In-plane: the line turns about h at the constant rate n - pitch_rate: the mean rotation
    rate of the nodes is exact (to (d angle)^2 / 12); energy_rate's defaults decide the same."""
    rng = np.random.default_rng(11)
    decided = set()
    for _ in range(200):
        pitch0, pitch_rate = rng.uniform(-0.5, 0.5), rng.uniform(-2e-3, 2e-3)
        force = rng.standard_normal(3) * 0.5
        closed, state, omega_lib = damper_decision(rng.uniform(1.0, 6000.0), 1.0, pitch0,
                                                   pitch_rate, 0.0, 0.0, force,
                                                   law_class=law_class)
        expected, margin = oracle_closed(state, omega_lib)
        if margin > 1e-6:
            assert closed is expected
            decided.add(closed)
    assert decided == {True, False}


def test_damper_out_of_plane_and_mixed_libration_match_the_definition():
    """Roll and pitch+roll: the finite difference is first-order, so keep a 5 % margin."""
    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(300):
        pitch_rate = 0.0 if checked % 2 else rng.uniform(-2e-3, 2e-3)
        args = (rng.uniform(-0.4, 0.4), pitch_rate, rng.uniform(-0.3, 0.3),
                rng.uniform(-2e-3, 2e-3), rng.standard_normal(3) * 0.5)
        closed, state, omega_lib = damper_decision(rng.uniform(1.0, 6000.0), 1.0, *args)
        expected, margin = oracle_closed(state, omega_lib)
        if margin > 0.05:
            assert closed is expected, args
            checked += 1
    assert checked > 150


def test_damper_opposes_a_drag_torque_on_the_swing():
    """Drag-like force (against v_G) on the tether below G swings the sub-satellite backward:
    closed while it swings forward (pitch rising), open while it swings backward."""
    _, a_hat, _ = lvlh(100.0)
    drag = -0.2 * a_hat
    forward, _, _ = damper_decision(100.0, 1.0, 0.1, +1e-3, 0.0, 0.0, drag)
    backward, _, _ = damper_decision(100.0, 1.0, 0.1, -1e-3, 0.0, 0.0, drag)
    assert (forward, backward) == (True, False)


def test_damper_is_open_when_time_does_not_advance_and_then_restarts():
    law = LibrationDamperLaw()
    s0, _ = tether_state(10.0, 0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))
    assert law.command(s0) is False
    assert law.command(s0) is False  # same time: no rate, open, memory restarts
    law.reset()
    assert law.command(tether_state(11.0, 0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))[0]) is False


# --- energy_rate: the energy, the dwell, the floor, the held period ----------------------------

def energy_rate_after(law, t1, *args):
    """Feed ``law`` the states at t1 - 1 and t1 of tether_state(*args); its second answer."""
    law.command(tether_state(t1 - 1.0, *args)[0])
    return law.command(tether_state(t1, *args)[0])


@pytest.mark.parametrize("pitch, pitch_rate, roll", [(0.3, 0.0, 0.0), (-0.2, 0.0, 0.25),
                                                      (0.1, 1.5e-3, 0.0), (0.0, -8e-4, 0.0)])
def test_energy_rate_estimates_the_libration_energy_of_model_md(pitch, pitch_rate, roll):
    """MODEL.md's H for a straight tether at a known pitch, roll and (in-plane) pitch rate."""
    law = EnergyRateLaw()
    t1 = 500.0
    energy_rate_after(law, t1, pitch, pitch_rate, roll, 0.0, (0.0, 0.1, 0.0))
    est = law.last_estimate
    theta = pitch + pitch_rate * t1
    assert est.theta_rad == pytest.approx(theta, abs=1e-9)
    assert est.phi_rad == pytest.approx(roll, abs=1e-9)
    assert est.n_rad_s == pytest.approx(N_ORBIT, rel=1e-12)
    assert est.theta_dot_rad_s == pytest.approx(pitch_rate, abs=1e-9)
    assert abs(est.phi_dot_rad_s) < 1e-9
    n2 = N_ORBIT ** 2
    expected = (0.5 * pitch_rate ** 2 * math.cos(roll) ** 2 + 0.5 * n2 * math.sin(roll) ** 2
                + 1.5 * n2 * (1.0 - math.cos(theta) ** 2 * math.cos(roll) ** 2))
    assert est.energy_s2 == pytest.approx(expected, rel=1e-6)


def test_energy_rate_dwell_holds_each_switch_change():
    """sigma alternates sign every second; with a 5 s dwell the switch changes at most every 5 s,
    and follows sigma again once the dwell has passed."""
    law, free = EnergyRateLaw(dwell_s=5.0), EnergyRateLaw()
    drag = 0.2 * np.array([0.0, -1.0, 0.0])
    answers, wanted = [], []
    for k in range(40):
        force = drag if k % 2 else -drag
        state = tether_state(100.0 + k, 0.1, 1e-3, 0.0, 0.0, force)[0]
        answers.append(law.command(state))
        wanted.append(free.command(state))
    changes = [k for k in range(1, 40) if answers[k] != answers[k - 1]]
    assert len(changes) >= 5 and min(np.diff(changes)) >= 5
    assert all(answers[k] == wanted[k] for k in changes)  # a change goes where sigma says
    assert wanted[1:] != answers[1:]


def test_energy_rate_floor_keeps_the_circuit_closed_below_it():
    """Below the floor the circuit stays closed even while the moment adds energy (sigma > 0)."""
    args = (0.05, 1e-4, 0.0, 0.0, (0.0, 0.2, 0.0))  # a thrust-like force on the forward swing
    assert energy_rate_after(EnergyRateLaw(), 300.0, *args) is False
    law = EnergyRateLaw(energy_floor_s2=1.0)
    assert energy_rate_after(law, 300.0, *args) is True
    assert law.last_estimate.power_w > 0.0
    low = EnergyRateLaw(energy_floor_s2=law.last_estimate.energy_s2 * 0.5)
    assert energy_rate_after(low, 300.0, *args) is False


def test_energy_rate_held_period_term_opens_when_the_kick_outweighs_sigma():
    """With an inertia, closed only if sigma + |tau_perp|^2 dt / (2 I) < 0."""
    args = (0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))
    plain = EnergyRateLaw()
    assert energy_rate_after(plain, 200.0, *args) is True
    est = plain.last_estimate
    state = tether_state(200.0, *args)[0]
    tau = state.tau_lorentz_closed_eci_nm
    kick = float(np.dot(tau, tau)) / 2.0  # |tau_perp|^2 dt / 2 with dt = 1 s (tau normal to e)
    big, small = kick / (-est.power_w) * 2.0, kick / (-est.power_w) * 0.5  # I above, below
    assert energy_rate_after(EnergyRateLaw(inertia_kg_m2=small), 200.0, *args) is False
    law = EnergyRateLaw(inertia_kg_m2=big)
    assert energy_rate_after(law, 200.0, *args) is True
    assert law.last_estimate.held_power_w == pytest.approx(est.power_w + kick / big, rel=1e-9)


@pytest.mark.parametrize("options", [dict(dwell_s=-1.0), dict(dwell_s=math.inf),
                                     dict(energy_floor_s2=math.nan), dict(inertia_kg_m2=0.0),
                                     dict(inertia_kg_m2=-5.0)])
def test_energy_rate_rejects_bad_options(options):
    with pytest.raises(ValueError, match=next(iter(options))):
        EnergyRateLaw(**options)


def test_energy_rate_first_state_and_stalled_time_are_open_and_restart():
    law = EnergyRateLaw(energy_floor_s2=1.0)  # would be closed whenever it acts
    s0 = tether_state(10.0, 0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))[0]
    assert law.command(s0) is False and law.last_estimate is None
    assert law.command(s0) is False  # same time: no rate, open, memory restarts
    assert law.command(tether_state(11.0, 0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))[0]) is True
    law.reset()
    assert law.command(tether_state(12.0, 0.1, 1e-3, 0.0, 0.0, (0.0, -0.2, 0.0))[0]) is False


# --- the assembler (the wrapper's logic, no ROS) ----------------------------------------------

def parts_of(state_value=0.0):
    return {Part.NODES: np.zeros((2, 3)) + [[1.0, 0, 0], [2.0, 0, 0]],
            Part.COM: (np.ones(3), np.full(3, state_value)),
            Part.LORENTZ_FORCE: np.full(3, -1.0), Part.LORENTZ_TORQUE: np.full(3, 0.5),
            Part.CURRENT: 1.25 * state_value, Part.LIBRATION: (0.1, 0.2, 0.3)}


def test_assembler_completes_each_stamp_once_in_any_arrival_order():
    asm = StateAssembler()
    a, b = parts_of(1.0), parts_of(2.0)
    queues = {p: [(p, 10, a[p]), (p, 20, b[p])] for p in Part}  # each topic in stamp order
    rng, order = random.Random(3), []
    while queues:  # a random interleaving of the topics
        part = rng.choice(sorted(queues, key=lambda q: q.value))
        order.append(queues[part].pop(0))
        if not queues[part]:
            del queues[part]
    done = [state for outcome, state in (asm.offer(*item) for item in order) if state]
    assert [s.stamp_ns for s in done] == [10, 20]
    assert done[0].time_s == 10e-9
    assert (done[0].current_a, done[1].current_a) == (1.25, 2.5)  # each its own stamp's current
    assert np.array_equal(done[1].v_com_eci_mps, np.full(3, 2.0))
    for p in Part:  # a repeated topic never answers twice
        assert asm.offer(p, 20, b[p]) == (Offer.STALE, None)
    assert np.array_equal(done[1].tau_lorentz_closed_eci_nm, np.full(3, 0.5))
    assert asm.completed == 2 and asm.stale == len(Part) and asm.runs == 1


def test_assembler_drops_older_incomplete_stamps_and_duplicates():
    asm = StateAssembler(max_pending=2)
    p = parts_of()
    assert asm.offer(Part.NODES, 5, p[Part.NODES])[0] is Offer.STORED
    assert asm.offer(Part.NODES, 5, p[Part.NODES])[0] is Offer.DUPLICATE
    outcomes = [asm.offer(part, 7, p[part])[0] for part in Part]
    assert outcomes[-1] is Offer.COMPLETED and asm.incomplete_dropped == 1
    for stamp in (8, 9, 10):
        asm.offer(Part.COM, stamp, p[Part.COM])
    assert asm.incomplete_dropped == 2  # beyond max_pending the oldest goes
    assert asm.offer(Part.NODES, 7, p[Part.NODES])[0] is Offer.STALE


class Answering:
    """A law that answers ``value`` whatever the state."""

    def __init__(self, value):
        self.value = value

    def command(self, state):
        return self.value


def test_a_law_answers_a_bool_or_a_fraction_and_nothing_else():
    from edt_controller_ros.decide import decide

    assert decide(OnOffLaw(), make_state()) == 1.0 and decide(PassiveLaw(), make_state()) == 0.0
    assert decide(Answering(np.bool_(True)), make_state()) == 1.0
    assert decide(Answering(0.25), make_state()) == 0.25  # a float32 exactly
    assert decide(Answering(0.1), make_state()) == float(np.float32(0.1))  # as Joy's axes carry it
    assert decide(Answering(1), make_state()) == 1.0
    with pytest.raises(TypeError, match=r"Answering.command must return a bool or a number in "
                                        r"\[0, 1\], got str: 'yes'"):
        decide(Answering("yes"), make_state())
    for bad in (1.5, -0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match="Answering.command must return"):
            decide(Answering(bad), make_state())


def test_the_documented_example_law_decides_as_its_docstring_says():
    """examples/calm_on_off.py (the node's docstring and the README point to it) is a real law:
    closed while the force drags and the libration is within its parameter, open otherwise."""
    import edt_controller_ros.node as wrapper
    from edt_controller_ros.plugins import build_law

    assert "examples/calm_on_off.py:CalmOnOff" in wrapper.__doc__
    law = build_law(f"{REPO / 'examples' / 'calm_on_off.py'}:CalmOnOff",
                    ["max_libration_deg=30"])
    calm, tumbling = (0.1, 0.0, 0.1), (0.9, 0.0, 0.9)  # rad: 5.7 and 51.6 deg
    assert decide_of(law, make_state((0.0, -0.1, 0.0), libration=calm)) == 1.0
    assert decide_of(law, make_state((0.0, -0.1, 0.0), libration=tumbling)) == 0.0
    assert decide_of(law, make_state((0.0, 0.1, 0.0), libration=calm)) == 0.0


def decide_of(law, state):
    from edt_controller_ros.decide import decide

    return decide(law, state)


# --- one process test: the on_off wrapper in a real graph -------------------------------------

@pytest.mark.graph
def test_on_off_node_answers_each_state_exactly_once(monkeypatch):
    """Start `on_off` as a process, publish synthetic states, expect one right command each."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from edt_msgs_py import convert
    from edt_msgs_py.topics import (COM, CONTROLLER_STATE_TOPICS, CURRENT_CMD, LIBRATION,
                                    LORENTZ_FORCE, LORENTZ_TORQUE, TETHER_CURRENT, TETHER_NODES)

    monkeypatch.setenv("ROS_DOMAIN_ID", str(DOMAIN_ID))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    proc = subprocess.Popen([sys.executable, "-m", "edt_controller_ros.cli", "on_off"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("test_sim", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    commands = []
    try:
        pubs = {t.name: node.create_publisher(t.msg_type, t.name, t.qos)
                for t in CONTROLLER_STATE_TOPICS}
        node.create_subscription(CURRENT_CMD.msg_type, CURRENT_CMD.name,
                                 lambda msg: commands.append(convert.command_from_joy(msg)),
                                 CURRENT_CMD.qos)

        def spin_until(predicate, timeout_s):
            deadline = time.monotonic() + timeout_s
            while not predicate() and time.monotonic() < deadline:
                assert proc.poll() is None, proc.communicate()[1]
                executor.spin_once(timeout_sec=0.02)
            return predicate()

        # hang guards only (the waits end on the event): generous, a loaded 2-core machine may
        # take tens of seconds to start a Python process that imports rclpy
        connected = spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values())
                               and node.count_publishers(CURRENT_CMD.name) >= 1, HANG_S)
        assert connected, f"the on_off node did not connect within {HANG_S} s"

        def publish_state(ns, force, order=None):
            stamp = convert.stamp_from_ns(ns)
            msgs = {TETHER_NODES.name: convert.pose_array([[R_C + 50, 0, 0], [R_C - 9950, 0, 0]],
                                                          stamp),
                    COM.name: convert.odometry((R_C, 0, 0), (0, 7600.0, 0), stamp),
                    LORENTZ_FORCE.name: convert.vector3_stamped(force, stamp),
                    LORENTZ_TORQUE.name: convert.vector3_stamped((0.0, 0.0, 1.0), stamp),
                    TETHER_CURRENT.name: convert.tether_current(0.5, stamp),
                    LIBRATION.name: convert.libration(0.01, 0.0, 0.01, stamp)}
            for name in order or msgs:
                pubs[name].publish(msgs[name])

        # (stamp ns, Lorentz force N, the law's answer: closed iff F . v_G <= 0, v_G = 7600 y)
        states = [(1_000_000_000, (0.0, -0.2, 0.0), True), (2_000_000_000, (0.0, 0.2, 0.0), False),
                  (3_000_000_000, (0.3, 0.0, 0.0), True), (4_000_000_000, (0.0, 1e-6, 0.1), False)]
        reverse = [LIBRATION.name, TETHER_CURRENT.name, LORENTZ_TORQUE.name, LORENTZ_FORCE.name,
                   COM.name, TETHER_NODES.name]
        for k, (ns, force, _) in enumerate(states):
            publish_state(ns, force, reverse if k % 2 else None)
            assert spin_until(lambda: len(commands) == k + 1, HANG_S), f"no answer to state {k}"
        publish_state(*states[-1][:2])  # the last state again: no second answer
        spin_until(lambda: len(commands) > len(states), 0.5)
        publish_state(500_000_000, (0.0, -0.2, 0.0))  # older than answered: a new run, answered
        publish_state(5_000_000_000, (0.0, -1.0, 0.0))
        assert spin_until(lambda: len(commands) > len(states) + 1, HANG_S)
        spin_until(lambda: False, 0.2)  # anything extra would arrive now
        # each command carries the stamp of the state it answers
        assert commands == [(ns, closed) for ns, _, closed in states] + [
            (500_000_000, True), (5_000_000_000, True)]
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            _, stderr = proc.communicate(timeout=5.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, stderr = proc.communicate()
    assert proc.returncode == 0, stderr  # the Jazzy shutdown pattern exits cleanly on SIGINT
