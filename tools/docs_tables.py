"""The docs' tables that mirror code, generated from the code itself.

    python tools/docs_tables.py --check    # exit 1 and name the stale blocks (tests/test_docs.py)
    python tools/docs_tables.py --write    # rewrite them in place

Three tables would go stale if written by hand:

- ``docs/graph.md``, the topic table: every topic of the graph contract (``edt_msgs_py.topics``)
  with its message type, direction, QoS profile (from ``edt_msgs_py.qos``), stamp and content,
  and the order the sim publishes a state in;
- ``docs/graph.md``, the sim node's parameters: every field of its settings dataclass with
  default, unit, bound and description (what ``ros2 param describe`` shows);
- ``docs/scenarios.md``, the scenario keys: every field of the scenario dataclasses
  (``edt_sim_ros.core.scenario``) with its default, its unit (from the key's unit suffix), what
  the loader allows (from its validators) and the schema's own comment on the field.

Each table sits between two HTML comments, ``<!-- BEGIN GENERATED: NAME ... -->`` and
``<!-- END GENERATED: NAME -->``; the text around them is written by hand.  A new topic or a new
scenario key shows up by running ``--write``; until then the docs test fails and says so.
"""

import argparse
import ast
import dataclasses
import io
import math
import re
import sys
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The unit of a scenario key, read from its name's suffix (the schema names every dimensional
# key with one).  Longest suffix first: "_rad_s" before "_s".
UNIT_SUFFIXES = (
    ("_m3_kg_s2", "m^3 kg^-1 s^-2"),
    ("_kg_m3", "kg/m^3"),
    ("_rad_s", "rad/s"),
    ("_s_m", "S/m"),
    ("_m3", "m^-3"),
    ("_m2", "m^2"),
    ("_sfu", "sfu (solar flux unit, 1e-22 W m^-2 Hz^-1)"),
    ("_mps", "m/s"),
    ("_ohm", "ohm"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_kg", "kg"),
    ("_pa", "Pa"),
    ("_nm", "N m"),
    ("_m", "m"),
    ("_s", "s"),
    ("_v", "V"),
    ("_a", "A"),
    ("_n", "N"),
)
# Float keys without a unit: a pure number, said here (a new float key without a unit suffix
# and not listed here is an error of this script, so a unit cannot be forgotten).
DIMENSIONLESS = {
    "integrator.stability_fraction": "1 (fraction)",
    "integrator.spectral_radius": "1",
    "integrator.max_strain": "1 (strain)",
    "tether.drag_coefficient": "1 (C_D)",
    "main.drag_coefficient": "1 (C_D)",
    "sub.drag_coefficient": "1 (C_D)",
    "gravity.j2_coefficient": "1",
    "orbit.eccentricity": "1",
    "environment.ap": "1 (planetary index)",
}

BEGIN = "<!-- BEGIN GENERATED: {name} (python tools/docs_tables.py --write; do not edit by hand) -->"
END = "<!-- END GENERATED: {name} -->"


# ----------------------------------------------------------------------------------- topics
def _qos_text(profile):
    """RELIABLE, VOLATILE, KEEP_LAST 100 (lifespan only when it is set)."""
    from rclpy.qos import QoSProfile

    parts = [profile.reliability.name, profile.durability.name,
             f"{profile.history.name} {profile.depth}"]
    if profile.lifespan != QoSProfile(depth=1).lifespan:
        parts.append(f"lifespan {profile.lifespan.nanoseconds / 1e9:g} s")
    return ", ".join(parts)


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def _from_schema(text):
    """The schema's comments and docstrings, as a reader of docs/ reads them: they cite the
    project's model notes as MODEL.md and its studies as the README; in docs/ both are here."""
    text = text.replace("MODEL.md", "model.md")
    return re.sub(r"\b(the )?README\b", "the docs", text)


def topics_block():
    """The topic table of docs/graph.md, from edt_msgs_py.topics."""
    from edt_msgs_py import topics

    lines = ["| topic | type | direction | QoS | stamped | content |",
             "|---|---|---|---|---|---|"]
    for topic in topics.ALL_TOPICS:
        name = f"`{topic.name}`" + ("" if topic.namespaced else " (absolute)")
        lines.append(f"| {name} | `{topic.type_string}` | {topic.direction.value} | "
                     f"{_qos_text(topic.qos)} | {'yes' if topic.stamped else 'no'} | "
                     f"{_cell(topic.content)} |")

    def names(group):
        return ", ".join(f"`{t.name}`" for t in group)

    lines += [
        "",
        f"Each control period the sim publishes, in this order: {names(topics.SIM_PUBLISHES)}.",
        f"One controller state is the stamped topics {names(topics.CONTROLLER_STATE_TOPICS)}, "
        "all with the same `header.stamp` (the sim time of the state).",
        f"With a state every `marker_period_s` of sim time: {names(topics.SIM_OPTIONAL)}. "
        f"Once, at the start, latched: {names(topics.SIM_LATCHED)}. "
        f"About 1 Hz of wall clock: {names(topics.SIM_STATUS)}. "
        f"The sim subscribes to: {names(topics.SIM_SUBSCRIBES)}.",
    ]
    return "\n".join(lines)


# -------------------------------------------------------------------------------- scenarios
def _field_comments(source):
    """{(class name, field name): comment} from the schema's source: the comment on a field's
    line and the comment-only lines right below it (the schema's continuation style)."""
    tree = ast.parse(source)
    comments = {}
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type == tokenize.COMMENT:
            comments[token.start[0]] = token.string.lstrip("#").strip()
    lines = source.splitlines()
    found = {}
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        for item in node.body:
            if not (isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name)):
                continue
            text = []
            line = item.end_lineno
            if line in comments:
                text.append(comments[line])
                line += 1
                while line <= len(lines) and lines[line - 1].strip().startswith("#"):
                    text.append(comments.get(line, ""))
                    line += 1
            found[(node.name, item.target.id)] = " ".join(" ".join(text).split())
    return found


