"""Motional field, OML current and Lorentz force on the tether (MODEL.md, "EMF, current and
Lorentz force"; paper Section 2).

For the present state (node positions and velocities in ECI, time t) the kernels compute, per
element e (nodes e and e + 1; the dumbbell's rod is one element):

* the midpoint r_e,mid = (r_e + r_(e+1))/2 and the midpoint velocity, the velocity relative to
  the co-rotating field and plasma v_rel = v - omega_E z_hat x r (MODEL.md), and the IGRF-13
  field B at the midpoint in ECI (:func:`edt_sim_ros.core.igrf.field_eci`, Earth rotation angle
  theta = GMST(epoch) + omega_E t, MODEL.md "Frames and time"), by default linearised about the
  tether's centre (4 IGRF evaluations instead of N, error ~3e-6 |B|; :data:`FIELD_LINEARISED`);
* the unit tangent from the sub-satellite toward the main satellite,
  e_t = (r_e - r_(e+1)) / |r_e - r_(e+1)|, and the motional field E_m = (v_rel x B) . e_t (V/m);
* the current-path length l_e = |r_(e+1) - r_e|, the *stretched* length: the wire that collects
  electrons and carries the current is the material line as it is now (an ANCF element is
  stretched by about T/(E A) ~ 7e-5 in the reference system, so the choice moves the current by
  about that much; the dumbbell's rod length is held at L by its constraint).

Then one OML solve over the elements (:func:`edt_sim_ros.core.oml.solve_oml_profile`, with the
plasma density of each element's midpoint and the section's perimeter and area), warm-started from
the anode potentials of the previous three calls extrapolated in time (kept in the workspace),
gives I(s); a tether of one element (the dumbbell's rod) with an ideal emitter has the closed
form of :mod:`edt_sim_ros.core.oml_uniform` instead (exact, where the shooting at
``oml_steps`` = 40 is off by up to 7e-4 and bisects on a saturated segment; ``oml_steps`` does
not enter).  The Lorentz force per unit length f = I(s) e_t x B is put on the nodes:

* every element (MODEL.md "(l_e/2) Int N^T f dxi", linear shape functions, e_t and B uniform
  on the element): node e gets l_e (i_mean - i_first) e_t x B, node e + 1 gets
  l_e i_first e_t x B, with i_mean = (1/l_e) Int_e I ds and i_first =
  (1/l_e) Int_e I (s - s_e)/l_e ds.  This is the exact resultant and the exact first moment of
  the element's force distribution.
* the dumbbell (MODEL.md "Dumbbell model") is one such element: one E_m for the rod (v_rel of
  the rod's centre, B at its midpoint), one OML solve on the whole rod, and the ends get the
  integrals of (1 - s/L) f(s) and (s/L) f(s).  The load follows the current profile, which rises
  from zero at the anode, so its centroid sits near 0.63-0.64 L from the main satellite, not at
  the midpoint: half of the resultant on each end (an earlier version did that) gets the force
  right and the moment about the centre of mass about 22 % too small
  (tests/test_electrodynamics.py, tests/test_dumbbell_lorentz.py).  That split stays available
  as ``dumbbell_load="uniform"`` (:data:`DUMBBELL_LOADS`) for one purpose: to show what a
  dumbbell with a uniform load gives against the flexible tether (the paper's Figure 7
  comparison, reproduction/REPORT.md); it is not a model to study the dumbbell with.

The result is the force the *closed* circuit would give (MODEL.md "Control law": a controller
needs it even while the switch is open); :func:`applied_force` turns it into the force actually
applied for a given switch state.

Every kernel is allocation-free: parameters live in an :class:`Electrodynamics` record and all
scratch in a caller-owned :class:`Workspace` (:func:`workspace`).
"""

import math
from dataclasses import dataclass
from datetime import datetime
from typing import NamedTuple

import numpy as np

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import OMEGA_EARTH_RAD_S, gmst_rad, parse_epoch
from edt_sim_ros.core.igrf import coefficients, field_eci
from edt_sim_ros.core.ionosphere import (IriGrid, build_iri_grid, electron_density,
                                         empty_iri_grid, geodetic, layer_parameters,
                                         profile_density)
from edt_sim_ros.core.jit import kernel
from edt_sim_ros.core.mechanics import ANCF, DUMBBELL
from edt_sim_ros.core.oml import (
    ALUMINIUM_CONDUCTIVITY_S_M, ION_MASS_O_PLUS_KG, OmlStatus, check_count, check_non_negative,
    check_positive, solve_oml_profile)
from edt_sim_ros.core.oml_uniform import solve_uniform_ideal, uniform_ideal_applies

