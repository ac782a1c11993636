"""The ROS message types the bags read and write, and their type stores (through ``rosbags``).

ROS 1 bags are written with the Noetic message definitions, ROS 2 bags with Humble's; both are
read through ``rosbags.highlevel.AnyReader``, which names every type the ROS 2 way
(``sensor_msgs/msg/Image``).
"""

from __future__ import annotations

from typing import Final

from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

__all__ = [
    "ARRAY_TYPES",
    "IMAGE",
    "JOINT_STATE",
    "NUMBER_TYPES",
    "ROI",
    "STRING",
    "typestore",
]

IMAGE: Final = "sensor_msgs/msg/Image"
JOINT_STATE: Final = "sensor_msgs/msg/JointState"
ROI: Final = "sensor_msgs/msg/RegionOfInterest"
STRING: Final = "std_msgs/msg/String"
_NUMBERS = ("Float32", "Float64", "Int8", "Int16", "Int32", "Int64")
_UNSIGNED = ("UInt8", "UInt16", "UInt32", "UInt64")
#: A single number per message (``data``).
NUMBER_TYPES: Final = frozenset(f"std_msgs/msg/{t}" for t in (*_NUMBERS, *_UNSIGNED))
#: An array of numbers per message (``data``), or a single number.
ARRAY_TYPES: Final = NUMBER_TYPES | frozenset(
    f"std_msgs/msg/{t}MultiArray" for t in (*_NUMBERS, *_UNSIGNED)
)


def typestore(version: int) -> Typestore:
    """The message definitions bags of ROS ``version`` (1 or 2) are written with."""
    return get_typestore(Stores.ROS1_NOETIC if version == 1 else Stores.ROS2_HUMBLE)
