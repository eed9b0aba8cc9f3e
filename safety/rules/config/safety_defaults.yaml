# Safety supervisor rules: the defaults of SafetyParameters written out
# (test_safety_rules checks this file equals the compiled-in defaults).
# Angles [rad], times [s], distances [m], forces [N]. Copy and edit for a
# setup; every key is optional. See docs/safety.md. Threshold rules also take
# `hard_limit` (fire at once, no debounce, above it; default .inf = none).
crane_axis_xy: [0.0, 0.0]
imu_to_base: [1.0, 0.0, 0.0, 0.0]   # w, x, y, z: the base frame in the IMU frame
imu_disagreement_tilt_only: true
thrust_mismatch_sigma: 2.0
thrust_settle_time: 2.5
thrust_efficiency_min_thrust: 40.0   # [N] thrust_efficiency_loss looks only at jets delivering this much
estimator_degraded_timeout: 1.0   # [s] DEGRADED (no position aiding) longer than this -> estimator_unhealthy
critical_nodes: [base_estimator, thrust_estimator, flight_controller, jet_control]
operator_nodes: [/_lifecycle_manager]   # the launcher's lifecycle manager beats for the operator
log_capacity: 10000
rules:
  emergency_stop:            {enabled: true, debounce: 0.0, action: jets_shutdown}
  non_finite_input:          {enabled: true, debounce: 0.0, action: jets_shutdown}
  # Orientation error, staged (docs/safety.md, "Orientation error"): warn at 20 deg; land at 35 deg;
  # jets off at 60 deg for 0.3 s (PX4's attitude failure detector, FD_FAIL_R/P and _TTRI) or at
  # 30 deg for 2 s (ArduCopter's crash check: 30 deg from the target for 2 s disarms).
  orientation_error_warn:       {enabled: true, threshold: 0.35, clear_threshold: 0.26, debounce: 0.2, action: warn}
  orientation_error:            {enabled: true, threshold: 0.61, clear_threshold: 0.44, debounce: 0.3, hard_limit: 0.79, action: land}
  orientation_error_growing:    {enabled: true, threshold: 1.05, clear_threshold: 0.87, debounce: 0.3, hard_limit: 1.31, action: jets_shutdown}
  orientation_error_persistent: {enabled: true, threshold: 0.52, clear_threshold: 0.44, debounce: 2.0, action: jets_shutdown}
  altitude_ceiling:          {enabled: true, threshold: 2.0, clear_threshold: 1.9, debounce: 0.2, action: land}
  crane_distance:            {enabled: true, threshold: 1.0, clear_threshold: 0.9, debounce: 0.2, action: land}
  rope_tension:              {enabled: true, threshold: 450.0, clear_threshold: 400.0, debounce: 0.2, hard_limit: 900.0, action: land}
  estimator_stale:           {enabled: true, threshold: 0.1, clear_threshold: 0.05, debounce: 0.0, action: jets_shutdown}
  estimator_unhealthy:       {enabled: true, debounce: 0.1, action: jets_shutdown}
  imu_estimate_disagreement: {enabled: true, threshold: 0.17, clear_threshold: 0.12, debounce: 0.2, action: land}
  thrust_mismatch:           {enabled: true, threshold: 0.6, clear_threshold: 0.4, debounce: 0.5, action: jets_shutdown}
  thrust_efficiency_loss:    {enabled: true, threshold: 0.15, clear_threshold: 0.1, debounce: 0.5, action: warn}
  jet_fault:                 {enabled: true, debounce: 0.0, action: jets_shutdown}
  node_inactive:             {enabled: true, debounce: 0.2, action: jets_shutdown}
  node_heartbeat:            {enabled: true, threshold: 0.5, clear_threshold: 0.25, debounce: 0.0, action: jets_shutdown}
  # The flight controller late on a fifth of its cycles for a second (wall-clock mode; never in lockstep).
  controller_deadline:       {enabled: true, threshold: 0.2, clear_threshold: 0.1, debounce: 1.0, action: land}
  # The operator's link lost for 2 s (watched once heard): land, the onboard supervisor decides alone.
  operator_heartbeat:        {enabled: true, threshold: 2.0, clear_threshold: 1.0, debounce: 0.0, action: land}
