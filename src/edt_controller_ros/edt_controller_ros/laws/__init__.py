"""The control laws: pure classes with ``command(state) -> bool or float`` (no ROS), and their
registry (a float is the fraction of the current, in [0, 1]).

``LAWS`` maps the console-script name to the law class; ``make_law(name)`` builds one with its
defaults.  ``setup.py`` registers the same names in the entry-point group
``edt_controller_ros.laws``, where :mod:`edt_controller_ros.plugins` finds them together with
the laws of separately installed packages (``./edt controllers`` lists them all).

A law's parameters are the keyword arguments of its ``__init__``, typed by their defaults and
described in the numpydoc "Parameters" section of its docstring
(:mod:`edt_controller_ros.parameters`).
"""

from edt_controller_ros.laws.always_on import AlwaysOnLaw
from edt_controller_ros.laws.base import ControlLaw
from edt_controller_ros.laws.energy_rate import EnergyRateLaw
from edt_controller_ros.laws.libration_damper import LibrationDamperLaw
from edt_controller_ros.laws.libration_modulator import LibrationModulatorLaw
from edt_controller_ros.laws.on_off import OnOffLaw
from edt_controller_ros.laws.passive import PassiveLaw

#: name (= console script = ``./edt run --controller NAME``) -> law class
LAWS = {
    "on_off": OnOffLaw,
    "passive": PassiveLaw,
    "always_on": AlwaysOnLaw,
    "libration_damper": LibrationDamperLaw,
    "energy_rate": EnergyRateLaw,
    "libration_modulator": LibrationModulatorLaw,
}


def make_law(name):
    """A new instance of the law registered as ``name``.

    Raises
    ------
    KeyError
        If no law has that name (the message lists the known ones).
    """
    try:
        return LAWS[name]()
    except KeyError:
        raise KeyError(f"unknown controller {name!r}; known: {', '.join(LAWS)}") from None


__all__ = ["LAWS", "AlwaysOnLaw", "ControlLaw", "EnergyRateLaw", "LibrationDamperLaw",
           "LibrationModulatorLaw", "OnOffLaw", "PassiveLaw", "make_law"]
