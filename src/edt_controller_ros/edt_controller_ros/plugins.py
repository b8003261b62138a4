"""Where laws come from: the entry-point group ``edt_controller_ros.laws`` and law files (no ROS).

A controller spec is either

- a NAME registered in the entry-point group :data:`ENTRY_POINT_GROUP`: the built-in laws are
  registered there by this package's ``setup.py``, and a separately installed package adds its
  own laws the same way (``entry_points={"edt_controller_ros.laws": ["my_law =
  my_pkg.my_module:MyLaw"]}``), so one lookup serves both; or
- ``path/to/file.py:ClassName``: the class is loaded from that file (it needs no package).

A law class is a class with ``command(state) -> bool``; its ``__init__``'s keyword arguments are
its parameters (:mod:`edt_controller_ros.parameters`).  :func:`build_law` turns a spec and
``name=value`` items into a law object; every failure is one :class:`LawError` line.
"""

import hashlib
import importlib.metadata
import importlib.util
import inspect
import re
import sys
from pathlib import Path
from typing import NamedTuple

from edt_controller_ros.errors import LawError
from edt_controller_ros.laws import LAWS
from edt_controller_ros.parameters import law_parameters, parse_law_params
from edt_validation.validators import one_line

#: the entry-point group of laws (name -> "module:Class")
ENTRY_POINT_GROUP = "edt_controller_ros.laws"
#: ``path/to/file.py:ClassName``
_FILE_SPEC = re.compile(r"^(?P<path>.+\.py):(?P<name>[A-Za-z_]\w*)$")
FILE_SPEC_FORM = "path/to/file.py:ClassName"


def registered_laws():
    """{name: importlib.metadata.EntryPoint} of :data:`ENTRY_POINT_GROUP`.

    The built-in laws come first, in the order of ``LAWS``; then the others, as discovered.

    Raises
    ------
    LawError
        Two installed packages register the same name for different classes.
    """
    found = {}
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        other = found.setdefault(entry.name, entry)
        if other.value != entry.value:
            raise LawError(f"controller {entry.name!r} is registered twice in entry-point group "
                           f"{ENTRY_POINT_GROUP}: {other.value} ({distribution(other)}) and "
                           f"{entry.value} ({distribution(entry)}); uninstall one")
    order = {name: i for i, name in enumerate(LAWS)}
    return dict(sorted(found.items(), key=lambda item: order.get(item[0], len(order))))


def distribution(entry):
    """The name of the installed package that registers ``entry`` ("?" if unknown)."""
    return entry.dist.name if getattr(entry, "dist", None) is not None else "?"


def law_class(spec):
    """The law class of a controller spec: a registered NAME or ``path/to/file.py:ClassName``.

    Raises
    ------
    LawError
        An unknown name (the message lists the known ones), a file that is missing, does not
        import (a syntax error: its line) or has no such class, an entry point that does not
        load, or a class without ``command()`` or with arguments that cannot be parameters.
    """
    match = _FILE_SPEC.match(spec)
    if match:
        return class_from_file(Path(match["path"]), match["name"])
    if spec.endswith(".py") or ".py:" in spec:
        raise LawError(f"controller {spec!r}: a law file is given as {FILE_SPEC_FORM}")
    laws = registered_laws()
    entry = laws.get(spec)
    if entry is None:
        raise LawError(f"controller {spec!r} is not a built-in law; known: "
                       f"{', '.join(laws) or 'none'}; or give {FILE_SPEC_FORM}")
    where = f"controller {spec!r} ({entry.value}, from {distribution(entry)})"
    try:
        loaded = entry.load()
    except Exception as error:  # anything its import raises: one line, not a traceback
        raise LawError(f"{where}: cannot load it: {type(error).__name__}: "
                       f"{one_line(error)}") from None
    return checked_law_class(loaded, where)


def is_law_spec(spec):
    """True for a law file spec (``path/to/file.py:ClassName``) or a registered law's name."""
    return bool(_FILE_SPEC.match(spec)) or spec in registered_laws()


def absolute_spec(spec):
    """``spec`` with a law file's path made absolute (for a process started elsewhere)."""
    match = _FILE_SPEC.match(spec)
    return f"{Path(match['path']).resolve()}:{match['name']}" if match else spec


def class_from_file(path, name):
    """The class ``name`` of the Python file ``path``, imported as a module of its own.

    Raises
    ------
    LawError
        As :func:`law_class`, for a file.
    """
    if not path.is_file():
        raise LawError(f"controller file {path}: no such file (give {FILE_SPEC_FORM})")
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:12]
    module_name = "_edt_law_" + re.sub(r"\W", "_", path.stem) + "_" + digest
    module_spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module  # as an import would (dataclasses and pickle look there)
    try:
        module_spec.loader.exec_module(module)
    except SyntaxError as error:
        del sys.modules[module_name]
        raise LawError(f"controller file {path}:{error.lineno}: syntax error: "
                       f"{one_line(error.msg)}") from None
    except Exception as error:  # anything its import raises: one line, not a traceback
        del sys.modules[module_name]
        raise LawError(f"controller file {path}: importing it failed: {type(error).__name__}: "
                       f"{one_line(error)}") from None
    found = getattr(module, name, None)
    if found is None:
        classes = [n for n, v in vars(module).items()
                   if inspect.isclass(v) and v.__module__ == module_name]
        raise LawError(f"controller file {path}: no {name!r} in it; its classes: "
                       f"{', '.join(classes) or 'none'}")
    return checked_law_class(found, f"controller {path}:{name}")


def checked_law_class(candidate, where):
    """``candidate`` if it is a class with ``command()`` whose arguments can be parameters.

    Raises
    ------
    LawError
        Otherwise.
    """
    if not (inspect.isclass(candidate) and callable(getattr(candidate, "command", None))):
        raise LawError(f"{where}: {getattr(candidate, '__name__', repr(candidate))} is not a law "
                       "class (a class with a method command(state) -> bool)")
    law_parameters(candidate)
    return candidate


def instantiate(cls, kwargs, where):
    """``cls(**kwargs)``; a ValueError or TypeError of the law's ``__init__`` as one line.

    Raises
    ------
    LawError
        The law rejected its arguments.
    """
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as error:
        raise LawError(f"{where}: {cls.__name__} rejected its parameters: "
                       f"{one_line(error)}") from None


def build_law(spec, params=()):
    """A new law object for a controller spec and ``["name=value", ...]`` parameters.

    Raises
    ------
    LawError
        A bad spec (:func:`law_class`) or parameter
        (:func:`~edt_controller_ros.parameters.parse_law_params`).
    """
    cls = law_class(spec)
    return instantiate(cls, parse_law_params(params, cls), f"controller {spec}")


class LawInfo(NamedTuple):
    """What ``./edt controllers`` shows of one registered law."""

    name: str
    target: str  #: "module:Class"
    distribution: str  #: the installed package that registers it
    doc: str  #: first line of the class docstring ("" if it cannot be loaded)
    parameters: tuple  #: LawParameter, ...
    error: str = ""  #: why it cannot be loaded, or ""


def law_catalog():
    """:class:`LawInfo` of every registered law; one that does not load carries its error.

    Raises
    ------
    LawError
        As :func:`registered_laws`.
    """
    out = []
    for name, entry in registered_laws().items():
        try:
            cls = law_class(name)
        except LawError as error:
            out.append(LawInfo(name, entry.value, distribution(entry), "", (), str(error)))
            continue
        doc = (cls.__doc__ or "").strip().splitlines()
        out.append(LawInfo(name, entry.value, distribution(entry), doc[0] if doc else "",
                           law_parameters(cls)))
    return out
