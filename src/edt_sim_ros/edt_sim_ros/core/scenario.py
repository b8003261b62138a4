"""The scenario schema: frozen dataclasses, one field per public key, SI units.

Every key is public (users and tests set them with ``--set section.key=value``); each field
says its unit, its default and where the default comes from (MODEL.md, the paper, or a choice
made here).  Loading a YAML file into this schema is done strictly by
:mod:`edt_sim_ros.core.scenario_loader`.
"""

import dataclasses
from dataclasses import dataclass, field

MODELS = ("ancf", "dumbbell")
CAPTURE_NODES = ("main", "sub")
SPEED_FRAMES = ("inertial", "relative")
# How B is evaluated along the tether: names of electrodynamics.FIELD_MODELS (a test checks it)
FIELD_MODELS = ("linearised", "midpoints")
# How the dumbbell's ends share its Lorentz load: names of electrodynamics.DUMBBELL_LOADS
DUMBBELL_LOADS = ("exact", "uniform")
# integrator.method: names of stepping.METHODS (a test checks it)
INTEGRATOR_METHODS = ("rk4", "generalized_alpha")
# integrator.step_control: generalized_alpha's fixed steps, or error-controlled ones
# (core/generalized_alpha.py, set_step_control)
STEP_CONTROLS = ("fixed", "adaptive")
# integrator.generalized_alpha_lorentz_force_at (core/coupling.py)
GA_LORENTZ_FORCE_AT = ("predicted_end", "step_start")
# A generalized-alpha step must resolve the orbit: at most this fraction of the circular orbital
# period at the main satellite's altitude (about 56 s at 450 km; the scheme is unconditionally
# stable, so this bounds what the step means, not its stability; choice).
GA_MAX_STEP_ORBIT_FRACTION = 0.01
# Lowest orbit.altitude_m allowed, m: the Karman line.  Below it drag (not modelled) would bring
# the system down within a revolution, so such a scenario describes no tether mission (choice).
MIN_ALTITUDE_M = 100e3
# tether.cross_section
CROSS_SECTIONS = ("round", "tape")
# environment.plasma: names of electrodynamics.PLASMA_MODELS (a test checks it)
PLASMA_MODELS = ("constant", "iri")
# environment.atmosphere: names of atmosphere.ATMOSPHERES (a test checks it)
ATMOSPHERES = ("none", "exponential", "msis")
# field.model: names of igrf.GENERATIONS (a test checks it)
FIELD_GENERATIONS = ("igrf13", "igrf14")


@dataclass(frozen=True)
class Earth:
    """Earth constants (MODEL.md, "Constants": the paper's G and M)."""

    gravitational_constant_m3_kg_s2: float = 6.673e-11  # G, the paper's value
    mass_kg: float = 5.979e24  # M, the paper's value
    equatorial_radius_m: float = 6378137.0  # R_E, WGS-84: altitudes are measured above it
    rotation_rate_rad_s: float = 7.2921159e-5  # omega_E

    @property
    def mu_m3_s2(self):
        """Gravitational parameter mu = G M, m^3/s^2."""
        return self.gravitational_constant_m3_kg_s2 * self.mass_kg


