"""rosbag2 bags with MCAP storage: written, checked and repaired as rosbag2 (jazzy) does.

A bag is a directory holding ``<name>_0.mcap``, ``<name>_1.mcap``, ... and ``metadata.yaml``
(``rosbag2_bagfile_information``, version 9). Each MCAP file has profile ``ros2``; each type's schema
(encoding ``ros2msg``) is its .msg text followed, for every nested type, by a line of 80 ``=``,
``MSG: pkg/Type`` and that type's text; messages are CDR; every channel carries the metadata
``offered_qos_profiles`` (the YAML text of the publishers' QoS list) and ``topic_type_hash`` (RIHS01);
a finished file ends with a Metadata record ``rosbag2`` holding the bag information. In metadata.yaml
rosbag2 jazzy reads ``offered_qos_profiles`` as a YAML *sequence* of profiles (rosbag2_storage
``yaml.hpp``, ``qos.cpp``): history, depth, reliability, durability, deadline, lifespan, liveliness,
liveliness_lease_duration, avoid_ros_namespace_conventions, policies as strings, durations as
{sec, nsec}.

Crash safety, as a recorder needs it: the open chunk is written out at least every
``flush_interval_s`` (0.5 s), files are split by duration or size, and metadata.yaml is written only
when a file is finished, so a killed recorder leaves finished files, one truncated file and no claim
that the truncated one is complete. ``reindex`` rebuilds a valid file from every complete chunk of a
truncated one and a true metadata.yaml, as ``ros2 bag reindex`` and ``mcap recover`` do, keeping the
original beside it (NAME.mcap.orig); it refuses, changing nothing, a file that is no MCAP file at all.
``open_bag`` does it for every reader of this project in a temporary copy: reading never modifies.

Nothing in this module depends on ROS: messages arrive serialised, QoS profiles as dicts
(``qos_profile``), type definitions and hashes from the ament share directories.
"""
from __future__ import annotations

import atexit
import functools
import json
import os
import re
import shutil
import stat
import struct
import sys
import tempfile
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from rocket_sim.io.errors import InputError
from rocket_sim.io.files import write_text

METADATA_VERSION = 9
MCAP_MAGIC = b"\x89MCAP0\r\n"
INFINITE = {"sec": 9223372036, "nsec": 854775807}
"""RMW_DURATION_INFINITE as rosbag2 writes it: what an endpoint with no deadline or lifespan reports."""
CHUNK_SIZE = 768 * 1024
FLUSH_INTERVAL_S = 0.5


def qos_profile(reliability: str = "reliable", durability: str = "volatile", depth: int = 10,
                history: str = "keep_last", deadline: dict = INFINITE, lifespan: dict = INFINITE,
                liveliness: str = "automatic", lease_duration: dict = INFINITE,
                avoid_ros_namespace_conventions: bool = False) -> dict:
    """One offered QoS profile in rosbag2's metadata-version-9 form."""
    return {"history": history, "depth": int(depth), "reliability": reliability, "durability": durability,
            "deadline": dict(deadline), "lifespan": dict(lifespan), "liveliness": liveliness,
            "liveliness_lease_duration": dict(lease_duration),
            "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions)}


def _share(package):
    """A package's share directory: from the ament index on a ROS install, else beside the Python
    environment (the wheels' layout, where AMENT_PREFIX_PATH is not set)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except (OSError, LookupError, ImportError):
        return Path(sys.prefix) / "share" / package


def _msg_text(full_type):
    package, kind, name = full_type.split("/")
    return (_share(package) / kind / f"{name}.msg").read_text()


def type_hash(full_type: str) -> str:
    """The RIHS01 type description hash of 'pkg/msg/Type', from the type description rosidl installs
    beside the .msg file; '' when it is not installed."""
    package, kind, name = full_type.split("/")
    try:
        hashes = json.loads((_share(package) / kind / f"{name}.json").read_text())["type_hashes"]
    except (OSError, ValueError, KeyError):
        return ""
    return next((h["hash_string"] for h in hashes if h["type_name"] == full_type), "")


@functools.cache
def _typestore():
    """rosbags' type store of ROS 2 Jazzy: the parsed field definitions of every type it knows."""
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


def _dependencies(full_type):
    """The message types ``full_type``'s fields use, in field order, from rosbags' parse of its
    definition (a type rosbags does not ship, as this project's own, parsed from its installed .msg)."""
    from rosbags.typesys import get_types_from_msg
    from rosbags.typesys.base import Nodetype
    store = _typestore()
    if full_type not in store.fielddefs:
        store.register(get_types_from_msg(_msg_text(full_type), full_type))
    deps = []
    for _, (kind, args) in store.fielddefs[full_type][1]:
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            kind, args = args[0]
        if kind == Nodetype.NAME:
            deps.append(args)
    return deps


def message_definition(full_type: str) -> str:
    """The concatenated definition rosbag2 stores as a schema for ``pkg/msg/Type``."""
    text = _msg_text(full_type)
    parts, seen, stack = [text.rstrip("\n")], {full_type}, _dependencies(full_type)
    while stack:
        dep = stack.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_text = _msg_text(dep)
        short = dep.replace("/msg/", "/")
        parts.append("=" * 80 + f"\nMSG: {short}\n" + dep_text.rstrip("\n"))
        stack.extend(_dependencies(dep))
    return "\n".join(parts) + "\n"


@dataclass
class _Topic:
    name: str
    type: str
    qos: list
    hash: str
    count: int = 0


@dataclass
class _File:
    path: str
    count: int = 0
    first: int = None
    last: int = None
    counts: dict = field(default_factory=dict)

    def add(self, topic, stamp_ns):
        self.count += 1
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.first = stamp_ns if self.first is None else min(self.first, stamp_ns)
        self.last = stamp_ns if self.last is None else max(self.last, stamp_ns)


def _bag_information(topics, files):
    """The ``rosbag2_bagfile_information`` of a bag: topics {name: _Topic}, files [_File]."""
    stamps = [t for f in files for t in (f.first, f.last) if t is not None]
    start = min(stamps) if stamps else 0
    return {"rosbag2_bagfile_information": {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": (max(stamps) - start) if stamps else 0},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.count for f in files),
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.type, "serialization_format": "cdr",
                                "offered_qos_profiles": t.qos, "type_description_hash": t.hash},
             "message_count": sum(f.counts.get(t.name, 0) for f in files)} for t in topics.values()],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [{"path": f.path, "starting_time": {"nanoseconds_since_epoch": f.first or 0},
                   "duration": {"nanoseconds": (f.last - f.first) if f.first is not None else 0},
                   "message_count": f.count} for f in files],
        "custom_data": {},
        "ros_distro": "jazzy",
    }}