__all__ = [
    "DEFAULT_ELECTRON_DENSITY_M3", "DEFAULT_EPOCH", "DEFAULT_OML_STEPS", "DUMBBELL_LOADS",
    "DUMBBELL_LOAD_EXACT", "DUMBBELL_LOAD_UNIFORM", "Electrodynamics",
    "FIELD_AT_MIDPOINTS", "FIELD_LINEARISED", "FIELD_MODELS", "LorentzState", "Workspace",
    "applied_force", "build_electrodynamics", "closed_circuit_force", "element_fields",
    "lorentz_state", "workspace",
]

DEFAULT_EPOCH = "2024-01-01T00:00:00Z"  # MODEL.md "Frames and time" (choice)
DEFAULT_ELECTRON_DENSITY_M3 = 1e11  # N_e, MODEL.md "Reference system" (choice)
# RK4 steps of the OML shooting along the whole tether (oml.DEFAULT_STEPS is 160).  40 steps
# (2 per element at N = 20), with the linearised field, against 2560 steps and the exact
# field on the reference straight state: I_av 5e-7, I(L) 1.4e-4, total force 1.6e-6 (ideal
# emitter); 1.4e-5, 1.3e-4, 1.3e-5 (V_CC = 50 V, Z_T = 100 ohm); <= 1.7e-5, 1.6e-4, 1.8e-5 at
# d = 1.5 mm (tests/test_electrodynamics.py::test_oml_steps_of_the_simulator_are_converged),
# for a quarter of the cost per shot of 160 steps.
DEFAULT_OML_STEPS = 40

# How B is evaluated at the element midpoints (Electrodynamics.field_model).
FIELD_AT_MIDPOINTS = 0  # IGRF-13 at every midpoint: n_elem series evaluations per call
# IGRF-13 at the tether's centre r_c (mean of the midpoints) and its gradient by forward
# differences, B(r) = B(r_c) + grad B (r - r_c): 4 series evaluations per call, whatever N.
# The dropped term, (1/2) d2B (r - r_c)^2 with |d2B| ~ 12 |B| / r^2 for the dipole, is about
# 3e-6 |B| at the ends of a 10 km tether (measured: tests/test_electrodynamics.py::
# test_linearised_field_matches_igrf_at_every_midpoint); IGRF itself is uncertain by ~1e-3.
# Used only when n_elem > 4 (below that it costs as much as FIELD_AT_MIDPOINTS).
FIELD_LINEARISED = 1
FIELD_MODELS = {"midpoints": FIELD_AT_MIDPOINTS, "linearised": FIELD_LINEARISED}
# How the dumbbell's ends share its distributed load (Electrodynamics.dumbbell_load).
DUMBBELL_LOAD_EXACT = 0  # Int (1 - s/L) f ds and Int (s/L) f ds: exact force and moment
DUMBBELL_LOAD_UNIFORM = 1  # half the resultant on each end: the moment ~22 % too small
DUMBBELL_LOADS = {"exact": DUMBBELL_LOAD_EXACT, "uniform": DUMBBELL_LOAD_UNIFORM}
# The plasma density of the OML current (Electrodynamics.plasma_model; environment.plasma)
PLASMA_CONSTANT = 0  # N_e = electron_density_m3 everywhere (MODEL.md's choice)
PLASMA_IRI = 1  # IRI-2020 (PyIRI) at each element's midpoint (core/ionosphere.py)
PLASMA_MODELS = {"constant": PLASMA_CONSTANT, "iri": PLASMA_IRI}
_GRADIENT_STEP_M = 100.0  # forward-difference step of grad B, m (error O(h D) << O(D^2))
# IRI on a tether of more elements than this: PyIRI's layer parameters (peak densities, heights,
# thicknesses: what the grid interpolates horizontally and in time, the costly part of an
# evaluation) at the two end midpoints only, linear in between, and the vertical profile at
# every midpoint's own altitude.  The parameters vary over hundreds of km (the grid's steps are
# 2.5 deg and 5 deg) and the ends are at most a tether length apart: against IRI at every
# midpoint the density differs by at most 0.3 % (900 random 20-element tethers of 5-20 km,
# straight or bowed, at any attitude, 255-1000 km, three dates and F10.7: max 2.1e-3, 99th
# percentile 6e-4, median 4e-5; tests/test_ionosphere.py), for 2 evaluations of the
# parameters instead of N (the grid itself is within 1.3 % of PyIRI above 250 km).
_IRI_AT_EVERY_MIDPOINT_UP_TO = 2

_TWO_PI = 2.0 * math.pi


