"""LRP on ROS: the ``ros`` object of blocks, the interpreter as a ROS 2 or ROS 1 node, and the
simulator as a node (`lrp sim-node`).

Nothing here imports rclpy or rospy at import time; `lrp.ros.ros2` and `lrp.ros.ros1` do,
when a run asks for them. ROS 1 and ROS 2 message modules share names, so one process uses
one of them.
"""

from .messages import MessageError, build, to_dict

__all__ = ["MessageError", "build", "to_dict"]
