"""Write MCAP bags in rosbag2's layout (rosbag2_storage_mcap, Jazzy) with the ``mcap`` library.

What a bag holds, record by record:

* Header: profile ``ros2``.
* One Schema per message type: name ``pkg/msg/Type``, encoding ``ros2msg`` and the complete
  definition (:func:`edt_sim_ros.bag.definitions.message_definition`).
* One Channel per topic: message encoding ``cdr``, metadata ``offered_qos_profiles`` (YAML,
  :mod:`edt_sim_ros.bag.qos`) and ``topic_type_hash`` (``RIHS01_...`` from the type's ``.json``).
* Messages: CDR bytes as ``rclpy.serialization.serialize_message`` gives them (or as received by
  a raw subscription), log_time and publish_time in integer nanoseconds, in zstd-compressed chunks.
* Metadata records: the caller's (name -> {str: str}), and at close the ``rosbag2`` record with
  ``serialized_metadata`` (the bag's rosbag2 metadata YAML, version 9) that rosbag2 writes too.

Serialize once: a message is serialized (or taken as received) once and its bytes go into the
chunk; no library writes rosbag2's MCAP layout from rclpy messages like this (rosbags' writer
writes directories, without publish times or Metadata records). Each finished chunk and each
Metadata record reaches the OS at once, so a ``kill -9`` loses only the chunk being filled
(:data:`DEFAULT_CHUNK_SIZE_B`); :mod:`edt_sim_ros.bag.recover` rebuilds a closed bag from the
rest.
"""

import operator
import os
import threading
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from edt_sim_ros.bag.definitions import (ENCODING_UNKNOWN, message_class, message_definition,
                                         normalize_type_name, type_hash, type_name_of)
from edt_sim_ros.bag.qos import qos_profiles_to_yaml, qos_to_dict
from edt_sim_ros.core.errors import InputError

PROFILE = "ros2"
MESSAGE_ENCODING = "cdr"
ROSBAG2_METADATA = "rosbag2"  # the metadata record rosbag2 reads back; reserved
ROSBAG2_METADATA_VERSION = 9  # Jazzy: QoS policies as strings
# Uncompressed bytes per chunk. A killed writer loses the chunk it was filling: 64 KiB is 27
# states of the 20-element tether (2.4 kB each), against 329 with rosbag2's 768 KiB, for a file
# under 2 % larger (zstd per chunk) and no measurable write cost (python -m bench.bag_chunks).
DEFAULT_CHUNK_SIZE_B = 64 * 1024
COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}
_UINT64_MAX = 2**64 - 1


def _library():
    try:
        from importlib.metadata import version
        return f"edt_sim_ros/{version('edt_sim_ros')}; mcap-python/{version('mcap')}"
    except Exception:  # noqa: BLE001 - the library string is informative only
        return "edt_sim_ros"


def _timestamp_ns(name, value):
    """An integer nanosecond count in [0, 2**64); floats are refused (seconds by mistake?)."""
    try:
        value = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer number of nanoseconds, "
                        f"not {type(value).__name__} {value!r}") from None
    if not 0 <= value <= _UINT64_MAX:
        raise ValueError(f"{name} = {value} ns is outside [0, 2**64)")
    return value