class Electrodynamics(NamedTuple):
    """Parameters of the electrodynamic forces (SI units); see :func:`build_electrodynamics`."""

    kind: int  # mechanics.ANCF or mechanics.DUMBBELL
    collection_width_m: float  # p / pi of the section: d of a round wire, 2 (w + t) / pi of a
    #                            tape w x t, m (OML collection, oml.solve_oml_profile)
    resistance_ohm_m: float  # 1 / (sigma_c A) of the section, ohm/m (conduction)
    electron_density_m3: float  # N_e, m^-3 (uniform)
    ion_mass_kg: float  # m_i, kg (inf: no ion collection)
    cathode_drop_v: float  # V_CC, V
    emitter_impedance_ohm: float  # Z_T, ohm
    oml_steps: int  # RK4 steps of the OML shooting along the whole tether
    field_model: int  # FIELD_AT_MIDPOINTS or FIELD_LINEARISED
    dumbbell_load: int  # DUMBBELL_LOAD_EXACT or DUMBBELL_LOAD_UNIFORM (the dumbbell only)
    earth_rotation_rad_s: float  # omega_E, rad/s (field and plasma co-rotate with the Earth)
    gmst_epoch_rad: float  # GMST at the epoch (t = 0), rad
    igrf_g: np.ndarray  # (14, 14) IGRF-13 g_n^m at the epoch, T
    igrf_h: np.ndarray  # (14, 14) IGRF-13 h_n^m at the epoch, T
    plasma_model: int = PLASMA_CONSTANT  # PLASMA_CONSTANT or PLASMA_IRI
    iri: IriGrid = empty_iri_grid()  # IRI's layer parameters (PLASMA_IRI only)
    epoch_ut_h: float = 0.0  # UT of the epoch in its day, h (the IRI grid's time origin)
    plasma_update_period_s: float = 0.0  # IRI densities held this long, s (0: every call)


class Workspace(NamedTuple):
    """Caller-owned scratch and per-element results of one call (n_elem = n_nodes - 1).

    After :func:`closed_circuit_force` the arrays hold that call's element quantities (ECI).
    ``warm_start`` = [t_1, Phi_1, t_2, Phi_2, t_3, Phi_3]: the times (s) and anode potentials
    (V) of the last three successful solves, latest first (nan: none); the next solve starts
    from their quadratic extrapolation in time (see :func:`closed_circuit_force`).
    """

    mid_pos_eci: np.ndarray  # (n_elem, 3) element midpoints, m
    v_rel_eci: np.ndarray  # (n_elem, 3) midpoint velocity relative to the co-rotating plasma, m/s
    b_eci: np.ndarray  # (n_elem, 3) IGRF field at the midpoints, T
    tangent_eci: np.ndarray  # (n_elem, 3) unit tangent e_t, sub-satellite toward main satellite
    em_v_m: np.ndarray  # (n_elem,) motional field E_m = (v_rel x B) . e_t, V/m
    density_m3: np.ndarray  # (n_elem,) plasma density N_e at the midpoints, m^-3
    iri_scratch: np.ndarray  # (3, 11) IRI's layer parameters: first and last midpoint, scratch
    plasma_due_s: np.ndarray  # (1,) time the IRI densities are next due, s (nan: now)
    length_m: np.ndarray  # (n_elem,) current-path (stretched) lengths |r_(e+1) - r_e|, m
    i_mean_a: np.ndarray  # (n_elem,) (1/l_e) Int_e I ds, A
    i_first_a: np.ndarray  # (n_elem,) (1/l_e) Int_e I (s - s_e)/l_e ds, A
    i_node_a: np.ndarray  # (n_elem + 1,) current at the nodes, A
    phi_node_v: np.ndarray  # (n_elem + 1,) tether minus plasma potential at the nodes, V
    field_scratch: np.ndarray  # (4, 3) linearised field: r_c, B(r_c), shifted point, B there
    warm_start: np.ndarray  # (6,) [t_1 s, Phi_1 V, t_2 s, Phi_2 V, t_3 s, Phi_3 V] of the last
    #                         three solves
    guess_memory: np.ndarray  # (2,) [|F(guess)| / |Phi(0) - guess| V/V, |Phi(0) - guess| V]
    #                           of the last warm solve (oml.solve_oml_profile; nan: none)
    oml_shots: np.ndarray  # (1,) shots of all the OML solves so far (oml.solve_oml_profile)


def workspace(n_nodes):
    """A :class:`Workspace` for a state of ``n_nodes`` nodes (2 for the dumbbell), cold start.

    Raises
    ------
    InputError
        If ``n_nodes`` is not an integer >= 2.
    """
    if isinstance(n_nodes, bool) or not isinstance(n_nodes, (int, np.integer)) or n_nodes < 2:
        raise InputError(f"n_nodes = {n_nodes!r}: must be an integer >= 2")
    n_elem = int(n_nodes) - 1
    return Workspace(
        mid_pos_eci=np.zeros((n_elem, 3)), v_rel_eci=np.zeros((n_elem, 3)),
        b_eci=np.zeros((n_elem, 3)), tangent_eci=np.zeros((n_elem, 3)),
        em_v_m=np.zeros(n_elem), density_m3=np.zeros(n_elem), iri_scratch=np.zeros((3, 11)),
        plasma_due_s=np.full(1, math.nan),
        length_m=np.zeros(n_elem),
        i_mean_a=np.zeros(n_elem),
        i_first_a=np.zeros(n_elem), i_node_a=np.zeros(n_elem + 1),
        phi_node_v=np.zeros(n_elem + 1), field_scratch=np.zeros((4, 3)),
        warm_start=np.full(6, math.nan), guess_memory=np.full(2, math.nan),
        oml_shots=np.zeros(1))


