"""slam_node alone, for a robot: its parameter file and the usual remappings.

    ros2 launch ekf_slam slam.launch.py odom:=/wheel/odom detections:=/landmarks \
        params_file:=/path/to/slam_node.yaml namespace:=robot1 use_sim_time:=false
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    config = PathJoinSubstitution([FindPackageShare("ekf_slam"), "config"])
    arguments = [
        DeclareLaunchArgument("params_file",
                              default_value=PathJoinSubstitution([config, "slam_node.yaml"]),
                              description="slam_node parameter file"),
        DeclareLaunchArgument("namespace", default_value="", description="node namespace"),
        DeclareLaunchArgument("odom", default_value="odom",
                              description="nav_msgs/Odometry input topic"),
        DeclareLaunchArgument("detections", default_value="landmark_detections",
                              description="mrpt_msgs/ObservationRangeBearing input topic"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="follow /clock"),
    ]
    slam = Node(
        package="ekf_slam",
        executable="slam_node",
        name="slam_node",
        namespace=LaunchConfiguration("namespace"),
        parameters=[LaunchConfiguration("params_file"),
                    {"use_sim_time": LaunchConfiguration("use_sim_time")}],
        remappings=[("odom", LaunchConfiguration("odom")),
                    ("landmark_detections", LaunchConfiguration("detections"))],
        output="screen",
    )
    return LaunchDescription(arguments + [slam])
