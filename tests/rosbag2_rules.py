"""A bag checked by the rules rosbag2 jazzy reads it with (rosbag2_storage ``yaml.hpp``, ``qos.cpp``,
rosbag2_storage_mcap), with independent readers for the contents: rosbags (which also computes RIHS01
type hashes on its own), mcap and mcap_ros2."""
import re
from pathlib import Path

import yaml

HISTORY = {"keep_last", "keep_all", "system_default", "unknown"}
RELIABILITY = {"reliable", "best_effort", "system_default", "best_available", "unknown"}
DURABILITY = {"transient_local", "volatile", "system_default", "best_available", "unknown"}
LIVELINESS = {"automatic", "manual_by_topic", "system_default", "best_available", "unknown"}
UINT64 = range(0, 2**64)


def _uint(node, where):
    assert isinstance(node, int) and not isinstance(node, bool) and node in UINT64, f"{where}: not a uint64: {node!r}"


def _string(node, where):
    assert isinstance(node, str), f"{where}: not a string: {node!r}"


def _duration(node, where):
    assert isinstance(node, dict) and set(node) == {"sec", "nsec"}, f"{where}: not a {{sec, nsec}} map: {node!r}"
    _uint(node["sec"], where + ".sec")
    _uint(node["nsec"], where + ".nsec")


def check_qos_list(node, where):
    """convert<std::vector<rclcpp::QoS>>::decode for version 9: a sequence of profiles."""
    assert isinstance(node, list), f"{where}: version 9 needs a YAML sequence, got {node!r}"
    for k, p in enumerate(node):
        w = f"{where}[{k}]"
        assert isinstance(p, dict), w
        assert p["history"] in HISTORY, f"{w}.history: {p['history']!r}"
        assert isinstance(p["depth"], int) and p["depth"] >= 0, f"{w}.depth"
        assert p["reliability"] in RELIABILITY, f"{w}.reliability: {p['reliability']!r}"
        assert p["durability"] in DURABILITY, f"{w}.durability: {p['durability']!r}"
        assert p["liveliness"] in LIVELINESS, f"{w}.liveliness: {p['liveliness']!r}"
        for key in ("deadline", "lifespan", "liveliness_lease_duration"):
            _duration(p[key], f"{w}.{key}")
        assert isinstance(p["avoid_ros_namespace_conventions"], bool), f"{w}.avoid_ros_namespace_conventions"


def check_information(info, where):
    """convert<rosbag2_storage::BagMetadata>::decode with every field this project writes."""
    assert info["version"] == 9, f"{where}.version"
    _string(info["storage_identifier"], where)
    assert info["storage_identifier"] == "mcap"
    _uint(info["duration"]["nanoseconds"], f"{where}.duration")
    _uint(info["starting_time"]["nanoseconds_since_epoch"], f"{where}.starting_time")
    _uint(info["message_count"], f"{where}.message_count")
    assert isinstance(info["topics_with_message_count"], list)
    for k, topic in enumerate(info["topics_with_message_count"]):
        w, meta = f"{where}.topics_with_message_count[{k}]", topic["topic_metadata"]
        for key in ("name", "type", "serialization_format", "type_description_hash"):
            _string(meta[key], f"{w}.{key}")
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", meta["type_description_hash"]), f"{w}: type_description_hash"
        check_qos_list(meta["offered_qos_profiles"], f"{w}.offered_qos_profiles")
        _uint(topic["message_count"], f"{w}.message_count")
    for key in ("compression_format", "compression_mode", "ros_distro"):
        _string(info[key], f"{where}.{key}")
    assert all(isinstance(p, str) for p in info["relative_file_paths"])
    for k, f in enumerate(info["files"]):
        _string(f["path"], f"{where}.files[{k}].path")
        _uint(f["starting_time"]["nanoseconds_since_epoch"], f"{where}.files[{k}].starting_time")
        _uint(f["duration"]["nanoseconds"], f"{where}.files[{k}].duration")
        _uint(f["message_count"], f"{where}.files[{k}].message_count")
    assert isinstance(info["custom_data"], dict) and all(isinstance(v, str) for v in info["custom_data"].values())
    assert sum(t["message_count"] for t in info["topics_with_message_count"]) == info["message_count"]
    assert sum(f["message_count"] for f in info["files"]) == info["message_count"]


def check_bag(directory):
    """Assert that ``directory`` is a bag rosbag2 jazzy accepts and that its metadata tells the truth;
    returns {topic: [(log time ns, CDR bytes, type)]} as rosbags reads it."""
    from mcap.reader import make_reader
    from mcap_ros2.reader import read_ros2_messages
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    directory = Path(directory)
    info = yaml.safe_load((directory / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    check_information(info, "metadata.yaml")
    assert info["relative_file_paths"] == [f["path"] for f in info["files"]]
    assert sorted(info["relative_file_paths"]) == sorted(p.name for p in directory.glob("*.mcap"))
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    counted = {}
    for f in info["files"]:
        path = directory / f["path"]
        with open(path, "rb") as fh:
            reader = make_reader(fh)
            header = reader.get_header()
            assert header.profile == "ros2"
            summary = reader.get_summary()
            assert summary is not None, f"{path.name} has no summary"
            for channel in summary.channels.values():
                schema = summary.schemas[channel.schema_id]
                assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
                meta = topics[channel.topic]["topic_metadata"]
                assert schema.name == meta["type"]
                qos_text = channel.metadata["offered_qos_profiles"]
                check_qos_list(yaml.safe_load(qos_text), f"{path.name}:{channel.topic}")
                assert yaml.safe_load(qos_text) == meta["offered_qos_profiles"]
                assert channel.metadata["topic_type_hash"] == meta["type_description_hash"]
            records = {m.name: m.metadata for m in reader.iter_metadata()}
            embedded = yaml.safe_load(records["rosbag2"]["serialized_metadata"])["rosbag2_bagfile_information"]
            check_information(embedded, f"{path.name}: rosbag2 metadata record")
            n = 0
            for _, channel, _message in reader.iter_messages():
                counted[channel.topic] = counted.get(channel.topic, 0) + 1
                n += 1
            assert n == f["message_count"], path.name
        assert sum(1 for _ in read_ros2_messages(str(path))) == f["message_count"]
    assert counted == {name: t["message_count"] for name, t in topics.items() if t["message_count"]}

    store = get_typestore(Stores.ROS2_JAZZY)
    out = {}
    with Reader(directory) as reader:
        for conn in reader.connections:
            if conn.msgtype not in store.fielddefs:
                definitions = {}
                for k, part in enumerate(conn.msgdef.data.split("=" * 80 + "\n")):
                    name, text = (conn.msgtype, part) if k == 0 else part.split("\n", 1)
                    definitions.update(get_types_from_msg(text, name.removeprefix("MSG: ").replace("/", "/msg/", 1)
                                                          if k else name))
                store.register(definitions)
            assert store.hash_rihs01(conn.msgtype) == topics[conn.topic]["topic_metadata"]["type_description_hash"]
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, raw, conn.msgtype))
    assert {t: len(v) for t, v in out.items()} == counted
    return out, store
