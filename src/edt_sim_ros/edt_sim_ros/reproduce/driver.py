"""One run of a control law on a Simulation, in process: the study's single entry point.

:func:`run_law` is the only place the studies of :mod:`edt_sim_ros.reproduce.price` run a law
on the simulation; pointed at another loop (the ROS-free closed loop), everything above it
stays. It calls the law once per control period with the state the controller node would
assemble from the sim's published messages (``nodes/state_messages.py``: the closed circuit's
force and moment evaluated at the state, the libration angles, the centre of mass, the current
flowing), sets ``Simulation.switch_fraction`` to the law's answer (a bool: 0 or 1; a float:
the fraction, PWM within the period) and advances one period.

It samples the run every ``sample_period_s`` into :class:`LawRun`, with the libration of the
chord main -> sub-satellite computed from the nodes' positions AND velocities
(:func:`chord_libration`), independently of any law's own estimate.
"""

import math
from typing import NamedTuple

import numpy as np

from edt_controller_ros.state import ControllerState
from edt_sim_ros.analysis.metrics import orbital_rate_rad_s
from edt_sim_ros.core.orbit_record import libration_energy_s2
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.simulation import Simulation

_TIME_EPS_S = 1e-9


class LawRun(NamedTuple):
    """Samples of one run (K samples, the first at the start), SI units, ECI."""

    t_s: np.ndarray  #: (K,) time, s
    r_com_eci_m: np.ndarray  #: (K, 3) centre of mass position, m
    v_com_eci_mps: np.ndarray  #: (K, 3) its velocity, m/s
    angle_rad: np.ndarray  #: (K,) the paper's angle from the vertical, rad
    pitch_rad: np.ndarray  #: (K,) pitch of the chord in G's LVLH frame, rad
    roll_rad: np.ndarray  #: (K,) roll of the chord, rad
    energy_s2: np.ndarray  #: (K,) H of the chord (:func:`chord_libration`), 1/s^2
    duty: np.ndarray  #: (K,) mean switch fraction since the previous sample (0 at the first)
    r_ends_eci_m: np.ndarray  #: (K, 2, 3) main and sub-satellite positions, m
    v_ends_eci_mps: np.ndarray  #: (K, 2, 3) their velocities, m/s
    error: str  #: the SimulationError's message if the run stopped early, else ""


def chord_libration(r_com_eci_m, v_com_eci_mps, r_main_eci_m, v_main_eci_mps, r_sub_eci_m,
                    v_sub_eci_mps):
    """Pitch, roll, their rates relative to LVLH and H of the chord main -> sub-satellite.

    e = d/|d|, d = r_sub - r_main; de/dt = (d_dot - e (e . d_dot)) / |d|; relative to the LVLH
    frame of G, which turns at n h_hat = r_G x v_G / |r_G|^2: de/dt - (n h_hat) x e. In LVLH
    components (r, a, h), e = (-cos phi cos theta, cos phi sin theta, sin phi) (MODEL.md
    "Libration angle"), so phi_dot = e_h' / cos phi and theta_dot = (cos theta e_a' +
    sin theta e_r') / cos phi; H by :func:`~edt_sim_ros.core.orbit_record.libration_energy_s2`.

    Parameters
    ----------
    r_com_eci_m, v_com_eci_mps : ndarray (3,)
        Centre of mass, m, m/s.
    r_main_eci_m, v_main_eci_mps, r_sub_eci_m, v_sub_eci_mps : ndarray (3,)
        The end nodes, m, m/s.

    Returns
    -------
    tuple of float
        (theta, phi, theta_dot, phi_dot, H): rad, rad, rad/s, rad/s, 1/s^2.
    """
    d = r_sub_eci_m - r_main_eci_m
    d_dot = v_sub_eci_mps - v_main_eci_mps
    length = float(np.linalg.norm(d))
    e = d / length
    e_dot = (d_dot - e * float(np.dot(e, d_dot))) / length
    h = np.cross(r_com_eci_m, v_com_eci_mps)
    frame_rate = h / float(np.dot(r_com_eci_m, r_com_eci_m))
    e_dot_rel = e_dot - np.cross(frame_rate, e)
    r_hat = r_com_eci_m / np.linalg.norm(r_com_eci_m)
    h_hat = h / np.linalg.norm(h)
    a_hat = np.cross(h_hat, r_hat)
    phi = math.asin(min(1.0, max(-1.0, float(np.dot(e, h_hat)))))
    theta = math.atan2(float(np.dot(e, a_hat)), -float(np.dot(e, r_hat)))
    cp = math.cos(phi)
    phi_dot = float(np.dot(e_dot_rel, h_hat)) / cp
    theta_dot = (math.cos(theta) * float(np.dot(e_dot_rel, a_hat))
                 + math.sin(theta) * float(np.dot(e_dot_rel, r_hat))) / cp
    n = float(orbital_rate_rad_s(r_com_eci_m, v_com_eci_mps))
    return theta, phi, theta_dot, phi_dot, float(libration_energy_s2(theta, phi, theta_dot,
                                                                     phi_dot, n))


