# Mirror of mrpt_msgs/msg/SingleRangeBearingObservation, same field layout.
float64 range   # distance (m)
float64 yaw     # angle about +Z (rad)
float64 pitch   # angle about +Y (rad)
int32 id        # landmark id, or -1 when landmarks are not identified
