"""Message types as bags store them: names, complete definitions, type hashes, classes.

The types come from the installed interface files (``<prefix>/share/<pkg>/msg/<Type>.msg``, or
``.idl`` where a type has no ``.msg``), found through the ament index like rosbag2 does; nothing
needs ``rclpy.init``. ``rosbags``' parsers read them into a typestore, and the typestore writes
the complete definition (``ros2msg``: the type's fields, then each nested type after a line of
80 ``=`` and ``MSG: pkg/Type``), the text every MCAP reader of ROS 2 bags parses.

The RIHS01 type hash is read from the ``.json`` type description rosidl installs, the hash the
graph reports and rosbag2 records: rosbags computes its own, which differs from rosidl's for
types holding a ``char`` (``std_msgs/msg/Char`` and four more of Jazzy's).
"""

import importlib
import json
import re
import threading
from functools import lru_cache
from pathlib import Path

from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, TypesysError, get_types_from_idl, get_types_from_msg, \
    get_typestore

from edt_sim_ros.core.errors import InputError

ENCODING_MSG = "ros2msg"
ENCODING_UNKNOWN = "unknown"  # what rosbag2 stores for a type without an installed definition

_ROS_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$")
_TYPESTORE = get_typestore(Stores.EMPTY)  # filled from the installed files as types are asked for
_TYPESTORE_LOCK = threading.Lock()


def split_type_name(type_name):
    """Split ``pkg/Type`` or ``pkg/msg/Type`` into ``(pkg, namespace, Type)``.

    Raises
    ------
    InputError
        If ``type_name`` is not of either form.
    """
    match = _TYPE_NAME.match(type_name) if isinstance(type_name, str) else None
    if match is None:
        raise InputError(f"message type {type_name!r} is not of the form pkg/msg/Type "
                         "(for example std_msgs/msg/Float64)")
    package, namespace, name = match.groups()
    return package, namespace or "msg", name


def normalize_type_name(type_name):
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type`` (the form ROS 2 graphs and bags use).

    Raises
    ------
    InputError
        If ``type_name`` is not of either form.
    """
    return "/".join(split_type_name(type_name))


def type_name_of(msg_class):
    """``pkg/msg/Type`` of a generated Python message class (e.g. ``std_msgs.msg.Float64``).

    Raises
    ------
    InputError
        If ``msg_class`` is not a generated ROS message class.
    """
    parts = getattr(msg_class, "__module__", "").split(".")
    if not isinstance(msg_class, type) or len(parts) < 2 or not hasattr(
            type(msg_class), "_TYPE_SUPPORT"):
        raise InputError(f"{msg_class!r} is not a generated ROS message class")
    return normalize_type_name(f"{parts[0]}/{parts[1]}/{msg_class.__name__}")


def message_class(type_name):
    """The Python class of ``pkg/msg/Type`` (``rosidl_runtime_py``'s ``get_message`` if it is
    installed, else the same import it does).

    Raises
    ------
    InputError
        If the type is not installed.
    """
    package, namespace, name = split_type_name(type_name)
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        get_message = None
    try:
        if get_message is not None:
            return get_message(f"{package}/{namespace}/{name}")
        return getattr(importlib.import_module(f"{package}.{namespace}"), name)
    except (ImportError, AttributeError, ValueError):
        raise InputError(f"message type {package}/{namespace}/{name} is not installed "
                         f"(no Python module {package}.{namespace} with a class {name})") from None


def _interface_file(package, namespace, name, suffix):
    """``<share of package>/<namespace>/<name><suffix>``, or None if it is not installed."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        share = get_package_share_directory(package)
    except (PackageNotFoundError, ValueError):
        return None
    path = Path(share) / namespace / f"{name}{suffix}"
    return path if path.is_file() else None


def _parse_installed(type_name):
    """rosbags' parse trees of the installed definition of ``type_name`` (``.msg``, else
    ``.idl``); None if neither is installed."""
    package, namespace, name = split_type_name(type_name)
    if (path := _interface_file(package, namespace, name, ".msg")) is not None:
        return get_types_from_msg(path.read_text(encoding="utf-8"), type_name)
    if (path := _interface_file(package, namespace, name, ".idl")) is not None:
        return get_types_from_idl(path.read_text(encoding="utf-8"))
    return None


def _nested_type_names(fields):
    """The ``pkg/msg/Type`` names a parse tree's fields refer to (plain, array or sequence)."""
    for _, (node, detail) in fields:
        if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            node, detail = detail[0]
        if node == Nodetype.NAME:
            yield detail


def _register(type_name):
    """Put ``type_name`` and every type it nests into the typestore; False if one of them has
    no installed definition (then none is added)."""
    found, pending = {}, [type_name]
    while pending:
        name = pending.pop()
        if name in found or name in _TYPESTORE.fielddefs:
            continue
        parsed = _parse_installed(name)
        if parsed is None or name not in parsed:
            return False
        found.update(parsed)
        pending += [n for _, fields in parsed.values() for n in _nested_type_names(fields)]
    if found:
        _TYPESTORE.register(found)
    return True


@lru_cache(maxsize=None)
def message_definition(type_name):
    """The complete definition of a type, as an MCAP schema of a ROS 2 bag holds it.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` (or ``pkg/Type``).

    Returns
    -------
    tuple of (str, str)
        The schema encoding and the text: ``"ros2msg"`` and rosbags' text of the installed
        definitions, or ``("unknown", "")`` if the type or a type it nests has no installed
        definition (what rosbag2 stores then).

    Raises
    ------
    InputError
        If the type name is malformed, or an installed definition does not parse.
    """
    root = normalize_type_name(type_name)
    with _TYPESTORE_LOCK:
        try:
            if not _register(root):
                return ENCODING_UNKNOWN, ""
            text, _ = _TYPESTORE.generate_msgdef(root, ros_version=2)
        except TypesysError as error:
            raise InputError(f"the installed definition of {root} does not parse: {error}") \
                from None
    return ENCODING_MSG, text


@lru_cache(maxsize=None)
def type_hash(type_name):
    """The type's RIHS01 hash (``"RIHS01_<64 hex>"``) from its installed ``.json``, or ``""``.

    ``""`` is what rosbag2 stores when it knows no hash.
    """
    package, namespace, name = split_type_name(type_name)
    path = _interface_file(package, namespace, name, ".json")
    if path is None:
        return ""
    full = f"{package}/{namespace}/{name}"
    try:
        hashes = json.loads(path.read_text(encoding="utf-8")).get("type_hashes", [])
    except (ValueError, AttributeError):
        return ""
    for entry in hashes:
        if isinstance(entry, dict) and entry.get("type_name") == full:
            return str(entry.get("hash_string", ""))
    return ""
