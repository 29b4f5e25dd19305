"""Every bag the project writes, checked by rosbag2 jazzy's rules and read back by independent readers;
truncated bags repaired; failed writes leave nothing."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("rocket_sim_msgs")

from rosbag2_rules import check_bag  # noqa: E402

from rocket_sim.io.bag import BagWriter, bag_problem, open_bag, qos_profile, reindex  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
RAVEN = ROOT / "rocket_sim" / "data" / "flights" / "ndrt_2020" / "raven_flight_data.csv"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("name", ["ndrt_2020_raven", "hedy_2025_cats"])
def test_shipped_bags_follow_rosbag2_rules(name):
    messages, _ = check_bag(ROOT / "bags" / name)
    assert len(messages["/imu/data"]) > 1000


def test_fly_bag_follows_rosbag2_rules_with_flight_sim_qos(tmp_path):
    out = cli("fly", "--bag", tmp_path / "b", "--rate", "20")
    assert out.returncode == 0, out.stderr
    messages, store = check_bag(tmp_path / "b")
    import yaml
    info = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
           for t in info["topics_with_message_count"]}
    # A ground station that joins late still gets every event: replayed as transient_local.
    assert qos["/flight_events"]["durability"] == "transient_local" and qos["/pose"]["durability"] == "volatile"
    assert all(q["reliability"] == "reliable" for q in qos.values())
    stamps = [s for s, _, _ in messages["/pose"]]
    header = [store.deserialize_cdr(raw, t).header.stamp for _, raw, t in messages["/pose"]]
    assert stamps == [h.sec * 10**9 + h.nanosec for h in header]


def test_fly_bag_refuses_an_existing_bag_and_bad_rates_in_one_line(tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    (tmp_path / "file").write_text("x")
    for args, text in (((tmp_path / "full",), "exists and is not empty"), ((tmp_path / "file",), "exists"),
                       ((tmp_path / "new", "--rate", "0"), "--rate"), ((tmp_path / "new", "--rate", "nan"), "--rate"),
                       ((tmp_path / "new", "--rate", "1e5"), "--rate"), (("/proc/rocket_sim/b",), "cannot")):
        out = cli("fly", "--bag", *args)
        assert out.returncode == 2 and text in out.stderr and "Traceback" not in out.stderr, (args, out.stderr)
        assert len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "new").exists()


def test_failed_log2bag_leaves_nothing_and_a_second_run_says_why(tmp_path):
    short = tmp_path / "short.csv"
    short.write_text("\n".join(RAVEN.read_text().splitlines()[:6]) + "\n")
    out = cli("log2bag", short, "-o", tmp_path / "bag")
    assert out.returncode == 2 and "no launch" in out.stderr and "Traceback" not in out.stderr
    assert not list(tmp_path.glob("bag*"))
    assert cli("log2bag", RAVEN, "-o", tmp_path / "bag").returncode == 0
    again = cli("log2bag", RAVEN, "-o", tmp_path / "bag")
    assert again.returncode == 2 and "exists" in again.stderr and "Traceback" not in again.stderr
    check_bag(tmp_path / "bag")


def write_flushed(directory, n, flush_every, split_s=0.0):
    """A recorder-like bag of n Float64 messages 10 ms apart, flushed to disk every ``flush_every``
    messages; returns [(file size after each flush, messages on disk by then)]."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64
    bag = BagWriter(directory, max_duration_s=split_s, flush_interval_s=0)
    bag.add_topic("/x", "std_msgs/msg/Float64", [qos_profile(reliability="best_effort")])
    marks = []
    for k in range(n):
        bag.write_serialized("/x", "std_msgs/msg/Float64", serialize_message(Float64(data=float(k))), k * 10_000_000)
        if (k + 1) % flush_every == 0:
            bag.flush()
            marks.append((len(bag.files), bag._fh.tell(), k + 1))
    return bag, marks


