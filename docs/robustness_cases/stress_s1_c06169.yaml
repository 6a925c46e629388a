name: stress_s1_c06169
description: 'Stress case (ekf-slam stress): corridor world, 0.293 landmarks/m², 51 landmarks; closest pass 0.02 m (0 on the path, 0 beside it); 79.3 s, 38 m at 0.89 m/s with 2 stops, 3 turns on the spot, 3 reversing segments; odometry σ 20.5 % of speed and 1.57 °/s; sensor 360°, 5.7 m, 4 Hz, σ 14.6 % of half range and 9.62°; association robust; clutter 1.71/scan, detection probability 1.00. Filter noise = simulation noise, other filter keys default.'
seed: 4294973465
simulation:
  landmarks:
  - { id: 0, x_m: -2.9831348689612227, y_m: -0.0761511285956538 }
  - { id: 1, x_m: 2.9831348689612227, y_m: 0.0761511285956538 }
  - { id: 2, x_m: -2.0422291270818342, y_m: 2.4741094957082392 }
  - { id: 3, x_m: -1.4726080110389403, y_m: 3.5049134283814087 }
  - { id: 4, x_m: 3.751092475210516, y_m: 0.6183023023112684 }
  - { id: 5, x_m: -0.9136851644072659, y_m: 4.5163574429067195 }
  - { id: 6, x_m: 4.310015321842191, y_m: 1.6297463168365791 }
  - { id: 7, x_m: -0.3547623177755912, y_m: 5.52780145743203 }
  - { id: 8, x_m: 4.868938168473866, y_m: 2.6411903313618903 }
  - { id: 9, x_m: 0.20416052885608327, y_m: 6.539245471957342 }
  - { id: 10, x_m: 5.42786101510554, y_m: 3.652634345887201 }
  - { id: 11, x_m: 0.7630833754877577, y_m: 7.550689486482652 }
  - { id: 12, x_m: 5.986783861737214, y_m: 4.664078360412512 }
  - { id: 13, x_m: 1.3220062221194322, y_m: 8.562133501007963 }
  - { id: 14, x_m: 6.545706708368889, y_m: 5.675522374937822 }
  - { id: 15, x_m: 1.880929068751119, y_m: 9.573577515533277 }
  - { id: 16, x_m: 7.104629555000576, y_m: 6.686966389463137 }
  - { id: 17, x_m: 2.381333287174318, y_m: 10.266898706729583 }
  - { id: 18, x_m: 5.951516480422423, y_m: 5.484288276238354 }
  - { id: 19, x_m: 3.993455680326865, y_m: 10.7357042170422 }
  - { id: 20, x_m: 4.651685516147665, y_m: 4.803899765913517 }
  - { id: 21, x_m: 6.420302597660419, y_m: 10.47390978278487 }
  - { id: 22, x_m: 8.509621849052547, y_m: 9.21182129470579 }
  - { id: 23, x_m: 9.870590016571064, y_m: 7.185522221769913 }
  - { id: 24, x_m: 10.312502104976254, y_m: 5.379852299325062 }
  - { id: 25, x_m: 10.393810660208679, y_m: 3.6918352722733885 }
  - { id: 26, x_m: 4.430350928165508, y_m: 3.929991917140454 }
  - { id: 27, x_m: 10.178150486347848, y_m: 2.015677984253949 }
  - { id: 28, x_m: 4.348630955134945, y_m: 3.2948466980685303 }
  - { id: 29, x_m: 9.672191545630842, y_m: 0.4032208173565188 }
  - { id: 30, x_m: 4.156908254323964, y_m: 2.6838393255305393 }
  - { id: 31, x_m: 8.891582193373713, y_m: -1.0956659708763377 }
  - { id: 32, x_m: 3.8611124470970584, y_m: 2.1158671046173625 }
  - { id: 33, x_m: 7.860465203869253, y_m: -2.43462464041231 }
  - { id: 34, x_m: 3.4703919396192235, y_m: 1.6084963443854274 }
  - { id: 35, x_m: 3.263766868717253, y_m: -1.8006092203029758 }
  - { id: 36, x_m: 8.557440183430867, y_m: 0.24373040207391128 }
  - { id: 37, x_m: 5.029006220210965, y_m: -4.569763581550774 }
  - { id: 38, x_m: 7.552303940557492, y_m: 0.51307718607368 }
  - { id: 39, x_m: 8.201035359712252, y_m: -5.41977357127697 }
  - { id: 40, x_m: 6.629127312752571, y_m: 0.03287777888604215 }
  - { id: 41, x_m: 11.114414700141273, y_m: -3.9043506391418683 }
  - { id: 42, x_m: 6.207224560011455, y_m: -0.987622509713239 }
  - { id: 43, x_m: 11.994822190885447, y_m: -2.4447718590582186 }
  - { id: 44, x_m: 12.279560304873357, y_m: -1.2460632588502643 }
  - { id: 45, x_m: 6.7435950241833424, y_m: 1.2607558254765925 }
  - { id: 46, x_m: 12.54690380773335, y_m: -0.13250571707959347 }
  - { id: 47, x_m: 7.010938527043336, y_m: 2.3743133672472627 }
  - { id: 48, x_m: 12.814247310593345, y_m: 0.9810518246910764 }
  - { id: 49, x_m: 7.27828202990333, y_m: 3.4878709090179356 }
  - { id: 50, x_m: 13.081590813453339, y_m: 2.09460936646175 }
  initial_pose:
    x_m: 0.0
    y_m: 0.0
    theta_rad: 1.596318000267643
  dt_s: 0.05
  steps: 1587
  controls:
    segments:
    - { duration_s: 3.25, v_mps: 0.0, omega_radps: 0.0 }
    - { duration_s: 7.35, v_mps: 0.0, omega_radps: 0.3366570078641759 }
    - { duration_s: 1.25, v_mps: 0.0, omega_radps: 0.7719439570167432 }
    - { duration_s: 3.85, v_mps: 0.0, omega_radps: 0.6009008686711843 }
    - { duration_s: 4.5, v_mps: 0.0, omega_radps: 0.0 }
    - { duration_s: 3.6, v_mps: 0.6542890221634374, omega_radps: 0.0 }
    - { duration_s: 9.8, v_mps: 0.7455490523020804, omega_radps: 0.0 }
    - { duration_s: 5.05, v_mps: -0.2588892699712415, omega_radps: -0.14156913804434976 }
    - { duration_s: 5.5, v_mps: 0.7996239256390307, omega_radps: -0.30065220413415655 }
    - { duration_s: 11.35, v_mps: 0.6481579214264247, omega_radps: -0.09782851548562138 }
    - { duration_s: 3.15, v_mps: -0.668680558735307, omega_radps: -0.05337956160064481 }
    - { duration_s: 11.3, v_mps: 0.5338532663987977, omega_radps: 0.3448671155687037 }
    - { duration_s: 3.75, v_mps: -0.26544288689288265, omega_radps: 0.0051272880633804535 }
    - { duration_s: 5.65, v_mps: 1.0410908723191636, omega_radps: 0.0 }
    after_schedule: hold_last
  odometry_noise_std:
    v_mps: 0.18201512578709195
    omega_radps: 0.027349021319248528
  sensor:
    period_s: 0.25
    max_range_m: 5.712166466792646
    min_range_m: 0.0
    fov_rad: 6.283185307179586
    noise_std:
      range_m: 0.4180209946776245
      bearing_rad: 0.1678948767092165
    ids: withheld
  faults:
    clutter_mean_per_scan: 1.7093354988440395
    detection_probability: 1.0
    wrong_id_fraction: 0.0
    range_bias_m: 0.0
    bearing_bias_rad: 0.0
  truth_motion: exact_arc
filter:
  motion_model: odometry
  motion_noise_std:
    v_mps: 0.18201512578709195
    omega_radps: 0.027349021319248528
  observation_noise_std:
    range_m: 0.4180209946776245
    bearing_rad: 0.1678948767092165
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