def controller_state(sim):
    """The :class:`ControllerState` of the sim's present state, as the controller node sees it.

    One closed-circuit evaluation (:meth:`Simulation.closed_lorentz_now_eci`), as the sim's
    published state makes.
    """
    in_plane, out_of_plane, angle = sim.libration_angles()
    r_com, v_com = sim.center_of_mass()
    lorentz = sim.closed_lorentz_now_eci()
    return ControllerState(round(sim.time_s * 1e9), sim.time_s, sim.pos_eci_m, r_com, v_com,
                           lorentz.force_eci_n, lorentz.moment_eci_nm, in_plane, out_of_plane,
                           angle, sim.current_a)


def run_law(scenario, law, duration_s, control_period_s=1.0, sample_period_s=10.0):
    """Run ``law`` on a new Simulation of ``scenario`` for ``duration_s``; the samples.

    Parameters
    ----------
    scenario : Scenario
    law : object with ``command(state) -> bool or float``
        Called once per control period (a float is the fraction of the current, in [0, 1]).
    duration_s : float
        Simulated time, s.
    control_period_s : float
        Time between two commands, s (> 0).
    sample_period_s : float
        Time between two samples, s: a multiple of the control period.

    Returns
    -------
    LawRun
        A run stopped by a SimulationError keeps its samples up to there and the message.
    """
    sim = Simulation(scenario)
    per_sample = max(1, round(sample_period_s / control_period_s))
    rows, on_s, error = [], 0.0, ""

    def sample(duty):
        r_com, v_com = sim.center_of_mass()
        pos, vel = sim.pos_eci_m, sim.vel_eci_m_s
        theta, phi, _, _, energy = chord_libration(r_com, v_com, pos[0], vel[0], pos[-1],
                                                   vel[-1])
        rows.append((sim.time_s, *r_com, *v_com, sim.libration_angles().paper_rad, theta, phi,
                     energy, duty, *pos[0], *pos[-1], *vel[0], *vel[-1]))

    sample(0.0)
    end = duration_s
    k = 0
    try:
        while sim.time_s < end - _TIME_EPS_S:
            u = float(law.command(controller_state(sim)))
            sim.switch_fraction = u
            step = min(control_period_s, end - sim.time_s)
            sim.advance(step)
            on_s += u * step
            k += 1
            if k % per_sample == 0 or sim.time_s >= end - _TIME_EPS_S:
                sample(on_s / (sim.time_s - rows[-1][0]))
                on_s = 0.0
    except SimulationError as stop:
        error = str(stop)
    a = np.array(rows)
    return LawRun(a[:, 0], a[:, 1:4], a[:, 4:7], a[:, 7], a[:, 8], a[:, 9], a[:, 10], a[:, 11],
                  a[:, 12:18].reshape(-1, 2, 3), a[:, 18:24].reshape(-1, 2, 3), error)
