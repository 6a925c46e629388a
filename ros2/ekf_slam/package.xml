<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ekf_slam</name>
  <version>0.1.0</version>
  <description>
    EKF-SLAM nodes: slam_node (joint-state EKF over range/bearing landmark detections) and
    sim_node (a planar robot among point landmarks, with noisy odometry and detections).
    The nodes are Rust binaries of the cargo workspace two folders up; this ament_cmake
    package builds them with cargo (or takes prebuilt ones, EKF_SLAM_BIN_DIR) and installs
    them to lib/ekf_slam with their parameter files, RViz configuration and launch files.
  </description>
  <maintainer email="dev@example.com">ekf-slam developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <exec_depend>ekf_slam_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>mrpt_msgs</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
