"""Fast and durable appends to an open rosbags ``Writer``: what ``BagWriter`` writes through.

rosbags' ``Writer.write`` builds several small buffers per MCAP record and inserts sqlite3 rows
one statement at a time, and it puts nothing on disk before ``close()`` but full 1 MiB MCAP
chunks (sqlite3: one transaction for the whole bag). :class:`Appender` writes the same bytes and
rows (an MCAP message record packed by one ``struct``; sqlite3 rows inserted in batches) and keeps
the ``Writer``'s statistics (message counts, first and last time) as ``Writer.write`` does, so its
``close()`` writes the same index and ``metadata.yaml``; :meth:`Appender.flush` puts everything
so far into the file (mcap: closes the pending chunk and flushes the file; sqlite3: inserts the
batch and commits). Relies on the storage writers' attributes of rosbags 0.10.11 to 0.11.x
(``McapWriter.chunk``/``close_chunk``/``bio``/``channel_stats``, ``Sqlite3Writer.conn``).
"""
from __future__ import annotations

import struct

from rosbags.interfaces import Connection
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.storage_mcap import McapWriter

_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  # op 0x05, record length, channel, sequence, log and publish time
_MESSAGE_FIELDS = 22  # bytes of the record after its length, before the data
_CHUNK_SIZE = 2**20  # rosbags' McapWriter closes a chunk above this
_INSERT = "INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)"


class Appender:
    """Writes messages of an open rosbags ``Writer`` straight into its storage plugin."""

    def __init__(self, bag: Writer) -> None:
        self.bag = bag
        self.storage = bag.storage
        self.mcap = isinstance(self.storage, McapWriter)
        self.rows: list[tuple[int, int, bytes]] = []
        if not self.mcap:  # commits reach the OS, which keeps them when the process is killed; no fsync
            self.storage.conn.commit()
            self.storage.conn.execute("PRAGMA synchronous = OFF")

    def write(self, connection: Connection, t_ns: int, data: bytes | bytearray | memoryview) -> None:
        """Append one message (``Writer.write`` without its per-call checks)."""
        cid = connection.id
        bag = self.bag
        bag.counts[cid] += 1
        bag.min_timestamp = min(bag.min_timestamp, t_ns)
        bag.max_timestamp = max(bag.max_timestamp, t_ns)
        if not self.mcap:
            self.rows.append((cid, t_ns, bytes(data)))
            return
        storage = self.storage
        chunk = storage.chunk
        if t_ns < chunk.message_start_time:
            chunk.message_start_time = t_ns
            storage.message_start_time = min(t_ns, storage.message_start_time)
        if t_ns > chunk.message_end_time:
            chunk.message_end_time = t_ns
            storage.message_end_time = max(t_ns, storage.message_end_time)
        storage.channel_stats[cid] += 1
        bio = chunk.bio
        chunk.msgs[cid].append((t_ns, bio.tell()))
        bio.write(_MESSAGE_RECORD.pack(0x05, _MESSAGE_FIELDS + len(data), cid, 0, t_ns, t_ns))
        bio.write(data)
        if bio.tell() > _CHUNK_SIZE:
            storage.close_chunk()

    def flush(self) -> None:
        """Everything appended so far into the file (OSError / sqlite3.Error on failure)."""
        if self.mcap:
            if self.storage.chunk.msgs:
                self.storage.close_chunk()
            self.storage.bio.flush()
            return
        self._insert()
        self.storage.conn.commit()

    def _insert(self) -> None:
        rows, self.rows = self.rows, []
        if rows:
            self.storage.conn.executemany(_INSERT, rows)

    def before_close(self) -> None:
        """Hand the pending rows to the storage before ``Writer.close()`` (which commits them)."""
        if not self.mcap:
            self._insert()
