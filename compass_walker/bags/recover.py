"""Recovery of a recording that did not finish: storage file(s) but no ``metadata.yaml``.

A recorder killed by SIGKILL (or a crash, a full disk) leaves a bag directory without
``metadata.yaml``; its mcap file also lacks the summary and footer, its sqlite3 database may hold
an uncommitted transaction. rosbags reads neither. Here:

* **mcap**: the records are scanned from the start and read up to the last complete one: every
  complete chunk (``BagWriter`` closes one at least every ``flush_interval``) and unchunked
  message, with the schemas and channels they declare; the incomplete rest is ignored.
* **sqlite3**: the database is copied with its rollback journal into a temporary directory and
  opened there, so SQLite rolls the interrupted transaction back in the copy (the bag itself is
  not modified); the committed messages are read (``BagWriter`` commits every ``flush_interval``).

Uncompressed storage only (ours and ``ros2 bag record``'s default).
"""
from __future__ import annotations

import shutil
import sqlite3
import struct
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from .errors import CorruptBagError, MissingMetadataError

MCAP_MAGIC = b"\x89MCAP0\r\n"
_RECORD = struct.Struct("<BQ")
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_MESSAGE = struct.Struct("<HIQQ")
_CHUNK = struct.Struct("<QQQI")
_SCHEMA, _CHANNEL, _MESSAGE_OP, _CHUNK_OP, _DATA_END, _FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02


@dataclass(frozen=True)
class Recovered:
    """What a recovery read: topic types, embedded definitions, messages (topic, log time, CDR)."""

    types: dict[str, str]
    definitions: dict[str, str]
    messages: list[tuple[str, int, bytes]]
    summary: str

    def typestore(self) -> Typestore:
        """The embedded ``ros2msg`` definitions parsed into a typestore (those that parse)."""
        store = get_typestore(Stores.EMPTY)
        for msgtype, text in self.definitions.items():
            try:
                parsed = get_types_from_msg(text, msgtype)
            except Exception:  # noqa: BLE001 - an unparsable definition: the package's own are used
                parsed = {}
            store.register(parsed)
        return store


def recover(bag: Path, files: list[Path]) -> Recovered:
    """Read the complete part of the storage ``files`` of ``bag`` (a directory without metadata)."""
    types: dict[str, str] = {}
    definitions: dict[str, str] = {}
    messages: list[tuple[str, int, bytes]] = []
    notes = []
    for file in files:
        if file.suffix == ".mcap":
            note = _mcap(file, types, definitions, messages)
        elif file.suffix == ".db3":
            note = _sqlite3(file, types, definitions, messages)
        else:
            raise MissingMetadataError(bag, f"has {file.name} but no metadata.yaml, and a compressed "
                                            f"storage file cannot be recovered; `ros2 bag reindex {bag}` may")
        notes.append(f"{file.name}: {note}")
    if not messages:
        raise MissingMetadataError(
            bag, f"has no metadata.yaml (the recording did not finish) and no complete message to "
            f"recover ({'; '.join(notes)})")
    messages.sort(key=lambda m: m[1])
    last = messages[-1][1] / 1e9
    summary = (f"recovered a truncated bag (no metadata.yaml: the recording did not finish): "
               f"{len(messages)} messages up to log time {last:.3f} s ({'; '.join(notes)})")
    return Recovered(types, definitions, messages, summary)


def _records(data: memoryview, start: int) -> Iterator[tuple[int, memoryview, int]]:
    """Complete MCAP records (op, body, end offset) from ``start``; stops at the first incomplete one."""
    pos = start
    while pos + _RECORD.size <= len(data):
        op, length = _RECORD.unpack_from(data, pos)
        end = pos + _RECORD.size + length
        if end > len(data):
            return
        yield op, data[pos + _RECORD.size:end], end
        pos = end