def _number(value):
    """A float as a reader writes it: 10000, 0.0005, 1.31e11, 6.378137e6, .inf."""
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    if value == int(value) and abs(value) < 1e6:
        return str(int(value))
    if abs(value) >= 1e6 or abs(value) < 1e-4:
        for digits in range(0, 17):
            text = f"{value:.{digits}e}"
            if float(text) == value:
                mantissa, exponent = text.split("e")
                return f"{mantissa}e{int(exponent)}"
    return repr(value)


def _default_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return _number(value)
    if isinstance(value, str):
        return f'"{value}"' if value == "" else value
    return str(value)


def _unit(key, value):
    if isinstance(value, (bool, str)):
        return "—"
    if key in DIMENSIONLESS:
        return DIMENSIONLESS[key]
    leaf = key.rsplit(".", 1)[-1]
    for suffix, unit in UNIT_SUFFIXES:
        if leaf.endswith(suffix):
            return unit
    if isinstance(value, int):
        return "count"
    raise SystemExit(f"docs_tables: scenario key {key} has no unit suffix; name it with its unit "
                     "(e.g. _m, _s) or add it to DIMENSIONLESS in tools/docs_tables.py")


def _allowed(validators, infinite, key, value):
    """What the loader allows, in its own words: its validator's message for a NaN probe."""
    if isinstance(value, bool):
        return "true, false"
    check = validators.get(key)
    if check is None:
        return "any text" if isinstance(value, str) else ""
    try:
        message = check(math.nan if isinstance(value, (int, float)) else "\0")
    except Exception:  # a validator of another shape: say nothing rather than guess
        return ""
    text = (message or "").removeprefix("must be ").removeprefix("must ")
    if key in infinite and "inf" not in text:
        text += "; .inf allowed"
    return text


def scenario_leaves():
    """[(section, key, default, field comment)] for every key of the schema, in schema order."""
    from edt_sim_ros.core import scenario as schema

    comments = _field_comments(Path(schema.__file__).read_text())
    rows = []
    defaults = schema.Scenario()
    for top in dataclasses.fields(schema.Scenario):
        value = getattr(defaults, top.name)
        top_comment = comments.get(("Scenario", top.name), "")
        if dataclasses.is_dataclass(value):
            section_class = type(value).__name__
            for sub in dataclasses.fields(value):
                comment = (sub.metadata.get("doc") or comments.get((section_class, sub.name))
                           or top_comment)
                rows.append((top.name, f"{top.name}.{sub.name}", getattr(value, sub.name),
                             comment))
        else:
            rows.append(("", top.name, value, top.metadata.get("doc") or top_comment))
    return rows


