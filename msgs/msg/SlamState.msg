# Joint EKF-SLAM state: robot pose and landmark map with their uncertainty.
#
# State vector order: [x, y, theta, L1x, L1y, L2x, L2y, ...] with x, y in metres and
# theta in radians (wrapped to (-pi, pi]), expressed in header.frame_id.

std_msgs/Header header            # stamp: time of the estimate; frame_id: map

int32[] landmark_ids              # one id per landmark, in state order
float64[] mean                    # [x, y, theta, L1x, L1y, ...], length 3 + 2*len(landmark_ids)

# Layouts of the covariance field (value of covariance_layout). With dim = 3 + 2*L:
uint8 COVARIANCE_FULL=0           # the full joint matrix, row-major, dim x dim values
uint8 COVARIANCE_BLOCKS=1         # robot 3x3 (9 values), then per landmark its 2x2 marginal (4)
                                  # followed by its 3x2 robot-landmark cross block (6), all
                                  # row-major: 9 + 10*L values; landmark-landmark blocks omitted
uint8 covariance_layout
float64[] covariance