@pytest.mark.parametrize("cut", [0.0, 0.13, 0.41, 0.77, 0.999])
def test_reindex_keeps_every_message_of_a_truncated_file_up_to_its_last_complete_chunk(tmp_path, cut):
    from mcap.reader import make_reader
    bag, _ = write_flushed(tmp_path / "b", 1000, 37)
    bag.close()
    path = tmp_path / "b" / "b_0.mcap"
    with open(path, "rb") as fh:
        chunks = make_reader(fh).get_summary().chunk_indexes
    # The process dies: the file ends anywhere after its header, inside a chunk or between two.
    at = max(8, int(cut * (chunks[-1].chunk_start_offset + chunks[-1].chunk_length)))
    expected = max([c.message_end_time // 10_000_000 + 1 for c in chunks
                    if c.chunk_start_offset + c.chunk_length <= at], default=0)
    with open(path, "r+b") as fh:
        fh.truncate(at)
    assert bag_problem(tmp_path / "b") is not None
    damaged = path.read_bytes()
    report = reindex(tmp_path / "b")
    assert report.messages == expected and report.repaired == ["b_0.mcap"]
    assert bag_problem(tmp_path / "b") is None
    assert (tmp_path / "b" / "b_0.mcap.orig").read_bytes() == damaged  # the original is kept
    if expected:
        messages, store = check_bag(tmp_path / "b")
        values = [store.deserialize_cdr(raw, t).data for _, raw, t in messages["/x"]]
        assert values == [float(k) for k in range(expected)]


def test_split_bag_damages_only_its_last_file_and_readers_repair_it(tmp_path):
    bag, marks = write_flushed(tmp_path / "b", 1000, 25, split_s=2.0)
    assert len(bag.files) == 5
    bag._fh.close()
    last = tmp_path / "b" / "b_4.mcap"
    last.write_bytes(last.read_bytes()[:-7])
    assert "b_4.mcap did not end" in bag_problem(tmp_path / "b")
    before = {p.name: p.read_bytes() for p in (tmp_path / "b").iterdir()}
    warnings = []
    copy = open_bag(tmp_path / "b", warnings.append)
    assert copy != tmp_path / "b" and len(warnings) == 1 and "bag reindex" in warnings[0]
    # A reader never modifies its input: the damaged bag is as it was, its copy is whole.
    assert {p.name: p.read_bytes() for p in (tmp_path / "b").iterdir()} == before
    messages, _ = check_bag(copy)
    # Every message flushed before the damage is kept: all of the first four files, and the last
    # file's complete chunks.
    assert len(messages["/x"]) >= 975


def test_reindex_command_and_readers_refuse_what_is_no_bag(tmp_path):
    out = cli("bag", "reindex", tmp_path)
    assert out.returncode == 2 and "no .mcap file" in out.stderr and "Traceback" not in out.stderr
    from rocket_sim.io.errors import InputError
    with pytest.raises(InputError, match="not a bag"):
        open_bag(tmp_path / "missing")
    import os
    for name, make in (("random", lambda p: p.write_bytes(np.random.default_rng(1).bytes(5000))),
                       ("empty", lambda p: p.write_bytes(b"")), ("header", lambda p: p.write_bytes(b"\x89MCAX0\r\n" * 9)),
                       ("fifo", lambda p: os.mkfifo(p)), ("loop", lambda p: p.symlink_to(p))):
        junk = tmp_path / name
        junk.mkdir()
        make(junk / "junk_0.mcap")
        (junk / "metadata.yaml").write_text("rosbag2_bagfile_information: {relative_file_paths: [junk_0.mcap]}\n")
        before = sorted(p.name for p in junk.iterdir())
        for verb in ("reindex", "check"):
            out = cli("bag", verb, junk)
            assert out.returncode in (1, 2) and "Traceback" not in out.stderr, (name, verb, out.stderr)
            assert "junk_0.mcap" in out.stdout + out.stderr, (name, verb)
        with pytest.raises(InputError, match="not a bag's file"):
            open_bag(junk)
        assert sorted(p.name for p in junk.iterdir()) == before, name  # nothing changed
    assert (tmp_path / "random" / "junk_0.mcap").read_bytes() == np.random.default_rng(1).bytes(5000)


HALCYON = ROOT / "rocket_sim" / "data" / "fleet" / "halcyon"


