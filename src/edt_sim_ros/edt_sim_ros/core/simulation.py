"""One simulation: the model built from a scenario, its state, and stepping with events.

:class:`Simulation` is what the command line and the ROS sim node drive.  ``nodal_force_eci_n``
is the hook for external generalised nodal forces: an (n_nodes, 3) array in N, ECI, held
constant through each RK4 step.  With ``electro.enabled`` the closed-circuit Lorentz force is
recomputed inside the numba loop (:mod:`edt_sim_ros.core.coupling`) and applied on top of the
hook while the switch is closed.

A modulated current: :attr:`Simulation.switch_fraction` u in [0, 1] is realised as pulse-width
modulation of the switch within each :meth:`Simulation.advance` call (one control period of the
loop): closed for the first part of the interval, open for the rest.  Why PWM and not a series
resistance (the other realisation; the emitter impedance Z_T of Phi(L) = -(V_CC + Z_T I(L)),
MODEL.md "EMF, current and Lorentz force", is one):

* the mean current and force are u times the closed circuit's (to one step's pulse and to the
  variation of the held force within the period), so the libration power a law plans with is
  u sigma (MODEL.md "Libration energy"): linear in u, with the closed circuit's moment, whose
  direction and lever arm it keeps;
* a resistance R gives a current profile I(s; R) of another shape (the bare segment collects
  less near the cathode), so the mean current is a nonlinear, state-dependent function of R: a
  fraction would need a root find on R per period on top of the OML solve, and the resistance
  turns I^2 R into heat on board, which a switch does not;
* the hardware is the switch the paper already has.

The pulses fall on the integrator's step grid (an interval of m equal steps is closed for its
first floor(u m + c) steps; c, the rounding owed, carries to the next interval: first-order
sigma-delta modulation). Cutting a step instead would change the step length, and
generalized-alpha's algorithmic acceleration belongs to the step length it was made with
(measured: pieces of u and 1 - u of a 1 s step made the ANCF of Case 1 blow up, an element
strained beyond 5 %, within 730 s). Error-controlled generalized-alpha
(``integrator.step_control: adaptive``) keeps this grid: its variable steps subdivide each
whole step of ``max_step_s`` (:func:`edt_sim_ros.core.generalized_alpha.ga_advance`), so the
pulses are whole steps of ``max_step_s`` and the closed time is the integral of u to within
one of them. With RK4 on the ANCF (steps of milliseconds) this is PWM
within the control period; with 1 s steps (generalized-alpha, the dumbbell) and a 1 s control
period the pulses are whole periods, at a mean rate u per period. Pulses of 1 s are ~450 times
shorter than the ANCF's first string mode (~450 s) and ~3000 times shorter than the pitch
libration (2 pi / (sqrt(3) n) ~ 3240 s); the pattern of a constant u repeats every ~1/u periods
(u = 0.05: 20 s), far from both while u >= 0.01 (100 s); a u below ~0.002 would pulse at the
string mode's period.
"""

import math
from typing import NamedTuple

import numba
import numpy as np

from edt_sim_ros.core import atmosphere as atm
from edt_sim_ros.core import coupling as cp
from edt_sim_ros.core import generalized_alpha as ga
from edt_sim_ros.core import guards
from edt_sim_ros.core import sampling
from edt_sim_ros.core.capture import apply_capture, debris_velocity
from edt_sim_ros.core.diagnostics import (LibrationAngles, angular_momentum, center_of_mass,
                                          center_of_mass_and_libration, libration_angles,
                                          linear_momentum, moment_about_center_of_mass, tensions,
                                          total_energy)
from edt_sim_ros.core.electrodynamics import build_electrodynamics, closed_circuit_force
from edt_sim_ros.core.electrodynamics import workspace as ed_workspace
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.frames import gmst_rad, parse_epoch
from edt_sim_ros.core.initial_state import initial_state
from edt_sim_ros.core.jit import entry_point
from edt_sim_ros.core.mechanics import build_ancf, build_dumbbell, j2_factor
from edt_sim_ros.core.oml import OmlStatus, raise_for_status
from edt_sim_ros.core.scenario_loader import ancf_stable_step_s
from edt_sim_ros.core.stepping import propagate, stepper

