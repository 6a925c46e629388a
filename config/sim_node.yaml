# Parameters of the simulator node (sim_node). Every key can also be given on the command
# line, e.g. `sim_node --ros-args -p speed:=4.0 -p scenario:=course_default`.
# Units are in the names. See README "sim_node parameters" for the full table.
sim_node:
  ros__parameters:
    # Scenario file path, or a bundled scenario name: lab_yard, course_default,
    # course_consistent, q1_short_loop_dense, q1_long_loop_dense, q1_long_loop_sparse,
    # q2_short_loop_dense, q2_long_loop_dense, q2_long_loop_sparse, q3_noise_smaller,
    # q3_noise_equal, q3_noise_larger.
    scenario: lab_yard
    seed: -1                 # -1 = the scenario's own seed
    speed: 1.0               # simulated s per wall-clock s; 1.0 = real time, 0 = as fast as possible
    use_sim_time: false      # accepted for launch files; the simulator is the clock source
    publish_clock: true      # publish /clock (rosgraph_msgs/Clock) in simulated time
    start_paused: false      # hold after the time origin until ~/step or ~/resume
    frames:
      map: map
      odom: odom
      base_link: base_link
      sensor: camera_link    # a mounted sensor's frame (scenario sensor.mount): /tf_static base_link → it
    qos_depth: 1000          # history of the reliable odom / landmark_detections / ground_truth/pose
    min_subscribers: 1       # wait for this many subscribers on odom AND landmark_detections
    match_timeout_s: 60.0    # ... for at most this long (0 = forever)
    flow_control:
      pose_topics: [slam/pose]    # never run more than window_steps ahead of these
      state_topics: [slam/state]  # after a scan, wait until these report it (slam_node: map_publish_rate_hz 0 makes this fast)
      window_steps: 20
      timeout_s: 10.0        # warn and go on after waiting this long for a lagging estimator
      wait_for_publishers: false  # before the first sample, wait (match_timeout_s) for a publisher on every topic above
    linger_s: 1.0            # after the last step, with exit_when_done
    exit_when_done: false    # false: keep the latched ground truth up until Ctrl-C
    evaluate: true           # run the evaluator (ground truth vs slam/pose + slam/state)
    evaluator:
      namespaces: [""]       # estimator namespaces relative to ours ("" = same namespace)
      associations: true     # score scans from slam/associations (exact association metrics)
