"""The crash-safe bag writer: chunks flushed at least every flush interval, files split by duration or
size, metadata.yaml written only when a file is finished.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from rocket_sim.io.bag.definitions import _bag_information, _dump, _File, _Topic, message_definition, qos_profile, type_hash
from rocket_sim.io.files import write_text

CHUNK_SIZE = 768 * 1024


FLUSH_INTERVAL_S = 0.5


class BagWriter:
    """Write serialised ROS 2 messages to a rosbag2 MCAP bag directory.

    ``add_topic`` declares a topic with its publishers' QoS (otherwise it is declared at its first
    message with rosbag2's default offer); ``write`` takes a message, ``write_serialized`` CDR bytes.
    ``max_duration_s`` / ``max_size_bytes`` (0: no limit) split the bag into files as rosbag2's
    ``max_bag_duration`` / ``max_bag_size`` do. With ``atomic`` the bag is written as ``DIR.part``
    and renamed to DIR by ``close``; used as a context manager, an exception removes it instead, so a
    failed write leaves nothing that looks complete. Without ``atomic`` (a recorder) the files are
    written in place and stay readable up to the last flush if the process dies. ``compress``: zstd
    chunks (rosbag2's MCAP ``zstd_fast`` preset does the same) for bags that are kept; a recorder
    writes uncompressed chunks, as rosbag2 does by default, for speed.
    """

    def __init__(self, directory, max_duration_s=0.0, max_size_bytes=0, atomic=False,
                 flush_interval_s=FLUSH_INTERVAL_S, compress=False):
        self.directory = Path(directory)
        if self.directory.exists() and (not self.directory.is_dir() or any(self.directory.iterdir())):
            raise FileExistsError(f"bag directory {self.directory} exists and is not empty")
        self._target = self.directory
        if atomic:
            self.directory = self.directory.with_name(self.directory.name + ".part")
            shutil.rmtree(self.directory, ignore_errors=True)
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OSError(f"cannot create bag directory {self._target} ({exc.strerror})") from None
        self.max_duration_ns = int(max_duration_s * 1e9)
        self.max_size_bytes = int(max_size_bytes)
        self.flush_interval_s = flush_interval_s
        self._compression = CompressionType.ZSTD if compress else CompressionType.NONE
        self.topics, self.files = {}, []
        self._serialize = None
        self._writer = None
        self._open_file()

    def _open_file(self):
        name = f"{self._target.name}_{len(self.files)}.mcap"
        self._fh = open(self.directory / name, "wb")
        self._writer = Writer(self._fh, chunk_size=CHUNK_SIZE, compression=self._compression)
        self._writer.start(profile="ros2", library="rocket_sim")
        self._schemas, self._channels = {}, {}
        self.files.append(_File(name))
        self._flushed = time.monotonic()

    def _finish_file(self):
        self._writer.add_metadata("rosbag2", {"serialized_metadata": _dump(self.information())})
        self._writer.finish()
        self._fh.close()

    def add_topic(self, topic: str, full_type: str, qos: list[dict] | None = None) -> None:
        """Declare ``topic`` of type 'pkg/msg/Type' with its offered QoS profiles (list of
        ``qos_profile`` dicts)."""
        if topic not in self.topics:
            self.topics[topic] = _Topic(topic, full_type, list(qos or [qos_profile()]), type_hash(full_type))

    def _channel(self, topic):
        if topic not in self._channels:
            t = self.topics[topic]
            if t.type not in self._schemas:
                self._schemas[t.type] = self._writer.register_schema(
                    name=t.type, encoding="ros2msg", data=message_definition(t.type).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=self._schemas[t.type],
                metadata={"offered_qos_profiles": yaml.safe_dump(t.qos, sort_keys=False) if t.qos else "",
                          "topic_type_hash": t.hash})
        return self._channels[topic]

    def write(self, topic: str, msg: object, stamp_ns: int) -> None:
        if self._serialize is None:
            from rclpy.serialization import serialize_message
            self._serialize = serialize_message
        module = type(msg).__module__.split(".")
        self.write_serialized(topic, f"{module[0]}/{module[1]}/{type(msg).__name__}", self._serialize(msg), stamp_ns)

    def write_serialized(self, topic: str, full_type: str, data: bytes, stamp_ns: int) -> None:
        """Write CDR bytes of type ``full_type`` ('pkg/msg/Type') with log time ``stamp_ns``."""
        stamp_ns = round(stamp_ns)  # a float time in ns: to the nearest, as header stamps are
        if stamp_ns < 0:
            raise ValueError(f"{topic}: a bag time cannot be negative ({stamp_ns} ns)")
        self.add_topic(topic, full_type)
        current = self.files[-1]
        if current.count and (
                (self.max_duration_ns and stamp_ns - current.first >= self.max_duration_ns)
                or (self.max_size_bytes and self._fh.tell() >= self.max_size_bytes)):
            self._finish_file()
            self._open_file()
            self._write_metadata()
            current = self.files[-1]
        t = self.topics[topic]
        self._writer.add_message(self._channel(topic), log_time=stamp_ns, data=data, publish_time=stamp_ns,
                                 sequence=t.count)
        t.count += 1
        current.add(topic, stamp_ns)
        if self.flush_interval_s and time.monotonic() - self._flushed > self.flush_interval_s:
            self.flush()

    def flush(self) -> None:
        """Write the open chunk and push it to the disk."""
        self._writer.flush()
        self._fh.flush()
        self._flushed = time.monotonic()

    def information(self) -> dict:
        return _bag_information(self.topics, self.files)

    def _write_metadata(self):
        write_text(self.directory / "metadata.yaml", _dump(self.information()))

    def close(self) -> Path:
        """Finish the open file and write metadata.yaml; returns the bag directory."""
        if self._writer is not None:
            self._finish_file()
            self._writer = None
            self._write_metadata()
            if self.directory != self._target:
                self.directory.rename(self._target)
                self.directory = self._target
        return self.directory

    def abort(self) -> None:
        """Stop writing; an atomic bag is removed, a recorder's bag is left for ``reindex``."""
        if self._writer is not None:
            self._fh.close()
            self._writer = None
            if self.directory != self._target:
                shutil.rmtree(self.directory, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, kind, *_):
        if kind is None:
            self.close()
        else:
            self.abort()