def _dump(info):
    return yaml.safe_dump(info, sort_keys=False)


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


# Reading, checking and repairing.

READ_ERRORS = (McapError, EOFError, struct.error, ValueError, zlib.error, KeyError, OSError)


def _file_complete(path):
    """True if the MCAP file ends with its footer and summary (it was finished)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            if fh.tell() < 2 * len(MCAP_MAGIC):
                return False
            fh.seek(-len(MCAP_MAGIC), os.SEEK_END)
            if fh.read() != MCAP_MAGIC:
                return False
            fh.seek(0)
            return make_reader(fh).get_summary() is not None
    except READ_ERRORS:
        return False


UNBEGUN = "holds no MCAP record yet"


def _not_mcap(path):
    """Why ``path`` cannot be an MCAP file at all (reindex cannot help), or None: a FIFO, a directory or
    a device is not read (a FIFO would block), and a file must begin with MCAP's magic. UNBEGUN for a
    file cut before its magic ended (empty, or a prefix of it): a writer killed as it opened the file."""
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return "is not a regular file"
        with open(path, "rb") as fh:
            head = fh.read(len(MCAP_MAGIC))
    except OSError as exc:
        return f"cannot be read ({exc.strerror})"
    if head == MCAP_MAGIC:
        return None
    return UNBEGUN if MCAP_MAGIC.startswith(head) else "is not an MCAP file (it does not begin with MCAP's magic bytes)"


def _unrepairable(paths):
    """(path, problem) of the first file no reindex can make part of a bag, or None. A file a writer
    left unbegun is repairable (as no messages) beside files that are MCAP; alone, there is no bag."""
    problems = {p: _not_mcap(p) for p in paths}
    begun = any(problem is None for problem in problems.values())
    return next(((p, problem) for p, problem in problems.items()
                 if problem is not None and not (problem == UNBEGUN and begun)), None)


def _keep_original(path):
    """Move ``path`` aside as PATH.orig (PATH.orig.1, ... if taken) before it is rewritten."""
    target, k = path.with_name(path.name + ".orig"), 0
    while target.exists():
        k += 1
        target = path.with_name(f"{path.name}.orig.{k}")
    try:
        os.link(path, target)
    except OSError:  # a file system without hard links
        shutil.copy2(path, target)
    return target


def _topic_of(channel, schema_name, topics):
    if channel.topic not in topics:
        qos = yaml.safe_load(channel.metadata.get("offered_qos_profiles") or "[]") or []
        topics[channel.topic] = _Topic(channel.topic, schema_name, qos, channel.metadata.get("topic_type_hash", ""))


def _recover(path, out, topics, file_info, information):
    """Copy every complete record of the (truncated) MCAP file ``path`` into a new file ``out``,
    counting its messages in ``file_info``; the new file ends with the rosbag2 record of
    ``information()``."""
    with open(path, "rb") as fh, open(out, "wb") as dst:
        writer = Writer(dst, chunk_size=CHUNK_SIZE, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="rocket_sim reindex")
        schemas, channels, names = {}, {}, {}
        try:
            for record in StreamReader(fh, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
                    names[record.id] = record.name
                elif isinstance(record, Channel) and record.schema_id in schemas:
                    channels[record.id] = (writer.register_channel(record.topic, record.message_encoding,
                                                                   schemas[record.schema_id], record.metadata),
                                           record.topic)
                    _topic_of(record, names[record.schema_id], topics)
                elif isinstance(record, Message) and record.channel_id in channels:
                    channel, topic = channels[record.channel_id]
                    writer.add_message(channel, record.log_time, record.data, record.publish_time, record.sequence)
                    file_info.add(topic, record.log_time)
        except READ_ERRORS:
            pass  # the end of what was written before the process died
        writer.add_metadata("rosbag2", {"serialized_metadata": _dump(information())})
        writer.finish()


def _scan(path, topics, file_info):
    """Topics and per-file counts of a complete MCAP file."""
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        stats = summary.statistics
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            _topic_of(channel, schema.name if schema else "", topics)
            count = stats.channel_message_counts.get(channel.id, 0) if stats else 0
            if count:
                file_info.counts[channel.topic] = file_info.counts.get(channel.topic, 0) + count
        if stats and stats.message_count:
            file_info.count = stats.message_count
            file_info.first, file_info.last = stats.message_start_time, stats.message_end_time


def _file_index(path):
    match = re.search(r"_(\d+)\.mcap$", path.name)
    return (int(match.group(1)) if match else 0, path.name)


@dataclass
class ReindexReport:
    directory: Path
    files: list
    messages: int
    repaired: list
    """Names of the files that were truncated and rebuilt."""

    def __str__(self):
        repaired = f", rebuilt {', '.join(self.repaired)} from its complete chunks" if self.repaired else ""
        return f"{self.directory}: {len(self.files)} file(s), {self.messages} messages{repaired}"


def reindex(directory: str | Path) -> ReindexReport:
    """Make ``directory`` a complete bag again: rebuild every truncated MCAP file from its complete
    records and write a metadata.yaml that describes the files as they are."""
    directory = Path(directory)
    paths = sorted(directory.glob("*.mcap"), key=_file_index)
    if not paths:
        raise InputError(directory, "", "not a bag: no .mcap file in it")
    unrepairable = _unrepairable(paths)
    if unrepairable:
        raise InputError(unrepairable[0], "", f"not a bag's file: it {unrepairable[1]}; nothing was changed")
    if not os.access(directory, os.W_OK):
        raise InputError(directory, "", "cannot be repaired in place: the directory is not writable")
    complete = [_file_complete(p) for p in paths]
    topics, files = {}, [_File(p.name) for p in paths]
    for path, info, done in zip(paths, files, complete):
        if done:
            _scan(path, topics, info)
    for path, info, done in zip(paths, files, complete):
        if not done:
            tmp = path.with_name(path.name + ".reindex")
            _recover(path, tmp, topics, info, lambda: _bag_information(topics, files))
            _keep_original(path)
            tmp.replace(path)
    repaired = [p.name for p, done in zip(paths, complete) if not done]
    write_text(directory / "metadata.yaml", _dump(_bag_information(topics, files)))
    return ReindexReport(directory, [f.path for f in files], sum(f.count for f in files), repaired)


def bag_problem(directory: str | Path) -> str | None:
    """Why ``directory`` is not a complete bag, or None if it is one."""
    directory = Path(directory)
    if not directory.is_dir():
        return "not a directory"
    paths = sorted(directory.glob("*.mcap"), key=_file_index)
    if not paths:
        return "no .mcap file in it"
    try:
        info = yaml.safe_load((directory / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        listed = set(info["relative_file_paths"])
    except (OSError, yaml.YAMLError, TypeError, KeyError):
        return "metadata.yaml is missing or unreadable"
    if listed != {p.name for p in paths}:
        return "metadata.yaml does not list the bag's files"
    unrepairable = _unrepairable(paths)
    if unrepairable:
        return f"{unrepairable[0].name} {unrepairable[1]}"
    broken = [p.name for p in paths if not _file_complete(p)]
    if broken:
        return f"{', '.join(broken)} did not end (the recorder stopped without closing it)"
    return None


def open_bag(directory: str | Path, warn: Callable[[str], None] | None = None) -> Path:
    """``directory`` as a readable bag, never modified: a complete bag as it is; an incomplete one (a
    recorder that was killed) reindexed in a temporary copy (removed when the process ends), with a
    warning through ``warn`` that names the command that repairs it. InputError if it is no bag at
    all or holds a file that is no MCAP file."""
    directory = Path(directory)
    problem = bag_problem(directory)
    if problem is None:
        return directory
    if problem in ("not a directory", "no .mcap file in it"):
        raise InputError(directory, "", f"not a bag: {problem}")
    unrepairable = _unrepairable(sorted(directory.glob("*.mcap")))
    if unrepairable:
        raise InputError(unrepairable[0], "", f"not a bag's file: it {unrepairable[1]}")
    scratch = tempfile.mkdtemp(prefix="rocket_sim_reindex_")
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    target = Path(scratch) / directory.name
    shutil.copytree(directory, target)
    report = reindex(target)
    (warn or (lambda text: print(text, file=sys.stderr)))(
        f"warning: {directory}: {problem}; read from a reindexed copy ({report.messages} messages), the bag "
        f"left as it is: `rocket-sim bag reindex {directory}` repairs it")
    return target