def scenarios_block():
    """The key tables of docs/scenarios.md, one per section, from the scenario dataclasses."""
    from edt_sim_ros.core import scenario as schema
    from edt_sim_ros.core import scenario_loader

    validators = getattr(scenario_loader, "VALIDATORS", {})
    infinite = getattr(scenario_loader, "INFINITE_ALLOWED", frozenset())
    defaults = schema.Scenario()
    out = []
    section = None
    for top, key, value, comment in scenario_leaves():
        if top != section:
            section = top
            if top:
                doc = (type(getattr(defaults, top)).__doc__ or "").strip()
                doc = _from_schema(" ".join(doc.split("\n\n")[0].split()))
                out += ["", f"### `{top}`", "", doc, ""] if doc else ["", f"### `{top}`", ""]
            else:
                out += ["### top level", ""]
            out += ["| key | default | unit | allowed | meaning (the schema's comment) |",
                    "|---|---|---|---|---|"]
        out.append(f"| `{key}` | `{_default_text(value)}` | {_unit(key, value)} | "
                   f"{_cell(_allowed(validators, infinite, key, value))} | "
                   f"{_cell(_from_schema(comment))} |")
    return "\n".join(out).strip("\n")


# ------------------------------------------------------------------------- sim parameters
#: Where the sim node's parameters are declared (a frozen dataclass whose fields carry
#: ``description``, ``units`` and ``bound`` metadata).  If the schema moves, change this line.
SIM_SETTINGS = ("edt_sim_ros.nodes.sim_settings", "SimSettings")


def sim_parameters_block():
    """The sim node's parameter table of docs/graph.md, from its settings dataclass."""
    import importlib

    module, name = SIM_SETTINGS
    settings = getattr(importlib.import_module(module), name)
    lines = ["| parameter | default | unit | bound | meaning |", "|---|---|---|---|---|"]
    for spec in dataclasses.fields(settings):
        meta = spec.metadata
        default = spec.default
        if isinstance(default, tuple):
            default_text = "none" if not default else ", ".join(map(str, default))
        elif isinstance(default, str) and default == "":
            default_text = '`""`'
        elif isinstance(default, float):  # ROS parameters are typed: 1.0, not 1
            default_text = f"`{default!r}`"
        else:
            default_text = f"`{_default_text(default)}`"
        bound = meta.get("bound")
        bound_text = "" if bound is None else f"{bound[0]} {bound[1]:g}"
        lines.append(f"| `{spec.name}` | {default_text} | {_cell(meta.get('units', ''))} | "
                     f"{bound_text} | {_cell(meta.get('description', ''))} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------- blocks
BLOCKS = {
    "topics": ("docs/graph.md", topics_block),
    "scenario-keys": ("docs/scenarios.md", scenarios_block),
    "sim-parameters": ("docs/graph.md", sim_parameters_block),
}


def _pattern(name):
    begin = re.escape(BEGIN.format(name=name))
    end = re.escape(END.format(name=name))
    return re.compile(f"({begin})\n(.*?)\n?({end})", re.S)


def committed_and_generated(name):
    """(the block as committed, the block as generated now) for one block; a blank line
    separates each marker from the table, so every Markdown renderer sees a table."""
    path, make = BLOCKS[name]
    text = (ROOT / path).read_text()
    match = _pattern(name).search(text)
    if match is None:
        raise SystemExit(f"docs_tables: {path} lacks the markers of block {name!r}")
    return match.group(2), f"\n{make()}\n"


def write(name):
    path, make = BLOCKS[name]
    file = ROOT / path
    text = file.read_text()
    if _pattern(name).search(text) is None:
        raise SystemExit(f"docs_tables: {path} lacks the markers of block {name!r}")
    new = _pattern(name).sub(lambda m: f"{m.group(1)}\n\n{make()}\n\n{m.group(3)}", text, count=1)
    if new != text:
        file.write_text(new)
        return True
    return False


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--check", action="store_true", help="exit 1 if a block is stale")
    action.add_argument("--write", action="store_true", help="rewrite the blocks in place")
    args = parser.parse_args(argv)
    stale = []
    for name, (path, _) in BLOCKS.items():
        if args.write:
            if write(name):
                print(f"rewrote {path} ({name})")
        else:
            committed, generated = committed_and_generated(name)
            if committed != generated:
                stale.append(f"{path} ({name})")
    if stale:
        print("stale: " + ", ".join(stale) + "; run python tools/docs_tables.py --write",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
