# The flight stack of launch_configs/takeoff_wall_clock.yaml and its short
# mission (6 s of the alpha ramp on the ground, then the turbines off), in
# lockstep on simulated time (the shared params file's set-up): the under-load
# test (test_mission_timing) runs it idle and beside stress-ng and compares
# the summaries.
name: stack_short_lockstep
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {auto_arm: false}
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {takeoff_duration: 10.0, log_period: 0.0}
lifecycle:
  mode: autostart
  transition_timeout: 30.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {transition: activate, components: [flight_controller]}
    - {wait: time, timeout: 6}                # 6 s of the 10 s alpha ramp, on the ground
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
