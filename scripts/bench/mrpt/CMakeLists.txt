# MRPT's range-bearing EKF-SLAM (CRangeBearingKFSLAM2D) on an `ekf-slam run --inputs`
# file: the driver of scripts/bench/mrpt_side_by_side.sh. Debian's libmrpt-dev ships
# CMake package files but no pkg-config, hence find_package.
cmake_minimum_required(VERSION 3.16)
project(mrpt_kfslam_driver CXX)

find_package(mrpt-slam REQUIRED)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

add_executable(mrpt_kfslam mrpt_kfslam.cpp)
# The filter's templates (CKalmanFilterCapable_impl.h) are instantiated inside
# libmrpt-slam, built by Debian; these flags reach the driver and whatever MRPT inlines
# into it.
target_compile_options(mrpt_kfslam PRIVATE -O3 -march=native)
target_link_libraries(mrpt_kfslam PRIVATE mrpt::slam)
