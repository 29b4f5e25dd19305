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
from rocket_sim.io.bag.definitions import INFINITE, METADATA_VERSION, message_definition, qos_profile, type_hash
from rocket_sim.io.bag.recovery import ReindexReport, bag_problem, open_bag, reindex
from rocket_sim.io.bag.writer import BagWriter

__all__ = ["INFINITE", "METADATA_VERSION", "BagWriter", "ReindexReport", "bag_problem", "message_definition", "open_bag",
           "qos_profile", "reindex", "type_hash"]
