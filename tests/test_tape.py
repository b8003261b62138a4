"""Tape tethers (tether.cross_section: tape; issue 18): collection by the perimeter, conduction,
mass and stiffness by the area.

Oracles (OML theory, Sanmartin, Martinez-Sanchez and Ahedo 1993, with the round wire's
diameter d replaced by p / pi for the collection and pi d^2 / 4 by A = w t for the conduction;
Sanmartin et al., Adv. Space Res. 56 (2015) for tapes):

* the short-tether limit (l = L/L* << 1, the ohmic drop negligible), ideal emitter:
  Phi = E_m (L - s), I(L) = e N_e (p / pi) sqrt(2 e E_m / m_e) (2/3) L^(3/2);
* the exact l = 4 point of the normalised solution, i_av = I_av / (sigma_c E_m A) = 3/4, where
  L* = [9 pi^2 m_e sigma_c^2 E_m R^2 / (128 e^3 N_e^2)]^(1/3) with R = 2 A / p (the scaling
  L*^(3/2) ~ sigma_c E_m A / (N_e p) of the equations, which for a round wire is R = d/2);
* the element mass rho A l_e and the axial stiffness E A of the ANCF.
"""

import math

import numpy as np
import pytest

from edt_sim_ros.core.oml import (ELECTRON_MASS_KG as M_E, ELEMENTARY_CHARGE_C as E_C, OmlStatus,
                                  solve_oml_profile)
from edt_sim_ros.core.simulation import build_electro, build_mechanics
from edt_sim_ros.scenarios import load

TAPE = ["tether.cross_section=tape", "tether.width_m=0.02", "tether.thickness_m=5e-5"]
FIELD_V_M = 0.15
DENSITY_M3 = 1e11


def _tape(overrides=()):
    scenario = load("reference", TAPE + list(overrides))
    return scenario, build_electro(scenario, build_mechanics(scenario))


def _solve(ed, length_m, n_elem=20, steps=4000):
    out = [np.empty(n_elem), np.empty(n_elem), np.empty(n_elem + 1), np.empty(n_elem + 1)]
    status, _, cathode_a, _, mean_a = solve_oml_profile(
        np.full(n_elem, FIELD_V_M), np.full(n_elem, length_m / n_elem),
        np.full(n_elem, DENSITY_M3), ed.collection_width_m, ed.resistance_ohm_m, ed.ion_mass_kg,
        0.0, 0.0, steps, math.nan, *out)
    assert status == OmlStatus.OK.value
    return cathode_a, mean_a


def _characteristic_length_m(sigma_s_m, area_m2, perimeter_m):
    radius = 2.0 * area_m2 / perimeter_m
    return (9 * math.pi ** 2 * M_E * sigma_s_m ** 2 * FIELD_V_M * radius ** 2
            / (128 * E_C ** 3 * DENSITY_M3 ** 2)) ** (1 / 3)


def test_short_tape_collects_by_its_perimeter():
    scenario, ed = _tape()
    w, t = scenario.tether.width_m, scenario.tether.thickness_m
    perimeter = 2 * (w + t)
    length_m = 0.01 * _characteristic_length_m(scenario.electro.conductivity_s_m, w * t, perimeter)
    closed_form = (E_C * DENSITY_M3 * perimeter / math.pi * math.sqrt(2 * E_C * FIELD_V_M / M_E)
                   * 2 / 3 * length_m ** 1.5)
    cathode_a, _ = _solve(ed, length_m)
    assert cathode_a == pytest.approx(closed_form, rel=5e-4)  # measured -2.0e-4 (ohmic drop)


def test_tape_at_l_4_carries_three_quarters_of_its_short_circuit_current():
    scenario, ed = _tape()
    w, t = scenario.tether.width_m, scenario.tether.thickness_m
    sigma = scenario.electro.conductivity_s_m
    length_m = 4.0 * _characteristic_length_m(sigma, w * t, 2 * (w + t))
    _, mean_a = _solve(ed, length_m)
    assert mean_a / (sigma * FIELD_V_M * w * t) == pytest.approx(0.75, rel=3e-4)  # measured 1.4e-6


def test_tape_mass_and_stiffness_follow_its_area():
    scenario, _ = _tape(["tether.elements=10"])
    mech = build_mechanics(scenario)
    area = scenario.tether.width_m * scenario.tether.thickness_m
    assert mech.line_density == pytest.approx(scenario.tether.density_kg_m3 * area, rel=1e-15)
    assert mech.axial_stiffness == pytest.approx(scenario.tether.youngs_modulus_pa * area,
                                                 rel=1e-15)
    element_mass = scenario.tether.density_kg_m3 * area * scenario.tether.length_m / 10
    assert mech.mass_off == pytest.approx(element_mass / 6, rel=1e-15)
