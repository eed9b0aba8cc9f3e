# Quick campaign for CI (docs/campaigns.md): four very short flights of
# launch_configs/campaign_fault_short.yaml (about 8 s simulated each): two faults
# (jet 0 flameout, IMU off) 1 s into the alpha ramp x two plant seeds, with a
# steady side wind; each must get the supervisor's answer in time. The integration
# test test_campaign_run runs it with -j 2.
# Run:
#   build/bin/ironflight campaign run launch_configs/campaigns/quick.yaml -j 2
name: quick
description: "CI: 4 short fault flights, 2 faults x 2 seeds"
base: ../campaign_fault_short.yaml
timeout: 600
samples: {method: grid}
parameters:
  fault: {values: [flameout, imu_off]}
  fault.phase: {values: [takeoff]}
  fault.onset: {values: [1.0]}
  seed: {values: [1, 2]}
  wind.steady_force_y: {values: [3.0]}
faults:
  flameout: {target: jet_0, kind: flameout, expect: jets_shutdown, rules: ["jet_fault[0]", "thrust_mismatch[0]"], timeout: 0.3}
  imu_off: {target: imu, kind: "off", expect: jets_shutdown, rules: [estimator_unhealthy, estimator_stale], timeout: 0.3}
figures:
  - detection_latency_s
  - tracking.max_attitude_error_deg
  - flight.max_com_z_m
  - estimation.base_position_rmse_m
  - safety_events.count
  - sim_duration_s
