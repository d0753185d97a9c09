# tiro's defaults (method `tiro`), as `tiro run` prints them. Pass a file like this one with
# --config; every key is optional and unknown keys are rejected. Units are in the key names.
# Table I of the paper: k, r_min, r_max, tau_raw, d_voxel, theta_tilt, gamma, r_submap,
# tau_tilt, k_nn. Meanings, ranges and reasons: src/tiro/core/*.hpp.
imu:
  orientation_source: madgwick     # madgwick | gyro_z (RT&R-style) | none (radar only)
  time_offset_ms: 0                # ms, IMU stamp minus radar stamp for one instant (tiro imu-offset SESSION estimates it)
  static_window_s: 10              # gyro bias = mean gyro over this initial window
  madgwick_beta: 0.002             # rad/s; not given by the paper (see ImuConfig)
  recovery_tilt_deg: 3             # deg, after an IMU gap: reset the tilt if the accelerometer disagrees by more
  recovery_average_s: 4            # s, then the tilt follows the running mean of the accelerometer for this long (0 = no recovery)
  tilt_aid_window_s: 10            # s, 0 = off: tilt error from the registered positions against the accelerometer over this window (keeps the velocity filter from running away)
  tilt_aid_min_m_s2: 0.1           # m/s^2, dead zone of that leak (0.6 deg)
  unknown_bias_gain: 0.001         # 1/s^2, learns the tilt part of the gyro bias from the accelerometer while it is unknown (moving start)
  compensate_acceleration: true    # vehicle acceleration (from gyro + registered velocity) out of the gravity reference
  accel_lowpass_s: 0.1             # s, accelerometer low-pass against chassis vibration
  accel_window_s: 1                # s, window of registered positions for the along-track acceleration
  velocity_gain: 0.3               # 1 = the paper's prior; < 1 = accelerometer-carried velocity filter, pulled by each registration by this gain
  velocity_huber_m_s: 0.3          # m/s, cap on a registration's pull in the velocity filter
  velocity_at_imu: true            # the filter carries the IMU's velocity, not the radar's
  transition_tilt_deg: 3           # deg, > 0: tilt turning more than this per window = a ramp's foot or crest: translation from the prior + accelerometer; 0 = off
  transition_window_s: 1           # s, window of that tilt change
  transition_lookback_s: 1.5       # s, > 0: a transition restarts from a fit of the positions registered over this span; 0 = mean of the last 1.5 s of scan pairs
  transition_fit_frame: world      # world (velocity changed by the accelerometer) | vehicle (constant in the vehicle's frame): the fit's model
  transition_max_s: 2.5            # s, longest a transition carries the velocity; then the registration until the tilt steadies (0 = no limit)
  transition_gap_wait_s: 10        # s, after an IMU gap (and its tilt reset's recovery) transitions carry constant velocity this long: the tilt error a gap leaves leaks gravity into the accelerometer
  velocity_max_accel_m_s2: 2       # m/s^2, larger accelerometer readings are not believed (attitude off)
  max_static_gyro_std_rad_s: 0.02  # warn when the "static" window moved
  max_static_accel_std_m_s2: 0.15  # rest test on the accelerometer (moving-start detection)
  moving_start_check_s: 1          # moving start: abandon the static window after this long
  rest_window_s: 2                 # after a moving start, the first rest this long sets the bias
  max_gap_s: 0.05                  # longer IMU steps are gaps: bridged, reported, wider yaw prior
  gap_yaw_sigma_deg_per_s: 1       # heading uncertainty per second of IMU gap
  gap_prior_translation: true      # scans over an IMU gap: translation from the velocity before it, heading from the registration
  gap_heading_from_map: true       # after a tilt reset: undo what the scans over the gap put into the submaps, heading from the map before it
  gap_heading_translation_sigma_m: 1  # m, translation prior of that heading registration (the carry over the gap is off by tenths)
  max_static_radar_motion_m: 0.3   # radar rest test in the static window (moving start)
  online_yaw_bias: false           # up-axis gyro bias from the heading innovations (Kalman)
  gyro_noise_density_rad_s_sqrt_hz: 6.17e-05  # VN-100 (Kalibr): the static window's bias error
  gyro_bias_walk_rad_s2_sqrt_hz: 1.28e-06     # VN-100 (Kalibr): the bias filter's process noise
  yaw_bias_innovation_age_s: 5     # innovation = -bias x this (the submap's age, measured)
  yaw_bias_innovation_sigma_deg: 0.02  # one scan's innovation noise (measured)
  yaw_rate_error_sigma: 0.005      # prior std of the innovation's turn-rate term (scale factor)
  yaw_bias_max_rad_s: 0.005        # bound on the online bias (half of it: std after a moving start)
features:
  k: 10                            # Table I
  r_min_m: 5                       # Table I
  r_max_m: 100                     # Table I
  tau_raw: 60                      # Table I, strictly above
  peaks_only: false                # k strongest bins (CFEAR), or local maxima only
deskew:
  rotation: true                   # 3-D rotation deskew with the slerped IMU attitude
  translation: true                # the paper's future work; false = tiro-rotation-deskew
  translation_passes: 3            # with translation: re-deskew with this scan's own velocity
tilt_filter:
  enabled: false                   # the paper's filter (Eq. 1); off by default, see TiltFilterConfig; method tiro-tilt-filter
  gamma_m: 3.5                     # Table I, Cauchy scale
  tau_tilt: 0.8                    # Table I, hard weight threshold (|dd| <= 1.75 m)
  cauchy_weights: true             # false = hard threshold only, kept points weigh 1
submaps:
  r_submap_m: 20                   # Table I
  theta_tilt_deg: 3                # Table I
  tilt_proximity: true             # false = plain nearest submap (ablation)
  max_submaps: 64                  # memory bound
  on_no_submap: nearest_with_tilt_filter   # or reset_velocity (the paper's literal reading)
  fallback_radius_m: 40            # m; nearest submap for the scan that leaves r_submap (>= r_submap_m)
  sticky: true                     # keep the previous scan's submap while compatible (not in the paper)
  fallback_prior_translation: false  # fallback across theta_tilt: heading only, translation from the prior (experimental)
  young_submap_scans: 0            # experimental, 1 = registrations against one-scan submaps lean on the prior for translation (see SubmapConfig)
  young_submap_prior_sigma_m: 0.015  # m per scan, their translation prior (registration.prior_sigma_m otherwise)
  young_submap_check_s: 1.0         # s, time constant of the check that registrations against grown submaps agree with the prior (0 = no check)
  young_submap_max_prior_error_m_s: 0.4  # m/s, the check: running mean of registered minus predicted velocity at most this
registration:
  voxel_m: 1                       # Table I, d_voxel
  knn: 4                           # Table I, k_nn
  max_correspondence_m: 2
  kernel: cauchy                   # none | huber | cauchy
  kernel_scale_m: 0.25
  prior_term: true                 # false = prior as initial guess only (the paper)
  point_sigma_m: 0.5               # m, noise of one correspondence
  prior_sigma_m: 0.1               # m per scan, constant-velocity prior
  prior_sigma_yaw_deg: 0.02        # deg per scan, IMU yaw-change prior
  reuse_correspondences: true      # keep proven-unchanged neighbours between iterations (same result, faster)
  max_iterations: 40
  converged_translation_m: 0.0001
  converged_rotation_rad: 0.00001
  min_correspondences: 25
  max_correction_m: 1              # larger corrections from the prior = failed registration
  max_correction_deg: 5
