# The flight stack with one process per component (launch_configs/
# takeoff_square_multiprocess.yaml's layout), lockstep; the plant drops a
# participant silent for 3 s (a killed process never acknowledges again; longer
# than the 2 s the mission runner waits for a lost one). The
# mission lights the turbines, runs 2 s of the alpha ramp, then waits for every
# turbine off: test_process_crash kills one component's process there and the
# rest of the stack must end with the turbines off.
name: stack_per_process
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep_on_timeout: drop, lockstep_timeout: 3.0}   # a killed process leaves no ack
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
    parameters: {auto_arm: false}  # the mission arms it
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {takeoff_duration: 10.0, log_period: 0.0}
processes:
  - {name: plant, components: [plant]}
  - {name: base_estimator, components: [base_estimator]}
  - {name: thrust_estimator, components: [thrust_estimator]}
  - {name: jet_control, components: [jet_control]}
  - {name: safety_supervisor, components: [safety_supervisor]}
  - {name: flight_controller, components: [flight_controller]}
lifecycle:
  mode: autostart
  transition_timeout: 5.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, base_estimator, thrust_estimator, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {transition: activate, components: [flight_controller]}
    - {wait: time, timeout: 2}
    - {wait: jets_off, timeout: 30}          # the test kills a process when this step starts
  abort_on: [tipped_over]
  progress_period: 1.0
