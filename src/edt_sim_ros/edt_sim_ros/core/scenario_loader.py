"""Strict loading of scenario YAML files and ``--set key=value`` overrides.

An unknown key, a value of the wrong type or a value out of range is an
:class:`~edt_sim_ros.core.errors.InputError` whose message names the source (file or
override), the field, the value and what is allowed.
"""

import dataclasses
import math
from datetime import datetime
from pathlib import Path

import yaml

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import decimal_year, parse_epoch
from edt_sim_ros.core.igrf import FIRST_YEAR, LAST_YEAR
from edt_sim_ros.core.scenario import (CAPTURE_NODES, DUMBBELL_LOADS, FIELD_MODELS, MODELS,
                                       SPEED_FRAMES, Scenario)


# --- small named validators: each returns None when the value is fine, else what is allowed ---
def positive(value):
    return None if value > 0 else "must be > 0"


def non_negative(value):
    return None if value >= 0 else "must be >= 0"


def fraction(value):
    return None if 0 < value <= 1 else "must be in (0, 1]"


def within(low, high):
    def check(value):
        return None if low <= value <= high else f"must be in [{low:g}, {high:g}]"
    return check


def one_of(choices):
    def check(value):
        return None if value in choices else "must be one of " + ", ".join(choices)
    return check


def utc_epoch(value):
    """An ISO-8601 date-time with its time zone (frames.parse_epoch), inside IGRF-13's span."""
    try:
        year = decimal_year(parse_epoch(value))
    except InputError:
        return ("must be an ISO-8601 UTC date-time with its time zone, such as "
                "2024-01-01T00:00:00Z")
    if not FIRST_YEAR <= year <= LAST_YEAR:
        return f"must lie inside IGRF-13, {FIRST_YEAR:.1f} to {LAST_YEAR:.1f} (decimal year {year:.4f})"
    return None


HALF_PI = math.pi / 2

# The float keys that may be +inf (YAML .inf, or --set key=inf); every other float must be finite.
# electro.ion_mass_kg = inf: mu_i = sqrt(m_e / m_i) = 0, no ion collection (oml.solve_oml).
INFINITE_ALLOWED = frozenset({"electro.ion_mass_kg"})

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
    "orbit.altitude_m": positive,
    "orbit.inclination_rad": within(0.0, math.pi),
    "initial.in_plane_offset_rad": within(-HALF_PI, HALF_PI),
    "initial.out_of_plane_offset_rad": within(-HALF_PI, HALF_PI),
    "integrator.step_s": non_negative,
    "integrator.stability_fraction": fraction,
    "integrator.dumbbell_step_s": positive,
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
    if path is not None:
        scenario = _build(scenario, _read_yaml(Path(path)), "", str(path))
        _check_consistency(scenario, str(path))
    for override in overrides:
        tree = {}
        key, value = _parse_override(override)
        _set_path(tree, key, value, f"--set {override}")
        scenario = _build(scenario, tree, "", f"--set {override}")
        _check_consistency(scenario, f"--set {override}")
    return scenario


def scenario_to_dict(scenario):
    """The scenario as plain nested dicts (for JSON summaries and bag metadata)."""
    return dataclasses.asdict(scenario)


def _read_yaml(path):
    try:
        text = path.read_text()
    except OSError as error:
        raise InputError(f"cannot read scenario file {path}: {error.strerror}") from None
    try:
        tree = yaml.safe_load(text)
    except (yaml.YAMLError, ValueError) as error:  # ValueError: a timestamp like 2024-13-01
        raise InputError(f"{path}: not valid YAML: {error}") from None
    if tree is None:
        return {}
    if not isinstance(tree, dict):
        raise InputError(f"{path}: a scenario file must be a mapping of keys, not {type(tree).__name__}")
    return tree


def _parse_override(text):
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise InputError(f"--set {text}: expected section.key=value, for example tether.length_m=5000")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except (yaml.YAMLError, ValueError):  # ValueError: a timestamp like 2024-13-01T00:00:00Z
        value = raw
    return key.strip(), value


def _set_path(tree, dotted, value, source):
    parts = dotted.split(".")
    node = tree
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise InputError(f"{source}: '{part}' is a value, not a section")
        node = child
    node[parts[-1]] = value


def _build(default, tree, prefix, source):
    """Return ``default`` (a dataclass instance) with the checked values of ``tree`` replaced."""
    if not isinstance(tree, dict):
        raise InputError(f"{source}: '{prefix.rstrip('.')}' must be a section (a mapping of keys)")
    fields = {f.name: f for f in dataclasses.fields(default)}
    unknown = sorted(set(tree) - set(fields))
    if unknown:
        where = prefix.rstrip(".") or "the top level"
        raise InputError(f"{source}: unknown key '{prefix}{unknown[0]}' (keys allowed in {where}: "
                         + ", ".join(sorted(fields)) + ")")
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
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if kind is float and isinstance(value, str):
        value = _number_or_text(value)  # YAML 1.1 reads 131e9 (no dot) as text
    if kind is str and isinstance(value, datetime):
        value = value.isoformat()  # YAML reads an unquoted 2024-01-01T00:00:00Z as a datetime
    if kind is int and isinstance(value, float) and value.is_integer():
        value = int(value)
    type_ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
    if not type_ok:
        raise InputError(f"{source}: {dotted} = {value!r}: must be {_kind_name(kind)}")
    if kind is float and not math.isfinite(value) and not (
            dotted in INFINITE_ALLOWED and value == math.inf):
        allowed = "a finite number or +inf" if dotted in INFINITE_ALLOWED else "a finite number"
        raise InputError(f"{source}: {dotted} = {value!r}: must be {allowed}")
    validator = VALIDATORS.get(dotted)
    problem = validator(value) if validator else None
    if problem:
        raise InputError(f"{source}: {dotted} = {value!r}: {problem}")
    return value


def _number_or_text(text):
    try:
        return float(text)
    except ValueError:
        return text


def _kind_name(kind):
    return {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}[kind]


def _check_consistency(scenario, source):
    if scenario.orbit.altitude_m <= scenario.tether.length_m:
        raise InputError(
            f"{source}: orbit.altitude_m = {scenario.orbit.altitude_m:g} must exceed "
            f"tether.length_m = {scenario.tether.length_m:g} (the sub-satellite hangs below the "
            "main satellite and must stay above the Earth's surface)")
