name: lab_yard
description: >-
  Lab page "Mapping yard": one counter-clockwise loop of a circle of radius 4 m around the
  origin in 32 s (128 prediction steps of 0.25 s, v = π/4 m/s, ω = π/16 rad/s) from the
  exactly known start [4, 0, π/2], 360° sensor with 5 m range at 1 Hz, supplied IDs, lab
  odometry model (midpoint heading). Four landmarks at 5-6.5 m from the origin; each is in
  range on 9-12 of the 32 scans and none is visible all the time. L1 is seen during the
  first 6 s and again from t = 28 s: that re-observation closes the loop and should pull
  the drifted pose and the whole map back. Odometry noise σv = 0.1 m/s (13 % of the speed,
  cheap wheel/visual odometry) and σω = 3°/s give ≈2.5 cm and 0.75° of error per step and
  ≈8° of heading random walk over the loop: clearly visible drift, yet small enough for the
  EKF linearization. Sensor noise 0.1 m / 2° is typical of a short-range fiducial or LiDAR
  landmark detector. Filter noise = simulation noise (consistent filter).
seed: 7
simulation:
  landmarks:   # L1..L4 at (radius, angle) (5.5, 15°), (6.5, 100°), (5.0, 190°), (6.0, 280°)
    - { id: 1, x_m: 5.31, y_m: 1.42 }
    - { id: 2, x_m: -1.13, y_m: 6.40 }
    - { id: 3, x_m: -4.92, y_m: -0.87 }
    - { id: 4, x_m: 1.04, y_m: -5.91 }
  initial_pose: { x_m: 4.0, y_m: 0.0, theta_rad: 1.5707963267948966 }
  dt_s: 0.25
  duration_s: 32.0
  controls:
    constant: { v_mps: 0.7853981633974483, omega_radps: 0.19634954084936207 }   # r = v/ω = 4 m, one loop in 32 s
  odometry_noise_std: { v_mps: 0.1, omega_radps: 0.05235987755982989 }
  sensor:
    period_s: 1.0
    max_range_m: 5.0
    min_range_m: 0.0
    fov_rad: 6.283185307179586   # 360°
    noise_std: { range_m: 0.1, bearing_rad: 0.03490658503988659 }
    ids: supplied
  faults:
    clutter_mean_per_scan: 0.0
    detection_probability: 1.0
    wrong_id_fraction: 0.0
    range_bias_m: 0.0
    bearing_bias_rad: 0.0
filter:   # = simulation noise
  motion_model: odometry
  motion_noise_std: { v_mps: 0.1, omega_radps: 0.05235987755982989 }
  observation_noise_std: { range_m: 0.1, bearing_rad: 0.03490658503988659 }
  initial_pose_std: { x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }
  association: known
  mahalanobis_threshold: 9.0
