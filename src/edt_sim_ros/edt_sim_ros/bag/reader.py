"""Read MCAP bags (ours or rosbag2's) for replay and analysis, with the ``mcap`` library."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from mcap.exceptions import McapError
from mcap.reader import make_reader

from edt_sim_ros.bag.definitions import message_class
from edt_sim_ros.bag.qos import qos_profiles_from_yaml
from edt_sim_ros.core.errors import InputError


@dataclass(frozen=True)
class TopicInfo:
    """One topic (MCAP channel) of a bag."""

    name: str  # e.g. /edt/current
    type: str  # pkg/msg/Type (the schema name)
    message_count: int
    offered_qos_yaml: str = ""  # channel metadata offered_qos_profiles, as stored
    type_hash: str = ""  # channel metadata topic_type_hash, e.g. RIHS01_...
    message_encoding: str = "cdr"
    schema_encoding: str = "ros2msg"

    @property
    def offered_qos_profiles(self):
        """The recorded publishers' QoS as rclpy ``QoSProfile``s.

        Raises
        ------
        InputError
            If the stored YAML is not rosbag2's.
        """
        return qos_profiles_from_yaml(self.offered_qos_yaml)


@dataclass(frozen=True)
class BagMessage:
    """One message of a bag: its topic, type, CDR bytes and times (ns)."""

    topic: str
    type: str  # pkg/msg/Type
    data: bytes  # the CDR payload
    log_time_ns: int
    publish_time_ns: int
    sequence: int = 0
    message: Optional[object] = field(default=None, compare=False)  # if deserialized

    def deserialize(self):
        """The message as its Python class (``rclpy.serialization.deserialize_message``).

        Raises
        ------
        InputError
            If the type is not installed here.
        """
        if self.message is not None:
            return self.message
        from rclpy.serialization import deserialize_message
        return deserialize_message(self.data, message_class(self.type))


class BagReader:
    """An MCAP bag opened for reading; a context manager.

    Parameters
    ----------
    path : str or os.PathLike
        A complete ``.mcap`` file (with its summary, as every closed bag has).

    Raises
    ------
    InputError
        If the file does not exist or is not a complete MCAP file.
    """

    def __init__(self, path):
        self.path = Path(path)
        try:
            self._stream = open(self.path, "rb")
        except OSError as error:
            raise InputError(f"cannot open bag {self.path}: {error.strerror}") from None
        try:
            self._reader = make_reader(self._stream)
            self.profile = self._reader.get_header().profile
            summary = self._reader.get_summary()
        except (McapError, OSError, ValueError, StopIteration) as error:
            self._stream.close()
            raise InputError(f"{self.path} is not a complete MCAP file ({error})") from None
        if summary is None:
            self._stream.close()
            raise InputError(f"{self.path} has no MCAP summary (was it closed?)")
        self._summary = summary
        counts = summary.statistics.channel_message_counts if summary.statistics else {}
        self.topics = {}
        for channel_id, channel in sorted(summary.channels.items()):
            schema = summary.schemas.get(channel.schema_id)
            self.topics[channel.topic] = TopicInfo(
                name=channel.topic, type=schema.name if schema else "",
                message_count=int(counts.get(channel_id, 0)),
                offered_qos_yaml=channel.metadata.get("offered_qos_profiles", ""),
                type_hash=channel.metadata.get("topic_type_hash", ""),
                message_encoding=channel.message_encoding,
                schema_encoding=schema.encoding if schema else "")
        statistics = summary.statistics
        self.message_count = int(statistics.message_count) if statistics else 0
        self.start_time_ns = int(statistics.message_start_time) if statistics else 0
        self.end_time_ns = int(statistics.message_end_time) if statistics else 0

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    def close(self):
        """Close the file; idempotent."""
        self._stream.close()

    @property
    def metadata(self):
        """``{name: {key: value}}`` of the bag's Metadata records (rosbag2's ``rosbag2`` too)."""
        return {record.name: dict(record.metadata) for record in self._reader.iter_metadata()}

    def messages(self, topics=None, *, deserialize=False):
        """Iterate over the messages in log-time order.

        Parameters
        ----------
        topics : iterable of str, optional
            Only these topics (default all).
        deserialize : bool
            Also deserialize each message into its Python class (``BagMessage.message``).

        Yields
        ------
        BagMessage

        Raises
        ------
        InputError
            With ``deserialize``, if a type is not installed here.
        """
        from rclpy.serialization import deserialize_message
        classes = {}
        selected = None if topics is None else list(topics)
        for schema, channel, record in self._reader.iter_messages(
                topics=selected, log_time_order=True):
            type_name = schema.name if schema else ""
            message = None
            if deserialize:
                if type_name not in classes:
                    classes[type_name] = message_class(type_name)
                message = deserialize_message(record.data, classes[type_name])
            yield BagMessage(topic=channel.topic, type=type_name, data=bytes(record.data),
                             log_time_ns=int(record.log_time),
                             publish_time_ns=int(record.publish_time),
                             sequence=int(record.sequence), message=message)


def read_metadata(path):
    """``{name: {key: value}}`` of the Metadata records of the bag at ``path``.

    Raises
    ------
    InputError
        If the file is not a complete MCAP file.
    """
    with BagReader(path) as bag:
        return bag.metadata
