"""Message types as rosbag2 stores them: names, complete definitions, type hashes, classes.

Everything here reads the installed interface files (``<prefix>/share/<pkg>/msg/<Type>.msg``,
``.idl`` and ``.json``) found through the ament index, exactly where rosbag2 looks; nothing
needs ``rclpy.init``.

The complete definition follows rosbag2's ``LocalMessageDefinitionSource::get_full_text``
(rosbag2_cpp, Jazzy) and ``docs/message_definition_encoding.md``:

* ``ros2msg``: the root type's ``.msg`` text, then for every dependency not seen before, in
  depth-first pre-order with each type's dependencies sorted as strings (rosbag2 collects them in
  a ``std::set``), a ``"\\n"``, a line of exactly 80 ``=``, a line ``MSG: <name as written in the
  field, e.g. builtin_interfaces/Time>`` and that type's ``.msg`` text.
* ``ros2idl`` (only when a type has no ``.msg``, as rosbag2 falls back): the same with ``IDL:``
  lines and ``.idl`` texts, the root preceded by its own delimiter.
"""

import importlib
import json
import re
from functools import lru_cache
from pathlib import Path

from edt_sim_ros.core.errors import InputError

SEPARATOR = "=" * 80  # the delimiter line between definitions (rosbag2, ros2msg and ros2idl)

ENCODING_MSG = "ros2msg"
ENCODING_IDL = "ros2idl"
ENCODING_UNKNOWN = "unknown"

# rosbag2_cpp's MSG_FIELD_TYPE_REGEX: the type of every field or constant line.
_MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
# rosbag2_cpp's IDL_FIELD_TYPE_REGEX: ``#include <pkg/msg/Type.idl>``.
_IDL_INCLUDE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
# rosbag2_cpp's PRIMITIVE_TYPES, plus ``wstring`` (rosbag2 would look for a ``pkg/wstring``
# definition, fail and fall back to IDL; we treat it as the primitive it is).
_PRIMITIVES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring"})
_ROS_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$")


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


def _dependencies(text, encoding, package):
    """The dependency names of one definition text, sorted as rosbag2's ``std::set`` is."""
    if encoding == ENCODING_IDL:
        return sorted(set(_IDL_INCLUDE.findall(text)))
    found = set()
    for field_type in _MSG_FIELD_TYPE.findall(text):
        if field_type not in _PRIMITIVES:
            found.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return sorted(found)


def _delimiter(name, encoding):
    return f"{SEPARATOR}\n{'IDL' if encoding == ENCODING_IDL else 'MSG'}: {name}\n"


def _full_text(root, encoding):
    """rosbag2's ``append_recursive``; FileNotFoundError (naming it) if a definition is missing."""
    suffix = ".idl" if encoding == ENCODING_IDL else ".msg"
    seen = set()

    def append(name, depth):
        if depth <= 0:
            raise InputError(f"the definition of {root} nests deeper than 50 levels")
        package, namespace, type_ = split_type_name(name)
        path = _interface_file(package, namespace, type_, suffix)
        if path is None:
            raise FileNotFoundError(f"{package}/{namespace}/{type_}{suffix}")
        text = path.read_text(encoding="utf-8")
        result = [text]
        for dependency in _dependencies(text, encoding, package):
            if dependency not in seen:
                seen.add(dependency)
                result += ["\n", _delimiter(dependency, encoding), append(dependency, depth - 1)]
        return "".join(result)

    text = append(root, 50)
    return _delimiter(root, encoding) + text if encoding == ENCODING_IDL else text


@lru_cache(maxsize=None)
def message_definition(type_name):
    """The complete definition of a type as rosbag2 writes it into an MCAP schema.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` (or ``pkg/Type``).

    Returns
    -------
    tuple of (str, str)
        The schema encoding and the text: ``"ros2msg"``; ``"ros2idl"`` if a definition it needs
        has no ``.msg`` file; ``("unknown", "")`` if neither is installed (what rosbag2 stores
        then).

    Raises
    ------
    InputError
        If the type name is malformed.
    """
    root = normalize_type_name(type_name)
    for encoding in (ENCODING_MSG, ENCODING_IDL):
        try:
            return encoding, _full_text(root, encoding)
        except FileNotFoundError:
            continue
    return ENCODING_UNKNOWN, ""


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
