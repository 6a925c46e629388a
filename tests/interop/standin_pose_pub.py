"""Stand-in for slam_node in the harness self-check: publishes slam/pose from rclpy.

Usage: python standin_pose_pub.py TOPIC SECONDS  (domain from ROS_DOMAIN_ID). Publishes a
PoseWithCovarianceStamped every 50 ms whose values encode the sequence number k:
position (k, 2k, 0), yaw 0.01·k, covariance[i] = i + k/1000, stamp k s, frame map.
"""
import math
import sys
import time

import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped


def main():
    topic, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("standin_pose_pub")
    pub = node.create_publisher(PoseWithCovarianceStamped, topic, 10)
    end = time.monotonic() + seconds
    k = 0
    while time.monotonic() < end:
        m = PoseWithCovarianceStamped()
        m.header.frame_id = "map"
        m.header.stamp.sec = k
        m.pose.pose.position.x, m.pose.pose.position.y = float(k), float(2 * k)
        m.pose.pose.orientation.z = math.sin(0.005 * k)
        m.pose.pose.orientation.w = math.cos(0.005 * k)
        m.pose.covariance = [i + k / 1000.0 for i in range(36)]
        pub.publish(m)
        k += 1
        time.sleep(0.05)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