def build_electrodynamics(kind, diameter_m, epoch=DEFAULT_EPOCH,
                          conductivity_s_m=ALUMINIUM_CONDUCTIVITY_S_M,
                          electron_density_m3=DEFAULT_ELECTRON_DENSITY_M3,
                          ion_mass_kg=ION_MASS_O_PLUS_KG, cathode_drop_v=0.0,
                          emitter_impedance_ohm=0.0, oml_steps=DEFAULT_OML_STEPS,
                          field_model="linearised", dumbbell_load="exact",
                          earth_rotation_rad_s=OMEGA_EARTH_RAD_S, where="electrodynamics",
                          field_generation="igrf13", area_m2=None, plasma="constant",
                          f107_sfu=150.0, plasma_update_period_s=0.0):
    """The :class:`Electrodynamics` record of a tether (defaults: MODEL.md's choices).

    Parameters
    ----------
    kind : int
        ``mechanics.ANCF`` or ``mechanics.DUMBBELL``.
    diameter_m : float
        Tether diameter d, m; for another section its perimeter over pi (a tape w x t:
        2 (w + t) / pi), the width that collects (oml.solve_oml_profile).
    epoch : str or datetime
        UTC date-time of t = 0 (ISO-8601 with its time zone, or an aware datetime): it fixes
        the IGRF-13 coefficients (held for the run) and GMST(epoch).
    conductivity_s_m : float
        sigma_c, S/m (default 3.5e7, aluminium).
    electron_density_m3 : float
        N_e, m^-3 (default 1e11).
    ion_mass_kg : float
        m_i, kg (default O+ 2.6567e-26; ``inf`` turns ion collection off).
    cathode_drop_v, emitter_impedance_ohm : float
        V_CC (V) and Z_T (ohm) of the emitter, >= 0 (default 0, 0: ideal).
    oml_steps : int
        RK4 steps of the OML shooting along the whole tether (:data:`DEFAULT_OML_STEPS`).
    field_model : str
        ``"linearised"`` (default) or ``"midpoints"``: see :data:`FIELD_LINEARISED`.
    dumbbell_load : str
        ``"exact"`` (default) or ``"uniform"``: see :data:`DUMBBELL_LOADS` (module docstring).
    earth_rotation_rad_s : float
        omega_E, rad/s, used for both theta(t) and v_rel.
    where : str
        Prefix of error messages (for example ``"scenario.plasma"``).
    field_generation : str
        IGRF generation of the coefficients, ``"igrf13"`` (default) or ``"igrf14"``
        (:data:`edt_sim_ros.core.igrf.GENERATIONS`).
    area_m2 : float or None
        Conducting cross-section A, m^2; None (default): the round wire's pi d^2 / 4.
    plasma : str
        ``"constant"`` (default: ``electron_density_m3`` everywhere) or ``"iri"`` (IRI-2020
        through PyIRI at every element's midpoint, :mod:`edt_sim_ros.core.ionosphere`).
    f107_sfu : float
        Daily F10.7 for ``"iri"``, sfu (ionosphere.F107_RANGE_SFU).
    plasma_update_period_s : float
        ``"iri"``: the densities are held this long once computed, s (0: every call).

    Returns
    -------
    Electrodynamics

    Raises
    ------
    InputError
        A value out of range (named in the message), an unknown ``kind`` or ``field_model``,
        or an epoch outside the IGRF generation.
    """
    if kind not in (ANCF, DUMBBELL):
        raise InputError(f"{where}.kind = {kind!r}: must be mechanics.ANCF ({ANCF}) or "
                         f"mechanics.DUMBBELL ({DUMBBELL})")
    if field_model not in FIELD_MODELS:
        raise InputError(f"{where}.field_model = {field_model!r}: must be one of "
                         f"{', '.join(FIELD_MODELS)}")
    if plasma not in PLASMA_MODELS:
        raise InputError(f"{where}.plasma = {plasma!r}: must be one of "
                         f"{', '.join(PLASMA_MODELS)}")
    if dumbbell_load not in DUMBBELL_LOADS:
        raise InputError(f"{where}.dumbbell_load = {dumbbell_load!r}: must be one of "
                         f"{', '.join(DUMBBELL_LOADS)}")
    if not isinstance(epoch, datetime):
        epoch = parse_epoch(epoch, f"{where}.epoch")
    g, h = coefficients(epoch, f"{where}.epoch", field_generation)
    diameter_m = check_positive(f"{where}.diameter_m", diameter_m)
    conductivity_s_m = check_positive(f"{where}.conductivity_s_m", conductivity_s_m)
    if area_m2 is None:
        resistance_ohm_m = 4.0 / (conductivity_s_m * math.pi * diameter_m * diameter_m)
    else:
        resistance_ohm_m = 1.0 / (conductivity_s_m * check_positive(f"{where}.area_m2", area_m2))
    return Electrodynamics(
        kind=int(kind), collection_width_m=diameter_m, resistance_ohm_m=resistance_ohm_m,
        electron_density_m3=check_positive(f"{where}.electron_density_m3", electron_density_m3),
        ion_mass_kg=check_positive(f"{where}.ion_mass_kg", ion_mass_kg, allow_infinite=True),
        cathode_drop_v=check_non_negative(f"{where}.cathode_drop_v", cathode_drop_v),
        emitter_impedance_ohm=check_non_negative(f"{where}.emitter_impedance_ohm",
                                                 emitter_impedance_ohm),
        oml_steps=check_count(f"{where}.oml_steps", oml_steps),
        field_model=FIELD_MODELS[field_model], dumbbell_load=DUMBBELL_LOADS[dumbbell_load],
        earth_rotation_rad_s=check_non_negative(f"{where}.earth_rotation_rad_s",
                                                earth_rotation_rad_s),
        gmst_epoch_rad=gmst_rad(epoch), igrf_g=g, igrf_h=h, plasma_model=PLASMA_MODELS[plasma],
        iri=build_iri_grid(epoch, f107_sfu, where) if plasma == "iri" else empty_iri_grid(),
        epoch_ut_h=(epoch.hour * 3600 + epoch.minute * 60 + epoch.second
                    + epoch.microsecond * 1e-6) / 3600.0,
        plasma_update_period_s=check_non_negative(f"{where}.plasma_update_period_s",
                                                  plasma_update_period_s))


