"""A law's parameters: the keyword arguments of its ``__init__``, typed by their defaults (no ROS).

Every argument of a law's ``__init__`` (after ``self``) must have a default; the default's type
is the parameter's type: bool, int, float or str.  A default of None means "unset" (the law
then uses its own fallback); the type comes from the docstring's type line then, e.g.
``inertia_kg_m2 : float or None``.  Values are checked by :func:`check_value` with the typing
rules of the scenario files (:func:`edt_validation.typed.typed`): an int parameter takes an int
only, a float parameter an int too (as a float) or text that spells a number, bool and str only
themselves (and a YAML timestamp, as its text).

The description is the first sentence of the argument's entry in the numpydoc "Parameters"
section of the class docstring (or of ``__init__``'s).  Written in the project's style,
"what it is, UNIT (>= LOW ...)", the entry also gives the units and a bound, which
:func:`check_value` enforces: ``>= x``, ``> x``, ``<= x`` or ``< x`` right after the opening
parenthesis (the first such parenthesis of the first sentence; the units are the words between
it and the comma before, and may be left out: "what it is (>= 1)").

``--controller-param name=value`` (``./edt simulate``) goes through :func:`parse_law_params`;
ROS parameters (``-p name:=value``) through
:func:`edt_controller_ros.ros_parameters.declare_law_parameters`.  Both apply these rules.
"""

import inspect
import re
from typing import NamedTuple, Optional

import yaml

from edt_controller_ros.errors import LawError
from edt_validation.typed import WrongType, typed
from edt_validation.validators import one_line, refusal

#: parameter type -> how messages name it
TYPE_NAMES = {bool: "a bool (true or false)", int: "an int (a whole number)",
              float: "a float (a number)", str: "a str (text)"}
_TYPE_WORDS = {"bool": bool, "int": int, "float": float, "str": str}
#: "[, UNIT ](OP BOUND": the units and the bound of a description in the project's style
_UNITS_AND_BOUND = re.compile(r"(?:,\s*(?P<units>[^,;()]+?)\s*)?\(\s*(?P<op>>=|<=|>|<)\s*"
                              r"(?P<bound>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")
_BOUND_CHECKS = {">=": lambda v, b: v >= b, ">": lambda v, b: v > b,
                 "<=": lambda v, b: v <= b, "<": lambda v, b: v < b}


class LawParameter(NamedTuple):
    """One keyword argument of a law's ``__init__``, as a typed parameter."""

    name: str
    type: type  #: bool, int, float or str
    default: object  #: the keyword's default; None: unset (the law's own fallback)
    description: str = ""  #: first sentence of its numpydoc entry
    units: str = ""  #: as the entry states them ("what, UNIT (>= 0)"), else ""
    bound: Optional[tuple] = None  #: (operator, number) stated in the entry, e.g. (">=", 0.0)

    def constraint(self):
        """The bound as text, e.g. ">= 0" ("" without one)."""
        return "" if self.bound is None else f"{self.bound[0]} {self.bound[1]:g}"


def numpydoc_parameters(doc):
    """{name: (type text, description text)} from a numpydoc docstring's "Parameters" section.

    Entries are ``name : type`` lines at the section's indentation (several names separated by
    commas share one entry), followed by more indented description lines; the section ends at
    the next section header (a line underlined with dashes).
    """
    lines = inspect.cleandoc(doc or "").splitlines()

    def is_header(i):
        return (i + 1 < len(lines) and lines[i].strip() != ""
                and set(lines[i + 1].strip()) == {"-"})

    start = next((i for i in range(len(lines)) if lines[i].strip() == "Parameters"
                  and is_header(i)), None)
    if start is None:
        return {}
    entries, names = {}, []
    for i in range(start + 2, len(lines)):
        line = lines[i]
        if is_header(i):
            break
        if not line.strip():
            continue
        if not line[0].isspace():
            head, _, kind = line.partition(":")
            names = [n.strip() for n in head.split(",")]
            for n in names:
                entries[n] = [kind.strip(), []]
        else:
            for n in names:
                entries[n][1].append(line.strip())
    return {n: (kind, " ".join(text)) for n, (kind, text) in entries.items()}


def first_sentence(text):
    """Up to the first full stop followed by a capital letter (or all of ``text``)."""
    return re.split(r"(?<=\.)\s+(?=[A-Z])", text.strip(), maxsplit=1)[0] if text else ""


