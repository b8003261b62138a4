"""List the control laws ``--controller`` takes: their one-line docs and parameters.

  ./edt controllers [SPEC ...] [--json]

Without SPEC: every registered law, the built-ins and those of separately installed packages
(entry-point group ``edt_controller_ros.laws``).  A SPEC (a name or path/to/file.py:ClassName)
shows that law only.  Each parameter is a keyword argument of the law's ``__init__``: set it with
``--controller-param NAME=VALUE`` (``./edt simulate``) or ``-p NAME:=VALUE`` (``ros2 run
edt_controller_ros controller --ros-args -p law:=SPEC``).
"""

import json

from edt_controller_ros.errors import LawError
from edt_controller_ros.parameters import law_parameters, parse_law_params
from edt_controller_ros.plugins import (ENTRY_POINT_GROUP, LawInfo, absolute_spec, instantiate,
                                        law_catalog, law_class)
from edt_sim_ros.core.errors import InputError


def controller_ros_args(spec, params=()):
    """``-p`` arguments of the generic ``controller`` executable for a spec and its parameters.

    ``["-p", "law:=SPEC", "-p", "NAME:=VALUE", ...]`` (a law file's path made absolute, each
    value as ROS reads it back, an unset one left out), checked first: the law is built once
    here, so a bad spec or parameter fails before any process starts.

    Raises
    ------
    InputError
        A bad spec or parameter (edt_controller_ros's LawError, the same one-line message).
    """
    try:
        cls = law_class(spec)
        kwargs = parse_law_params(params, cls)
        instantiate(cls, kwargs, f"controller {spec}")
    except LawError as error:
        raise InputError(str(error)) from None
    out = ["-p", f"law:={absolute_spec(spec)}"]
    for name, value in kwargs.items():
        if value is not None:
            out += ["-p", f"{name}:={ros_value(value)}"]
    return out


def ros_value(value):
    """A bool, int, float or str as the text of a ``-p name:=value`` that reads back the same
    (rcl reads a float's repr, inf and nan included, as a double)."""
    return json.dumps(value) if isinstance(value, (bool, str)) else repr(value)


def add_arguments(parser):
    parser.add_argument("specs", nargs="*", metavar="SPEC",
                        help="show only these laws: a name or path/to/file.py:ClassName")
    parser.add_argument("--json", action="store_true",
                        help="print the laws as one JSON list on one line")


def catalog(specs=()):
    """:class:`~edt_controller_ros.plugins.LawInfo` of every registered law, or of ``specs``.

    Raises
    ------
    InputError
        A spec that is not a law, or two packages registering one name.
    """
    try:
        known = law_catalog()
        if not specs:
            return known
        named = {info.name: info for info in known}
        out = []
        for spec in specs:
            if spec in named:
                out.append(named[spec])
                continue
            cls = law_class(spec)  # a file, or a name that is not registered (the error)
            doc = (cls.__doc__ or "").strip().splitlines()
            out.append(LawInfo(spec, spec, "", doc[0] if doc else "", law_parameters(cls)))
        return out
    except LawError as error:
        raise InputError(str(error)) from None


def as_dict(info):
    """A LawInfo as plain JSON values (a parameter's type by name, e.g. "float")."""
    return {"name": info.name, "target": info.target, "distribution": info.distribution,
            "doc": info.doc, "error": info.error,
            "parameters": [{"name": p.name, "type": p.type.__name__, "default": p.default,
                            "description": p.description, "units": p.units,
                            "constraint": p.constraint()} for p in info.parameters]}


def format_law(info):
    """Lines for people: name and origin, the doc, then one line per parameter."""
    origin = ", ".join(text for text in (info.target, info.distribution) if text)
    lines = [f"{info.name}  ({origin})", f"    {info.error or info.doc}"]
    for p in info.parameters:
        default = "unset" if p.default is None else json.dumps(p.default)
        lines.append(f"    --controller-param {p.name}={default}  ({p.type.__name__}) "
                     f"{p.description}")
    return lines


def run(args):
    laws = catalog(args.specs)
    if args.json:
        print(json.dumps([as_dict(info) for info in laws]))
        return 0
    for info in laws:
        print("\n".join(format_law(info)))
    if not args.specs:
        print(f"\n{len(laws)} laws (entry-point group {ENTRY_POINT_GROUP}); "
              "or --controller path/to/file.py:ClassName")
    return 0