@dataclass(frozen=True)
class Tether:
    """The tether (paper Table 1; MODEL.md "Tether discretisation")."""

    length_m: float = 10_000.0  # L, unstretched
    diameter_m: float = 0.5e-3  # d, m (round section: A = pi d^2 / 4, perimeter pi d)
    density_kg_m3: float = 1450.0  # rho
    youngs_modulus_pa: float = 131e9  # E
    damping_s: float = 0.01  # Kelvin-Voigt alpha in sigma = E (eps + alpha eps_dot) (choice)
    elements: int = 20  # N two-node ANCF elements (convergence study in README)
    slack: bool = True  # clip the axial force at zero: a string cannot push (README)
    gauss_points: int = 2  # Gauss-Legendre points per element for gravity (>= 2)
    cross_section: str = "round"  # round (diameter_m) or tape (width_m x thickness_m): the
    #                               area A (conduction, mass, stiffness) and the perimeter p
    #                               (OML collection, dI/ds ~ p / pi) of the section (issue 18)
    width_m: float = 0.02  # tape width w, m (tape only; Sanmartin et al., Adv. Space Res. 56
    #                        (2015): 1-6 cm)
    thickness_m: float = 50e-6  # tape thickness t, m (tape only; same source: 10-54 um)
    drag_coefficient: float = 2.2  # C_D of the tether in cross-flow (environment.atmosphere
    #                                only; a cylinder in free-molecular flow, about 2.2, choice)


@dataclass(frozen=True)
class Body:
    """An end body, a point mass."""

    mass_kg: float
    drag_area_m2: float = 1.0  # A, the body's area facing the flow, m^2 (environment.atmosphere
    #                            only; choice: 1 m^2; the shipped deorbit scenario sets its own)
    drag_coefficient: float = 2.2  # C_D, free-molecular flow on a compact body (Vallado,
    #                                4th ed., Section 8.6.2: 2.2, choice)


@dataclass(frozen=True)
class Orbit:
    """Initial orbit (paper Section 4.1: circular, the defaults; issue 18: Keplerian elements)."""

    altitude_m: float = 450e3  # main satellite altitude above R_E at t = 0, >= MIN_ALTITUDE_M
    inclination_rad: float = 0.0  # 0 = equatorial, prograde
    eccentricity: float = 0.0  # e of the centre of mass's osculating orbit, [0, 1) (0: the
    #                            paper's circular orbit); its perigee must stay above
    #                            MIN_ALTITUDE_M
    raan_rad: float = 0.0  # right ascension of the ascending node, rad (0: node on ECI +X)
    argument_of_perigee_rad: float = 0.0  # omega, rad, from the ascending node
    true_anomaly_rad: float = 0.0  # nu of the start, rad (0 with omega 0: at the node, as
    #                                before these keys existed)
    tle_line1: str = ""  # a two-line element set (both lines, or neither: ""): the main
    tle_line2: str = ""  # satellite starts at its SGP4 state at electro.epoch (core/tle.py),
    #                      which replaces altitude_m, inclination_rad and the elements above


@dataclass(frozen=True)
class Initial:
    """Initial attitude and shape (MODEL.md "Initial state")."""

    in_plane_offset_rad: float = 0.0  # pitch of the tether from the local vertical, + leading
    out_of_plane_offset_rad: float = 0.0  # roll of the tether, + toward the orbit normal
    prestretch: bool = True  # start each element at its static gravity-gradient stretch


