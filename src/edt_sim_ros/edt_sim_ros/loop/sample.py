"""One SI sample of the simulation per control period: what crosses the loop's seam.

:func:`sample_of` computes it once from a :class:`~edt_sim_ros.core.simulation.Simulation`
(one closed-circuit Lorentz evaluation, one libration evaluation); the run's tracker, the
in-process controller and the sim node's message encoder
(:mod:`edt_sim_ros.nodes.messages`) all read this one sample.  Its arrays are read-only
copies, so a law can keep them.  :func:`sample_of_batch` is the same sample from what the
kernel that stepped to the state evaluated there
(:meth:`~edt_sim_ros.core.simulation.Simulation.advance_samples` with ``closed_lorentz``): the
closed loop's every control period in one kernel call instead of several from Python.
"""

import dataclasses

import numpy as np

from edt_msgs_py.values import NS_PER_S, seconds_to_ns
from edt_sim_ros.core.diagnostics import LibrationAngles
from edt_sim_ros.core.sampling import TRACE_COLUMNS


def _frozen(array):
    array.setflags(write=False)
    return array


@dataclasses.dataclass(frozen=True, eq=False, slots=True)
class Sample:
    """The state at one stamp, SI units, ECI (arrays read-only float64).

    Attributes
    ----------
    stamp_ns : int
        Simulated time, integer ns (the ``header.stamp`` of the state's messages).
    r_nodes_eci_m : ndarray (n, 3)
        Node positions, m; row 0 the main satellite, row -1 the sub-satellite.
    r_com_eci_m, v_com_eci_mps : ndarray (3,)
        Centre of mass position, m, and velocity, m/s.
    f_lorentz_closed_eci_n : ndarray (3,)
        Total Lorentz force the closed circuit gives in this state, N (whatever the switch).
    tau_lorentz_closed_eci_nm : ndarray (3,)
        Its moment about the centre of mass, sum_k (r_k - r_G) x F_k, N m.
    libration_in_plane_rad, libration_out_of_plane_rad, libration_rad : float
        Pitch, roll and the paper's angle, rad (MODEL.md "Libration angle"); this order
        everywhere at the seam (the ``/edt/libration`` message's x, y, z).
    current_a : float
        Mean tether current flowing, A (0 while the switch is open).
    switch_fraction : float
        The switch fraction u applied over the step that ended here (0 open, 1 closed).
    """

    stamp_ns: int
    r_nodes_eci_m: np.ndarray
    r_com_eci_m: np.ndarray
    v_com_eci_mps: np.ndarray
    f_lorentz_closed_eci_n: np.ndarray
    tau_lorentz_closed_eci_nm: np.ndarray
    libration_in_plane_rad: float
    libration_out_of_plane_rad: float
    libration_rad: float
    current_a: float
    switch_fraction: float

    @property
    def time_s(self):
        """The stamp in seconds (``stamp_ns / 1e9``, as a controller reads it from a message)."""
        return self.stamp_ns / NS_PER_S

    @property
    def libration_angles(self):
        """The core's :class:`LibrationAngles` (in-plane, out-of-plane, paper), rad."""
        return LibrationAngles(self.libration_in_plane_rad, self.libration_out_of_plane_rad,
                               self.libration_rad)


def sample_of(sim, switch_fraction):
    """The :class:`Sample` of ``sim``'s present state.

    Parameters
    ----------
    sim : Simulation
    switch_fraction : float
        The switch fraction applied over the step just taken.

    Raises
    ------
    SimulationError
        The closed-circuit evaluation failed (the OML solve).
    """
    r_com, v_com, angles = sim.center_of_mass_and_libration()
    lorentz = sim.closed_lorentz_now_eci()  # one closed-circuit evaluation per state
    return _sample(sim, r_com, v_com, lorentz.force_eci_n, lorentz.moment_eci_nm, angles,
                   sim.current_a, switch_fraction)


_IN_PLANE, _OUT_OF_PLANE, _PAPER, _CURRENT = (
    TRACE_COLUMNS.index(name) for name in ("libration_in_plane_rad", "libration_out_of_plane_rad",
                                           "libration_rad", "current_a"))


def sample_of_batch(sim, batch, switch_fraction):
    """:func:`sample_of` of ``sim``'s present state from what ``sim.advance_samples`` observed
    of it with ``closed_lorentz`` (the one sample of ``batch``; the same values bit for bit:
    the same kernels on the same state)."""
    row = batch.rows[0]
    com, lorentz = batch.com, batch.lorentz
    return _sample(sim, com[0].copy(), com[1].copy(), lorentz[0].copy(), lorentz[1].copy(),
                   (row[_IN_PLANE], row[_OUT_OF_PLANE], row[_PAPER]), row[_CURRENT],
                   switch_fraction)


def _sample(sim, r_com, v_com, force, moment, angles, current_a, switch_fraction):
    """The :class:`Sample` of ``sim``'s present state from its parts (arrays of its own, frozen
    here; ``angles`` in-plane, out-of-plane, paper)."""
    in_plane, out_of_plane, paper = angles
    return Sample(
        stamp_ns=seconds_to_ns(sim.time_s), r_nodes_eci_m=_frozen(sim.pos_eci_m.copy()),
        r_com_eci_m=_frozen(r_com), v_com_eci_mps=_frozen(v_com),
        f_lorentz_closed_eci_n=_frozen(force), tau_lorentz_closed_eci_nm=_frozen(moment),
        libration_in_plane_rad=float(in_plane), libration_out_of_plane_rad=float(out_of_plane),
        libration_rad=float(paper), current_a=float(current_a),
        switch_fraction=float(switch_fraction))
