name: mrclam1_robot3_nn
description: >-
  UTIAS MR.CLAM Dataset 1 (Leung et al., IJRR 30(8), 2011), robot 3, the whole run
  (about 1,490 s), unknown IDs, nearest-neighbour association. Scored against the Vicon landmark survey after SE(2)
  alignment (data/README.md says how to obtain the files).
dataset:
  format: mrclam
  dir: data/mrclam1
  robot: 3
  # The published Landmark_Groundtruth.dat gives subjects 11 and 17 each other's
  # positions: every robot's map puts both about 6 m off and the other 13 within
  # 0.3 m, and exchanging them fixes both (docs/real_data_notes.md, "Reading the data
  # right"; the same correction is in a later commit of the DanielIngham mirror).
  swap_landmarks: [[11, 17]]
  calibration_end_s: 600
filter:
  motion_model: odometry
  motion_noise_scaling: per_sqrt_second
  motion_noise_std: { v_mps: 0.05, omega_radps: 0.1 }
  observation_noise_std: { range_m: 0.12, bearing_rad: 0.02 }
  association: nearest_neighbour
  # Measured on all five robots (docs/real_data.md, "Choosing the filter"): the plain
  # EKF's Jacobians, no linearity test (the camera sees tubes from under a metre, and
  # those sightings carry information on real data) and a 99 % innovation gate (the
  # detections have outliers) map best.
  jacobians: standard
  linearity_threshold: null
  innovation_gate_probability: 0.99