_TIME_TOLERANCE_S = 1e-9
_OML_OK = OmlStatus.OK.value


class ClosedLorentz(NamedTuple):
    """The closed circuit's load now (:meth:`Simulation.closed_lorentz_now_eci`)."""

    force_eci_n: np.ndarray  #: (3,) total closed-circuit Lorentz force F_l, N, ECI
    moment_eci_nm: np.ndarray  #: (3,) its moment about the centre of mass, N m, ECI


def section(tether):
    """(area A in m^2, perimeter p in m) of the tether's cross-section (``tether.cross_section``):
    a round wire pi d^2 / 4 and pi d, a tape w t and 2 (w + t)."""
    if tether.cross_section == "tape":
        return tether.width_m * tether.thickness_m, 2.0 * (tether.width_m + tether.thickness_m)
    return math.pi * tether.diameter_m ** 2 / 4, math.pi * tether.diameter_m


def build_mechanics(scenario):
    """The :class:`~edt_sim_ros.core.mechanics.Mechanics` record of a scenario's model."""
    tether = scenario.tether
    mu = scenario.earth.mu_m3_s2
    j2 = (j2_factor(mu, scenario.gravity.j2_coefficient, scenario.earth.equatorial_radius_m)
          if scenario.gravity.j2 else 0.0)
    if scenario.model == "dumbbell":
        return build_dumbbell(mu, scenario.main.mass_kg, scenario.sub.mass_kg, tether.length_m,
                              scenario.integrator.constraint_rate_rad_s, j2)
    area, _ = section(tether)
    point_mass = np.zeros(tether.elements + 1)
    point_mass[0] = scenario.main.mass_kg
    point_mass[-1] = scenario.sub.mass_kg
    stiffness = tether.youngs_modulus_pa * area
    return build_ancf(mu, point_mass, tether.length_m, tether.elements, stiffness,
                      stiffness * tether.damping_s, tether.density_kg_m3 * area, tether.slack,
                      tether.gauss_points, j2)


def build_electro(scenario, mechanics):
    """The :class:`~edt_sim_ros.core.electrodynamics.Electrodynamics` record of a scenario."""
    electro = scenario.electro
    area, perimeter = section(scenario.tether)
    round_wire = scenario.tether.cross_section == "round"
    return build_electrodynamics(
        mechanics.kind, scenario.tether.diameter_m if round_wire else perimeter / math.pi,
        epoch=electro.epoch,
        conductivity_s_m=electro.conductivity_s_m,
        electron_density_m3=electro.electron_density_m3, ion_mass_kg=electro.ion_mass_kg,
        cathode_drop_v=electro.cathode_drop_v,
        emitter_impedance_ohm=electro.emitter_impedance_ohm, oml_steps=electro.oml_steps,
        field_model=electro.field_model, dumbbell_load=electro.dumbbell_load,
        earth_rotation_rad_s=scenario.earth.rotation_rate_rad_s,
        where="electro", field_generation=scenario.field.model,
        area_m2=None if round_wire else area, plasma=scenario.environment.plasma,
        f107_sfu=scenario.environment.f107_sfu,
        plasma_update_period_s=scenario.environment.update_period_s)


