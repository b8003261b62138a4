"""Read bags (ours or rosbag2's) for replay and analysis, through ``rosbags``' rosbag2 reader.

A bag is any of what ``ros2 bag`` reads: a rosbag2 directory (``metadata.yaml`` and its
``.mcap`` or ``.db3`` files, one or several when the recording was split), or one ``.mcap`` or
``.db3`` file alone. ``rosbags.rosbag2.Reader`` reads all of them: topics, message counts,
offered QoS, and the messages in log-time order (split files one after the other, as rosbag2
writes them in time order). What it does not expose, the MCAP Metadata records (the sim's
``scenario`` and ``summary``), is read from the ``.mcap`` files with the ``mcap`` library.
"""

import sqlite3
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import yaml
from backports.zstd import ZstdError  # what rosbags' zstd raises on a bad chunk (Python < 3.14)
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import MCAP0_MAGIC
from rosbags.rosbag2 import Reader, ReaderError

from edt_sim_ros.bag.definitions import message_class
from edt_sim_ros.bag.qos import qos_from_rosbags
from edt_sim_ros.core.errors import InputError

#: What reading a bad or damaged bag raises in rosbags, the mcap library, sqlite3 or YAML.
READ_ERRORS = (ReaderError, McapError, ZstdError, sqlite3.Error, yaml.YAMLError, OSError,
               KeyError, TypeError, ValueError, EOFError, struct.error)
