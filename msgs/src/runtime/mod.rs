//! ROS 2 runtime plumbing shared by the nodes.
