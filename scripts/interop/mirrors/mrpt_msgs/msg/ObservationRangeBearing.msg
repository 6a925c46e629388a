# Mirror of mrpt_msgs/msg/ObservationRangeBearing, same field layout.
std_msgs/Header header
geometry_msgs/Pose sensor_pose_on_robot
float64 min_sensor_distance   # (m)
float64 max_sensor_distance   # (m)
float64 sensor_std_range      # (m)
float64 sensor_std_yaw        # (rad)
float64 sensor_std_pitch      # (rad)
SingleRangeBearingObservation[] sensed_data
