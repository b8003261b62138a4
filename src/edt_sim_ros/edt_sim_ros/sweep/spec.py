"""The sweep file: its schema (frozen dataclasses), strict loading, and expansion into runs.

A sweep file is YAML::

    name: length                  # the output folder's name (letters, digits, . _ -)
    scenario: reference           # a shipped scenario's name, or a path relative to this file
    duration_s: 600               # simulated time of every run, s ... or orbits: 1 (exactly one)
    control_period_s: 1.0         # s between two states / commands (default 1)
    until_altitude_m: 250000      # stop a run below this mean perigee altitude, m (default 0: off)
    record_period_s: 600          # s between two states a run's bag keeps (default 0: all)
    keep: bag                     # what a run keeps beside its row: bag (default) or series
    set: ["tether.elements=10"]   # overrides applied to every run, first
    grid:                         # the cartesian product of these overrides (in file order) ...
      tether.length_m: [5000, 10000, 20000]
    runs:                         # ... or a list of runs instead of a grid (not both)
      - {label: short, set: ["tether.length_m=5000"]}
    controllers: [always_on, passive]   # every grid point (or run) with every controller
    plots: [current_mean_a, force_mean_n]   # metrics drawn as bar charts (default: PLOTS;
                                            # any of analysis.metrics.METRIC_KEYS)

``keep: series`` keeps each run's time series as ``series/NNN-LABEL-CONTROLLER.npz``
(:mod:`edt_sim_ros.analysis.series_file`, the arrays a bag's analysis reads, bit for bit) instead
of recording a bag: the run encodes and writes no message, and its row comes from the series in
memory (:mod:`edt_sim_ros.analysis.series_recorder`).  In-process runs only (not ``--graph``).

An unknown key, a value of the wrong type or out of range is an
:class:`~edt_sim_ros.core.errors.InputError` naming the file, the key and what is allowed.  The
overrides of ``set`` are checked on the scenario at load time (they apply to every run); those of
a grid point or a run are checked by the run itself, so a bad one is one failed row.
"""

import dataclasses
import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from edt_sim_ros.analysis.metrics import METRIC_KEYS
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.scenarios import load, resolve
from edt_validation.typed import WrongType, typed
from edt_validation.validators import finite_non_negative, finite_positive, refusal, require

#: metrics drawn as bar charts when the sweep file has no ``plots`` key
PLOTS = ("current_mean_a", "force_mean_n", "switch_on_fraction")

#: what a run keeps beside its row (the ``keep`` key): a bag, or its series (no bag)
KEEP_BAG, KEEP_SERIES = "bag", "series"
KEEPS = (KEEP_BAG, KEEP_SERIES)

_FOLDER_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(frozen=True)
class RunEntry:
    """One run of a ``runs:`` list."""

    label: str  # the run's name in the table and its bag's file name
    set: tuple = ()  # its overrides, ``section.key=value`` strings, applied after the sweep's


@dataclass(frozen=True)
class GridAxis:
    """One key of a ``grid:`` and the values it takes."""

    key: str  # a scenario key, e.g. tether.length_m
    values: tuple  # its values (numbers, strings or booleans), in the file's order