@kernel
def _linearised_field(ed, theta_rad, work):
    """B at every midpoint from B(r_c) + grad B (r - r_c), r_c the mean midpoint (ECI, T).

    grad B by forward differences of :data:`_GRADIENT_STEP_M` along the ECI axes; see
    :data:`FIELD_LINEARISED`.  ``work.b_eci`` is written.
    """
    n_elem = work.mid_pos_eci.shape[0]
    centre = work.field_scratch[0]
    b_centre = work.field_scratch[1]
    shifted = work.field_scratch[2]
    b_shifted = work.field_scratch[3]
    for j in range(3):
        total = 0.0
        for e in range(n_elem):
            total += work.mid_pos_eci[e, j]
        centre[j] = total / n_elem
    field_eci(centre, theta_rad, ed.igrf_g, ed.igrf_h, b_centre)
    for e in range(n_elem):
        for i in range(3):
            work.b_eci[e, i] = b_centre[i]
    inv_h = 1.0 / _GRADIENT_STEP_M
    for j in range(3):  # column j of grad B: dB/dx_j
        for i in range(3):
            shifted[i] = centre[i]
        shifted[j] += _GRADIENT_STEP_M
        field_eci(shifted, theta_rad, ed.igrf_g, ed.igrf_h, b_shifted)
        for e in range(n_elem):
            offset = (work.mid_pos_eci[e, j] - centre[j]) * inv_h
            for i in range(3):
                work.b_eci[e, i] += (b_shifted[i] - b_centre[i]) * offset


@kernel
def _densities_along(work):
    """IRI's density at every midpoint from the layer parameters of the end midpoints
    (``work.iri_scratch`` rows 0 and 1), interpolated linearly in the element index, and each
    midpoint's own altitude (km, in ``work.density_m3`` on entry); see
    :data:`_IRI_AT_EVERY_MIDPOINT_UP_TO`.  F1 is taken absent along the tether when an end
    lacks it (its parameters NaN there)."""
    n_elem = work.density_m3.shape[0]
    first, last, p = work.iri_scratch[0], work.iri_scratch[1], work.iri_scratch[2]
    for e in range(n_elem):
        w = e / (n_elem - 1)
        for k in range(p.shape[0]):
            p[k] = (1.0 - w) * first[k] + w * last[k]
        work.density_m3[e] = profile_density(p, work.density_m3[e])


