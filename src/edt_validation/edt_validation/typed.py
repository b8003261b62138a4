"""The strict typing of YAML values: what a field of type bool, int, float or str takes.

One engine for the scenario files and ``--set`` overrides (``edt_sim_ros.core.scenario_loader``),
the laws' parameters (``edt_controller_ros.parameters``) and the sweep files
(``edt_sim_ros.sweep.spec``).  A YAML reader gives Python values; :func:`typed` turns the few
spellings a user means as the field's type into it, and refuses every other type:

- a float field takes an int (as a float; one beyond the float range as +-inf) and text that
  spells a number (YAML 1.1 reads ``1e-3`` and ``131e9``, without a dot, as text);
- a str field takes a YAML timestamp (an unquoted ``2024-01-01T00:00:00Z``) as its ISO text;
- an int field takes a whole float (``20.0``) only where the caller allows it;
- bool is not a number, and no number is a bool.
"""

from datetime import datetime


class WrongType(ValueError):
    """A value that a field of the asked type does not take (the caller words the message)."""


def number_or_text(text):
    """The float ``text`` spells, else ``text`` unchanged."""
    try:
        return float(text)
    except ValueError:
        return text


def int_to_float(value):
    """An int as a float; one beyond the float range (a YAML 1e999 written out) as +-inf."""
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")


def typed(value, kind, whole_floats=False):
    """``value`` as a field of type ``kind`` takes it (see the module docstring).

    Parameters
    ----------
    value : object
        A value as a YAML reader (or a ROS parameter) gives it.
    kind : type
        bool, int, float or str.
    whole_floats : bool
        An int field takes a float with a whole value (20.0 -> 20).

    Returns
    -------
    object
        The value, of type ``kind``.

    Raises
    ------
    WrongType
        A value of another type.
    """
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = int_to_float(value)
    elif kind is float and isinstance(value, str):
        value = number_or_text(value)
    elif kind is str and isinstance(value, datetime):
        value = value.isoformat()
    elif kind is int and whole_floats and isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
        raise WrongType(value)
    return value