@dataclass(frozen=True)
class SweepSpec:
    """A whole sweep, as read from its file (see the module docstring for the keys)."""

    name: str  # output folder name
    scenario: str  # a shipped name, or an absolute path (resolved against the sweep file)
    controllers: tuple  # law names (edt_controller_ros.laws.LAWS, or executables with --graph)
    duration_s: float | None = None  # simulated time of every run, s; None: ``orbits``
    orbits: float | None = None  # run length in orbital periods; None: ``duration_s``
    control_period_s: float = 1.0  # s
    until_altitude_m: float = 0.0  # m; 0: run the whole duration
    record_period_s: float = 0.0  # s; 0: every state in the bag
    keep: str = KEEP_BAG  # what each run keeps: KEEP_BAG (its bag) or KEEP_SERIES (no bag)
    set: tuple = ()  # overrides applied to every run
    grid: tuple = ()  # GridAxis, ...: cartesian product
    runs: tuple = ()  # RunEntry, ...: a list instead of a grid
    plots: tuple = PLOTS  # metric names drawn as bar charts
    source: str = ""  # the sweep file, for messages


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: everything a worker needs (plain values, picklable)."""

    index: int  # 0-based position in the sweep (and the table)
    label: str  # grid point ("tether.length_m=5000") or run label; "base" without grid or runs
    scenario: str  # shipped name or absolute path
    overrides: tuple  # sweep ``set`` then the point's / run's overrides
    controller: str
    duration_s: float | None  # s; None: ``orbits``
    orbits: float | None
    control_period_s: float  # s
    bag: str  # bag file name, relative to the sweep's output folder
    grid_values: tuple = ()  # (key, value) pairs of the grid point, for the table's columns
    until_altitude_m: float = 0.0  # m; 0: run the whole duration
    record_period_s: float = 0.0  # s; 0: every state in the bag
    keep: str = KEEP_BAG  # KEEP_BAG: record ``bag``; KEEP_SERIES: write ``series`` instead
    series: str = ""  # series file name (KEEP_SERIES), relative to the sweep's output folder


# --- small named validators: each returns the checked value or raises InputError -------------
def _problem(source, key, value, allowed):
    return InputError(refusal(key, value, allowed, source))


def text(source, key, value):
    """A non-empty string."""
    if not isinstance(value, str) or not value.strip():
        raise _problem(source, key, value, "must be a non-empty string")
    return value


def folder_name(source, key, value):
    """A name usable as one folder: letters, digits, '.', '_', '-'; not starting with '.'."""
    if not isinstance(value, str) or not _FOLDER_NAME.fullmatch(value):
        raise _problem(source, key, value, "must be a folder name: letters, digits, '.', '_' "
                                           "and '-', starting with a letter or digit")
    return value


def number(source, key, value, validator=finite_positive):
    """A finite number that ``validator`` accepts (default > 0; ``finite_non_negative``: >= 0).
    YAML 1.1 reads ``1e3`` as text: accepted, as in a scenario."""
    try:
        value = typed(value, float)
    except WrongType:
        raise _problem(source, key, value, validator(None)) from None
    return require(value, validator, key, InputError, source)


def choice(source, key, value, allowed):
    """One of the strings ``allowed``."""
    if value not in allowed:
        raise _problem(source, key, value, "must be one of " + ", ".join(allowed))
    return value


def string_list(source, key, value, non_empty=False):
    """A list of non-empty strings (no duplicates)."""
    if not isinstance(value, list) or (non_empty and not value):
        raise _problem(source, key, value, "must be a " + ("non-empty " if non_empty else "")
                       + "list of strings")
    for position, item in enumerate(value):
        text(source, f"{key}[{position}]", item)
    if len(set(value)) != len(value):
        raise _problem(source, key, value, "must not repeat an entry")
    return tuple(value)


def override(source, key, value):
    """A ``section.key=value`` string."""
    text(source, key, value)
    name, sep, _ = value.partition("=")
    if not sep or not name.strip():
        raise _problem(source, key, value, "must be section.key=value, e.g. tether.length_m=5000")
    return value


def mapping(source, key, value, fields):
    """A mapping whose keys are all among ``fields``."""
    if not isinstance(value, dict):
        raise _problem(source, key, value, "must be a mapping of keys")
    unknown = sorted(str(k) for k in set(value) - set(fields))
    if unknown:
        where = f"in {key}" if key else "at the top level"
        raise InputError(f"{source}: unknown key '{unknown[0]}' {where} (allowed: "
                         + ", ".join(sorted(fields)) + ")")
    return value


# --- the file -------------------------------------------------------------------------------
_TOP_KEYS = tuple(f.name for f in dataclasses.fields(SweepSpec) if f.name != "source")
_RUN_KEYS = tuple(f.name for f in dataclasses.fields(RunEntry))


def load_sweep(path):
    """Read a sweep file strictly into a :class:`SweepSpec`.

    Parameters
    ----------
    path : str or Path
        The YAML file.  A scenario given as a path is resolved against the file's folder.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        The file cannot be read or parsed; an unknown key; a value of the wrong type or out of
        range; the scenario does not exist; an override of ``set`` is not allowed on it.
    """
    path = Path(path)
    source = str(path)
    try:
        tree = yaml.safe_load(path.read_text())
    except OSError as error:
        raise InputError(f"cannot read sweep file {path}: {error.strerror}") from None
    except (yaml.YAMLError, ValueError) as error:
        raise InputError(f"{path}: not valid YAML: {' '.join(str(error).split())}") from None
    return sweep_from_dict(tree, source, base_dir=path.resolve().parent)


def sweep_from_dict(tree, source="<sweep>", base_dir="."):
    """A :class:`SweepSpec` from a parsed sweep file (a dict), checked as :func:`load_sweep`.

    Parameters
    ----------
    tree : dict
        The file's content.
    source : str
        Where it came from, for messages.
    base_dir : str or Path
        The folder a scenario path is relative to.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        As :func:`load_sweep`.
    """
    if tree is None:
        tree = {}
    if not isinstance(tree, dict):
        raise InputError(f"{source}: a sweep file must be a mapping of keys, not "
                         f"{type(tree).__name__}")
    mapping(source, "", tree, _TOP_KEYS)
    for required in ("name", "scenario", "controllers"):
        if required not in tree:
            raise InputError(f"{source}: missing key '{required}' (required: name, scenario, "
                             "controllers, and duration_s or orbits)")
    values = {
        "name": folder_name(source, "name", tree["name"]),
        "scenario": _scenario(source, text(source, "scenario", tree["scenario"]), Path(base_dir)),
        "controllers": string_list(source, "controllers", tree["controllers"], non_empty=True),
        "source": source,
    }
    if ("duration_s" in tree) == ("orbits" in tree):
        raise InputError(f"{source}: give exactly one of duration_s (s) and orbits (orbital "
                         "periods)")
    for key in ("duration_s", "orbits", "control_period_s"):
        if key in tree:
            values[key] = number(source, key, tree[key])
    for key in ("until_altitude_m", "record_period_s"):
        if key in tree:
            values[key] = number(source, key, tree[key], finite_non_negative)
    if "keep" in tree:
        values["keep"] = choice(source, "keep", tree["keep"], KEEPS)
    if "set" in tree:
        values["set"] = tuple(override(source, f"set[{i}]", item) for i, item in
                              enumerate(string_list(source, "set", tree["set"])))
    if "grid" in tree and "runs" in tree:
        raise InputError(f"{source}: give a grid or a list of runs, not both")
    if "grid" in tree:
        values["grid"] = _grid(source, tree["grid"])
    if "runs" in tree:
        values["runs"] = _runs(source, tree["runs"])
    if "plots" in tree:
        values["plots"] = string_list(source, "plots", tree["plots"])
        for position, metric in enumerate(values["plots"]):
            if metric not in METRIC_KEYS:
                raise _problem(source, f"plots[{position}]", metric,
                               "must be a metric: " + ", ".join(METRIC_KEYS))
    spec = SweepSpec(**values)
    try:  # the sweep-wide overrides apply to every run: a bad one is the file's error
        load(spec.scenario, spec.set)
    except InputError as error:
        raise InputError(f"{source}: set: {error}") from None
    return spec


def _scenario(source, value, base_dir):
    looks_like_path = Path(value).suffix in (".yaml", ".yml") or "/" in value
    if looks_like_path:
        path = (base_dir / value).resolve()
        if not path.is_file():
            raise _problem(source, "scenario", value, f"no such file ({path})")
        return str(path)
    try:
        resolve(value)
    except InputError as error:
        raise InputError(f"{source}: scenario: {error}") from None
    return value


def _grid(source, tree):
    if not isinstance(tree, dict) or not tree:
        raise _problem(source, "grid", tree, "must be a mapping of scenario keys to lists of "
                                             "values")
    axes = []
    for key, values in tree.items():
        if not isinstance(key, str) or not key.strip() or "=" in key:
            raise _problem(source, "grid key", key, "must be a scenario key such as "
                                                    "tether.length_m")
        if not isinstance(values, list) or not values:
            raise _problem(source, f"grid.{key}", values, "must be a non-empty list of values")
        for position, value in enumerate(values):
            if not isinstance(value, (bool, int, float, str)):
                raise _problem(source, f"grid.{key}[{position}]", value,
                               "must be a number, a string or true/false")
        axes.append(GridAxis(key=key, values=tuple(values)))
    return tuple(axes)


def _runs(source, items):
    if not isinstance(items, list) or not items:
        raise _problem(source, "runs", items, "must be a non-empty list of {label, set}")
    entries = []
    for position, item in enumerate(items):
        where = f"runs[{position}]"
        mapping(source, where, item, _RUN_KEYS)
        if "label" not in item:
            raise InputError(f"{source}: {where}: missing key 'label'")
        label = text(source, f"{where}.label", item["label"])
        overrides = string_list(source, f"{where}.set", item.get("set", []))
        entries.append(RunEntry(label=label, set=tuple(
            override(source, f"{where}.set[{i}]", o) for i, o in enumerate(overrides))))
    labels = [entry.label for entry in entries]
    if len(set(labels)) != len(labels):
        raise _problem(source, "runs", labels, "labels must be unique")
    return tuple(entries)


# --- expansion ------------------------------------------------------------------------------
def override_text(key, value):
    """The ``key=value`` override of one grid value, read back by the scenario loader as ``value``.

    Numbers and booleans are written as JSON (``5000``, ``0.0005``, ``true``), which YAML reads
    back to the same value; a string as is unless YAML would read it as something else.
    """
    if isinstance(value, str):
        try:
            plain = yaml.safe_load(value) == value
        except yaml.YAMLError:
            plain = False
        return f"{key}={value if plain else json.dumps(value)}"
    return f"{key}={json.dumps(value)}"


def _value_label(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)


def expand(spec):
    """The runs of a sweep, in table order: each grid point (or run) with each controller.

    Parameters
    ----------
    spec : SweepSpec

    Returns
    -------
    list of RunSpec
        Bags are named ``bags/NNN-LABEL-CONTROLLER.mcap``, series files
        ``series/NNN-LABEL-CONTROLLER.npz`` (NNN the index).
    """
    if spec.grid:
        keys = [axis.key for axis in spec.grid]
        points = []
        for combo in itertools.product(*(axis.values for axis in spec.grid)):
            pairs = tuple(zip(keys, combo))
            points.append((",".join(f"{k}={_value_label(v)}" for k, v in pairs),
                           tuple(override_text(k, v) for k, v in pairs), pairs))
    elif spec.runs:
        points = [(entry.label, entry.set, ()) for entry in spec.runs]
    else:
        points = [("base", (), ())]
    runs = []
    for (label, overrides, pairs), controller in itertools.product(points, spec.controllers):
        index = len(runs)
        stem = _UNSAFE.sub("_", f"{label}-{controller}").strip("_")
        runs.append(RunSpec(
            index=index, label=label, scenario=spec.scenario,
            overrides=spec.set + tuple(overrides), controller=controller,
            duration_s=spec.duration_s, orbits=spec.orbits,
            control_period_s=spec.control_period_s, bag=f"bags/{index:03d}-{stem}.mcap",
            grid_values=pairs, until_altitude_m=spec.until_altitude_m,
            record_period_s=spec.record_period_s, keep=spec.keep,
            series=f"series/{index:03d}-{stem}.npz"))
    return runs
