"""QoS profiles in the form rosbag2 (Jazzy, bag metadata version 9) stores them.

The channel metadata ``offered_qos_profiles`` is the YAML that rosbag2_storage's ``qos.cpp``
writes for a list of profiles: per profile, in this order, ``history``, ``depth``,
``reliability``, ``durability``, ``deadline``, ``lifespan``, ``liveliness``,
``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``; the policies as the
lower-case names of ``rmw_qos_*_policy_to_str`` (``keep_last``, ``reliable``, ``volatile``,
``automatic``, ...), the durations as ``{sec, nsec}``. Reading also accepts the integers of
version <= 8 bags, as rosbag2 does.
"""

import yaml
from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)

from edt_sim_ros.core.errors import InputError

_NS_PER_S = 1_000_000_000
_POLICIES = (("history", HistoryPolicy), ("reliability", ReliabilityPolicy),
             ("durability", DurabilityPolicy), ("liveliness", LivelinessPolicy))
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")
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


def _policy_value(enum, key, value):
    if isinstance(value, bool):
        raise InputError(f"offered_qos_profiles: {key} {value!r} is not a policy")
    if isinstance(value, int):
        return enum(value)
    try:
        return enum[str(value).upper()]
    except KeyError:
        allowed = ", ".join(k.lower() for k in enum.__members__ if not k.startswith("RMW"))
        raise InputError(f"offered_qos_profiles: {key} {value!r} is not one of {allowed}") \
            from None


def qos_from_dict(item):
    """An rclpy ``QoSProfile`` from one rosbag2 mapping (version 9 names or <= 8 integers).

    Raises
    ------
    InputError
        If a key is missing or a value is not allowed.
    """
    try:
        policies = {key: _policy_value(enum, key, item[key]) for key, enum in _POLICIES}
        durations = {key: Duration(seconds=int(item[key]["sec"]),
                                   nanoseconds=int(item[key]["nsec"])) for key in _DURATIONS}
        depth = int(item["depth"])
        avoid = bool(item["avoid_ros_namespace_conventions"])
    except (KeyError, TypeError, ValueError) as error:
        raise InputError(f"offered_qos_profiles: a profile lacks or mangles {error}") from None
    return QoSProfile(depth=depth, avoid_ros_namespace_conventions=avoid, **policies, **durations)


def qos_profiles_from_yaml(text):
    """The list of rclpy ``QoSProfile``s in an ``offered_qos_profiles`` string ('' -> []).

    Raises
    ------
    InputError
        If the text is not a YAML list of rosbag2 profiles.
    """
    if not text:
        return []
    try:
        items = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise InputError(f"offered_qos_profiles is not YAML: {error}") from None
    if items is None:
        return []
    if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
        raise InputError("offered_qos_profiles is not a YAML list of profiles")
    return [qos_from_dict(i) for i in items]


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