@dataclass(frozen=True)
class Integrator:
    """Time integration: RK4 (the paper's integrator) or generalized-alpha (README, issue 9)."""

    method: str = "rk4"  # rk4 or generalized_alpha (ANCF only: the dumbbell always uses RK4)
    step_s: float = 0.0  # 0 = automatic: RK4 from the stiffest element's stability limit,
    #                      generalized_alpha generalized_alpha_step_s, the dumbbell dumbbell_step_s
    stability_fraction: float = 0.8  # automatic RK4 step = this fraction of its stability limit
    dumbbell_step_s: float = 1.0  # automatic step of the dumbbell (no stiffness limit)
    generalized_alpha_step_s: float = 1.0  # automatic step of generalized_alpha, s (the
    #                                        accuracy study in the README)
    spectral_radius: float = 0.0  # generalized_alpha's rho_inf in [0, 1]: the amplitude factor
    #                               per step of modes with omega h >> 1 (1: no damping); 0
    #                               keeps a slack, snapping tether sane (README study)
    newton_tolerance_m: float = 1e-6  # generalized_alpha: Newton stops when the estimated
    #                                   position error is below this, m
    generalized_alpha_lorentz_force_at: str = "predicted_end"  # where generalized_alpha
    #   evaluates the Lorentz force it holds over a step: predicted_end (the scheme's
    #   predictor of the step's end, where its equilibrium is written: second order) or
    #   step_start (RK4's rule, first order here: to compare; README measurement)
    step_control: str = "fixed"  # generalized_alpha (RK4 and the dumbbell ignore it): fixed
    #                              steps of the step above, or adaptive: steps within each one
    #                              sized so the estimated local position error stays below
    #                              step_tolerance_m (small through an impact, whole ones after)
    step_tolerance_m: float = 0.01  # adaptive: local position error allowed per step, m
    min_step_s: float = 1e-3  # adaptive: smallest step, s (kept whatever its error)
    max_newton_iterations: int = 20  # generalized_alpha: iterations per step before the run
    #                                  stops with "did not converge"
    max_strain: float = 0.05  # a step that strains an element (or the dumbbell's rod) beyond
    #                           this stops the run (issue 10): 5x the largest strain of the
    #                           shipped capture cases (0.009, case3), above a real tether's
    #                           failure (~0.01-0.02); inf turns the bound off
    constraint_rate_rad_s: float = 0.01  # Baumgarte rate of the dumbbell's rod constraint
    allow_unstable_step: bool = False  # accept a step_s beyond the ANCF's RK4 stability limit
    #                                    (stability studies: the run then stops at the blow-up)


@dataclass(frozen=True)
class Capture:
    """Debris capture (MODEL.md "Debris capture"; paper Table 2)."""

    enabled: bool = False
    node: str = "sub"  # which end captures: main or sub
    time_s: float = 0.0  # simulated time of the capture
    mass_kg: float = 50.0  # debris mass m_d
    speed_mps: float = 7800.0  # debris speed along the capturing node's velocity direction
    speed_frame: str = "inertial"  # inertial, or relative to the capturing node


@dataclass(frozen=True)
class Electro:
    """Electrodynamics: OML current and Lorentz force (MODEL.md "Magnetic field" and "EMF,
    current and Lorentz force"; paper Section 2).  On by default, as in every shipped scenario
    (this is an electrodynamic-tether simulator); ``enabled: false`` gives the mechanics alone,
    and every run summary says which (``electro_enabled``)."""

    enabled: bool = True  # compute the closed-circuit Lorentz force at every RK4 step (choice)
    epoch: str = "2024-01-01T00:00:00Z"  # UTC of t = 0: IGRF-13 coefficients, GMST (MODEL.md)
    conductivity_s_m: float = 3.5e7  # sigma_c, S/m, aluminium (MODEL.md Reference system, choice)
    electron_density_m3: float = 1e11  # N_e, m^-3, uniform (MODEL.md Reference system, choice)
    ion_mass_kg: float = 2.6567e-26  # m_i, kg, O+ = 16 u (MODEL.md Constants, choice);
    #                                   inf (YAML .inf, --set ...=inf) = no ion collection
    cathode_drop_v: float = 0.0  # V_CC, V (MODEL.md: 0 = ideal emitter, choice)
    emitter_impedance_ohm: float = 0.0  # Z_T, ohm (MODEL.md: 0 = ideal emitter, choice)
    update_period_s: float = 0.0  # T_ed, s: recompute the force every T_ed (0 = every RK4 step)
    switch: bool = True  # initial switch state: true = circuit closed, current flows
    oml_steps: int = 40  # RK4 steps of the OML shooting (electrodynamics.DEFAULT_OML_STEPS; a
    #                      one-element tether with an ideal emitter is solved in closed form)
    field_model: str = "linearised"  # B linearised about the tether's centre, or IGRF at
    #                                   every element midpoint (electrodynamics.FIELD_MODELS)
    dumbbell_load: str = "exact"  # the dumbbell's ends: exact generalised forces of the load,
    #                               or "uniform" (half the resultant each: only to compare, see
    #                               electrodynamics.DUMBBELL_LOADS)


