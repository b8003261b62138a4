"""Assemble one controller state from the stamped topics (pure Python, no ROS).

The sim publishes each state on six stamped topics (nodes, com, lorentz_force, lorentz_torque,
tether current, libration) with the same header.stamp. They arrive independently; the assembler
keeps the parts per stamp and hands out a :class:`~edt_controller_ros.state.ControllerState`
once, when the last part of a stamp arrives, so every value of a state is of that one stamp.
Rules:

- each stamp completes at most once; a part repeated before completion keeps the first copy;
- stamps are answered in increasing order: a part whose stamp equals the last completed stamp is
  stale and ignored (a repeated topic never triggers a second answer);
- a part whose stamp is OLDER than the last completed one starts a new run (a new sim: each topic
  is delivered in order, so one run never goes back in time): everything pending is dropped,
  :attr:`StateAssembler.runs` counts up and the new run is answered from its first state;
- when a stamp completes, older incomplete stamps can no longer complete (each topic is delivered
  in order), so they are dropped and counted;
- at most ``max_pending`` incomplete stamps are kept (the oldest is dropped beyond that).
"""

import enum

from edt_controller_ros.state import ControllerState

NS_PER_S = 1_000_000_000


class Part(enum.Enum):
    """The stamped parts of one state (one per topic of ``CONTROLLER_STATE_TOPICS``)."""

    NODES = "nodes"  #: (n, 3) node positions, m, ECI
    COM = "com"  #: (r (3,), v (3,)) centre of mass, m and m/s, ECI
    LORENTZ_FORCE = "lorentz_force"  #: (3,) closed-circuit force, N, ECI
    LORENTZ_TORQUE = "lorentz_torque"  #: (3,) its moment about the centre of mass, N m, ECI
    CURRENT = "current"  #: mean tether current flowing, A
    LIBRATION = "libration"  #: (in-plane, out-of-plane, paper) angles, rad


class Offer(enum.Enum):
    """What happened to one offered part."""

    STORED = "stored"  #: kept; its state is not complete yet
    COMPLETED = "completed"  #: it completed a state (returned with the state)
    DUPLICATE = "duplicate"  #: that part of that stamp was already there; ignored
    STALE = "stale"  #: stamp equal to the last completed one; ignored
    NEW_RUN = "new run"  #: stamp older than the last completed one: a new run starts with it


class StateAssembler:
    """Collects parts per stamp; see the module docstring for the rules.

    Parameters
    ----------
    max_pending : int
        Most incomplete stamps kept at once (>= 1).
    """

    def __init__(self, max_pending=64):
        if max_pending < 1:
            raise ValueError(f"max_pending must be >= 1, got {max_pending}")
        self.max_pending = max_pending
        self._pending = {}  # stamp_ns -> {Part: value}
        self.last_completed_ns = None
        self.runs = 1  #: runs seen: 1, plus one each time the stamps jumped back
        self.completed = 0
        self.duplicates = 0
        self.stale = 0
        self.incomplete_dropped = 0

    def offer(self, part, stamp_ns, value):
        """Add one part. Returns ``(Offer, ControllerState or None)``.

        The outcome is NEW_RUN when this part started a new run (it is then stored as the
        first part of that run's first state).
        """
        outcome = Offer.STORED
        if self.last_completed_ns is not None and stamp_ns < self.last_completed_ns:
            self.incomplete_dropped += len(self._pending)
            self._pending.clear()
            self.last_completed_ns = None
            self.runs += 1
            outcome = Offer.NEW_RUN
        if self.last_completed_ns is not None and stamp_ns == self.last_completed_ns:
            self.stale += 1
            return Offer.STALE, None
        parts = self._pending.setdefault(stamp_ns, {})
        if part in parts:
            self.duplicates += 1
            return Offer.DUPLICATE, None
        parts[part] = value
        if len(parts) < len(Part):
            if len(self._pending) > self.max_pending:
                del self._pending[min(self._pending)]
                self.incomplete_dropped += 1
            return outcome, None
        del self._pending[stamp_ns]
        older = [s for s in self._pending if s < stamp_ns]
        for s in older:
            del self._pending[s]
        self.incomplete_dropped += len(older)
        self.last_completed_ns = stamp_ns
        self.completed += 1
        return Offer.COMPLETED, self._state(stamp_ns, parts)

    def _state(self, stamp_ns, parts):
        r_com, v_com = parts[Part.COM]
        in_plane, out_of_plane, paper = parts[Part.LIBRATION]
        return ControllerState(
            stamp_ns=stamp_ns, time_s=stamp_ns / NS_PER_S, r_nodes_eci_m=parts[Part.NODES],
            r_com_eci_m=r_com, v_com_eci_mps=v_com,
            f_lorentz_closed_eci_n=parts[Part.LORENTZ_FORCE],
            tau_lorentz_closed_eci_nm=parts[Part.LORENTZ_TORQUE], libration_in_plane_rad=in_plane,
            libration_out_of_plane_rad=out_of_plane, libration_rad=paper,
            current_a=parts[Part.CURRENT])