@kernel
def element_fields(ed, pos_eci_m, vel_eci_m_s, t_s, work):
    """Fill the element quantities of ``work`` for the present state (MODEL.md, Section 2).

    Midpoints, the plasma density there (``ed.plasma_model``: the constant, or IRI at the
    midpoint's geodetic position and UT), v_rel = v_mid - omega_E z_hat x r_mid, B(r_mid)
    from IGRF at
    theta = GMST(epoch) + omega_E t (exact, or linearised about the tether's centre when
    ``ed.field_model`` is FIELD_LINEARISED and n_elem > 4), e_t = (r_e - r_(e+1))/l_e,
    l_e = |r_(e+1) - r_e| and E_m = (v_rel x B) . e_t, for every element (the dumbbell's rod
    is one element).

    Parameters
    ----------
    ed : Electrodynamics
    pos_eci_m, vel_eci_m_s : ndarray, shape (n_nodes, 3)
        Node positions (m) and inertial velocities (m/s), ECI; node 0 is the main satellite.
    t_s : float
        Time since the epoch, s.
    work : Workspace
        For ``n_nodes``; its element arrays are written.
    """
    omega = ed.earth_rotation_rad_s
    theta = (ed.gmst_epoch_rad + omega * t_s) % _TWO_PI
    cos_theta = math.cos(theta)
    sin_theta = math.sin(theta)
    ut_h = ed.epoch_ut_h + t_s / 3600.0
    refresh_plasma = ed.plasma_model == PLASMA_IRI and not t_s < work.plasma_due_s[0] - 1e-9
    if refresh_plasma:
        work.plasma_due_s[0] = t_s + ed.plasma_update_period_s
    n_elem = pos_eci_m.shape[0] - 1
    along = n_elem > _IRI_AT_EVERY_MIDPOINT_UP_TO  # IRI's layers from the end midpoints
    linearised = ed.field_model == FIELD_LINEARISED and n_elem > 4
    for e in range(n_elem):
        mid = work.mid_pos_eci[e]
        v_rel = work.v_rel_eci[e]
        tangent = work.tangent_eci[e]
        length2 = 0.0
        for j in range(3):
            mid[j] = 0.5 * (pos_eci_m[e, j] + pos_eci_m[e + 1, j])
            v_rel[j] = 0.5 * (vel_eci_m_s[e, j] + vel_eci_m_s[e + 1, j])
            tangent[j] = pos_eci_m[e, j] - pos_eci_m[e + 1, j]
            length2 += tangent[j] * tangent[j]
        v_rel[0] += omega * mid[1]
        v_rel[1] -= omega * mid[0]
        length = math.sqrt(length2)
        inv_length = 1.0 / length
        for j in range(3):
            tangent[j] *= inv_length
        work.length_m[e] = length
        if refresh_plasma:
            # the midpoint in ECEF (frames.eci_to_ecef), then geodetic (WGS-84) for IRI
            x = cos_theta * mid[0] + sin_theta * mid[1]
            y = cos_theta * mid[1] - sin_theta * mid[0]
            lat_deg, lon_deg, alt_km = geodetic(x, y, mid[2])
            if not along:
                work.density_m3[e] = electron_density(ed.iri, lat_deg, lon_deg, alt_km, ut_h,
                                                      work.iri_scratch[0])
            else:
                work.density_m3[e] = alt_km  # the profile comes once the layers are known
                if e == 0 or e == n_elem - 1:
                    layer_parameters(ed.iri, lat_deg, lon_deg, ut_h,
                                     work.iri_scratch[0 if e == 0 else 1])
        elif ed.plasma_model != PLASMA_IRI:
            work.density_m3[e] = ed.electron_density_m3
        if not linearised:
            field_eci(mid, theta, ed.igrf_g, ed.igrf_h, work.b_eci[e])
    if refresh_plasma and along:
        _densities_along(work)
    if linearised:
        _linearised_field(ed, theta, work)
    for e in range(n_elem):
        v_rel = work.v_rel_eci[e]
        tangent = work.tangent_eci[e]
        b = work.b_eci[e]
        # (v_rel x B) . e_t
        work.em_v_m[e] = ((v_rel[1] * b[2] - v_rel[2] * b[1]) * tangent[0]
                          + (v_rel[2] * b[0] - v_rel[0] * b[2]) * tangent[1]
                          + (v_rel[0] * b[1] - v_rel[1] * b[0]) * tangent[2])


@kernel
def _anode_guess(warm, t_s):
    """Start value of Phi(0), V: the last solves extrapolated to ``t_s`` in time.

    Quadratic through the last three (Lagrange, any spacing), linear through the last two
    when there are only two, the last value alone when there is only one, when time did not
    advance between the last two or when ``t_s`` lies before the last solve or more than 4 of
    their intervals after it; nan (cold start) when there is none.  Along deorbit2027's
    dumbbell at 1 s steps (6000 solves from t = 2000 s, IRI plasma, measured 2026-12-18) the
    median error of the quadratic is 2.6e-8 EMF+ against 2.8e-6 for the linear one (Phi(0)
    moves by about 1e-3 of EMF+ per step).
    """
    t_1 = warm[0]
    phi_1 = warm[1]
    t_2 = warm[2]
    phi_2 = warm[3]
    t_3 = warm[4]
    phi_3 = warm[5]
    if math.isnan(phi_1) or math.isnan(phi_2) or not t_1 > t_2:
        return phi_1
    ahead = (t_s - t_1) / (t_1 - t_2)
    if ahead < 0.0 or ahead > 4.0:
        return phi_1
    if math.isnan(phi_3) or not t_2 > t_3:
        return phi_1 + ahead * (phi_1 - phi_2)
    return (phi_1 * (t_s - t_2) * (t_s - t_3) / ((t_1 - t_2) * (t_1 - t_3))
            + phi_2 * (t_s - t_1) * (t_s - t_3) / ((t_2 - t_1) * (t_2 - t_3))
            + phi_3 * (t_s - t_1) * (t_s - t_2) / ((t_3 - t_1) * (t_3 - t_2)))