@dataclass(frozen=True)
class Field:
    """The geomagnetic field model (issue 18)."""

    model: str = "igrf13"  # igrf13 (MODEL.md, the paper's; 1900-2025) or igrf14 (IGRF-14,
    #                        ppigrf 2.1.0's IGRF14.shc; 1900-2030); electro.epoch must lie in it


@dataclass(frozen=True)
class Gravity:
    """Gravity beyond the point-mass Earth of MODEL.md (issue 18)."""

    j2: bool = False  # add the J2 zonal term (Curtis, Orbital Mechanics for Engineering
    #                   Students, eq. 12.30) on every mass (choice: off, as in the paper)
    j2_coefficient: float = 1.08262668e-3  # J2, dimensionless: EGM2008's -sqrt(5) C20_bar,
    #                                        with earth.equatorial_radius_m as its radius


@dataclass(frozen=True)
class Environment:
    """The plasma and the neutral atmosphere around the tether (issue 18)."""

    plasma: str = "constant"  # constant (electro.electron_density_m3 everywhere, MODEL.md) or
    #                           iri (IRI-2020 through PyIRI 0.1.7 at each element's midpoint,
    #                           the dumbbell's rod midpoint; core/ionosphere.py)
    f107_sfu: float = 150.0  # daily F10.7 solar flux, sfu (1e-22 W m^-2 Hz^-1), for iri:
    #                          in [60, 370] (ionosphere.F107_RANGE_SFU); 150: issue 18's target
    f107a_sfu: float = 150.0  # 81-day mean F10.7, sfu, for msis (same range)
    ap: float = 15.0  # daily planetary index Ap, for msis, [0, 400] (15: moderate, choice)
    atmosphere: str = "none"  # none (MODEL.md: no drag), exponential (the test atmosphere
    #                           below) or msis (NRLMSIS 2.1 through pymsis 0.13.0): drag on
    #                           both bodies and every tether element (core/atmosphere.py)
    exponential_density_kg_m3: float = 1.184e-12  # rho_0 of exponential, kg/m^3, at
    #                                               exponential_altitude_m (Vallado, 4th ed.,
    #                                               Table 8-4, 450 km)
    exponential_altitude_m: float = 450e3  # h_0 of exponential, m above R_E (same table)
    exponential_scale_height_m: float = 60.828e3  # H of exponential, m (same table, 450 km)
    update_period_s: float = 1.0  # the IRI densities and the drag are held this long once
    #                               computed, s (0: every step); in 1 s the tether moves 7.6 km
    #                               and N_e and rho change by < 1e-3 (README measurement); 10 s
    #                               is within 3e-3 of every step in an orbit's mean current and
    #                               works (tests/test_environment_period.py)


@dataclass(frozen=True)
class Scenario:
    """One simulation: what is simulated, from which state, with which numerics."""

    description: str = ""  # free text shown in summaries
    model: str = "ancf"  # ancf (flexible tether) or dumbbell (rigid massless rod)
    earth: Earth = field(default_factory=Earth)
    tether: Tether = field(default_factory=Tether)
    main: Body = field(default_factory=lambda: Body(mass_kg=10_000.0))  # m_m, node 0
    sub: Body = field(default_factory=lambda: Body(mass_kg=50.0))  # m_n, node N (emitter)
    orbit: Orbit = field(default_factory=Orbit)
    initial: Initial = field(default_factory=Initial)
    integrator: Integrator = field(default_factory=Integrator)
    capture: Capture = field(default_factory=Capture)
    electro: Electro = field(default_factory=Electro)
    gravity: Gravity = field(default_factory=Gravity)
    environment: Environment = field(default_factory=Environment)
    field: Field = dataclasses.field(default_factory=Field)  # last: its name shadows field()
