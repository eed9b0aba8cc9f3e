# Base flight of the fault campaigns (launch_configs/campaigns/fault_matrix_seeds.yaml;
# docs/campaigns.md): the graph of launch_configs/campaign_hover_short.yaml (the
# Simbody plant and the five components in one process, lockstep on simulated
# time, driven by the mission runner) and its short flight (alpha ramp 10 s, climb
# 0.5 m in 5 s, hover 3 s). 5 s into the alpha ramp jet 0 flames out; the mission
# expects the supervisor to shut the jets down within 0.3 s and ends there. A
# campaign sample replaces the fault and the expected answer, and the pause before
# the fault (phase and onset).
# Run:
#   build/bin/ironflight launch launch_configs/campaign_fault_short.yaml [--summary FILE] [--record]
# Expect: "expected action seen: jet_fault[0] JETS_SHUTDOWN ..." about 0.1 s after
#   the fault, then "result: OK" and exit code 0.
name: campaign_fault_short
description: "short closed-loop flight with one fault and the supervisor's expected answer: the fault campaigns' base"
run:
  duration: 0.0
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: base_estimator
    type: ironflight/BasePoseEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: thrust_estimator
    type: ironflight/ThrustEstimator
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: jet_control
    type: ironflight/JetControl
    parameter_files: [params/ironflight_mk3_flight.yaml]
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters: {auto_arm: false}  # the mission arms it
  - name: flight_controller
    type: ironflight/FlightController
    parameter_files: [params/ironflight_mk3_flight.yaml]
    parameters:
      takeoff_duration: 10.0
      climb_height: 0.5
      climb_duration: 5.0
      square_side: 0.0
      hover_duration: 3.0
      descent_duration: 5.0
      landing_duration: 5.0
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
    - {wait: time, timeout: 5}               # the fault's onset after the flight controller's activation
    - {fault: jet_0, kind: flameout}         # no restart
    - {expect: jets_shutdown, rules: [jet_fault, thrust_mismatch], timeout: 0.3}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]   # checked until the fault step
  progress_period: 0.0                        # no progress lines: the campaign runner shows its own
