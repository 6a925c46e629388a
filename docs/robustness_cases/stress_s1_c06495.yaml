name: stress_s1_c06495
description: 'Stress case (ekf-slam stress): clustered world, 0.179 landmarks/m², 57 landmarks; closest pass 0.00 m (2 on the path, 1 beside it); 47.2 s, 22 m at 0.54 m/s with 0 stops, 0 turns on the spot, 0 reversing segments; odometry σ 30.8 % of speed and 5.98 °/s; sensor 223°, 8.0 m, 2 Hz, σ 6.9 % of half range and 9.65°; association robust; clutter 0.00/scan, detection probability 1.00. Filter noise = simulation noise, other filter keys default.'
seed: 4294973791
simulation:
  landmarks:
  - { id: 0, x_m: 7.4829466628203765, y_m: -2.7036617277866553 }
  - { id: 1, x_m: 7.113361500508843, y_m: -2.280652753977665 }
  - { id: 2, x_m: -8.832359718243676, y_m: -2.969807490063913 }
  - { id: 3, x_m: -9.675678784704223, y_m: -2.6522552901882577 }
  - { id: 4, x_m: -8.518163936811522, y_m: -2.888713210613123 }
  - { id: 5, x_m: -6.163871040731608, y_m: -0.7565956517182062 }
  - { id: 6, x_m: -8.37280552848948, y_m: -2.1155070353312313 }
  - { id: 7, x_m: -10.37592201679107, y_m: -3.6902906986736803 }
  - { id: 8, x_m: -8.00591276390358, y_m: -0.7380498161063116 }
  - { id: 9, x_m: -9.059884707443246, y_m: -3.3066616599579266 }
  - { id: 10, x_m: 2.5575293881881143, y_m: -9.850811695100443 }
  - { id: 11, x_m: 3.4487390477606783, y_m: -9.132410796676115 }
  - { id: 12, x_m: 3.8354465839720446, y_m: -8.836577377961877 }
  - { id: 13, x_m: 2.358550466417307, y_m: -9.336951082697352 }
  - { id: 14, x_m: 2.91830621445507, y_m: -8.63653991361344 }
  - { id: 15, x_m: -12.540589209325887, y_m: -19.66541748591554 }
  - { id: 16, x_m: -10.936517960887482, y_m: -18.87983810189341 }
  - { id: 17, x_m: -10.258472169877955, y_m: -17.53369484383537 }
  - { id: 18, x_m: -10.210289392906422, y_m: -18.98378105318141 }
  - { id: 19, x_m: -11.310739920653862, y_m: -19.324306840561988 }
  - { id: 20, x_m: -10.854341825029646, y_m: -17.27200193141343 }
  - { id: 21, x_m: -10.83990671312799, y_m: -18.815451788664884 }
  - { id: 22, x_m: -10.561800850680577, y_m: -19.594148781652144 }
  - { id: 23, x_m: -11.570022567500185, y_m: -19.301796235628565 }
  - { id: 24, x_m: -10.17576218471489, y_m: -19.780147267982148 }
  - { id: 25, x_m: -15.581269273248452, y_m: -17.127108581460618 }
  - { id: 26, x_m: -15.296814258032162, y_m: -18.320858427557415 }
  - { id: 27, x_m: -15.481401977913329, y_m: -17.066546754129313 }
  - { id: 28, x_m: -14.137163411048425, y_m: -17.801842343831524 }
  - { id: 29, x_m: -13.138362455957214, y_m: -16.667713577763728 }
  - { id: 30, x_m: 3.2471115026769404, y_m: 5.568672320877698 }
  - { id: 31, x_m: 4.3984473835771585, y_m: 5.248295206343556 }
  - { id: 32, x_m: 5.172275443796444, y_m: 4.048718486027055 }
  - { id: 33, x_m: 3.5144423271075675, y_m: 6.773723673602677 }
  - { id: 34, x_m: 3.329289185748444, y_m: 5.657596133530491 }
  - { id: 35, x_m: 4.771355521329537, y_m: 4.018255579736019 }
  - { id: 36, x_m: 6.080337094215516, y_m: 4.315122088250906 }
  - { id: 37, x_m: 2.4189344997204394, y_m: 5.633877747448928 }
  - { id: 38, x_m: -7.544382808364044, y_m: 0.9036698164212185 }
  - { id: 39, x_m: -6.095898842009339, y_m: 1.9219802094572576 }
  - { id: 40, x_m: -5.703564783403362, y_m: 3.5555847009218287 }
  - { id: 41, x_m: -5.347630468641671, y_m: 1.2178702913351287 }
  - { id: 42, x_m: -4.832781311306655, y_m: -0.1358398613055738 }
  - { id: 43, x_m: -4.990524238253325, y_m: 2.5592217753346476 }
  - { id: 44, x_m: -5.383860228007865, y_m: 4.046765481559348 }
  - { id: 45, x_m: -5.683382344585766, y_m: 2.2441296219330433 }
  - { id: 46, x_m: -5.147578414419318, y_m: 1.5426862316447523 }
  - { id: 47, x_m: -5.477674575492498, y_m: 2.9269600797018036 }
  - { id: 48, x_m: -4.684217976685805, y_m: 3.564914073469952 }
  - { id: 49, x_m: -7.229233266549538, y_m: 2.723645325924192 }
  - { id: 50, x_m: -6.968039639725945, y_m: 2.5001968301990103 }
  - { id: 51, x_m: -8.29562547238102, y_m: -1.0783157250108775 }
  - { id: 52, x_m: -9.520295421838144, y_m: -1.640744413759616 }
  - { id: 53, x_m: -9.919661994804793, y_m: -1.4756266030132497 }
  - { id: 54, x_m: -2.8539213537767187, y_m: -4.804665354276387 }
  - { id: 55, x_m: -4.775080104751686, y_m: -8.121443989221385 }
  - { id: 56, x_m: -4.464788838169597, y_m: -11.609779050232866 }
  initial_pose:
    x_m: 0.0
    y_m: 0.0
    theta_rad: -2.106691528774655
  dt_s: 0.05
  steps: 945
  controls:
    segments:
    - { duration_s: 13.2, v_mps: 0.5913599802410505, omega_radps: 0.0 }
    - { duration_s: 11.45, v_mps: 0.46816533942875993, omega_radps: 0.0 }
    - { duration_s: 11.85, v_mps: 0.39115263140430834, omega_radps: 0.4789198815300713 }
    - { duration_s: 4.65, v_mps: 0.3081934906789731, omega_radps: 0.0 }
    - { duration_s: 6.1, v_mps: 0.4445914418434346, omega_radps: 0.0 }
    after_schedule: hold_last
  odometry_noise_std:
    v_mps: 0.16505628685341733
    omega_radps: 0.10430927637620883
  sensor:
    period_s: 0.5
    max_range_m: 7.983028135767019
    min_range_m: 0.0
    fov_rad: 3.9006421921506615
    noise_std:
      range_m: 0.2748036279483075
      bearing_rad: 0.16846806352817725
    ids: withheld
  faults:
    clutter_mean_per_scan: 0.0
    detection_probability: 1.0
    wrong_id_fraction: 0.0
    range_bias_m: 0.0
    bearing_bias_rad: 0.0
  truth_motion: exact_arc
