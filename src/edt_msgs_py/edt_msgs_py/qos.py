"""Named QoS profiles of the graph contract (no bare ``10`` anywhere in the project).

Importing this module does not initialise rclpy: a ``QoSProfile`` is a plain value object.
"""

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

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
