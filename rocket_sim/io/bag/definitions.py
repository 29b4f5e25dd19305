"""What rosbag2 (jazzy) writes about a bag's types and topics: QoS profiles in metadata-version-9 form,
message definitions (the installed .msg texts, nested types found by rosbags' parse), RIHS01 hashes,
and the bag information of metadata.yaml.
"""
from __future__ import annotations

import functools
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

METADATA_VERSION = 9


MCAP_MAGIC = b"\x89MCAP0\r\n"


INFINITE = {"sec": 9223372036, "nsec": 854775807}
"""RMW_DURATION_INFINITE as rosbag2 writes it: what an endpoint with no deadline or lifespan reports."""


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
