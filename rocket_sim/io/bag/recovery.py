"""Bags checked and repaired: a truncated MCAP file rebuilt from its complete chunks (the original kept
beside it), a true metadata.yaml, a refusal that changes nothing for a file that is no MCAP file, and
readers that work on a repaired temporary copy.
"""
from __future__ import annotations

import atexit
import os
import re
import shutil
import stat
import struct
import sys
import tempfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from rocket_sim.io.bag.definitions import MCAP_MAGIC, _bag_information, _dump, _File, _Topic
from rocket_sim.io.bag.writer import CHUNK_SIZE
from rocket_sim.io.errors import InputError
from rocket_sim.io.files import write_text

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