def build_atmosphere(scenario):
    """The :class:`~edt_sim_ros.core.atmosphere.Atmosphere` of a scenario (drag), or None."""
    env = scenario.environment
    if env.atmosphere == "none":
        return None
    epoch = parse_epoch(scenario.electro.epoch, "electro.epoch")
    grid, axes = atm.no_atmosphere().log_density, atm.no_atmosphere().axes
    if env.atmosphere == "msis":
        grid, axes = atm.build_msis_grid(epoch, env.f107_sfu, env.f107a_sfu, env.ap)
    _, perimeter = section(scenario.tether)
    return atm.Atmosphere(
        model=atm.ATMOSPHERES[env.atmosphere],
        body_drag_area_m2=np.array([scenario.main.drag_coefficient * scenario.main.drag_area_m2,
                                    scenario.sub.drag_coefficient * scenario.sub.drag_area_m2]),
        tether_drag_width_m=scenario.tether.drag_coefficient * perimeter / math.pi,
        earth_rotation_rad_s=scenario.earth.rotation_rate_rad_s,
        earth_radius_m=scenario.earth.equatorial_radius_m,
        reference_density_kg_m3=env.exponential_density_kg_m3,
        reference_altitude_m=env.exponential_altitude_m,
        scale_height_m=env.exponential_scale_height_m, gmst_epoch_rad=gmst_rad(epoch),
        epoch_ut_h=(epoch.hour * 3600 + epoch.minute * 60 + epoch.second
                    + epoch.microsecond * 1e-6) / 3600.0,
        log_density=grid, axes=axes, update_period_s=env.update_period_s)


def max_step_s(scenario):
    """Largest step the integrator takes, s: the scenario's, or the automatic one.

    ANCF with RK4: a fraction of RK4's stability limit for the stiffest element; its highest
    angular frequency with the consistent mass is sqrt(12 E / rho) / l_e, an upper bound of the
    assembled tether's (end masses only lower it), with Kelvin-Voigt damping alpha.
    ANCF with generalized_alpha: ``integrator.generalized_alpha_step_s`` (no stability limit;
    the README's accuracy study; with ``integrator.step_control: adaptive`` the whole step that
    the error-controlled steps subdivide).  Dumbbell: ``integrator.dumbbell_step_s``.
    """
    integrator = scenario.integrator
    if integrator.step_s > 0:
        return integrator.step_s
    if scenario.model == "dumbbell":
        return integrator.dumbbell_step_s
    if integrator.method == "generalized_alpha":
        return integrator.generalized_alpha_step_s
    return ancf_stable_step_s(scenario.tether) * integrator.stability_fraction


def integrator_method(scenario):
    """The integrator a scenario's run uses: ``integrator.method``, but always ``rk4`` for the
    dumbbell (its rod constraint has no stiffness limit: RK4 at 1 s is already far below the
    speed targets, README "Generalized-alpha")."""
    return "rk4" if scenario.model == "dumbbell" else scenario.integrator.method


