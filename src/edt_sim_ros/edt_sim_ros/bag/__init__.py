"""Bags: write MCAP in rosbag2's layout (sim, ``record``), read what ``ros2 bag`` reads
(``play``, analysis: rosbag2 directories, split or not, ``.mcap`` and ``.db3``), recover a
truncated MCAP file (``recover``).

Usable without ``rclpy.init``; message types are found through the ament index like rosbag2 does.

>>> from edt_sim_ros.bag import BagWriter, BagReader            # doctest: +SKIP
>>> with BagWriter("run.mcap") as bag:
...     bag.add_topic("/edt/current", "std_msgs/msg/Float64", [qos])
...     bag.write("/edt/current", Float64(data=1.5), log_time_ns=10**9)
>>> with BagReader("run.mcap") as bag:
...     for m in bag.messages(deserialize=True):
...         print(m.topic, m.log_time_ns, m.message)
"""

from edt_sim_ros.bag.definitions import (message_class, message_definition, normalize_type_name,
                                         type_hash, type_name_of)
from edt_sim_ros.bag.qos import (offer_for_replay, qos_from_rosbags, qos_profiles_to_yaml,
                                 request_for_recording)
from edt_sim_ros.bag.reader import BagMessage, BagReader, TopicInfo, read_metadata
from edt_sim_ros.bag.writer import BagWriter

__all__ = [
    "BagMessage", "BagReader", "BagWriter", "TopicInfo", "message_class", "message_definition",
    "normalize_type_name", "offer_for_replay", "qos_from_rosbags", "qos_profiles_to_yaml",
    "read_metadata", "request_for_recording", "type_hash", "type_name_of",
]