def _string(body: memoryview, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(body, pos)
    return bytes(body[pos + 4:pos + 4 + n]).decode(), pos + 4 + n


def _mcap(file: Path, types: dict[str, str], definitions: dict[str, str],
          messages: list[tuple[str, int, bytes]]) -> str:
    data = memoryview(file.read_bytes())
    if bytes(data[:len(MCAP_MAGIC)]) != MCAP_MAGIC:
        raise CorruptBagError(file, "not an MCAP file (bad magic bytes)")
    schemas: dict[int, tuple[str, str]] = {}
    channels: dict[int, str] = {}
    chunks, complete = 0, len(MCAP_MAGIC)
    try:
        for op, body, end in _records(data, len(MCAP_MAGIC)):
            if op in (_DATA_END, _FOOTER):
                break
            if op == _CHUNK_OP:
                _chunk(file, body, schemas, channels, types, definitions, messages)
                chunks += 1
            else:
                _record(op, body, schemas, channels, types, definitions, messages)
            complete = end
    except (struct.error, UnicodeDecodeError, KeyError) as err:
        raise CorruptBagError(file, f"cannot recover the MCAP records: {err}") from err
    return f"{chunks} complete chunk(s), the incomplete last {len(data) - complete} bytes ignored"


def _chunk(file: Path, body: memoryview, schemas: dict, channels: dict, types: dict, definitions: dict,
           messages: list) -> None:
    pos = _CHUNK.size
    compression, pos = _string(body, pos)
    (size,) = _U64.unpack_from(body, pos)
    if compression:
        raise CorruptBagError(file, f"cannot recover a {compression}-compressed MCAP chunk")
    for op, record, _ in _records(body[pos + 8:pos + 8 + size], 0):
        _record(op, record, schemas, channels, types, definitions, messages)


def _record(op: int, body: memoryview, schemas: dict[int, tuple[str, str]], channels: dict[int, str],
            types: dict[str, str], definitions: dict[str, str], messages: list[tuple[str, int, bytes]]) -> None:
    if op == _SCHEMA:
        (sid,) = _U16.unpack_from(body, 0)
        name, pos = _string(body, 2)
        encoding, pos = _string(body, pos)
        (n,) = _U32.unpack_from(body, pos)
        schemas[sid] = (name, bytes(body[pos + 4:pos + 4 + n]).decode() if encoding == "ros2msg" else "")
    elif op == _CHANNEL:
        cid, sid = struct.unpack_from("<HH", body, 0)
        topic, _ = _string(body, 4)
        msgtype, text = schemas[sid]
        channels[cid] = topic
        types[topic] = msgtype
        if text:
            definitions[msgtype] = text
    elif op == _MESSAGE_OP:
        cid, _, log_time, _ = _MESSAGE.unpack_from(body, 0)
        messages.append((channels[cid], log_time, bytes(body[_MESSAGE.size:])))


def _sqlite3(file: Path, types: dict[str, str], definitions: dict[str, str],
             messages: list[tuple[str, int, bytes]]) -> str:
    with tempfile.TemporaryDirectory(prefix="compass_walker_recover_") as tmp:
        copy = Path(tmp) / file.name
        shutil.copyfile(file, copy)
        journal = file.with_name(file.name + "-journal")
        if journal.is_file():
            shutil.copyfile(journal, copy.with_name(copy.name + "-journal"))
        try:
            conn = sqlite3.connect(copy)
            try:
                ids = {}
                for tid, name, msgtype in conn.execute("SELECT id, name, type FROM topics"):
                    ids[tid] = name
                    types[name] = msgtype
                tables = {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
                if "message_definitions" in tables:
                    for msgtype, encoding, text in conn.execute(
                            "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions"):
                        if encoding == "ros2msg" and text:
                            definitions[msgtype] = text
                rows = conn.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
                found = [(ids[tid], t, bytes(raw)) for tid, t, raw in rows if tid in ids]
            finally:
                conn.close()
        except sqlite3.Error as err:
            raise CorruptBagError(file, f"cannot recover the SQLite database: {err}") from err
    messages.extend(found)
    rolled = " (an interrupted transaction rolled back)" if journal.is_file() else ""
    return f"{len(found)} committed messages{rolled}"
