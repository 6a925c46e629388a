# Mirror of tf2_msgs/msg/TFMessage (ROS 2 Jazzy/Kilted), same field layout.
geometry_msgs/TransformStamped[] transforms
