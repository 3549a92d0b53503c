"""Bag I/O without DDS: telemetry to rosbag2 MCAP bags and back (rosbags + mcap)."""

from drill_sim_ros.bag.messages import TelemetryMessages, TopicSpec, point_topics
from drill_sim_ros.bag.reader import read_bag
from drill_sim_ros.bag.writer import TelemetryBagWriter

__all__ = ["TelemetryBagWriter", "TelemetryMessages", "TopicSpec", "point_topics", "read_bag"]
