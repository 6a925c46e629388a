name: mrclam1_robot1_calibrated
description: >-
  UTIAS MR.CLAM Dataset 1 (Leung et al., IJRR 30(8), 2011), robot 1, the whole run
  (about 1,490 s), known IDs (the barcode read names the landmark), noise calibrated on the first 600 s. Scored against the Vicon landmark survey after SE(2)
  alignment (data/README.md says how to obtain the files).
dataset:
  format: mrclam
  dir: data/mrclam1
  robot: 1
  # The published Landmark_Groundtruth.dat gives subjects 11 and 17 each other's
  # positions: every robot's map puts both about 6 m off and the other 13 within
  # 0.3 m, and exchanging them fixes both (docs/real_data_notes.md, "Reading the data
  # right"; the same correction is in a later commit of the DanielIngham mirror).
  swap_landmarks: [[11, 17]]
  calibration_end_s: 600
filter:
  # Fitted by `ekf-slam calibrate config/datasets/mrclam1_robot1.yaml` (maximum
  # likelihood of the innovations on (0, 600] s; docs/real_data.md, "Calibration").
  motion_noise_scaling: per_sqrt_second
  motion_noise_std: { v_mps: 0.0529, omega_radps: 0.0480 }
  observation_noise_std: { range_m: 0.0659, bearing_rad: 0.00471 }
  range_noise_fraction: 0.0282
  innovation_gate_probability: 0.99
  motion_model: odometry
  association: known
  # Measured on all five robots (docs/real_data.md, "Choosing the filter"): the plain
  # EKF's Jacobians, no linearity test (the camera sees tubes from under a metre, and
  # those sightings carry information on real data) and a 99 % innovation gate (the
  # detections have outliers) map best.
  jacobians: standard
  linearity_threshold: null
