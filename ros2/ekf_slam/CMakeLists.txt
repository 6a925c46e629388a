cmake_minimum_required(VERSION 3.16)
# No C or C++ here: the executables are built by cargo.
project(ekf_slam NONE)

find_package(ament_cmake REQUIRED)

# Through the link when a workspace links this folder into its src/.
get_filename_component(package_dir "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(EKF_SLAM_REPO "${package_dir}/../.." ABSOLUTE)

set(EKF_SLAM_BIN_DIR "" CACHE PATH
  "Directory holding prebuilt slam_node and sim_node; empty: build them with cargo")
set(EKF_SLAM_CARGO_PROFILE "release" CACHE STRING "cargo profile when building them")

if(EKF_SLAM_BIN_DIR STREQUAL "")
  find_program(CARGO_EXECUTABLE cargo REQUIRED)
  # The workspace's own target directory, so that a colcon build after `cargo build`
  # (or the other way round) compiles nothing twice.
  set(cargo_target_dir "${EKF_SLAM_REPO}/target")
  if(EKF_SLAM_CARGO_PROFILE STREQUAL "dev")
    set(bin_dir "${cargo_target_dir}/debug")
  else()
    set(bin_dir "${cargo_target_dir}/${EKF_SLAM_CARGO_PROFILE}")
  endif()
  add_custom_target(ekf_slam_binaries ALL
    COMMAND "${CARGO_EXECUTABLE}" build --profile "${EKF_SLAM_CARGO_PROFILE}"
            -p slam_node -p sim_node --bins
            --manifest-path "${EKF_SLAM_REPO}/Cargo.toml" --target-dir "${cargo_target_dir}"
    WORKING_DIRECTORY "${EKF_SLAM_REPO}"
    USES_TERMINAL
    COMMENT "cargo build --profile ${EKF_SLAM_CARGO_PROFILE} -p slam_node -p sim_node")
else()
  set(bin_dir "${EKF_SLAM_BIN_DIR}")
endif()

# Where `ros2 run ekf_slam slam_node` looks.
install(PROGRAMS "${bin_dir}/slam_node" "${bin_dir}/sim_node"
  DESTINATION lib/${PROJECT_NAME})
install(FILES
    "${EKF_SLAM_REPO}/config/slam_node.yaml"
    "${EKF_SLAM_REPO}/config/sim_node.yaml"
    "${EKF_SLAM_REPO}/config/ekf_slam.rviz"
  DESTINATION share/${PROJECT_NAME}/config)
install(DIRECTORY "${EKF_SLAM_REPO}/config/scenarios"
  DESTINATION share/${PROJECT_NAME}/config)
install(DIRECTORY launch DESTINATION share/${PROJECT_NAME})

ament_package()