class Simulation:
    """State and stepping of one scenario.

    Attributes
    ----------
    nodal_force_eci_n : ndarray, shape (n_nodes, 3)
        External generalised nodal force, N, ECI, added on top of the Lorentz force.
    closed_force_eci_n : ndarray, shape (n_nodes, 3)
        Nodal Lorentz force the closed circuit gives, N, ECI, as last computed (RK4: at the
        start of the latest step; generalized_alpha: at its predicted end, by default; or at
        t = 0); zeros without ``electro.enabled``.
    applied_force_eci_n : ndarray, shape (n_nodes, 3)
        The Lorentz force the next step applies: ``closed_force_eci_n`` while ``switch_closed``,
        zeros while it is open.
    """

    def __init__(self, scenario):
        self.scenario = scenario
        self.mechanics = build_mechanics(scenario)
        self.pos_eci_m, self.vel_eci_m_s, self.orbit_rate_rad_s = initial_state(scenario,
                                                                                self.mechanics)
        self.nodal_force_eci_n = np.zeros_like(self.pos_eci_m)
        self.max_step_s = max_step_s(scenario)
        self.time_s = 0.0
        self.steps = 0
        self.capture_pending = scenario.capture.enabled
        n_nodes = self.pos_eci_m.shape[0]
        self.integrator_method = integrator_method(scenario)
        integrator = scenario.integrator
        self._stepper = stepper(self.integrator_method, n_nodes, integrator.max_strain,
                                integrator.spectral_radius, integrator.newton_tolerance_m,
                                integrator.max_newton_iterations,
                                atmosphere=build_atmosphere(scenario))
        if self.integrator_method == "generalized_alpha" and integrator.step_control == "adaptive":
            ga.set_step_control(self._stepper.ga, integrator.step_tolerance_m,
                                integrator.min_step_s)
        self.electro_enabled = scenario.electro.enabled
        self._force_at_end = integrator.generalized_alpha_lorentz_force_at == "predicted_end"
        self._coupling = cp.coupling(n_nodes)
        self._switch_fraction = 1.0 if scenario.electro.switch else 0.0
        self._closed_now = self._switch_fraction > 0.0  # the switch of the steps to come
        self._pwm_residue_steps = 0.0  # closed steps owed by the PWM's rounding, in [0, 1)
        self.electrodynamics = None
        self._ed_work = None
        self._entries = {}  # kernel -> its compiled function for this simulation's arguments
        self._types = {}  # id of an argument -> (the argument, its numba type): see _typeof
        self._entries_state = (None, None, None)  # the public arrays they were typed with
        if self.electro_enabled:
            self.electrodynamics = build_electro(scenario, self.mechanics)
            self._ed_work = ed_workspace(n_nodes)
            status = cp.update_force(self.electrodynamics, self.pos_eci_m, self.vel_eci_m_s, 0.0,
                                     self._ed_work, self._coupling)
            raise_for_status(status, "t = 0 s")
            cp.refresh_applied(self._coupling, self.switch_closed)

    def _call(self, func, *args):
        """``func(*args)`` through its compiled function for this simulation's arguments
        (:func:`~edt_sim_ros.core.jit.entry_point`: typed once, not on every call).

        The records passed are this simulation's own, built once; the public arrays a user might
        replace (:attr:`pos_eci_m`, :attr:`vel_eci_m_s`, :attr:`nodal_force_eci_n`) retype every
        kernel when one of them is replaced.
        """
        entries, typed = self._entries, self._entries_state
        if not (self.pos_eci_m is typed[0] and self.vel_eci_m_s is typed[1]
                and self.nodal_force_eci_n is typed[2]):
            entries.clear()
            self._types.clear()
            self._entries_state = (self.pos_eci_m, self.vel_eci_m_s, self.nodal_force_eci_n)
        entry = entries.get(func)
        if entry is None:
            entry = entries[func] = entry_point(func, args, self._typeof)
        return entry(*args)

    def _typeof(self, arg):
        """numba's type of a kernel argument, typed once per argument: the records (a Stepper,
        an Electrodynamics: a millisecond each) are typed for the first kernel only.  An array or
        record keeps its type (dtype, layout and fields do not change); the entry holds the
        argument, so its id is not reused."""
        if isinstance(arg, (bool, int, float)) or arg is None:
            return numba.typeof(arg)
        known = self._types.get(id(arg))
        if known is None:
            known = self._types[id(arg)] = (arg, numba.typeof(arg))
        return known[1]

    # --- electrodynamics ------------------------------------------------------------------
    @property
    def closed_force_eci_n(self):
        return self._coupling.closed_force_eci_n

    @property
    def applied_force_eci_n(self):
        return self._coupling.applied_force_eci_n

    @property
    def switch_closed(self):
        """True when current flows during the next :meth:`advance` (``switch_fraction`` > 0).

        Settable between steps: True sets ``switch_fraction`` to 1, False to 0.
        """
        return self._switch_fraction > 0.0

    @switch_closed.setter
    def switch_closed(self, closed):
        self.switch_fraction = 1.0 if closed else 0.0

    @property
    def switch_fraction(self):
        """Fraction u of each :meth:`advance` interval the switch is closed, in [0, 1].

        0 open, 1 closed; in between, pulse-width modulation on the integrator's step grid:
        each :meth:`advance` call of m steps is closed for its first floor(u m + c) steps and
        open for the rest, c the rounding left over from the previous calls (module
        docstring).  Over any run the closed time is the integral of u to within one step.
        Settable between steps.

        Raises
        ------
        ValueError
            On setting a value that is not a number in [0, 1].
        """
        return self._switch_fraction

    @switch_fraction.setter
    def switch_fraction(self, fraction):
        fraction = float(fraction)
        if not 0.0 <= fraction <= 1.0:  # NaN fails too
            raise ValueError(f"switch_fraction must be in [0, 1], got {fraction}")
        self._switch_fraction = fraction
        self._set_switch(fraction > 0.0)

    def _set_switch(self, closed):
        """The switch of the steps to come (the pieces of a PWM period); the applied force."""
        self._closed_now = closed
        self._call(cp.refresh_applied, self._coupling, closed)

    @property
    def current_available_a(self):
        """I_av = (1/L) Int I ds of the closed circuit, A, as last computed (0: no electro)."""
        return float(self._coupling.scalars[cp.CURRENT_AVAILABLE_A])

    @property
    def current_a(self):
        """I_av flowing, A, as a mean over the next :meth:`advance`: u times the closed circuit's
        (u = ``switch_fraction``)."""
        return self._switch_fraction * self.current_available_a

    @property
    def closed_total_force_eci_n(self):
        """F_l, the sum of the closed-circuit nodal forces, N, ECI (MODEL.md "Control law")."""
        return self._coupling.closed_total_eci.copy()

    def closed_total_force_now_eci_n(self):
        """F_l evaluated at the present state, N, ECI (:meth:`closed_lorentz_now_eci`'s force).

        Each call is one closed-circuit evaluation (it advances the OML warm start): a caller
        that also needs the moment takes both from one :meth:`closed_lorentz_now_eci`.
        """
        return self.closed_lorentz_now_eci().force_eci_n

    def closed_lorentz_now_eci(self):
        """Closed-circuit Lorentz force and its moment about G at the present state, ECI.

        One evaluation of the closed-circuit nodal forces F_k (one OML solve, which advances the
        warm start once) gives both what a controller needs at this instant (MODEL.md "Control
        law", "Libration energy and energy-rate switching"):

        * F_l = sum_k F_k, N;
        * tau_G = sum_k (r_k - r_G) x F_k, N m, about the centre of mass r_G.  For linear shape
          functions the nodal forces carry the exact first moment of the distributed load
          f(s) = I(s) e_t x B (:mod:`~edt_sim_ros.core.electrodynamics`), so this is the exact
          moment Int (r(s) - r_G) x f(s) ds of the current profile I(s), not that of a uniform
          load.

        :attr:`closed_total_force_eci_n` is the value held through the latest step (computed at
        its start); this one is computed now, without changing what the next step applies.
        Zeros without ``electro.enabled``.

        Returns
        -------
        ClosedLorentz
            ``force_eci_n`` (3,), N, and ``moment_eci_nm`` (3,), N m, both ECI.

        Raises
        ------
        SimulationError
            The OML solve failed (:func:`~edt_sim_ros.core.oml.raise_for_status`).
        """
        total = np.zeros(3)
        moment = np.zeros(3)
        if self.electro_enabled:
            nodal = np.zeros_like(self.pos_eci_m)
            status = self._call(closed_circuit_force, self.electrodynamics, self.pos_eci_m,
                                self.vel_eci_m_s, self.time_s, self._ed_work, nodal, total)[0]
            if status != _OML_OK:  # format the message only for a failure
                raise_for_status(status, f"t = {self.time_s:g} s")
            self._call(moment_about_center_of_mass, self.mechanics, self.pos_eci_m,
                       self.vel_eci_m_s, nodal, moment)
        return ClosedLorentz(total, moment)

    @property
    def applied_total_force_eci_n(self):
        """Sum of the applied nodal Lorentz forces, N, ECI."""
        return self._coupling.applied_force_eci_n.sum(axis=0)

    def electro_integrals(self):
        """Time integrals over every step taken so far (left-point: exact for held values).

        Returns
        -------
        dict
            ``time_s`` (Int dt), ``current_available_as`` (Int I_av dt, closed circuit, A s),
            ``current_as`` (of the current flowing), ``force_ns`` (Int |F_applied| dt, N s),
            ``work_j`` (work of the applied Lorentz force, J), ``updates`` (OML solves).
        """
        s = self._coupling.scalars
        return {"time_s": s[cp.INT_TIME_S], "current_available_as": s[cp.INT_CURRENT_AVAILABLE_AS],
                "current_as": s[cp.INT_CURRENT_APPLIED_AS], "force_ns": s[cp.INT_FORCE_NS],
                "work_j": s[cp.WORK_J], "updates": int(s[cp.UPDATES])}

    @property
    def electro_integral_array(self):
        """The array the integrals of :meth:`electro_integrals` are accumulated in, by the
        kernels, in place (indices ``coupling.INT_*``, ``coupling.WORK_J``): for a caller that
        reads them after every step without building a dict (the per-orbit records).  Read only.
        """
        return self._coupling.scalars

    @property
    def orbital_period_s(self):
        """2 pi / n of the initial centre-of-mass orbit, s."""
        return 2 * math.pi / self.orbit_rate_rad_s

    @property
    def capture_node(self):
        """Index of the node that captures the debris."""
        return 0 if self.scenario.capture.node == "main" else self.pos_eci_m.shape[0] - 1

    def advance(self, duration_s):
        """Step the simulation ``duration_s`` seconds on, applying a due capture on the way.

        With 0 < ``switch_fraction`` = u < 1 the switch is closed for the first of the interval's
        integrator steps and open for the rest (pulse-width modulation on the step grid;
        module docstring).

        Raises
        ------
        SimulationError
            A step turned the state non-finite, strained an element beyond
            ``integrator.max_strain``, or did not converge (generalized-alpha), or the OML solve
            failed; the state is left at the last good step.
        """
        u = self._switch_fraction
        if 0.0 < u < 1.0:
            end = self.time_s + duration_s
            steps = max(1, math.ceil(duration_s / self.max_step_s - 1e-9))  # as _integrate
            wanted = u * steps + self._pwm_residue_steps
            closed_steps = min(steps, math.floor(wanted))
            self._pwm_residue_steps = wanted - closed_steps
            try:
                self._set_switch(True)
                self._advance_held(duration_s * closed_steps / steps)
                self._set_switch(False)
                self._advance_held(end - self.time_s)
            finally:
                self._set_switch(True)  # u > 0: the next advance starts closed
            return
        self._advance_held(duration_s)

    def _advance_held(self, duration_s):
        """:meth:`advance` with the switch held as ``_closed_now`` says."""
        end = self.time_s + duration_s
        while True:
            if (self.capture_pending
                    and self.scenario.capture.time_s <= self.time_s + _TIME_TOLERANCE_S):
                self.apply_capture()
            stop = end
            if self.capture_pending and self.scenario.capture.time_s < end:
                stop = self.scenario.capture.time_s
            if stop - self.time_s <= _TIME_TOLERANCE_S:
                break
            self._integrate(stop - self.time_s)
        self.time_s = max(self.time_s, end)

    def advance_samples(self, sample_s, end_s, count, batch, closed_lorentz=False):
        """Up to ``count`` samples, each one :meth:`advance` ``(min(sample_s, end_s -
        time_s))`` step for step, observed into ``batch``, in one kernel call.

        :func:`edt_sim_ros.core.sampling.advance_samples` takes them and observes each sample
        (its trace row, the libration extremes, the orbit accumulator: see
        :class:`~edt_sim_ros.core.sampling.SampleBatch`).  A sample with a capture due in it
        is left to :meth:`advance`, and so is every sample while 0 < ``switch_fraction`` < 1
        (the pulse-width modulation): they stop the batch with ``Stop.SINGLE``.  With
        ``closed_lorentz`` each sample's :meth:`closed_lorentz_now_eci` goes into
        ``batch.lorentz`` (force, moment) too.

        Returns
        -------
        taken : int
            Samples taken (``batch.rows[:taken]``).
        stop : sampling.Stop
            Why the batch stopped.

        Raises
        ------
        SimulationError
            As :meth:`advance`, or as :meth:`closed_lorentz_now_eci` (the clock is then at the
            sample, which is not observed); the samples before the failed one are taken and
            observed.
        """
        batch.counts[sampling.TAKEN] = 0
        if 0.0 < self._switch_fraction < 1.0:
            return 0, sampling.Stop.SINGLE
        batch.clock[sampling.TIME] = self.time_s
        batch.counts[sampling.STEPS] = self.steps
        taken, stop = self._call(
            sampling.advance_samples, self._stepper, self.mechanics, self.electrodynamics,
            self.pos_eci_m, self.vel_eci_m_s, self.nodal_force_eci_n, self._ed_work, self._coupling,
            self.max_step_s, float(self.scenario.electro.update_period_s), self._closed_now,
            self._force_at_end, self._switch_fraction, self.capture_pending,
            float(self.scenario.capture.time_s), float(sample_s), float(end_s), int(count),
            float(self.scenario.earth.mu_m3_s2), bool(closed_lorentz), batch)
        self.time_s = float(batch.clock[sampling.TIME])
        self.steps = int(batch.counts[sampling.STEPS])
        stop = sampling.Stop(stop)
        if stop == sampling.Stop.LORENTZ_FAILED:
            raise_for_status(int(batch.counts[sampling.STATUS]), f"t = {self.time_s:g} s")
        if stop == sampling.Stop.FAILED:
            self._stop_at_failure(int(batch.counts[sampling.STATUS]),
                                  int(batch.counts[sampling.DONE_STEPS]),
                                  float(batch.clock[sampling.FAILED_DT]))
        return taken, stop

    def apply_capture(self):
        """Capture the scenario's debris now (MODEL.md "Debris capture")."""
        capture = self.scenario.capture
        node = self.capture_node
        v_debris = debris_velocity(self.vel_eci_m_s[node], capture.speed_mps, capture.speed_frame)
        apply_capture(self.mechanics, self.pos_eci_m, self.vel_eci_m_s, node, capture.mass_kg,
                      v_debris)
        ga.request_restart(self._stepper.ga)  # the mass matrix changed
        self.capture_pending = False

    def newton_statistics(self):
        """Generalized-alpha's counts so far: ``steps``, ``iterations`` (force evaluations of
        Newton), ``factorizations`` (Newton matrices assembled and factored), ``halvings``
        (steps split because Newton did not converge), ``rejections`` (steps the error control
        rejected and retried smaller); zeros with RK4."""
        state = self._stepper.ga.state
        return {"steps": int(state[ga.STEPS]), "iterations": int(state[ga.ITERATIONS]),
                "factorizations": int(state[ga.FACTORIZATIONS]),
                "halvings": int(state[ga.HALVINGS]), "rejections": int(state[ga.REJECTIONS])}

    def _integrate(self, interval_s):
        steps = max(1, math.ceil(interval_s / self.max_step_s - 1e-9))
        dt = interval_s / steps
        self._stepper.clock[0] = self.time_s
        if self.electro_enabled:
            done, status = self._call(
                cp.propagate_electrodynamic, self._stepper, self.mechanics, self.electrodynamics,
                self.pos_eci_m, self.vel_eci_m_s, self.nodal_force_eci_n, self.time_s, dt, steps,
                self.scenario.electro.update_period_s, self._closed_now, self._ed_work,
                self._coupling, self._force_at_end)
        else:
            done, status = self._call(propagate, self._stepper, self.mechanics, self.pos_eci_m,
                                      self.vel_eci_m_s, self.nodal_force_eci_n, dt, steps)
        self.steps += done
        if status == guards.FINITE:
            self.time_s += interval_s
            return
        self._stop_at_failure(status, done, dt)

    def _stop_at_failure(self, status, done, dt):
        """A step of an interval of steps of ``dt`` failed with the guards ``status`` after
        ``done`` good ones (counted in :attr:`steps` already): the clock to the state kept,
        and the :class:`SimulationError` that says what failed."""
        self.time_s += done * dt
        kept = (f"(step {self.steps + 1}, dt = {dt:.3g} s); the state is kept at t = "
                f"{self.time_s:.6g} s")
        info = self._stepper.info
        if status == guards.OML_FAILED:
            raise_for_status(int(self._coupling.scalars[cp.OML_STATUS]),
                             f"t = {self.time_s:.6g} s (step {self.steps + 1}; the state is kept "
                             "there)")
        if status == guards.STRAIN_EXCEEDED:
            raise SimulationError(
                f"the strain of element {int(info[guards.INFO_ELEMENT])} (0 = at the main "
                f"satellite) reached {info[guards.INFO_STRAIN]:.4g}, beyond integrator."
                f"max_strain = {self.scenario.integrator.max_strain:g}, in the step after t = "
                f"{self.time_s:.6g} s {kept}")
        if status == guards.NEWTON_FAILED:
            raise SimulationError(
                f"generalized-alpha's Newton iteration did not converge in the step after t = "
                f"{self.time_s:.6g} s, even in pieces of 1/{2 ** ga.MAX_HALVINGS} of it: "
                f"{int(info[guards.INFO_ITERATIONS])} iterations, last "
                f"position increment {info[guards.INFO_STRAIN]:.3g} m against integrator."
                f"newton_tolerance_m = {self.scenario.integrator.newton_tolerance_m:g} m {kept}")
        quantity = ("node position" if status == guards.NON_FINITE_POSITION else
                    "node velocity")
        raise SimulationError(
            f"a {quantity} turned non-finite in the step after t = {self.time_s:.6g} s {kept}")

    # --- diagnostics of the present state -------------------------------------------------
    def libration_angles(self):
        """The :class:`LibrationAngles` (in-plane, out-of-plane, paper angle), rad."""
        return LibrationAngles(*self._call(libration_angles, self.mechanics, self.pos_eci_m,
                                           self.vel_eci_m_s))

    def energy_j(self):
        return self._call(total_energy, self.mechanics, self.pos_eci_m, self.vel_eci_m_s)

    def center_of_mass_and_libration(self):
        """``(r_com, v_com, LibrationAngles)`` of the present state, m, m/s, rad, in one kernel
        call (:meth:`center_of_mass`, :meth:`libration_angles`)."""
        r_com, v_com = np.empty(3), np.empty(3)
        angles = self._call(center_of_mass_and_libration, self.mechanics, self.pos_eci_m,
                            self.vel_eci_m_s, r_com, v_com)
        return r_com, v_com, LibrationAngles(*angles)

    def angular_momentum(self):
        return angular_momentum(self.mechanics, self.pos_eci_m, self.vel_eci_m_s)

    def linear_momentum(self):
        return linear_momentum(self.mechanics, self.vel_eci_m_s)

    def center_of_mass(self):
        return center_of_mass(self.mechanics, self.pos_eci_m, self.vel_eci_m_s)

    def drag_power_w(self):
        """Power of the drag on the tether, sum_k F_k . v_k, W (<= 0): the drag the latest step
        applied (held for ``environment.update_period_s``) at the present velocities; 0 before
        the first step and without an atmosphere."""
        return float(np.vdot(self._stepper.drag_eci, self.vel_eci_m_s))

    def end_to_end_spin_rad_s(self):
        """Inertial rotation rate of the line from the main satellite to the sub-satellite,
        |r x v| / |r|^2 with r and v the sub-satellite's position and velocity relative to
        the main satellite, rad/s (the orbital rate, about 1.1e-3 rad/s, for a tether that
        hangs vertical; a spinning tether needs a tension of about m_red omega^2 L)."""
        rel = self.pos_eci_m[-1] - self.pos_eci_m[0]
        rel_v = self.vel_eci_m_s[-1] - self.vel_eci_m_s[0]
        return float(np.linalg.norm(np.cross(rel, rel_v)) / np.dot(rel, rel))

    def tensions_n(self):
        return tensions(self.mechanics, self.pos_eci_m, self.vel_eci_m_s,
                        self.nodal_force_eci_n + self.applied_force_eci_n)
