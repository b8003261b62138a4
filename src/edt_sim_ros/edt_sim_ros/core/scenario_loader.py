"""Strict loading of scenario YAML files and ``--set key=value`` overrides.

An unknown key, a value of the wrong type or a value out of range is an
:class:`~edt_sim_ros.core.errors.InputError` whose message is one line naming the source
(file or override), the field, the value and what is allowed.  Whatever the input (binary or
non-UTF-8 bytes, YAML syntax errors, deep nesting, huge numbers), no other exception leaves
:func:`load_scenario` (tests/test_input_fuzz.py feeds it random input).

Physical sense is checked once each layer is applied: the sub-satellite stays above the
surface, the orbit above ``MIN_ALTITUDE_M``, a step given by hand inside RK4's stability
limit for the ANCF tether and a generalized-alpha step that resolves the orbit.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import yaml

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import decimal_year, parse_epoch
from edt_sim_ros.core.igrf import span
from edt_sim_ros.core.initial_state import resolved_orbit
from edt_sim_ros.core.ionosphere import F107_RANGE_SFU
from edt_sim_ros.core.tle import check_tle_line
from edt_sim_ros.core.rk4 import stable_step_kelvin_voigt
from edt_sim_ros.core.scenario import (CAPTURE_NODES, CROSS_SECTIONS, DUMBBELL_LOADS,
                                       FIELD_GENERATIONS, FIELD_MODELS, PLASMA_MODELS,
                                       ATMOSPHERES,
                                       GA_MAX_STEP_ORBIT_FRACTION, INTEGRATOR_METHODS,
                                       GA_LORENTZ_FORCE_AT, MIN_ALTITUDE_M, MODELS, SPEED_FRAMES,
                                       STEP_CONTROLS, Scenario)
from edt_validation.typed import WrongType, typed
from edt_validation.validators import (at_least, fraction, non_negative, one_line, one_of,
                                       positive, refusal, shown, within)


def _epoch_year(value):
    """Decimal year of an ISO-8601 date-time with its time zone, or None if it is not one."""
    try:
        return decimal_year(parse_epoch(value))
    except (InputError, ValueError, OverflowError):  # year 9999, or 0001 with an offset
        return None


def utc_epoch(value):
    """An ISO-8601 date-time with its time zone (frames.parse_epoch); its span against the
    field model is checked with the whole scenario (:func:`epoch_inside_field_model`)."""
    if _epoch_year(value) is None:
        return ("must be an ISO-8601 UTC date-time with its time zone, such as "
                "2024-01-01T00:00:00Z")
    return None


def eccentricity(value):
    return None if 0.0 <= value < 1.0 else "must be in [0, 1) (a closed orbit)"


HALF_PI = math.pi / 2

# The float keys that may be +inf (YAML .inf, or --set key=inf); every other float must be finite.
# electro.ion_mass_kg = inf: mu_i = sqrt(m_e / m_i) = 0, no ion collection (oml.solve_oml).
# integrator.max_strain = inf: no strain bound (a stability study that wants to see the NaN).
INFINITE_ALLOWED = frozenset({"electro.ion_mass_kg", "integrator.max_strain"})

VALIDATORS = {
    "model": one_of(MODELS),
    "earth.gravitational_constant_m3_kg_s2": positive,
    "earth.mass_kg": positive,
    "earth.equatorial_radius_m": positive,
    "earth.rotation_rate_rad_s": non_negative,
    "tether.length_m": positive,
    "tether.diameter_m": positive,
    "tether.density_kg_m3": positive,
    "tether.youngs_modulus_pa": positive,
    "tether.damping_s": non_negative,
    "tether.elements": within(1, 5000),
    "tether.gauss_points": within(2, 8),
    "main.mass_kg": positive,
    "sub.mass_kg": positive,
    "orbit.altitude_m": at_least(MIN_ALTITUDE_M, "the Karman line: below it the orbit decays "
                                                 "within a revolution"),
    "orbit.inclination_rad": within(0.0, math.pi),
    "initial.in_plane_offset_rad": within(-HALF_PI, HALF_PI),
    "initial.out_of_plane_offset_rad": within(-HALF_PI, HALF_PI),
    "integrator.method": one_of(INTEGRATOR_METHODS),
    "integrator.step_s": non_negative,
    "integrator.stability_fraction": fraction,
    "integrator.dumbbell_step_s": positive,
    "integrator.generalized_alpha_step_s": positive,
    "integrator.spectral_radius": within(0.0, 1.0),
    "integrator.newton_tolerance_m": within(1e-8, 1.0),  # ECI round-off near 7000 km: ~1e-9 m
    "integrator.generalized_alpha_lorentz_force_at": one_of(GA_LORENTZ_FORCE_AT),
    "integrator.step_control": one_of(STEP_CONTROLS),
    "integrator.step_tolerance_m": within(1e-8, 100.0),
    "integrator.min_step_s": within(1e-6, 1.0),
    "integrator.max_newton_iterations": within(2, 1000),
    "integrator.max_strain": at_least(1e-6, "inf turns the bound off"),
    "integrator.constraint_rate_rad_s": non_negative,
    "capture.node": one_of(CAPTURE_NODES),
    "capture.time_s": non_negative,
    "capture.mass_kg": positive,
    "capture.speed_mps": non_negative,
    "capture.speed_frame": one_of(SPEED_FRAMES),
    "electro.epoch": utc_epoch,
    "electro.conductivity_s_m": positive,
    "electro.electron_density_m3": positive,
    "electro.ion_mass_kg": positive,
    "electro.cathode_drop_v": non_negative,
    "electro.emitter_impedance_ohm": non_negative,
    "electro.update_period_s": non_negative,
    "electro.oml_steps": within(1, 100_000),
    "electro.field_model": one_of(FIELD_MODELS),
    "electro.dumbbell_load": one_of(DUMBBELL_LOADS),
    # --- issue 18, the environment ---
    "field.model": one_of(FIELD_GENERATIONS),
    "gravity.j2_coefficient": within(0.0, 0.1),
    "environment.plasma": one_of(PLASMA_MODELS),
    "environment.f107_sfu": within(*F107_RANGE_SFU),
    "environment.f107a_sfu": within(*F107_RANGE_SFU),
    "environment.ap": within(0.0, 400.0),
    "environment.atmosphere": one_of(ATMOSPHERES),
    "environment.update_period_s": non_negative,
    "environment.exponential_density_kg_m3": positive,
    "environment.exponential_altitude_m": non_negative,
    "environment.exponential_scale_height_m": positive,
    "main.drag_area_m2": non_negative,
    "main.drag_coefficient": non_negative,
    "sub.drag_area_m2": non_negative,
    "sub.drag_coefficient": non_negative,
    "tether.drag_coefficient": non_negative,
    "orbit.tle_line1": check_tle_line(1),
    "orbit.tle_line2": check_tle_line(2),
    "tether.cross_section": one_of(CROSS_SECTIONS),
    "tether.width_m": positive,
    "tether.thickness_m": positive,
    "orbit.eccentricity": eccentricity,
    "orbit.raan_rad": within(-2 * math.pi, 2 * math.pi),
    "orbit.argument_of_perigee_rad": within(-2 * math.pi, 2 * math.pi),
    "orbit.true_anomaly_rad": within(-2 * math.pi, 2 * math.pi),
}


def load_scenario(path, overrides=()):
    """Load a scenario file and apply ``key=value`` overrides on top.

    Parameters
    ----------
    path : str or Path or None
        YAML file; None starts from the schema's defaults.
    overrides : iterable of str
        ``section.key=value`` strings; the value is read as YAML (``5000``, ``true``, ``ancf``).

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        The file cannot be read or parsed, or a key, type or value is not allowed.
    """
    scenario = Scenario()
    layers = []  # (source, top-level sections it set), in order: for the consistency checks
    if path is not None:
        source = one_line(str(path))
        tree = _read_yaml(Path(path), source)
        scenario = _build(scenario, tree, "", source)
        layers.append((source, set(tree) if isinstance(tree, dict) else set()))
    for override in overrides:
        source = one_line(f"--set {override}")
        tree = {}
        key, value = _parse_override(override, source)
        _set_path(tree, key, value, source)
        scenario = _build(scenario, tree, "", source)
        layers.append((source, set(tree)))
    _check_consistency(scenario, layers)
    return scenario


def scenario_to_dict(scenario):
    """The scenario as plain nested dicts (for JSON summaries and bag metadata)."""
    return dataclasses.asdict(scenario)


# --- one-line messages ---
def yaml_problem(error):
    """One line for a YAML error: where (line, column, 1-based), what the parser found and, if
    it says so, the construct it was in (PyYAML's own message spans six lines)."""
    def at(mark):
        return f"line {mark.line + 1}, column {mark.column + 1}"

    if isinstance(error, yaml.reader.ReaderError):  # a control character such as NUL
        code = error.character if isinstance(error.character, int) else ord(error.character)
        return f"character {error.position + 1}: #x{code:04x} is not allowed ({error.reason})"
    problem = getattr(error, "problem", None)
    mark = getattr(error, "problem_mark", None)
    if not (problem and mark):
        return one_line(" ".join(str(error).split()))
    text = f"{at(mark)}: {problem}"
    context, context_mark = getattr(error, "context", None), getattr(error, "context_mark", None)
    if context:
        text += f" ({context}" + (f" from {at(context_mark)})" if context_mark else ")")
    return one_line(" ".join(text.split()))


def utf8_text(data, source):
    """The text of a scenario file's bytes, or the InputError naming the first bad byte."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InputError(f"{source}: not a text file: byte 0x{data[error.start]:02x} at offset "
                         f"{error.start} is not UTF-8 (a scenario file is UTF-8 YAML)") from None


def parse_yaml(text, source):
    """``yaml.safe_load(text)``, every failure turned into a one-line InputError."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise InputError(f"{source}: not valid YAML at {yaml_problem(error)}") from None
    except (ValueError, OverflowError) as error:  # a timestamp like 2024-13-01, !!int "x"
        raise InputError(f"{source}: not valid YAML: {one_line(error)}") from None
    except RecursionError:
        raise InputError(f"{source}: not valid YAML: nested too deeply (a scenario has two "
                         "levels of sections)") from None


def _read_yaml(path, source):
    try:
        data = path.read_bytes()
    except OSError as error:
        raise InputError(f"cannot read scenario file {source}: "
                         f"{one_line(error.strerror or error)}") from None
    tree = parse_yaml(utf8_text(data, source), source)
    if tree is None:
        return {}
    if not isinstance(tree, dict):
        raise InputError(f"{source}: a scenario file must be a mapping of keys, "
                         f"not {type(tree).__name__}")
    return tree


def _parse_override(text, source):
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise InputError(f"{source}: expected section.key=value, for example tether.length_m=5000")
    try:
        value = parse_yaml(raw, source) if raw.strip() else ""
    except InputError:  # not YAML (a timestamp like 2024-13-01T00:00:00Z): taken as text
        value = raw
    return key.strip(), value


def _set_path(tree, dotted, value, source):
    parts = dotted.split(".")
    node = tree
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise InputError(f"{source}: {shown(part)} is a value, not a section")
        node = child
    node[parts[-1]] = value


def _build(default, tree, prefix, source):
    """Return ``default`` (a dataclass instance) with the checked values of ``tree`` replaced."""
    if not isinstance(tree, dict):
        raise InputError(f"{source}: {shown(prefix.rstrip('.'))} must be a section (a mapping "
                         f"of keys), not {shown(tree)}")
    fields = {f.name: f for f in dataclasses.fields(default)}
    unknown = sorted(set(tree) - set(fields), key=str)  # a YAML key may be a number or null
    if unknown:
        where = prefix.rstrip(".") or "the top level"
        raise InputError(f"{source}: unknown key {shown(f'{prefix}{unknown[0]}')} (keys allowed "
                         f"in {where}: " + ", ".join(sorted(fields)) + ")")
    values = {}
    for name, value in tree.items():
        dotted = prefix + name
        current = getattr(default, name)
        if dataclasses.is_dataclass(current):
            values[name] = _build(current, value, dotted + ".", source)
        else:
            values[name] = _check_value(dotted, value, fields[name].type, source)
    return dataclasses.replace(default, **values)


def _check_value(dotted, value, kind, source):
    try:
        value = typed(value, kind, whole_floats=True)
    except WrongType:
        raise InputError(refusal(dotted, value, f"must be {_kind_name(kind)}", source)) from None
    if kind is float and not math.isfinite(value) and not (
            dotted in INFINITE_ALLOWED and value == math.inf):
        allowed = "a finite number or +inf" if dotted in INFINITE_ALLOWED else "a finite number"
        raise InputError(refusal(dotted, value, f"must be {allowed}", source))
    validator = VALIDATORS.get(dotted)
    problem = validator(value) if validator else None
    if problem:
        raise InputError(refusal(dotted, value, problem, source))
    return value


def _kind_name(kind):
    return {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}[kind]


def ancf_stable_step_s(tether):
    """RK4's stability limit, s, for the ANCF tether (stability fraction 1), or None if none.

    The formula of ``simulation.max_step_s``: the stiffest element's highest angular frequency
    with the consistent mass, sqrt(12 E / rho) / l_e, with Kelvin-Voigt damping alpha
    (rk4.stable_step_kelvin_voigt).  None when the frequency or the limit is not a usable
    finite positive number (extreme E, rho, L or alpha).
    """
    try:
        omega_max = math.sqrt(12 * tether.youngs_modulus_pa / tether.density_kg_m3) / (
            tether.length_m / tether.elements)
        usable = 0 < omega_max ** 2 < math.inf and tether.damping_s * omega_max ** 2 < math.inf
    except (OverflowError, ZeroDivisionError):
        return None
    if not usable:
        return None
    with np.errstate(all="ignore"):
        limit = stable_step_kelvin_voigt(omega_max, tether.damping_s, 1.0)
    return float(limit) if 0 < limit < math.inf else None


def sub_above_surface(scenario):
    """None when the tether is shorter than the altitude, else what is allowed."""
    if scenario.orbit.altitude_m > scenario.tether.length_m:
        return None
    return (f"orbit.altitude_m = {scenario.orbit.altitude_m:g} must exceed tether.length_m = "
            f"{scenario.tether.length_m:g} (the sub-satellite hangs below the main satellite "
            "and must stay above the Earth's surface)")


def orbital_period_s(scenario):
    """Period of a circular orbit at the main satellite's altitude, s (None if not finite)."""
    try:
        radius = scenario.earth.equatorial_radius_m + scenario.orbit.altitude_m
        period = 2 * math.pi * math.sqrt(radius ** 3 / scenario.earth.mu_m3_s2)
    except (OverflowError, ZeroDivisionError, ValueError):
        return None
    return period if 0 < period < math.inf else None


def step_within_stability(scenario):
    """None when the ANCF's RK4 step (automatic or given by hand) is stable, else the problem."""
    integrator = scenario.integrator
    if scenario.model != "ancf" or integrator.method != "rk4" or integrator.allow_unstable_step:
        return None  # no stiffness limit: the dumbbell, generalized-alpha; or a stability study
    limit = ancf_stable_step_s(scenario.tether)
    if limit is None:
        return ("the ANCF tether's stiffest frequency sqrt(12 E / rho) / (L / N) (tether."
                "youngs_modulus_pa, density_kg_m3, length_m, elements, damping_s) gives no "
                "usable RK4 step: choose values with a finite positive stability limit")
    step = integrator.step_s
    if step > limit:
        return (f"integrator.step_s = {step:g} s exceeds RK4's stability limit {limit:.6g} s for "
                "this ANCF tether: it must be <= the limit, or 0 for the automatic one (or set "
                "integrator.allow_unstable_step: true for a stability study)")
    return None


def step_resolves_orbit(scenario):
    """None when a generalized-alpha step is at most GA_MAX_STEP_ORBIT_FRACTION of the circular
    orbital period, else the problem.  The scheme is unconditionally stable: this bounds what a
    step can mean (beyond it the step no longer describes the orbit), not its stability."""
    integrator = scenario.integrator
    if scenario.model != "ancf" or integrator.method != "generalized_alpha":
        return None
    period = orbital_period_s(scenario)
    step = integrator.step_s or integrator.generalized_alpha_step_s
    if period is None or step <= GA_MAX_STEP_ORBIT_FRACTION * period:
        return None
    which = "step_s" if integrator.step_s else "generalized_alpha_step_s"
    return (f"integrator.{which} = {step:g} s exceeds {GA_MAX_STEP_ORBIT_FRACTION:g} of the "
            f"orbital period ({GA_MAX_STEP_ORBIT_FRACTION * period:.4g} s) for "
            "generalized_alpha: the step must resolve the orbit")


def epoch_inside_field_model(scenario):
    """None when electro.epoch lies inside the span of field.model's IGRF generation."""
    year = _epoch_year(scenario.electro.epoch)
    first, last = span(scenario.field.model)
    if first <= year <= last:
        return None
    return (f"electro.epoch = {scenario.electro.epoch}: must lie inside "
            f"IGRF-{scenario.field.model[4:]}, {first:.1f} to {last:.1f} (decimal year "
            f"{year:.4f}; field.model = {scenario.field.model})")


def perigee_above_karman(scenario):
    """None when the initial orbit's perigee (the keys', or the TLE's at electro.epoch:
    initial_state.resolved_orbit) is above MIN_ALTITUDE_M, else the problem."""
    if bool(scenario.orbit.tle_line1) != bool(scenario.orbit.tle_line2):
        return "orbit.tle_line1 and orbit.tle_line2 must be given together"
    orbit = resolved_orbit(scenario)
    r_start = scenario.earth.equatorial_radius_m + orbit.altitude_m
    e = orbit.eccentricity
    r_perigee = r_start * (1.0 + e * math.cos(orbit.true_anomaly_rad)) / (1.0 + e)
    altitude = r_perigee - scenario.earth.equatorial_radius_m
    if altitude >= MIN_ALTITUDE_M:
        return None
    keys = "tle_line1/2" if scenario.orbit.tle_line1 else (
        "altitude_m, eccentricity, true_anomaly_rad")
    return (f"orbit: the perigee altitude {altitude / 1e3:.4g} km ({keys}) is below "
            f"{MIN_ALTITUDE_M / 1e3:g} km, the Karman line")


#: The checks of the whole scenario, with the sections each one reads.
CONSISTENCY_CHECKS = ((epoch_inside_field_model, {"electro", "field"}),
                      (perigee_above_karman, {"orbit", "earth", "electro"}),
                      (sub_above_surface, {"orbit", "tether"}),
                      (step_within_stability, {"model", "tether", "integrator"}),
                      (step_resolves_orbit, {"model", "integrator", "orbit", "earth"}))


def _check_consistency(scenario, layers):
    """Run the checks once on the finished scenario (so a later --set may fix an earlier one);
    a problem names the last layer (file or --set) that set a section the check reads."""
    for check, sections in CONSISTENCY_CHECKS:
        problem = check(scenario)
        if problem:
            culprits = [source for source, touched in layers if touched & sections]
            where = culprits[-1] if culprits else "the schema's defaults"
            raise InputError(f"{where}: {problem}")