#: What deserializing a bad CDR payload raises (rclpy's RMWError is a RuntimeError).
DESERIALIZE_ERRORS = (RuntimeError, ValueError)
STORAGE_SUFFIXES = (".mcap", ".db3")


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag."""

    name: str  # e.g. /edt/current
    type: str  # pkg/msg/Type
    message_count: int
    offered_qos_profiles: tuple = ()  # the recorded publishers' QoS, rclpy QoSProfiles
    type_hash: str = ""  # the type's RIHS01_... as stored ("" if none)
    message_encoding: str = "cdr"


@dataclass(frozen=True)
class BagMessage:
    """One message of a bag: its topic, type, CDR bytes and log time (ns)."""

    topic: str
    type: str  # pkg/msg/Type
    data: bytes  # the CDR payload
    log_time_ns: int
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


def _looks_truncated(path):
    """True for a file that starts like an MCAP file (a recording that was not closed?)."""
    try:
        with open(path, "rb") as stream:
            return stream.read(len(MCAP0_MAGIC)) == MCAP0_MAGIC
    except OSError:
        return False


def _unreadable(path, error):
    """The InputError for a bag that rosbags cannot open."""
    detail = f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else '-'}"
    if path.suffix == ".mcap" and path.is_file():
        hint = (f"; if its recording was killed, `edt recover {path}` rebuilds a complete bag "
                "from what it holds") if _looks_truncated(path) else ""
        return InputError(f"{path} is not a complete MCAP file ({detail}){hint}")
    return InputError(f"{path} is not a readable rosbag2 bag ({detail})")


class BagReader:
    """A bag opened for reading; a context manager.

    Parameters
    ----------
    path : str or os.PathLike
        A rosbag2 directory (``metadata.yaml`` with ``.mcap`` or ``.db3`` files, split or not)
        or a single complete ``.mcap`` or ``.db3`` file.

    Raises
    ------
    InputError
        If the path does not exist, is not a bag, or the bag cannot be read (a truncated MCAP
        file among them: ``edt recover`` rebuilds it).
    """

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.exists():
            raise InputError(f"cannot open bag {self.path}: no such file or directory")
        if not self.path.is_dir() and self.path.suffix not in STORAGE_SUFFIXES:
            raise InputError(f"{self.path} is not a bag: give a rosbag2 directory (with "
                             "metadata.yaml), an .mcap or a .db3 file")
        try:
            self._reader = Reader(self.path)
            self._reader.open()
        except READ_ERRORS as error:
            raise _unreadable(self.path, error) from None
        try:
            self._connections = {}  # topic -> rosbags connections (one per file of a split bag)
            for connection in self._reader.connections:
                self._connections.setdefault(connection.topic, []).append(connection)
            self.topics = {topic: self._topic_info(topic, connections)
                           for topic, connections in sorted(self._connections.items())}
            self.message_count = int(self._reader.message_count)
            self.start_time_ns = int(self._reader.start_time) if self.message_count else 0
            self.end_time_ns = int(self._reader.end_time) - 1 if self.message_count else 0
        except BaseException:
            self._reader.close()
            raise

    def _topic_info(self, topic, connections):
        first = connections[0]
        types = {c.msgtype for c in connections}
        if len(types) > 1:
            raise InputError(f"{self.path}: topic {topic} is stored with several types "
                             f"({', '.join(sorted(types))}); one type per topic")
        return TopicInfo(
            name=topic, type=first.msgtype,
            message_count=sum(int(c.msgcount) for c in connections),
            offered_qos_profiles=tuple(qos_from_rosbags(q)
                                       for q in first.ext.offered_qos_profiles),
            type_hash=first.digest or "", message_encoding=first.ext.serialization_format)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    def close(self):
        """Close the bag; idempotent."""
        if self._reader.is_open:
            self._reader.close()

    def _storage_files(self):
        """The bag's storage files, in order (a directory's from its metadata.yaml)."""
        if not self.path.is_dir():
            return [self.path]
        info = yaml.safe_load((self.path / "metadata.yaml").read_text(encoding="utf-8"))
        return [self.path / Path(name).name
                for name in info["rosbag2_bagfile_information"]["relative_file_paths"]]

    def _mcap_files(self):
        try:
            return [p for p in self._storage_files() if p.suffix == ".mcap"]
        except READ_ERRORS as error:
            raise _unreadable(self.path, error) from None

    @property
    def profile(self):
        """The MCAP header's profile of the first ``.mcap`` file (``ros2``), "" for sqlite3."""
        for path in self._mcap_files():
            try:
                with open(path, "rb") as stream:
                    return make_reader(stream).get_header().profile
            except READ_ERRORS as error:
                raise _unreadable(path, error) from None
        return ""

    @property
    def metadata(self):
        """``{name: {key: value}}`` of the MCAP Metadata records of the bag's ``.mcap`` files
        (a name in several files: the first one's); ``{}`` for sqlite3.

        Raises
        ------
        InputError
            If a file is damaged.
        """
        records = {}
        for path in self._mcap_files():
            try:
                with open(path, "rb") as stream:
                    for record in make_reader(stream).iter_metadata():
                        records.setdefault(record.name, dict(record.metadata))
            except READ_ERRORS as error:
                raise InputError(f"{path} is damaged ({type(error).__name__}: {error})") \
                    from None
        return records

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
            If a file is damaged past its index, or with ``deserialize`` if a type is not
            installed here or a payload does not decode.
        """
        from rclpy.serialization import deserialize_message
        names = self._connections if topics is None else [t for t in topics
                                                          if t in self._connections]
        connections = [c for name in names for c in self._connections[name]]
        if not connections:
            return
        classes = {}
        stream = self._reader.messages(connections=connections)
        while True:
            try:
                connection, log_time_ns, data = next(stream)
            except StopIteration:
                return
            except READ_ERRORS as error:
                raise InputError(f"{self.path} is damaged ({type(error).__name__}: "
                                 f"{str(error).splitlines()[0] if str(error) else '-'})") \
                    from None
            type_name = connection.msgtype
            message = None
            if deserialize:
                if type_name not in classes:
                    classes[type_name] = message_class(type_name)
                try:
                    message = deserialize_message(bytes(data), classes[type_name])
                except DESERIALIZE_ERRORS as error:
                    raise InputError(f"{self.path}: a {connection.topic} message does not "
                                     f"decode as {type_name} ({error})") from None
            yield BagMessage(topic=connection.topic, type=type_name, data=bytes(data),
                             log_time_ns=int(log_time_ns), message=message)


def read_metadata(path):
    """``{name: {key: value}}`` of the MCAP Metadata records of the bag at ``path``.

    Raises
    ------
    InputError
        If it is not a readable bag.
    """
    with BagReader(path) as bag:
        return bag.metadata
