"""What a control law is: any object with ``command(state) -> bool`` (no ROS in a law)."""

from typing import Protocol, runtime_checkable

from edt_controller_ros.state import ControllerState


@runtime_checkable
class ControlLaw(Protocol):
    """A current-switch law.

    ``command`` is called exactly once per simulated state, in time order, and returns the switch
    for the next control period: True = circuit closed (current flows), False = open. A law may
    keep memory between calls (e.g. the previous state); it may define ``reset()`` to forget it.
    """

    def command(self, state: ControllerState) -> bool:
        ...
