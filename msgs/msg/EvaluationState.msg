# Per-step evaluation of the estimate against the simulator's ground truth.

std_msgs/Header header            # stamp: time of the evaluated estimate; frame_id: map

float64 position_error_m          # Euclidean distance between estimated and true robot position
float64 heading_error_rad         # estimated minus true heading, wrapped to (-pi, pi]
float64 map_rms_m                 # RMS position error over the mapped (initialized) landmarks
uint32 landmarks_mapped           # landmarks initialized in the filter
uint32 landmarks_total            # landmarks in the true world
float64 pose_nees                 # pose NEES (3 dof) with the heading error wrapped
uint32 wrong_associations         # cumulative count of detections associated to the wrong landmark