def law_parameters(law_class):
    """The :class:`LawParameter` of each keyword argument of ``law_class.__init__``, in order.

    Raises
    ------
    LawError
        An argument without a default, ``*args`` / ``**kwargs``, or a default that is not a
        bool, int, float, str or None (None needs "bool", "int", "float" or "str" in the
        docstring's type line).
    """
    where = law_class.__name__
    try:
        signature = inspect.signature(law_class)
    except (TypeError, ValueError) as error:
        raise LawError(f"{where}: cannot read its __init__ arguments: {one_line(error)}") from None
    init = law_class.__init__
    docs = {**numpydoc_parameters("" if init is object.__init__ else inspect.getdoc(init)),
            **numpydoc_parameters(inspect.getdoc(law_class))}
    out = []
    for p in signature.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or p.default is p.empty:
            raise LawError(f"{where}.__init__: argument {p.name!r} has no default (a law's "
                           "arguments are keyword arguments with defaults: the default gives "
                           "the parameter's type)")
        kind_text, text = docs.get(p.name, ("", ""))
        kind = _default_type(p.default, kind_text, f"{where}.__init__: argument {p.name!r}")
        description = first_sentence(text)
        match = _UNITS_AND_BOUND.search(description)
        units, bound = ("", None) if match is None else (
            match["units"] or "", (match["op"], float(match["bound"])))
        out.append(LawParameter(p.name, kind, p.default, description, units, bound))
    return tuple(out)


def _default_type(default, kind_text, where):
    if default is None:
        words = re.findall(r"[a-z]+", kind_text)
        kinds = [_TYPE_WORDS[w] for w in words if w in _TYPE_WORDS]
        if len(kinds) == 1:
            return kinds[0]
        raise LawError(f"{where} defaults to None: its numpydoc type line must name one of "
                       f"bool, int, float, str (e.g. 'float or None'), got {kind_text!r}")
    if type(default) in TYPE_NAMES:
        return type(default)
    raise LawError(f"{where} defaults to {one_line(repr(default))} "
                   f"({type(default).__name__}): a parameter's default must be a bool, int, "
                   "float, str or None")


def check_value(param, value, where):
    """``value`` as ``param`` takes it (an int as a float for a float parameter).

    None is taken by a parameter whose default is None (it means unset).

    Raises
    ------
    LawError
        A value of another type, or one outside the stated bound (the message names ``where``,
        the parameter, the type or bound expected and the value).
    """
    if value is None and param.default is None:
        return None
    try:
        value = typed(value, param.type)
    except WrongType:
        raise LawError(refusal(param.name, value, f"expected {TYPE_NAMES[param.type]}" + (
            " or unset" if param.default is None else ""), where)) from None
    if param.bound is not None and not _BOUND_CHECKS[param.bound[0]](value, param.bound[1]):
        raise LawError(refusal(param.name, value, f"must be {param.constraint()}" + (
            f" {param.units}" if param.units else ""), where))
    return value


def parse_law_params(items, law_class, where="--controller-param"):
    """``["name=value", ...]`` as keyword arguments of ``law_class`` (values read as YAML).

    A later item for the same name wins.  YAML 1.1 reads ``1e-3`` (no dot) as text; a float
    parameter takes such text as the number it spells.

    Raises
    ------
    LawError
        An item without ``=``, a name the law does not take (the message lists those it does),
        a value that is not YAML or of the wrong type.
    """
    params = {p.name: p for p in law_parameters(law_class)}
    where = f"{where} of {law_class.__name__}"
    kwargs = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise LawError(f"{where}: {one_line(repr(item))}: expected NAME=VALUE, e.g. "
                           f"{next(iter(params), 'dwell_s')}=20")
        if name not in params:
            raise LawError(f"{where}: no parameter {name!r}; it takes: "
                           f"{', '.join(params) or 'none'}")
        try:
            value = yaml.safe_load(text)
        except (yaml.YAMLError, ValueError) as error:
            problem = getattr(error, "problem", None) or error
            raise LawError(f"{where}: {name} = {one_line(repr(text))}: not a YAML value "
                           f"({one_line(problem)})") from None
        kwargs[name] = check_value(params[name], value, where)
    return kwargs