@kernel
def _remember_anode(warm, t_s, phi_v):
    """Store a successful solve's Phi(0) for the next warm start (nan ``phi_v``: forget all).

    Time going back (a new run, a step retried) forgets the older solves; a second solve at
    the same time replaces the latest.
    """
    if math.isnan(phi_v) or not t_s >= warm[0]:  # failure, no current or time went back
        for k in range(2, 6):
            warm[k] = math.nan
    elif t_s > warm[0]:
        for k in range(5, 1, -1):
            warm[k] = warm[k - 2]
    warm[0] = t_s
    warm[1] = phi_v


@kernel
def closed_circuit_force(ed, pos_eci_m, vel_eci_m_s, t_s, work, force_eci, total_force_eci):
    """Lorentz force on the nodes that the closed circuit would give now, N, ECI.

    :func:`element_fields`, then the OML solve over the elements (lengths l_e, field E_m;
    :func:`edt_sim_ros.core.oml.solve_oml_profile`), then the nodal assembly of f = I(s) e_t x B
    (module docstring; MODEL.md "EMF, current and Lorentz force" and "Dumbbell model").

    The solve is warm-started from ``work.warm_start``: the anode potentials of the last three
    successful calls extrapolated quadratically in time (one call per step moves Phi(0) smoothly
    along the orbit, so the first shot is close to the root).  A failure or
    no current resets it to a cold start.  ``work.guess_memory`` carries the secant slope and
    the guess's error of the last warm solve, which scale and limit the first secant step
    (``guess_memory`` of :func:`edt_sim_ros.core.oml.solve_oml_profile`), and
    ``work.oml_shots`` counts the shots.

    Parameters
    ----------
    ed : Electrodynamics
    pos_eci_m, vel_eci_m_s : ndarray, shape (n_nodes, 3)
        Node positions (m) and inertial velocities (m/s), ECI; node 0 = main satellite = anode.
        The dumbbell has 2 nodes.
    t_s : float
        Time since the epoch, s.
    work : Workspace
        From ``workspace(n_nodes)``.
    force_eci : ndarray, shape (n_nodes, 3)
        Written with the generalised nodal Lorentz forces, N (zeros without current or on
        failure).
    total_force_eci : ndarray, shape (3,)
        Written with their sum, N: F_l of the control law (MODEL.md "Control law").

    Returns
    -------
    status : int
        An :class:`edt_sim_ros.core.oml.OmlStatus` value (raise with
        :func:`edt_sim_ros.core.oml.raise_for_status`); the forces are zero unless ``OK``.
    anode_potential_v : float
        Phi(0), V.
    current_cathode_a : float
        I(L), A: the current through the emitter.
    zero_potential_m : float
        s_B, m from the anode (see ``solve_oml``).
    current_mean_a : float
        I_av = (1/L) Int_0^L I ds, A, L the current-path length.
    """
    element_fields(ed, pos_eci_m, vel_eci_m_s, t_s, work)
    if uniform_ideal_applies(work.em_v_m, ed.cathode_drop_v, ed.emitter_impedance_ohm):
        status, anode_v, cathode_a, zero_potential_m, mean_a = solve_uniform_ideal(
            work.em_v_m, work.length_m, work.density_m3, ed.collection_width_m,
            ed.resistance_ohm_m, work.i_mean_a, work.i_first_a, work.i_node_a, work.phi_node_v)
    else:
        status, anode_v, cathode_a, zero_potential_m, mean_a = solve_oml_profile(
            work.em_v_m, work.length_m, work.density_m3, ed.collection_width_m,
            ed.resistance_ohm_m, ed.ion_mass_kg, ed.cathode_drop_v, ed.emitter_impedance_ohm,
            ed.oml_steps, _anode_guess(work.warm_start, t_s), work.i_mean_a, work.i_first_a,
            work.i_node_a, work.phi_node_v, work.guess_memory, work.oml_shots)
    n = pos_eci_m.shape[0]
    for k in range(n):
        for j in range(3):
            force_eci[k, j] = 0.0
    for j in range(3):
        total_force_eci[j] = 0.0
    if status != OmlStatus.OK.value or cathode_a <= 0.0:
        _remember_anode(work.warm_start, t_s, math.nan)
        return status, anode_v, cathode_a, zero_potential_m, mean_a
    _remember_anode(work.warm_start, t_s, anode_v)
    for e in range(n - 1):
        t = work.tangent_eci[e]
        b = work.b_eci[e]
        cx = t[1] * b[2] - t[2] * b[1]  # e_t x B, N/(A m)
        cy = t[2] * b[0] - t[0] * b[2]
        cz = t[0] * b[1] - t[1] * b[0]
        second = work.length_m[e] * work.i_first_a[e]  # Int f (s - s_e)/l_e ds / |e_t x B|
        first = work.length_m[e] * work.i_mean_a[e] - second
        if ed.kind == DUMBBELL and ed.dumbbell_load == DUMBBELL_LOAD_UNIFORM:
            first = 0.5 * work.length_m[e] * work.i_mean_a[e]
            second = first
        force_eci[e, 0] += first * cx
        force_eci[e, 1] += first * cy
        force_eci[e, 2] += first * cz
        force_eci[e + 1, 0] += second * cx
        force_eci[e + 1, 1] += second * cy
        force_eci[e + 1, 2] += second * cz
    for k in range(n):
        for j in range(3):
            total_force_eci[j] += force_eci[k, j]
    return status, anode_v, cathode_a, zero_potential_m, mean_a


