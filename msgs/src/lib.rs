//! Wire-exact ROS 2 (Jazzy/Kilted) message types used by the EKF-SLAM nodes, and the small
//! runtime layer both nodes share (participant set-up, `--ros-args`, parameters, QoS, clock).

pub mod runtime;
