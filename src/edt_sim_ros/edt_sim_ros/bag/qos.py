"""QoS profiles in the form rosbag2 (Jazzy, bag metadata version 9) stores them.

The channel metadata ``offered_qos_profiles`` is the YAML that rosbag2_storage's ``qos.cpp``
writes for a list of profiles: per profile, in this order, ``history``, ``depth``,
``reliability``, ``durability``, ``deadline``, ``lifespan``, ``liveliness``,
``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``; the policies as the
lower-case names of ``rmw_qos_*_policy_to_str`` (``keep_last``, ``reliable``, ``volatile``,
``automatic``, ...), the durations as ``{sec, nsec}``. Reading is rosbags' (it parses the
names of version 9 and the integers of version <= 8, as rosbag2 does); here its profiles become
rclpy's. The adaptation rules of rosbag2's recorder and player are here too: no library has them.
"""

import yaml
from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)

_NS_PER_S = 1_000_000_000
# rosbag2's default offer and request (rclcpp::QoS(10): keep_last 10, reliable, volatile).
DEFAULT_DEPTH = 10
# The recorder's own queue (keep_last): samples it can hold before its callbacks take them.
RECORDING_DEPTH = 1000


def _policy_name(enum, value):
    return enum(int(value)).name.lower()


def _duration_dict(duration):
    nanoseconds = int(duration.nanoseconds)
    return {"sec": nanoseconds // _NS_PER_S, "nsec": nanoseconds % _NS_PER_S}


def qos_to_dict(profile):
    """One rclpy ``QoSProfile`` as the mapping rosbag2 writes (keys in rosbag2's order)."""
    return {
        "history": _policy_name(HistoryPolicy, profile.history),
        "depth": int(profile.depth),
        "reliability": _policy_name(ReliabilityPolicy, profile.reliability),
        "durability": _policy_name(DurabilityPolicy, profile.durability),
        "deadline": _duration_dict(profile.deadline),
        "lifespan": _duration_dict(profile.lifespan),
        "liveliness": _policy_name(LivelinessPolicy, profile.liveliness),
        "liveliness_lease_duration": _duration_dict(profile.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(profile.avoid_ros_namespace_conventions),
    }


def qos_profiles_to_yaml(profiles):
    """The ``offered_qos_profiles`` string for a sequence of rclpy ``QoSProfile``s.

    Like yaml-cpp's ``Dump`` in rosbag2: block style, no trailing newline, ``[]`` if empty.
    """
    dicts = [qos_to_dict(p) for p in profiles]
    return yaml.safe_dump(dicts, sort_keys=False, default_flow_style=False).rstrip("\n")


def qos_from_rosbags(qos):
    """An rclpy ``QoSProfile`` from one that rosbags read from a bag (``rosbags.interfaces.Qos``).

    A policy rclpy does not know (rosbags' ``manual_by_node``, deprecated) becomes ``unknown``.
    """
    def policy(enum, value):
        return enum.__members__.get(value.name, enum.UNKNOWN)

    def duration(value):
        return Duration(seconds=int(value.sec), nanoseconds=int(value.nsec))

    return QoSProfile(
        history=policy(HistoryPolicy, qos.history), depth=int(qos.depth),
        reliability=policy(ReliabilityPolicy, qos.reliability),
        durability=policy(DurabilityPolicy, qos.durability),
        deadline=duration(qos.deadline), lifespan=duration(qos.lifespan),
        liveliness=policy(LivelinessPolicy, qos.liveliness),
        liveliness_lease_duration=duration(qos.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions))


def _compatibility_key(profile):
    """The policies that decide whether endpoints match (rosbag2 excludes history, lifespan)."""
    return (int(profile.reliability), int(profile.durability), profile.deadline.nanoseconds,
            int(profile.liveliness), profile.liveliness_lease_duration.nanoseconds)


def _known(policy, default):
    """``policy``, or ``default`` if it is ``unknown`` (a publisher cannot offer that)."""
    return default if policy.name == "UNKNOWN" else policy


def offer_for_replay(profiles):
    """The QoS a player offers for a topic recorded with ``profiles``.

    rosbag2's ``Rosbag2QoS::adapt_offer_to_recorded_offers``: if all recorded publishers offered
    effectively the same profile, that profile; else (or with none recorded) rosbag2's default
    offer, keep_last 10, reliable, volatile. One deviation: rosbag2 always replaces the history
    by keep_last 10, since the graph does not tell a recorder the publishers' history (it reads
    ``unknown``, depth 0); we do so only then, and keep a history that is known (a bag the sim
    wrote itself), so a replay buffers as much as the original publisher did.
    """
    profiles = list(profiles)
    if profiles and len({_compatibility_key(p) for p in profiles}) == 1:
        first = profiles[0]
        if first.history == HistoryPolicy.KEEP_ALL:
            history = {"history": HistoryPolicy.KEEP_ALL}
        elif first.history == HistoryPolicy.KEEP_LAST and first.depth > 0:
            history = {"history": HistoryPolicy.KEEP_LAST, "depth": int(first.depth)}
        else:
            history = {"history": HistoryPolicy.KEEP_LAST, "depth": DEFAULT_DEPTH}
        return QoSProfile(
            **history, reliability=_known(first.reliability, ReliabilityPolicy.RELIABLE),
            durability=_known(first.durability, DurabilityPolicy.VOLATILE),
            deadline=first.deadline, lifespan=first.lifespan,
            liveliness=_known(first.liveliness, LivelinessPolicy.SYSTEM_DEFAULT),
            liveliness_lease_duration=first.liveliness_lease_duration,
            avoid_ros_namespace_conventions=first.avoid_ros_namespace_conventions)
    return QoSProfile(depth=DEFAULT_DEPTH)


def request_for_recording(profiles, min_depth=RECORDING_DEPTH):
    """The QoS a recorder requests to hear every publisher offering ``profiles``.

    rosbag2's ``Rosbag2QoS::adapt_request_to_offers``: reliable only if every publisher is
    reliable, transient_local only if every publisher is; keep_last with the largest publisher
    depth (Jazzy: "use DDS queue depth ... as a maximum value across publishers"), but at least
    ``min_depth``: the graph reports publishers' depth as 0, and with rosbag2's 10 a Python
    recorder loses samples of any burst longer than 10 (a reliable reader acknowledges a sample
    once it is in its history, so an overwritten one is gone).
    """
    profiles = list(profiles)
    reliable = bool(profiles) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    transient = bool(profiles) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
    depth = max([int(min_depth)] + [int(p.depth) for p in profiles])
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable or not profiles
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient
        else DurabilityPolicy.VOLATILE)
