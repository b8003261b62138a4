"""Recover an MCAP bag whose writer was killed: keep every complete record, write a closed bag.

A bag written by :class:`~edt_sim_ros.bag.writer.BagWriter` (or rosbag2) whose process died
(``kill -9``, power loss) ends inside a chunk or before its summary: the readers that need the
summary and index refuse it. What it holds is still readable from the start: the header, the
Metadata records (written at once, e.g. the ``scenario``) and every chunk written out completely
(with its schemas, channels and messages). The ``mcap`` library for Python has no recovery of its
own (the Go ``mcap recover`` has), so this reads the file in order with the library's
``StreamReader`` (chunk CRCs checked) up to the first record that is cut or damaged, and writes
what came before into a new bag through :class:`BagWriter`: schemas and channel metadata byte for
byte, messages with their log and publish times and sequence numbers, the Metadata records, and
the summary, indexes and ``rosbag2`` metadata a closed bag has. Like ``mcap recover`` it keeps
the file's order of messages.
"""

import itertools
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import zstandard
from mcap.exceptions import McapError
from mcap.records import Channel, DataEnd, Footer, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader

from edt_sim_ros.bag.writer import ROSBAG2_METADATA, BagWriter
from edt_sim_ros.core.errors import InputError

#: What a cut or damaged record raises while reading in order (EndOfFile is an McapError; a
#: chunk whose CRC does not match CRCValidationError; a bad zstd frame ZstdError, a bad lz4 one
#: RuntimeError; a garbled length struct.error or MemoryError; a garbled string
#: UnicodeDecodeError).
_CUT_ERRORS = (McapError, CRCValidationError, zstandard.ZstdError, RuntimeError, struct.error,
               EOFError, UnicodeDecodeError, MemoryError)


@dataclass
class Recovery:
    """What :func:`recover` found and wrote."""

    source: str
    output: str
    complete: bool = False  # the source reached its data end: nothing was lost
    stopped_by: Optional[str] = None  # what ended the reading of a truncated or damaged source
    messages: int = 0  # messages written to the output
    message_counts: dict = field(default_factory=dict)  # topic -> messages
    metadata: list = field(default_factory=list)  # names of the Metadata records kept
    bytes_read: int = 0  # bytes of the source that held complete records, B
    bytes_total: int = 0  # size of the source, B


def complete_records(stream, report):
    """The records of an MCAP stream in file order, up to the first cut or damaged one.

    Parameters
    ----------
    stream : binary file object
        Positioned at the start of the file.
    report : Recovery
        ``complete``, ``stopped_by`` and ``bytes_read`` are set on it as the reading goes.

    Yields
    ------
    mcap.records.McapRecord
        Header, schemas, channels, messages (out of their chunks), metadata, ...; the summary
        section is not read (the output gets its own).
    """
    reader = StreamReader(stream, validate_crcs=True, record_size_limit=2**31)
    records = reader.records
    while True:
        try:
            record = next(records)
        except StopIteration:
            return
        except _CUT_ERRORS as error:
            report.stopped_by = f"{type(error).__name__}: {error}".strip().rstrip(":")
            return
        report.bytes_read = stream.tell()  # a chunk's records come once it is read whole
        if isinstance(record, (DataEnd, Footer)):
            report.complete = True
            return
        yield record


def recover(source, output, *, overwrite=False):
    """Write the complete part of the MCAP file ``source`` into a closed bag at ``output``.

    Parameters
    ----------
    source : str or os.PathLike
        An MCAP file, complete or cut short (a killed recording).
    output : str or os.PathLike
        The bag to write (rosbags, mcap_ros2 and ``ros2 bag`` read it whole).
    overwrite : bool
        Replace an existing ``output``.

    Returns
    -------
    Recovery

    Raises
    ------
    InputError
        If ``source`` cannot be opened or does not start like an MCAP file, ``output`` is
        ``source``, or ``output`` exists and ``overwrite`` is False.
    """
    source, output = Path(source), Path(output)
    if source.is_dir():
        raise InputError(f"{source} is a directory: give the .mcap file of the recording "
                         "to recover")
    if output.exists() and source.exists() and os.path.samefile(source, output):
        raise InputError(f"the output {output} is the bag to recover; choose another path")
    try:
        stream = open(source, "rb")
    except OSError as error:
        raise InputError(f"cannot open bag {source}: {error.strerror}") from None
    report = Recovery(source=str(source), output=str(output),
                      bytes_total=os.fstat(stream.fileno()).st_size)
    with stream:
        records = complete_records(stream, report)
        first = next(records, None)
        if first is None:
            raise InputError(f"{source} is not an MCAP file ({report.stopped_by or 'empty'})")
        with BagWriter(output, overwrite=overwrite) as writer:
            _copy(itertools.chain([first], records), writer, report)
            report.message_counts = {t: n for t, n in writer.message_counts.items() if n}
            report.messages = writer.message_count
    return report


def _copy(records, writer, report):
    """Write the channels (with their schemas), messages and Metadata records to ``writer``."""
    schemas, topics = {}, {}  # schema id -> Schema; channel id -> topic
    for record in records:
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel) and record.id not in topics:
            schema = schemas.get(record.schema_id)
            if schema is None:
                continue  # a schemaless channel has no ROS type: rosbag2 writes none
            writer.add_stored_topic(record.topic, schema.name, (schema.encoding, schema.data),
                                    record.message_encoding, dict(record.metadata))
            topics[record.id] = record.topic
        elif isinstance(record, Message) and record.channel_id in topics:
            writer.write(topics[record.channel_id], record.data, record.log_time,
                         publish_time_ns=record.publish_time, sequence=record.sequence)
        elif isinstance(record, Metadata) and record.name != ROSBAG2_METADATA \
                and record.name not in report.metadata:
            writer.add_metadata(record.name, dict(record.metadata))
            report.metadata.append(record.name)
