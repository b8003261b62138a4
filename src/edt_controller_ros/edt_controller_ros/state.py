"""The state a control law sees: SI values only, no ROS (the wrapper builds it from messages)."""

import math
from dataclasses import dataclass

import numpy as np


_FLOAT64 = np.dtype(np.float64)


def _frozen_array(value, shape, what):
    arr = value  # a read-only float64 array that owns its data (a sample's) is shared as it is
    if not (type(arr) is np.ndarray and arr.dtype is _FLOAT64 and arr.base is None
            and not arr.flags.writeable):
        arr = np.array(value, dtype=np.float64)  # a copy: the state owns its data
        arr.setflags(write=False)
    if arr.ndim != len(shape) or (shape[0] is not None and arr.shape[0] != shape[0]) \
            or arr.shape[-1] != shape[-1]:
        raise ValueError(f"{what} must have shape {shape}, got {arr.shape}")
    return arr


@dataclass(frozen=True, eq=False)
class ControllerState:
    """One simulated state, as the sim published it (all arrays read-only float64).

    Attributes
    ----------
    stamp_ns : int
        header.stamp shared by the state's stamped topics, integer ns of sim time.
    time_s : float
        The same time in seconds.
    r_nodes_eci_m : ndarray (n, 3)
        Node positions, m, ECI; row 0 the main satellite, row -1 the sub-satellite.
    r_com_eci_m, v_com_eci_mps : ndarray (3,)
        Centre of mass position (m) and velocity (m/s), ECI.
    f_lorentz_closed_eci_n : ndarray (3,)
        Total Lorentz force the CLOSED circuit gives in this state, N, ECI (published whatever
        the switch is).
    tau_lorentz_closed_eci_nm : ndarray (3,)
        Moment of the CLOSED circuit's nodal Lorentz forces about the centre of mass,
        sum_k (r_k - r_G) x F_k, N m, ECI: the real current profile's moment (the load is not
        uniform; MODEL.md "Dumbbell model"), published whatever the switch is.
    libration_in_plane_rad, libration_out_of_plane_rad, libration_rad : float
        Pitch, roll and the paper's angle, rad (MODEL.md "Libration angle").
    current_a : float
        Mean tether current actually flowing, A (0 while the switch is open), as the sim
        published it with this state's stamp (``/edt/tether/current``).
    """

    stamp_ns: int
    time_s: float
    r_nodes_eci_m: np.ndarray
    r_com_eci_m: np.ndarray
    v_com_eci_mps: np.ndarray
    f_lorentz_closed_eci_n: np.ndarray
    tau_lorentz_closed_eci_nm: np.ndarray
    libration_in_plane_rad: float
    libration_out_of_plane_rad: float
    libration_rad: float
    current_a: float = math.nan

    def __post_init__(self):
        # a field is set again only when it changes (a copy, a conversion): the in-process loop
        # builds one state per control period from values that already have the right types
        fields = self.__dict__
        nodes = _frozen_array(fields["r_nodes_eci_m"], (None, 3), "r_nodes_eci_m")
        if nodes.shape[0] < 2:
            raise ValueError(f"r_nodes_eci_m needs at least the two end nodes, got {nodes.shape}")
        fields["r_nodes_eci_m"] = nodes
        for name in ("r_com_eci_m", "v_com_eci_mps", "f_lorentz_closed_eci_n",
                     "tau_lorentz_closed_eci_nm"):
            fields[name] = _frozen_array(fields[name], (3,), name)
        for name in ("time_s", "libration_in_plane_rad", "libration_out_of_plane_rad",
                     "libration_rad", "current_a"):
            if type(fields[name]) is not float:
                fields[name] = float(fields[name])
        if type(fields["stamp_ns"]) is not int:
            fields["stamp_ns"] = int(fields["stamp_ns"])

    @property
    def r_main_eci_m(self):
        """Main satellite position (node 0), m, ECI."""
        return self.r_nodes_eci_m[0]

    @property
    def r_sub_eci_m(self):
        """Sub-satellite position (last node), m, ECI."""
        return self.r_nodes_eci_m[-1]