@kernel
def applied_force(closed_force_eci_n, switch_closed, out_force_eci):
    """The Lorentz force actually applied, N: the closed-circuit force if the switch is closed,
    zero if it is open (MODEL.md "EMF, current and Lorentz force": switch open, I = 0).

    Parameters
    ----------
    closed_force_eci_n : ndarray, shape (n_nodes, 3)
        From :func:`closed_circuit_force`, N.
    switch_closed : bool
        State of the tether's switch.
    out_force_eci : ndarray, shape (n_nodes, 3)
        Written, N; may be ``closed_force_eci_n`` itself.
    """
    scale = 1.0 if switch_closed else 0.0
    for k in range(closed_force_eci_n.shape[0]):
        for j in range(3):
            out_force_eci[k, j] = scale * closed_force_eci_n[k, j]


@dataclass(frozen=True)
class LorentzState:
    """One evaluation of :func:`closed_circuit_force`, copied out for tests and diagnostics."""

    status: OmlStatus
    anode_potential_v: float  # Phi(0), V
    current_cathode_a: float  # I(L), A
    zero_potential_m: float  # s_B, m from the anode
    current_mean_a: float  # I_av = (1/L) Int I ds, A
    total_force_eci: np.ndarray  # (3,) F_l, N
    force_eci: np.ndarray  # (n_nodes, 3) nodal forces, N
    mid_pos_eci: np.ndarray  # (n_elem, 3) m
    v_rel_eci: np.ndarray  # (n_elem, 3) m/s
    b_eci: np.ndarray  # (n_elem, 3) T
    tangent_eci: np.ndarray  # (n_elem, 3) e_t, sub-satellite toward main
    em_v_m: np.ndarray  # (n_elem,) V/m
    density_m3: np.ndarray  # (n_elem,) N_e at the midpoints, m^-3
    length_m: np.ndarray  # (n_elem,) m
    i_mean_a: np.ndarray  # (n_elem,) A
    i_first_a: np.ndarray  # (n_elem,) A
    i_node_a: np.ndarray  # (n_elem + 1,) A
    phi_node_v: np.ndarray  # (n_elem + 1,) V


def lorentz_state(ed, pos_eci_m, vel_eci_m_s, t_s, work=None):
    """Evaluate :func:`closed_circuit_force` and return everything as a :class:`LorentzState`.

    Parameters
    ----------
    ed : Electrodynamics
    pos_eci_m, vel_eci_m_s : array_like, shape (n_nodes, 3)
        m and m/s, ECI (2 nodes for the dumbbell).
    t_s : float
        Time since the epoch, s.
    work : Workspace, optional
        Reused (and its warm start updated) if given; a fresh one (cold start) otherwise.

    Raises
    ------
    InputError
        If the arrays are not (n_nodes, 3) with n_nodes >= 2 (exactly 2 for the dumbbell).
    """
    pos = np.ascontiguousarray(pos_eci_m, dtype=np.float64)
    vel = np.ascontiguousarray(vel_eci_m_s, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] < 2 or vel.shape != pos.shape:
        raise InputError(f"pos_eci_m {pos.shape} and vel_eci_m_s {vel.shape}: must both be "
                         "(n_nodes, 3) with n_nodes >= 2")
    if ed.kind == DUMBBELL and pos.shape[0] != 2:
        raise InputError(f"pos_eci_m {pos.shape}: the dumbbell has exactly 2 nodes")
    if work is None:
        work = workspace(pos.shape[0])
    force = np.zeros_like(pos)
    total = np.zeros(3)
    status, anode_v, cathode_a, zero_m, mean_a = closed_circuit_force(
        ed, pos, vel, float(t_s), work, force, total)
    return LorentzState(
        status=OmlStatus(status), anode_potential_v=anode_v, current_cathode_a=cathode_a,
        zero_potential_m=zero_m, current_mean_a=mean_a, total_force_eci=total,
        force_eci=force, **{name: getattr(work, name).copy() for name in (
            "mid_pos_eci", "v_rel_eci", "b_eci", "tangent_eci", "em_v_m", "density_m3", "length_m",
            "i_mean_a", "i_first_a", "i_node_a", "phi_node_v")})
