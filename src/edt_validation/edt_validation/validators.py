"""Small named validators and the one-line message they end in (no ROS, standard library only).

A validator takes a value and returns None when the value is allowed, else what is allowed, as
the end of a sentence: ``finite_positive(-1.0) == "must be a finite number > 0"``.  Validators
that take arguments (:func:`within`, :func:`at_least`, :func:`one_of`) return one.
:func:`require` applies a validator and raises the caller's error class with the one message
style of the project, what, where and what is allowed::

    WHERE: WHAT = VALUE: ALLOWED      (e.g. "--set tether.length_m=-5: tether.length_m = -5.0:
                                       must be > 0")
    WHAT = VALUE: ALLOWED             (without a where: a function's argument)

Used by the scenario loader, the sweep files, the OML solver's arguments, the closed loop's
settings, the command line's number types, the player's options and the laws' parameters.
"""

import math
import numbers
import reprlib

_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 60
_SHOWN.maxlong = 40


def one_line(text):
    """``text`` with its control characters (newlines included) escaped, for a one-line message.
    """
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def shown(value):
    """A short, one-line repr of a user's value (a huge or self-referencing one is elided)."""
    return one_line(_SHOWN.repr(value))


def refusal(what, value, allowed, where=None):
    """The one-line message refusing ``value`` for ``what``.

    Parameters
    ----------
    what : str
        The name of what was given (a key, an argument, an option).
    value : object
        What was given.
    allowed : str
        What is allowed, as a validator says it ("must be ...").
    where : str, optional
        Where it was given (a file, ``--set ...``, a law's parameters).

    Returns
    -------
    str
    """
    message = f"{what} = {shown(value)}: {allowed}"
    return f"{where}: {message}" if where else message


def require(value, check, what, error, where=None):
    """``value`` if ``check`` allows it.

    Parameters
    ----------
    value : object
    check : callable
        A validator of this module (value -> None or what is allowed).
    what, where : str
        See :func:`refusal`.
    error : type
        The exception class to raise (the caller's: InputError, LawError, ValueError).

    Returns
    -------
    object
        ``value`` unchanged.

    Raises
    ------
    error
        With :func:`refusal`'s message when ``check`` refuses the value.
    """
    allowed = check(value)
    if allowed:
        raise error(refusal(what, value, allowed, where))
    return value


def is_number(value):
    """True for an int or a float, not a bool."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _finite(value):
    return is_number(value) and math.isfinite(value)


def finite_number(value):
    """A finite int or float."""
    return None if _finite(value) else "must be a finite number"


def finite_positive(value):
    """A finite number > 0."""
    return None if _finite(value) and value > 0 else "must be a finite number > 0"


def finite_non_negative(value):
    """A finite number >= 0."""
    return None if _finite(value) and value >= 0 else "must be a finite number >= 0"


def positive_or_infinite(value):
    """A number > 0, +inf included."""
    return None if is_number(value) and value > 0 else "must be a number > 0 (inf allowed)"


def count(value):
    """An integer >= 1 (a number of elements, steps)."""
    whole = isinstance(value, numbers.Integral) and not isinstance(value, bool)  # numpy's too
    return None if whole and value >= 1 else "must be an integer >= 1"


# The bounds below test numbers already known to be numbers (a scenario's typed value): their
# messages state the bound only.
def positive(value):
    """> 0."""
    return None if value > 0 else "must be > 0"


def non_negative(value):
    """>= 0."""
    return None if value >= 0 else "must be >= 0"


def fraction(value):
    """In (0, 1]."""
    return None if 0 < value <= 1 else "must be in (0, 1]"


def within(low, high):
    """A validator of [low, high]."""
    def check(value):
        return None if low <= value <= high else f"must be in [{low:g}, {high:g}]"
    return check


def at_least(low, why):
    """A validator of >= low; the message says ``why``."""
    def check(value):
        return None if value >= low else f"must be >= {low:g} ({why})"
    return check


def one_of(choices):
    """A validator of one of ``choices`` (strings)."""
    def check(value):
        return None if value in choices else "must be one of " + ", ".join(choices)
    return check
