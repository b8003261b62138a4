"""Frame ids of the graph contract (REP-103: SI units, radians).

- ``ECI_FRAME`` ("eci"): Earth-centred inertial, X to the vernal equinox, Z to the North Pole
  (MODEL.md "Frames and time"). Positions m, velocities m/s, forces N.
- ``COM_FRAME`` ("com"): origin at the centre of mass of the tether system, axes PARALLEL to ECI
  (it translates, it does not rotate). It is the ``child_frame_id`` of ``/edt/com`` (so the twist,
  expressed in the child frame, holds the ECI components of the velocity) and the frame of the
  ``/edt/tether/marker`` line strip.
- ``LVLH_FRAME`` ("lvlh"): the local-vertical local-horizontal frame of the centre of mass; the
  frame id of ``/edt/libration``, whose angles are measured in it (MODEL.md "Libration angle").
"""

ECI_FRAME = "eci"
COM_FRAME = "com"
LVLH_FRAME = "lvlh"
