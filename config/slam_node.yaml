# ROS 2 parameters of slam_node (`--ros-args --params-file config/slam_node.yaml`).
# Every name can also be set with `-p name:=value` (e.g. `-p motion_noise_std.v_mps:=0.2`,
# `-p initial_pose:=[4.0,0.0,1.5707963267948966]`). Unknown names are errors.
# The values below are the built-in defaults.
slam_node:
  ros__parameters:
    use_sim_time: false

    # --- filter (the same keys as a scenario's `filter:` section) ---
    motion_model: odometry              # velocity | odometry
    motion_noise_std: { v_mps: 0.1, omega_radps: 0.05235987755982989 }        # σ per second
    observation_noise_std: { range_m: 0.1, bearing_rad: 0.03490658503988659 } # used when a
                                        # detection's own sensor σ is unusable
    initial_pose_std: { x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }
    association: known                  # known | nearest_neighbour
    mahalanobis_threshold: 9.0          # gate for nearest_neighbour
    sensor_mount: { x_m: 0.0, y_m: 0.0, yaw_rad: 0.0 }  # ignored: messages carry sensor_pose_on_robot
    mode: slam                          # slam | odometry_only (baseline)

    # --- node ---
    initial_pose: [0.0, 0.0, 0.0]       # [x_m, y_m, theta_rad] in map_frame
    map_frame: map
    odom_frame: odom
    base_frame: base_link
    use_tf_for_detections: true         # detections in another frame: its pose in base_frame
    localization_only: false            # hold the map fixed (after ~/load_map): localize, add nothing
                                        # from /tf_static or /tf is the sensor mount
    odometry_source: pose_delta         # pose_delta | twist | tf (odom -> base_link on /tf)
    # sensor_noise_override: { range_m: 0.1, bearing_rad: 0.0349 }  # instead of the messages' σ
    publish_tf: true                    # map -> odom on /tf
    map_publish_rate_hz: 2.0            # slam/landmarks + slam/state; 0 = every detection
    path_publish_rate_hz: 5.0           # slam/path; 0 = with every pose
    path_max_length: 2000
    state_full_covariance_max_landmarks: 50
    max_landmark_labels: 100
    ellipse_segments: 24
    ellipse_point_budget: 20000
    max_detections_per_message: 10000
    max_pending_detections: 100
    max_detection_wait_s: 1.0           # 0 = wait for odometry indefinitely
    max_detection_latency_s: 1.0        # late detections up to this far behind odometry are
                                        # motion-compensated, older ones dropped
    max_detection_backlog: 100          # detection messages waiting while an update runs;
                                        # beyond, the oldest are dropped (detection_overload)
    time_jump_reset_s: 3.0              # two inputs in a row stamped this far before the
                                        # newest one: time went back (source restarted, bag
                                        # replayed), reset the filter; 0 = never (drop them)
    input_reliability: best_effort      # odom + landmark_detections: best_effort matches
                                        # best-effort and reliable publishers; reliable
                                        # matches reliable ones only, and loses nothing
    odom_qos_depth: 1000
    detections_qos_depth: 1000
    diagnostics_period_s: 10.0          # info line with the input counters; 0 = never
    diagnostics_rate_hz: 1.0            # /diagnostics (inputs, drops, filter); 0 = off
    record_bag: ""                     # a directory: record inputs and outputs (rosbag2, MCAP)
    managed: false                      # true: a lifecycle node, unconfigured until
                                        # ~/change_state configures and activates it
