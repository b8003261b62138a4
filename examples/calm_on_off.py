"""An example control law with a parameter: the paper's on-off law, but open while tumbling.

Run it in-process (no ROS graph)::

    ./edt simulate case1 --set capture.node=main --orbits 0.5 \
        --controller examples/calm_on_off.py:CalmOnOff --controller-param max_libration_deg=2

or as a controller node of the graph (the sim waits for it in lockstep)::

    ros2 run edt_controller_ros controller --ros-args \
        -p law:=examples/calm_on_off.py:CalmOnOff -p max_libration_deg:=2.0

``./edt controllers examples/calm_on_off.py:CalmOnOff`` shows its parameter.  A law needs no ROS:
``command(state)`` gets an :class:`edt_controller_ros.state.ControllerState` (SI units, ECI) and
returns True to close the circuit.
"""

import math

import numpy as np


class CalmOnOff:
    """Closed when F_l . v_G <= 0 (the force drags), unless the libration exceeds a limit.

    Parameters
    ----------
    max_libration_deg : float
        Libration angle above which the circuit stays open, deg (>= 0).
    """

    def __init__(self, max_libration_deg=20.0):
        if not (math.isfinite(max_libration_deg) and max_libration_deg >= 0.0):
            raise ValueError(f"max_libration_deg must be a finite number >= 0, got "
                             f"{max_libration_deg}")
        self.max_libration_rad = math.radians(max_libration_deg)

    def command(self, state):
        drags = np.dot(state.f_lorentz_closed_eci_n, state.v_com_eci_mps) <= 0.0
        calm = abs(state.libration_rad) <= self.max_libration_rad
        return bool(drags and calm)
