"""The sim's state as the contract's messages, built once per control period.

:func:`state_messages` turns a :class:`~edt_sim_ros.core.simulation.Simulation` into one
message per published topic, all with the same ``header.stamp`` (the simulated time), in the
contract's publication order (the unstamped topics first, then the stamped ones a controller
assembles into one state).
"""

from edt_msgs_py import convert
from edt_msgs_py.topics import (CLOCK, COM, CURRENT, LIBRATION, LIBRATION_ANGLE, LORENTZ_FORCE,
                                LORENTZ_TORQUE, SIM_PUBLISHES, SWITCH_STATE, TETHER_CURRENT,
                                TETHER_MARKER, TETHER_NODES)


def state_messages(sim, switch_applied, with_marker=False):
    """``[(topic, message), ...]`` describing the present state of ``sim``.

    Parameters
    ----------
    sim : Simulation
    switch_applied : bool
        The switch state applied over the step just taken (published on /edt/switch_state).
    with_marker : bool
        Also the tether as a LINE_STRIP marker centred on the centre of mass.
    """
    stamp = convert.stamp_from_seconds(sim.time_s)
    angle, in_plane, out_of_plane = sim.libration_angles()
    r_com, v_com = sim.center_of_mass()
    lorentz = sim.closed_lorentz_now_eci()  # one closed-circuit evaluation per state
    current_a = sim.current_a
    built = {
        CLOCK.name: convert.clock(stamp),
        CURRENT.name: convert.float64(current_a),
        LIBRATION_ANGLE.name: convert.float64(angle),
        SWITCH_STATE.name: convert.boolean(bool(switch_applied)),
        TETHER_NODES.name: convert.pose_array(sim.pos_eci, stamp),
        COM.name: convert.odometry(r_com, v_com, stamp),
        LORENTZ_FORCE.name: convert.vector3_stamped(lorentz.force_n, stamp),
        LORENTZ_TORQUE.name: convert.vector3_stamped(lorentz.moment_nm, stamp),
        TETHER_CURRENT.name: convert.tether_current(current_a, stamp),
        LIBRATION.name: convert.libration(in_plane, out_of_plane, angle, stamp),
    }
    messages = [(topic, built[topic.name]) for topic in SIM_PUBLISHES]
    if with_marker:
        messages.append((TETHER_MARKER, convert.tether_marker(sim.pos_eci, r_com, stamp)))
    return messages
