# The fault matrix over seeds (docs/campaigns.md; the cells of docs/safety.md,
# "Fault-injection matrix", that demand an action): seven faults x three flight
# phases x ten plant noise seeds = 210 short flights of
# launch_configs/campaign_fault_short.yaml, each expecting the supervisor's
# answer from the listed rules within the cell's latency limit.
# Run:
#   build/bin/ironflight campaign run launch_configs/campaigns/fault_matrix_seeds.yaml -j 2
name: fault_matrix_seeds
description: "7 faults x 3 phases x 10 seeds: verdict and detection latency of every cell"
base: ../campaign_fault_short.yaml
timeout: 900
samples: {method: grid}
parameters:
  fault: {values: [imu_off, imu_garbage, imu_delayed, camera_off, rpm_off, flameout, stuck_throttle]}
  fault.phase: {values: [takeoff, climb, hover]}    # onset: 5 s / 2 s / 1 s into the phase
  seed: {min: 1, max: 10}
faults:
  imu_off: {target: imu, kind: "off", expect: jets_shutdown, rules: [estimator_unhealthy, estimator_stale], timeout: 0.3}
  imu_garbage: {target: imu, kind: garbage, expect: jets_shutdown, rules: [non_finite_input], timeout: 0.05}
  imu_delayed: {target: imu, kind: delayed, magnitude: 0.05, expect: jets_shutdown, rules: [estimator_unhealthy, estimator_stale], timeout: 0.3}
  camera_off: {target: camera, kind: "off", expect: land, rules: [estimator_unhealthy, estimator_stale], timeout: 2.0}
  rpm_off: {target: rpm_0, kind: "off", expect: jets_shutdown, rules: ["jet_fault[0]", "thrust_mismatch[0]", non_finite_input], timeout: 1.0}
  flameout: {target: jet_0, kind: flameout, expect: jets_shutdown, rules: ["jet_fault[0]", "thrust_mismatch[0]"], timeout: 0.3}
  stuck_throttle: {target: jet_0, kind: stuck_throttle, expect: jets_shutdown, rules: ["thrust_mismatch[0]", "jet_fault[0]"], timeout: 1.5}
figures:
  - detection_latency_s
  - tracking.max_attitude_error_deg
  - flight.max_com_z_m
  - safety_events.count
