"""The controller in this process: sample -> ControllerState -> law -> switch fraction (no ROS).

:class:`InProcessTransport` is the closed loop's transport when the law runs in the sim's
process: each sample becomes the :class:`~edt_controller_ros.state.ControllerState` the
controller node would assemble from the sample's messages (the same values bit for bit: the
messages carry every float64 unchanged and the node's ``time_s`` is ``stamp_ns / 1e9`` too),
and the law answers it through :func:`~edt_controller_ros.decide.decide`, as in the node.
:func:`law_from_spec` is the one way to get a law from a spec (the plug-in loader).
"""

import sys

from edt_controller_ros.decide import decide
from edt_controller_ros.errors import LawError
from edt_controller_ros.plugins import build_law
from edt_controller_ros.state import ControllerState
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.loop.protocol import Answer


def law_from_spec(spec, params=()):
    """A new law object for a controller spec and ``["NAME=VALUE", ...]`` parameters.

    ``spec`` is a registered name (the built-ins and the entry-point group
    ``edt_controller_ros.laws``) or ``path/to/file.py:ClassName``
    (:func:`edt_controller_ros.plugins.build_law`).

    Raises
    ------
    InputError
        A bad spec or parameter (edt_controller_ros's LawError, the same one-line message).
    """
    try:
        return build_law(spec, params)
    except LawError as error:
        raise InputError(str(error)) from None


def controller_state(sample):
    """The :class:`~edt_controller_ros.state.ControllerState` of a
    :class:`~edt_sim_ros.loop.sample.Sample` (its read-only arrays shared, not copied)."""
    return ControllerState(
        stamp_ns=sample.stamp_ns, time_s=sample.time_s, r_nodes_eci_m=sample.r_nodes_eci_m,
        r_com_eci_m=sample.r_com_eci_m, v_com_eci_mps=sample.v_com_eci_mps,
        f_lorentz_closed_eci_n=sample.f_lorentz_closed_eci_n,
        tau_lorentz_closed_eci_nm=sample.tau_lorentz_closed_eci_nm,
        libration_in_plane_rad=sample.libration_in_plane_rad,
        libration_out_of_plane_rad=sample.libration_out_of_plane_rad,
        libration_rad=sample.libration_rad, current_a=sample.current_a)


class InProcessTransport:
    """A control law in this process, answering every state it is sent (the last one too, as in
    the graph) with one :class:`~edt_sim_ros.loop.protocol.Answer` stamped with the state's
    stamp.

    Parameters
    ----------
    law : object with ``command(state) -> bool`` (or a fraction in [0, 1])
    """

    def __init__(self, law):
        self.law = law
        self._pending = []

    def wait_for_controller(self, timeout_s):
        """The law is here: True at once."""
        return True

    def command_publishers(self):
        """One: the law."""
        return 1

    def surviving_command_publishers(self):
        """One: the law (it never dies)."""
        return 1

    def command_publisher_names(self):
        """The law's class name."""
        return [type(self.law).__name__]

    def send(self, sample, with_marker):
        """Ask the law about ``sample`` (the marker is for viewers: ignored)."""
        self._pending.append(Answer(sample.stamp_ns, decide(self.law, controller_state(sample))))

    def send_orbit(self, record):
        """An orbit's record: not part of a law's state (ignored)."""

    def receive(self, wait_s):
        """The law's answer to the last state (never waits)."""
        answers, self._pending = self._pending, []
        return answers

    def warn(self, text):
        """Print ``edt: <text>`` on stderr."""
        print(f"edt: {text}", file=sys.stderr)
