"""Optional ROS 2 node (extra ``ros``): grasp pose, annotated image, status, pick service.

``python -m lightgrasp.ros.node --config configs/robot-real.yaml [--dry-run]`` starts
node ``lightgrasp`` (see :mod:`lightgrasp.ros.node`). Nothing here imports rclpy at
import time; :mod:`lightgrasp.ros.messages` holds the ROS-free conversions.
"""