filter:
  motion_model: odometry
  motion_noise_std:
    v_mps: 0.16505628685341733
    omega_radps: 0.10430927637620883
  observation_noise_std:
    range_m: 0.2748036279483075
    bearing_rad: 0.16846806352817725
  initial_pose_std:
    x_m: 0.0
    y_m: 0.0
    theta_rad: 0.0
  association: jcbb
  mahalanobis_threshold: 6.0
  sensor_mount:
    x_m: 0.0
    y_m: 0.0
    yaw_rad: 0.0
  mode: slam
  jacobians: invariant
  update_iterations: 1
  measurement: range_bearing
  bearing_only:
    method: simplified
    s_min_m: 1.0
    s_max_m: 10.0
    alpha: 0.3
    beta: 3.0
    prune_tau: 0.001
    fis_exponent: 1.0
    rho_init_per_m: 0.5
    sigma_rho_per_m: 0.25
    linearity_threshold: 0.1
    detection_probability: 0.9
    fov_rad: 6.283185307179586
    max_range_m: null
    min_range_m: 0.0
  new_landmark_threshold: 25.0
  jcbb_max_nodes: 10000
  confirm_count: 3
  confirm_window_scans: 5
  loop_closure_min_support: 3
  loop_closure_innovation_ratio: 4.0
  linearity_threshold: 0.3
  nis_window: 30
  nis_test_probability: 0.99