class BagWriter:
    """An MCAP bag being written; a context manager that always closes it.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.mcap`` file to create.
    overwrite : bool
        Replace an existing file (default); if False an existing file is an :class:`InputError`.
    compression : {"zstd", "lz4", "none"}
        Chunk compression (default zstd).
    chunk_size_b : int
        Uncompressed bytes per chunk before it is written out, B (default 64 KiB: what a
        killed writer can lose, see :data:`DEFAULT_CHUNK_SIZE_B`).

    Raises
    ------
    InputError
        If the file exists and ``overwrite`` is False, or it cannot be created.

    Examples
    --------
    >>> with BagWriter(tmp / "run.mcap") as bag:                        # doctest: +SKIP
    ...     bag.add_topic("/edt/current", "std_msgs/msg/Float64", [qos])
    ...     bag.write("/edt/current", Float64(data=1.5), log_time_ns=10**9)
    ...     bag.add_metadata("scenario", {"yaml": text})

    Closing happens at the end of the ``with`` block, also when it raises, and is idempotent:
    a run that fails keeps what it recorded in a complete, readable file.
    """

    def __init__(self, path, *, overwrite=True, compression="zstd",
                 chunk_size_b=DEFAULT_CHUNK_SIZE_B):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression {compression!r} is not one of {sorted(COMPRESSIONS)}")
        self.path = Path(path)
        try:
            self._stream = open(self.path, "wb" if overwrite else "xb")
        except FileExistsError:
            raise InputError(f"{self.path} exists; remove it or choose another path") from None
        except OSError as error:
            raise InputError(f"cannot create bag {self.path}: {error.strerror}") from None
        self._lock = threading.RLock()
        self._closed = False
        self._schemas = {}  # type name -> schema id
        self._topics = {}  # topic -> dict(channel id, type, qos dicts, hash)
        self._counts = {}  # topic -> messages written
        self._metadata_names = set()
        self._time_range_ns = None
        try:
            self._writer = Writer(self._stream, chunk_size=int(chunk_size_b),
                                  compression=COMPRESSIONS[compression])
            self._writer.start(profile=PROFILE, library=_library())
        except BaseException:
            self._stream.close()
            raise

    # -- context manager -------------------------------------------------------------------

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    @property
    def closed(self):
        """True once :meth:`close` has run."""
        return self._closed

    @property
    def topics(self):
        """``{topic: pkg/msg/Type}`` of the topics added so far."""
        with self._lock:
            return {name: info["type"] for name, info in self._topics.items()}

    @property
    def message_count(self):
        """Messages written so far, all topics."""
        with self._lock:
            return sum(self._counts.values())

    @property
    def message_counts(self):
        """``{topic: messages written so far}``."""
        with self._lock:
            return dict(self._counts)

    def _check_open(self):
        if self._closed:
            raise ValueError(f"bag {self.path} is closed")

    # -- content ---------------------------------------------------------------------------

    def add_topic(self, topic, msg_type, offered_qos_profiles=(), topic_type_hash=None):
        """Add a topic (an MCAP channel, and the schema of its type if new).

        Parameters
        ----------
        topic : str
            Fully qualified topic name, e.g. ``/edt/current``.
        msg_type : str or type
            ``pkg/msg/Type`` (or ``pkg/Type``), or the generated message class.
        offered_qos_profiles : sequence of rclpy.qos.QoSProfile
            The profiles the topic's publishers offered (stored as rosbag2's YAML; may be empty).
        topic_type_hash : str, optional
            ``RIHS01_...``; default: the hash in the type's installed ``.json`` (or "").

        Raises
        ------
        InputError
            If the type name is malformed or the type is not installed, or the topic was
            already added with another type.
        """
        type_name = (normalize_type_name(msg_type) if isinstance(msg_type, str)
                     else type_name_of(msg_type))
        with self._lock:
            self._check_open()
            if self._known_topic(topic, type_name):
                return
            encoding, text = message_definition(type_name)
            if encoding == ENCODING_UNKNOWN:
                message_class(type_name)  # InputError if the type does not exist at all
            profiles = list(offered_qos_profiles)
            digest = type_hash(type_name) if topic_type_hash is None else str(topic_type_hash)
            self._add_channel(topic, type_name, (encoding, text.encode("utf-8")),
                              MESSAGE_ENCODING,
                              {"offered_qos_profiles": qos_profiles_to_yaml(profiles),
                               "topic_type_hash": digest},
                              [qos_to_dict(p) for p in profiles])

    def add_stored_topic(self, topic, type_name, schema, message_encoding, channel_metadata):
        """Add a topic exactly as another bag stores it (what :mod:`~edt_sim_ros.bag.recover`
        copies): the schema and the channel metadata are kept byte for byte.

        Parameters
        ----------
        topic : str
        type_name : str
            The schema's name, ``pkg/msg/Type``.
        schema : tuple of (str, bytes)
            The schema's encoding (``ros2msg``, ...) and data.
        message_encoding : str
            The channel's (``cdr``).
        channel_metadata : mapping of str to str
            The channel's metadata (``offered_qos_profiles``, ``topic_type_hash``).

        Raises
        ------
        InputError
            If the topic was already added with another type.
        """
        with self._lock:
            self._check_open()
            if self._known_topic(topic, type_name):
                return
            try:
                qos = yaml.safe_load(channel_metadata.get("offered_qos_profiles", "")) or []
            except yaml.YAMLError:
                qos = []
            self._add_channel(topic, type_name, schema, message_encoding, dict(channel_metadata),
                              qos if isinstance(qos, list) else [])

    def _known_topic(self, topic, type_name):
        """True if ``topic`` is in the bag with ``type_name``; InputError if with another."""
        if topic not in self._topics:
            return False
        if self._topics[topic]["type"] != type_name:
            raise InputError(f"topic {topic} is already in {self.path} with type "
                             f"{self._topics[topic]['type']}, not {type_name}")
        return True

    def _add_channel(self, topic, type_name, schema, message_encoding, metadata, qos_dicts):
        """Register the schema of ``type_name`` (once) and the channel of ``topic``."""
        if type_name not in self._schemas:
            encoding, data = schema
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding=encoding, data=data)
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding=message_encoding,
            schema_id=self._schemas[type_name], metadata=metadata)
        self._topics[topic] = {"channel": channel_id, "type": type_name,
                               "encoding": message_encoding,
                               "hash": metadata.get("topic_type_hash", ""), "qos": qos_dicts}
        self._counts[topic] = 0

    def write(self, topic, message, log_time_ns, publish_time_ns=None, sequence=None):
        """Append one message of an added topic.

        Parameters
        ----------
        topic : str
            A topic given to :meth:`add_topic` before.
        message : ROS message or bytes
            The message (serialized here with ``rclpy.serialization.serialize_message``) or its
            CDR bytes, e.g. from a raw subscription.
        log_time_ns : int
            Receive/log time, ns (an integer; rosbag2's ``recv_timestamp``).
        publish_time_ns : int, optional
            Publication time, ns (rosbag2's ``send_timestamp``); default ``log_time_ns``.
        sequence : int, optional
            MCAP sequence number; default the topic's message counter (1, 2, ...).

        Raises
        ------
        KeyError
            If the topic was not added.
        TypeError, ValueError
            If a time is not an integer in [0, 2**64), or the bag is closed.
        """
        log_time_ns = _timestamp_ns("log_time_ns", log_time_ns)
        publish_time_ns = log_time_ns if publish_time_ns is None else _timestamp_ns(
            "publish_time_ns", publish_time_ns)
        if isinstance(message, (bytes, bytearray, memoryview)):
            data = bytes(message)
        else:
            from rclpy.serialization import serialize_message
            data = serialize_message(message)
        with self._lock:
            self._check_open()
            try:
                info = self._topics[topic]
            except KeyError:
                raise KeyError(f"topic {topic} was not added to {self.path} "
                               "(call add_topic first)") from None
            self._counts[topic] += 1
            self._writer.add_message(
                channel_id=info["channel"], log_time=log_time_ns, data=data,
                publish_time=publish_time_ns,
                sequence=self._counts[topic] if sequence is None else int(sequence) % 2**32)
            self._stream.flush()  # a chunk the writer just finished reaches the OS now
            low, high = self._time_range_ns or (log_time_ns, log_time_ns)
            self._time_range_ns = (min(low, log_time_ns), max(high, log_time_ns))

    def add_metadata(self, name, data):
        """Store a Metadata record (e.g. the scenario a run was made from).

        Parameters
        ----------
        name : str
            The record's name; each name once per bag; ``rosbag2`` is reserved.
        data : mapping of str to str

        Raises
        ------
        ValueError
            If the name is reserved or used already, or the bag is closed.
        TypeError
            If a key or value is not a string.
        """
        if not isinstance(name, str) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in dict(data).items()):
            raise TypeError("metadata needs a str name and a mapping of str to str")
        with self._lock:
            self._check_open()
            if name == ROSBAG2_METADATA:
                raise ValueError(f"metadata name {ROSBAG2_METADATA!r} is reserved for rosbag2's")
            if name in self._metadata_names:
                raise ValueError(f"metadata {name!r} is already in {self.path}")
            self._metadata_names.add(name)
            self._writer.add_metadata(name, dict(data))
            self._stream.flush()

    # -- closing ---------------------------------------------------------------------------

    def _rosbag2_metadata(self):
        """rosbag2's BagMetadata (version 9) for this one-file bag, as YAML."""
        start, end = self._time_range_ns or (0, 0)
        count = sum(self._counts.values())
        info = {
            "version": ROSBAG2_METADATA_VERSION,
            "storage_identifier": "mcap",
            "relative_file_paths": [self.path.name],
            "duration": {"nanoseconds": end - start},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": topic, "type": info["type"],
                                    "serialization_format": info["encoding"],
                                    "offered_qos_profiles": info["qos"],
                                    "type_description_hash": info["hash"]},
                 "message_count": self._counts[topic]}
                for topic, info in self._topics.items()],
            "compression_format": "",
            "compression_mode": "",
            "files": [{"path": self.path.name,
                       "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": end - start}, "message_count": count}],
            "custom_data": {},
            "ros_distro": os.environ.get("ROS_DISTRO", "jazzy"),
        }
        return yaml.safe_dump(info, sort_keys=False, default_flow_style=False)

    def close(self):
        """Finish the file (summary, indexes, footer) and close it; idempotent.

        The file is closed even if finishing it fails (the error is raised after).
        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._writer.add_metadata(ROSBAG2_METADATA,
                                          {"serialized_metadata": self._rosbag2_metadata()})
                self._writer.finish()
            finally:
                self._stream.close()
