"""The simulator and slam_node together, on simulated time; RViz with rviz:=true.

    ros2 launch ekf_slam demo.launch.py scenario:=lab_yard rviz:=true
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    config = PathJoinSubstitution([FindPackageShare("ekf_slam"), "config"])
    arguments = [
        DeclareLaunchArgument("scenario", default_value="lab_yard",
                              description="a bundled scenario name or a scenario file"),
        DeclareLaunchArgument("rviz", default_value="false", description="start RViz"),
    ]
    sim = Node(
        package="ekf_slam",
        executable="sim_node",
        name="sim_node",
        parameters=[PathJoinSubstitution([config, "sim_node.yaml"]),
                    {"scenario": LaunchConfiguration("scenario")}],
        output="screen",
    )
    slam = Node(
        package="ekf_slam",
        executable="slam_node",
        name="slam_node",
        parameters=[PathJoinSubstitution([config, "slam_node.yaml"]),
                    # Reliable, as the in-process demo: the simulator's first samples can go
                    # out before slam_node has matched its writers.
                    {"use_sim_time": True, "input_reliability": "reliable"}],
        output="screen",
    )
    rviz = Node(
        package="rviz2",
        executable="rviz2",
        arguments=["-d", PathJoinSubstitution([config, "ekf_slam.rviz"])],
        condition=IfCondition(LaunchConfiguration("rviz")),
    )
    return LaunchDescription(arguments + [sim, slam, rviz])