def test_log2bag_puts_the_gnss_track_on_navsat_fix_and_it_reads_back(tmp_path):
    from rocket_sim.io.logs.gnss import load_gnss
    from rocket_sim.ros.log_bag import bag_to_log
    out = cli("log2bag", HALCYON / "altimeter_halcyon_10hz.csv", "--gnss", HALCYON / "gnss_halcyon.csv", "-o", tmp_path / "bag")
    assert out.returncode == 0, out.stderr
    messages, store = check_bag(tmp_path / "bag")
    fixes = [store.deserialize_cdr(raw, t) for _, raw, t in messages["/navsat/fix"]]
    track = load_gnss(HALCYON / "gnss_halcyon.csv")
    log_start = float(np.loadtxt(HALCYON / "altimeter_halcyon_10hz.csv", delimiter=",", skiprows=1, usecols=0,
                                 max_rows=1))
    kept = track.time >= log_start
    assert len(fixes) == kept.sum()
    np.testing.assert_allclose([f.latitude for f in fixes], track.latitude[kept])
    np.testing.assert_allclose([f.longitude for f in fixes], track.longitude[kept])
    back = bag_to_log(tmp_path / "bag")
    assert back.gnss is not None and back.landing is not None


@pytest.mark.parametrize("head", [b"", b"\x89MCA"])
def test_a_split_file_killed_as_it_opened_is_repaired_as_no_messages(tmp_path, head):
    """A recorder killed just after it opened its next split file leaves that file empty (or cut inside
    MCAP's magic): beside files that are MCAP it is a truncated file, not a stranger."""
    bag, _ = write_flushed(tmp_path / "b", 200, 50, split_s=1.0)
    bag._fh.close()
    files = sorted((tmp_path / "b").glob("b_*.mcap"))
    files[-1].write_bytes(head)
    report = reindex(tmp_path / "b")
    assert files[-1].name in report.repaired and bag_problem(tmp_path / "b") is None
    assert (tmp_path / "b" / (files[-1].name + ".orig")).read_bytes() == head
    messages, _ = check_bag(tmp_path / "b")
    assert 0 < len(messages["/x"]) < 200


WRITTEN_TYPES = ("sensor_msgs/msg/Imu", "std_msgs/msg/Float64", "geometry_msgs/msg/PoseStamped",
                 "geometry_msgs/msg/TwistStamped", "nav_msgs/msg/Odometry", "sensor_msgs/msg/FluidPressure",
                 "sensor_msgs/msg/NavSatFix", "rosgraph_msgs/msg/Clock", "visualization_msgs/msg/MarkerArray",
                 "geometry_msgs/msg/PoseArray", "rocket_sim_msgs/msg/FlightEvent", "rocket_sim_msgs/msg/WindProfile",
                 "rocket_sim_msgs/msg/LandingStatistics", "rocket_sim_msgs/msg/Altitude")


@pytest.mark.parametrize("full_type", WRITTEN_TYPES)
def test_schemas_and_hashes_agree_with_rosbags_type_system(full_type):
    """The schema written is rosbag2's (the installed .msg texts, comments kept); rosbags, reading it as
    a reader would, finds every type's fields as its own Jazzy store has them, and the RIHS01 hash
    rosidl installed is the one rosbags computes."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from rocket_sim.io.bag import message_definition, type_hash
    store = get_typestore(Stores.ROS2_JAZZY)
    text = message_definition(full_type)
    parts = text.split("=" * 80 + "\n")
    parsed = dict(get_types_from_msg(parts[0], full_type))
    for part in parts[1:]:
        name, body = part.split("\n", 1)
        package, kind = name.removeprefix("MSG: ").split("/")
        parsed.update(get_types_from_msg(body, f"{package}/msg/{kind}"))
    if full_type.startswith("rocket_sim_msgs/"):
        store.register({k: v for k, v in parsed.items() if k.startswith("rocket_sim_msgs/")})
    for name, (_, fields) in parsed.items():
        assert [f[0] for f in fields] == [f[0] for f in store.fielddefs[name][1]], name
    assert type_hash(full_type) == store.hash_rihs01(full_type) != ""
