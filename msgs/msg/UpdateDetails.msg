# What one range/bearing scan update of slam_node computed, for inspection and for
# checking the filter by hand (topic slam/update, published only while subscribed). One
# message per applied detections message.
#
# The scan's re-observations are fused in one batched correction, so a detection's S is
# its 2x2 diagonal block of the batch's S = H P H^T + R, its gain rows are its two columns
# of the batch's K = P H^T S^-1, and its NIS uses that block; the batch NIS is `nis`.
# Everything can be recomputed from the prior below: H is zero outside its rows.
#
# Matrices are flattened row-major. The per-detection arrays hold a fixed number of
# entries per detection (k per detection: entries k*i .. k*i+k-1 belong to detection i)
# and are NaN where the quantity does not apply: the fused quantities unless UPDATED, the
# placement quantities unless INITIALIZED, and the row the linearity test left out when
# only one row of a pairing was fused (see fused_rows).

uint8 UPDATED=0                   # fused into landmark_ids[i] as a re-observation
uint8 INITIALIZED=1               # created landmark landmark_ids[i]
uint8 IGNORED=2                   # re-observation of landmark_ids[i], not fused (odometry-only mode)
uint8 REJECTED=3                  # not used; reject_reasons[i] says why

uint8 ROW_RANGE=1                 # fused_rows bit: the range row was fused
uint8 ROW_BEARING=2               # fused_rows bit: the bearing row was fused

std_msgs/Header header            # stamp: the detections message's; frame_id: map
string jacobians                  # the filter's linearisation: "standard", "first_estimates" or
                                  # "invariant" (the invariant EKF then retracts the mean on the
                                  # group and transports P after the Joseph correction), with
                                  # "+iterated N" when the update relinearises N times
float64[3] prior_pose             # robot x, y, theta before the update
uint32 nis_dof                    # degrees of freedom of the fused batch; 0 when nothing was fused
float64 nis                       # NIS of the fused batch (0 when nis_dof is 0)

# The prior over the rows of the joint state the update touched: the robot (0, 1, 2),
# then each fused landmark's x and y, in the order of the batch.
int32[] prior_state_rows          # n rows of the joint state (as state_indices below)
float64[] prior_mean              # n: the mean at those rows before the update
float64[] prior_covariance        # n x n: the covariance over those rows before the update

# Per detection, in detection order (entries per detection in brackets).
uint8[] outcomes                  # [1] one of the outcome constants
int32[] landmark_ids              # [1] map ID (as in SlamState); -1 when REJECTED
string[] reject_reasons           # [1] "" unless REJECTED, else e.g. "innovation_gate"
float64[] measured                # [2] range (m), bearing (rad)
int32[] state_indices             # [1] row of the landmark's x in the joint state (UPDATED, INITIALIZED); -1 otherwise
uint8[] fused_rows                # [1] ROW_RANGE | ROW_BEARING when UPDATED; 0 otherwise
float64[] predicted               # [2] h(x): range, bearing at the linearisation point
float64[] innovation              # [2] z - h(x), bearing wrapped
float64[] innovation_covariance   # [4] S, 2x2 block of the batch's S
float64[] measurement_noise       # [4] R, 2x2 (UPDATED and INITIALIZED)
float64[] detection_nis           # [1] nu^T S^-1 nu over the block
float64[] h_robot                 # [6] dh/d(x, y, theta), 2x3
float64[] h_landmark              # [4] dh/d(landmark x, y), 2x2
float64[] gain_robot              # [6] gain rows of the robot x, y, theta, 3x2
float64[] gain_landmark           # [4] gain rows of the observed landmark x, y, 2x2
float64[] landmark_position       # [2] INITIALIZED: g(x_r, z)
float64[] g_robot                 # [6] INITIALIZED: Gr = dg/d(x, y, theta), 2x3
float64[] g_measurement           # [4] INITIALIZED: Gz = dg/d(range, bearing), 2x2
float64[] robot_covariance        # [9] INITIALIZED: P_rr it was placed from (after the batch's correction), 3x3
float64[] landmark_covariance     # [4] INITIALIZED: created P_LL = Gr P_rr Gr^T + Gz R Gz^T, 2x2
float64[] landmark_robot_covariance  # [6] INITIALIZED: created P_Lr = Gr P_rr, 2x3 (with landmark j: Gr P_rj)
