"""Named QoS profiles of the graph contract (no bare ``10`` anywhere in the project).

Importing this module does not initialise rclpy: a ``QoSProfile`` is a plain value object.
"""

from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)

#: History depth of the lockstep topics (states and commands).
#: In lockstep the sim publishes one state and then waits for one command, so at most ONE sample
#: per topic is ever in flight and a depth of 1 would already lose nothing. The margin covers
#: the cases where nobody waits: free-run (``lockstep: false``), a command that timed out (the sim
#: holds the last command and steps on) and ``play`` of a bag. With RELIABLE + KEEP_LAST a sample
#: is lost only when a reader falls more than ``depth`` samples behind, so 100 lets a controller
#: lag 100 control periods before anything is dropped; the memory cost is small (a PoseArray of 21
#: nodes is ~1.2 kB, so 100 of them ~120 kB per topic).
LOCKSTEP_DEPTH = 100


def _reliable_volatile(depth):
    """RELIABLE, VOLATILE, KEEP_LAST ``depth``: the shape of every profile of the contract."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


#: States (sim -> controllers) and commands (controller -> sim): every sample must arrive.
#: RELIABLE: lost samples are re-sent; VOLATILE: a late joiner gets no stale state of an earlier
#: step (the sim waits for its controller to connect before publishing the first state).
LOCKSTEP_QOS = _reliable_volatile(LOCKSTEP_DEPTH)

#: Liveliness lease of a command publisher (a controller), s.  A controller whose process dies
#: (SIGKILL, a crash, a frozen machine) stops asserting its liveliness, and the sim's
#: subscription reports it "not alive" one lease after its last assertion: a second, where
#: DDS discovery alone takes the participant lease (about 20 s with Fast DDS) to drop it.  With
#: LIVELINESS_AUTOMATIC, DDS asserts it from its own thread (Fast DDS: every 2/3 of the lease,
#: rmw_fastrtps' choice), so a law that computes for a long time, holding Python's GIL or not,
#: stays alive: a stalled controller is a miss, a dead one is lost.  1 s leaves a third of a
#: second for a late announcement on a loaded machine; a late one only matters at a miss (the
#: sim asks only then) and recovers at the next announcement.
COMMAND_LIVELINESS_LEASE_S = 1.0

#: Commands (controller -> sim): :data:`LOCKSTEP_QOS` with LIVELINESS_AUTOMATIC and a lease of
#: :data:`COMMAND_LIVELINESS_LEASE_S`.  Both sides use it: DDS matches a publisher only if it
#: offers a lease no longer than the subscriber requests (a publisher with ROS' default infinite
#: lease, such as a bare ``ros2 topic pub``, does not match the sim: give it this profile).
#: Recorders request the default (infinite) lease, so they match it.
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE,
                         liveliness=LivelinessPolicy.AUTOMATIC,
                         liveliness_lease_duration=Duration(seconds=COMMAND_LIVELINESS_LEASE_S))

#: ``/clock``. rclpy's ``TimeSource`` (``use_sim_time``) subscribes with BEST_EFFORT, VOLATILE,
#: KEEP_LAST 1 (so is rclcpp's ``ClockQoS``). A RELIABLE publisher is compatible with BEST_EFFORT
#: and with RELIABLE subscribers (a recorder), so the clock is offered RELIABLE; only the newest
#: time matters to a clock, hence depth 1. Subscribers of our own tools use this profile too.
CLOCK_DEPTH = 1
CLOCK_QOS = _reliable_volatile(CLOCK_DEPTH)

#: The optional RViz / Foxglove marker: only the newest picture matters, so depth 1; RELIABLE
#: (RViz's default subscriber is RELIABLE, and BEST_EFFORT viewers still match).
VISUALIZATION_DEPTH = 1
VISUALIZATION_QOS = _reliable_volatile(VISUALIZATION_DEPTH)

#: ``/rosout`` as rcl offers it (``rcl_qos_profile_rosout_default``, Jazzy): KEEP_LAST 1000,
#: RELIABLE, TRANSIENT_LOCAL, lifespan 10 s. Our nodes never create this publisher (rclpy does);
#: the profile is what the sim's bag records as offered for the log message it writes.
ROSOUT_DEPTH = 1000
ROSOUT_LIFESPAN_S = 10
ROSOUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ROSOUT_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        lifespan=Duration(seconds=ROSOUT_LIFESPAN_S))

#: ``/edt/scenario``: published once, and every late joiner (a viewer, ``./edt record`` or
#: ``ros2 bag record`` started later) must still get it: TRANSIENT_LOCAL ("latched"), RELIABLE,
#: KEEP_LAST 1 (there is one scenario per run).  A subscriber must ask for TRANSIENT_LOCAL too to
#: get the sample published before it joined; a VOLATILE one still matches, for what comes later.
LATCHED_DEPTH = 1
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LATCHED_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: ``/diagnostics``: RELIABLE, VOLATILE (as diagnostic_updater and the aggregator use it); a few
#: samples of margin for a slow reader of a 1 Hz topic.
DIAGNOSTICS_DEPTH = 10
DIAGNOSTICS_QOS = _reliable_volatile(DIAGNOSTICS_DEPTH)
