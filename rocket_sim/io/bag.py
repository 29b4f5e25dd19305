"""rosbag2-compatible MCAP bags, written the way rosbag2's MCAP storage writes them.

A bag is a directory holding ``<name>_0.mcap`` and ``metadata.yaml``. The MCAP file has profile
``ros2``; each type's schema (encoding ``ros2msg``) is its .msg text followed, for every nested type, by
a line of 80 ``=``, ``MSG: pkg/Type`` and that type's text; messages are CDR from
rclpy.serialization; a Metadata record ``rosbag2`` carries the bag information. Chunks are small and
flushed as they are written, and metadata.yaml is rewritten as the bag grows, so a recorder that is
killed leaves a bag that is readable up to its last flushed chunk.
"""
import re
import sys
import time
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from rocket_sim.io.files import write_text

PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "string", "wstring"}
CHUNK_SIZE = 64 * 1024
METADATA_EVERY_S = 1.0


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


def _dependencies(package, text):
    deps = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line.split()[0 if len(line.split()) < 2 else 1]:
            continue
        field_type = re.sub(r"\[.*?\]", "", line.split()[0])
        field_type = re.sub(r"<=\d+$", "", field_type)
        if field_type in PRIMITIVES:
            continue
        if field_type == "Header":
            deps.append("std_msgs/msg/Header")
        elif "/" in field_type:
            pkg, name = field_type.split("/")[0], field_type.split("/")[-1]
            deps.append(f"{pkg}/msg/{name}")
        else:
            deps.append(f"{package}/msg/{field_type}")
    return deps


def message_definition(full_type):
    """The concatenated definition rosbag2 stores as a schema for ``pkg/msg/Type``."""
    text = _msg_text(full_type)
    parts, seen, stack = [text.rstrip("\n")], {full_type}, list(_dependencies(full_type.split("/")[0], text))
    while stack:
        dep = stack.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_text = _msg_text(dep)
        short = dep.replace("/msg/", "/")
        parts.append("=" * 80 + f"\nMSG: {short}\n" + dep_text.rstrip("\n"))
        stack.extend(_dependencies(dep.split("/")[0], dep_text))
    return "\n".join(parts) + "\n"


def type_name(msg):
    """'pkg/msg/Type' of an rclpy message instance."""
    module = type(msg).__module__.split(".")
    return f"{module[0]}/{module[1]}/{type(msg).__name__}"


class _Flushing:
    """A file whose every write is flushed, so chunks reach the disk as soon as MCAP emits them."""

    def __init__(self, fh):
        self.fh = fh

    def write(self, data):
        n = self.fh.write(data)
        self.fh.flush()
        return n

    def __getattr__(self, name):
        return getattr(self.fh, name)


class BagWriter:
    """Write serialised ROS 2 messages to a rosbag2 MCAP directory.

    ``write(topic, msg, stamp_ns)`` registers topics as they first appear; ``close()`` finishes the file
    (summary and index) and the final metadata.yaml.
    """

    def __init__(self, directory, qos=None):
        from rclpy.serialization import serialize_message
        self._serialize = serialize_message
        self.directory = Path(directory)
        if self.directory.exists() and any(self.directory.iterdir()):
            raise FileExistsError(f"bag directory {self.directory} exists and is not empty")
        self.directory.mkdir(parents=True, exist_ok=True)
        self.file_name = f"{self.directory.name}_0.mcap"
        self._fh = open(self.directory / self.file_name, "wb")
        # Uncompressed chunks, as rosbag2 writes by default: recording speed before file size.
        self._writer = Writer(_Flushing(self._fh), chunk_size=CHUNK_SIZE, compression=CompressionType.NONE)
        self._writer.start(profile="ros2", library="rocket_sim")
        self._schemas, self._channels, self._counts, self._types = {}, {}, {}, {}
        self._qos = qos or {}
        self._first = self._last = None
        self._last_meta = 0.0
        self._write_metadata()

    def write(self, topic, msg, stamp_ns):
        self.write_serialized(topic, type_name(msg), self._serialize(msg), stamp_ns)

    def write_serialized(self, topic, full_type, data, stamp_ns):
        """Write CDR bytes of type ``full_type`` ('pkg/msg/Type'), as a recorder receives them."""
        if topic not in self._channels:
            if full_type not in self._schemas:
                self._schemas[full_type] = self._writer.register_schema(
                    name=full_type, encoding="ros2msg", data=message_definition(full_type).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=self._schemas[full_type],
                metadata={"offered_qos_profiles": self._qos.get(topic, "")})
            self._counts[topic], self._types[topic] = 0, full_type
        stamp_ns = int(stamp_ns)
        self._writer.add_message(self._channels[topic], log_time=stamp_ns, data=data, publish_time=stamp_ns,
                                 sequence=self._counts[topic])
        self._counts[topic] += 1
        self._first = stamp_ns if self._first is None else min(self._first, stamp_ns)
        self._last = stamp_ns if self._last is None else max(self._last, stamp_ns)
        if time.monotonic() - self._last_meta > METADATA_EVERY_S:
            self._write_metadata()

    def info(self):
        start = self._first or 0
        duration = (self._last - self._first) if self._first is not None else 0
        total = sum(self._counts.values())
        return {"rosbag2_bagfile_information": {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total,
            "topics_with_message_count": [
                {"topic_metadata": {"name": topic, "type": self._types[topic], "serialization_format": "cdr",
                                    "offered_qos_profiles": self._qos.get(topic, ""), "type_description_hash": ""},
                 "message_count": count} for topic, count in self._counts.items()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [{"path": self.file_name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": total}],
            "custom_data": {},
            "ros_distro": "jazzy",
        }}

    def _write_metadata(self):
        write_text(self.directory / "metadata.yaml", yaml.safe_dump(self.info(), sort_keys=False))
        self._last_meta = time.monotonic()

    def close(self):
        info = self.info()
        self._writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(info, sort_keys=False)})
        self._writer.finish()
        self._fh.close()
        self._write_metadata()
        return self.directory

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
