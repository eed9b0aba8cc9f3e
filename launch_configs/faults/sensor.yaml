# User story (fault family "sensor"): a sensor fails during take-off. The IMU stops
# delivering samples (plant fault imu:off); the base estimator loses its
# prediction input and the supervisor must shut the jets down
# (estimator_unhealthy or estimator_stale, docs/safety.md).
# The default mission's graph (launch_configs/takeoff_square.yaml: the Simbody
# plant and the five components in one process, lockstep on simulated time),
# driven by the mission runner (docs/mission.md): configure, activate, ARM,
# turbines lit, flight controller active; 5 s into the alpha ramp the fault is
# injected, the mission then expects the safety supervisor's action and ends
# soon after (about 20 s simulated).
# Run:
#   build/bin/ironflight launch launch_configs/faults/sensor.yaml [--summary FILE] [--record]
# Expect: the fault accepted by the plant, "expected action seen: estimator_unhealthy
#   JETS_SHUTDOWN ... s after the fault" within 0.5 s, the turbines off;
#   "result: OK" and exit code 0 when the supervisor answered as expected; "FAILED:
#   timeout: expect ..." with what fired instead (exit 1) when it did not.
#   estimator_unhealthy fires about 0.2 s after the fault (the estimator reporting the
#   lost IMU input, then the rule's 0.1 s debounce).
name: fault_sensor
description: "fault family sensor: IMU off in the alpha ramp, the supervisor shuts the jets down"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [../params/ironflight_mk3_flight.yaml]
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [../params/ironflight_mk3_flight.yaml]
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [../params/ironflight_mk3_flight.yaml]
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [../params/ironflight_mk3_flight.yaml]
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [../params/ironflight_mk3_flight.yaml]
    parameters: {auto_arm: false}  # the mission arms it
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [../params/ironflight_mk3_flight.yaml]
    parameters:
      takeoff_duration: 25.0
      climb_height: 1.0
      climb_duration: 10.0
      square_side: 0.5
      square_leg_duration: 8.0
      hover_duration: 10.0
      descent_duration: 10.0
      landing_duration: 5.0     # a slow ramp leaves the robot long at alpha 0.7-0.95, where the feet carry too little to hold a torque imbalance: it tipped over at alpha 0.85 in a 25 s ramp
      log_period: 0.0
lifecycle:
  mode: autostart
  transition_timeout: 30.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}          # every turbine IDLE or RUNNING (simulated s)
    - {transition: activate, components: [flight_controller]}
    - {wait: time, timeout: 5}               # 5 s into the 25 s alpha ramp: alpha 0.2, still on the ground
    - {fault: imu, kind: "off"}             # permanent; /plant/inject_fault, from the current simulated time
    - {expect: jets_shutdown, rules: [estimator_unhealthy, estimator_stale], timeout: 0.5}
    - {wait: jets_off, timeout: 20}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]   # checked until the fault step
  progress_period: 1.0
