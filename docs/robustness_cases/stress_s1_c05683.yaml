name: stress_s1_c05683
description: 'Stress case (ekf-slam stress): uniform world, 0.080 landmarks/m², 64 landmarks; closest pass 0.23 m (0 on the path, 1 beside it); 68.5 s, 26 m at 0.37 m/s with 1 stops, 1 turns on the spot, 3 reversing segments; odometry σ 49.8 % of speed and 14.63 °/s; sensor 74°, 12.6 m, 10 Hz, σ 8.6 % of half range and 9.76°; association nearest_neighbour; clutter 0.00/scan, detection probability 1.00. Filter noise = simulation noise, other filter keys default.'
seed: 4294972979
simulation:
  landmarks:
  - { id: 0, x_m: -1.877250322546736, y_m: 5.85540695708675 }
  - { id: 1, x_m: 10.371439377862844, y_m: -8.60451171969948 }
  - { id: 2, x_m: 15.015199841804504, y_m: 3.746371779129678 }
  - { id: 3, x_m: 13.8278683160715, y_m: 7.264090384448867 }
  - { id: 4, x_m: 12.832911656342882, y_m: 7.897985815330141 }
  - { id: 5, x_m: 15.062770547853814, y_m: -3.987308745852358 }
  - { id: 6, x_m: 0.3580695071379818, y_m: -3.086559448020431 }
  - { id: 7, x_m: 7.326286413066503, y_m: 3.942845816641242 }
  - { id: 8, x_m: 9.801892495320251, y_m: 8.745996189711637 }
  - { id: 9, x_m: 21.044850285768206, y_m: -5.1875944027546215 }
  - { id: 10, x_m: 1.7287220534857521, y_m: -15.582546052279405 }
  - { id: 11, x_m: -2.0800783428044873, y_m: 2.6676108586077802 }
  - { id: 12, x_m: 8.148914740354206, y_m: -17.54913264232235 }
  - { id: 13, x_m: 2.371802745703638, y_m: -3.2842727694081066 }
  - { id: 14, x_m: 2.1733074250528954, y_m: 4.200853823491915 }
  - { id: 15, x_m: 14.971153689742552, y_m: 10.900753039166613 }
  - { id: 16, x_m: -9.24616170892984, y_m: 5.939971893918269 }
  - { id: 17, x_m: -5.355778932589573, y_m: 6.121614146319239 }
  - { id: 18, x_m: 6.836451915351988, y_m: 9.503181351288308 }
  - { id: 19, x_m: -2.0443429519532845, y_m: 1.3656894030253213 }
  - { id: 20, x_m: 2.3510702832701007, y_m: -5.638188217523227 }
  - { id: 21, x_m: 7.386581043758332, y_m: 4.155016465796447 }
  - { id: 22, x_m: -11.451904530653156, y_m: -0.25841272481855526 }
  - { id: 23, x_m: 2.5656991182681708, y_m: -3.7471606333583907 }
  - { id: 24, x_m: -1.0087666406667584, y_m: 9.039049996935631 }
  - { id: 25, x_m: -1.294495089150903, y_m: 6.923196605131121 }
  - { id: 26, x_m: 12.598490984195314, y_m: 0.39685523892337926 }
  - { id: 27, x_m: -2.6190237255925606, y_m: 14.028090791844328 }
  - { id: 28, x_m: -6.611240289819579, y_m: -0.6948067943566869 }
  - { id: 29, x_m: 9.257304027983375, y_m: 7.260415016152425 }
  - { id: 30, x_m: 1.4561336466705672, y_m: 1.3333751485909495 }
  - { id: 31, x_m: 10.841926837984323, y_m: -5.094752080445604 }
  - { id: 32, x_m: 9.262625443281292, y_m: -12.738744258100098 }
  - { id: 33, x_m: 4.200086716169642, y_m: 3.78315135881423 }
  - { id: 34, x_m: -12.133467173790509, y_m: 3.0917914862051745 }
  - { id: 35, x_m: -9.84170251404471, y_m: 1.6749683594421931 }
  - { id: 36, x_m: 7.751441953045854, y_m: -13.069830380610405 }
  - { id: 37, x_m: 0.7813308982319818, y_m: 12.888032654501245 }
  - { id: 38, x_m: 21.181903399998255, y_m: -0.9680637470573572 }
  - { id: 39, x_m: 1.0007476749905315, y_m: -3.2295271779747114 }
  - { id: 40, x_m: -9.51275707771355, y_m: -0.34921033275688984 }
  - { id: 41, x_m: -2.0056097968202433, y_m: 8.90947307051303 }
  - { id: 42, x_m: 10.355229691774104, y_m: 12.607301595736327 }
  - { id: 43, x_m: 21.27449417538962, y_m: -2.064910130420561 }
  - { id: 44, x_m: 8.260368803270678, y_m: -1.2238076445107318 }
  - { id: 45, x_m: -1.165789307201143, y_m: -7.149268290749054 }
  - { id: 46, x_m: -10.036482700044118, y_m: -0.6099523789280319 }
  - { id: 47, x_m: 9.934510804606445, y_m: -11.126520277443321 }
  - { id: 48, x_m: 11.974102225482733, y_m: 7.169326459597272 }
  - { id: 49, x_m: 3.31295948331322, y_m: 11.980331279189912 }
  - { id: 50, x_m: 16.497010290270843, y_m: -9.769488261739442 }
  - { id: 51, x_m: 9.356808656259352, y_m: 15.268628185365216 }
  - { id: 52, x_m: 1.0150058690757593, y_m: -15.315310394201985 }
  - { id: 53, x_m: 14.002377295186688, y_m: -9.95178958374085 }
  - { id: 54, x_m: -10.721102199280095, y_m: -3.656751370651099 }
  - { id: 55, x_m: 7.506680242711797, y_m: -2.286564930594034 }
  - { id: 56, x_m: 17.647952191890795, y_m: -12.73091239293591 }
  - { id: 57, x_m: -0.9237088141229997, y_m: -11.309664554226396 }
  - { id: 58, x_m: 4.043999144646071, y_m: 7.293379747882682 }
  - { id: 59, x_m: -4.766388698904481, y_m: 5.836916722429219 }
  - { id: 60, x_m: 20.730111172991208, y_m: 2.6442335064188995 }
  - { id: 61, x_m: 4.59119989020075, y_m: -7.515793715036027 }
  - { id: 62, x_m: -6.677162049460862, y_m: -5.54060009945313 }
  - { id: 63, x_m: 4.579080962508399, y_m: 2.5013566984986073 }
  initial_pose:
    x_m: 0.0
    y_m: 0.0
    theta_rad: -0.24728841627066567
  dt_s: 0.05
  steps: 1371
  controls:
    segments:
    - { duration_s: 3.6, v_mps: 0.2267537341260877, omega_radps: 0.4645324245425283 }
    - { duration_s: 1.35, v_mps: 0.0, omega_radps: 0.0 }
    - { duration_s: 7.65, v_mps: 0.20996357692121104, omega_radps: -0.05969471164729415 }
    - { duration_s: 8.05, v_mps: 0.42740248209070436, omega_radps: -0.3389043676153102 }
    - { duration_s: 4.95, v_mps: -0.6095154796631654, omega_radps: -0.09490569374863522 }
    - { duration_s: 4.45, v_mps: 0.0, omega_radps: 0.45850389830410526 }
    - { duration_s: 6.3, v_mps: 0.4432598717020932, omega_radps: -0.40700453100971196 }
    - { duration_s: 3.4, v_mps: -0.6805131979542876, omega_radps: -0.1339142837664055 }
    - { duration_s: 3.9, v_mps: 0.3123640728149165, omega_radps: 0.0 }
    - { duration_s: 7.45, v_mps: -0.716443263299815, omega_radps: -0.17258890850480957 }
    - { duration_s: 7.65, v_mps: 0.2349126257394301, omega_radps: 0.3739038586971283 }
    - { duration_s: 9.8, v_mps: 0.41944135879981226, omega_radps: 0.0 }
    after_schedule: hold_last
  odometry_noise_std:
    v_mps: 0.18454283624506443
    omega_radps: 0.25529060409084026
  sensor:
    period_s: 0.1
    max_range_m: 12.64632272297869
    min_range_m: 0.0
    fov_rad: 1.2950063211590648
    noise_std:
      range_m: 0.5445830420886604
      bearing_rad: 0.17035064405433395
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
    v_mps: 0.18454283624506443
    omega_radps: 0.25529060409084026
  observation_noise_std:
    range_m: 0.5445830420886604
    bearing_rad: 0.17035064405433395
  initial_pose_std:
    x_m: 0.0
    y_m: 0.0
    theta_rad: 0.0
  association: nearest_neighbour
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
