# User story (fault family "jet"): a turbine fails during take-off. Jet 0 (left
# arm) flames out (plant fault jet_0:flameout); jet control sees it on RPM and
# reports the turbine in fault, and the supervisor must shut the jets down
# (jet_fault[0], or thrust_mismatch[0] first).
# The default mission's graph (launch_configs/takeoff_square.yaml: the Simbody
# plant and the five components in one process, lockstep on simulated time),
# driven by the mission runner (docs/mission.md): configure, activate, ARM,
# turbines lit, flight controller active; 5 s into the alpha ramp the fault is
# injected, the mission then expects the safety supervisor's action and ends
# soon after (about 20 s simulated).
# Run:
#   build/bin/ironflight launch launch_configs/faults/jet.yaml [--summary FILE] [--record]
# Expect: the fault accepted, "expected action seen: jet_fault[0] JETS_SHUTDOWN ..."
#   within 0.5 s, then jet 0 FAULT and the others OFF (wait jets_stopped);
#   "result: OK" and exit code 0 when the supervisor answered as expected; "FAILED:
#   timeout: expect ..." with what fired instead (exit 1) when it did not.
#   jet_fault[0] fires about 0.1 s after the fault: the time jet control takes to see
#   the flameout on RPM (the rule itself has no debounce).
name: fault_jet
description: "fault family jet: jet 0 flameout in the alpha ramp, the supervisor shuts the jets down"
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
    - {fault: jet_0, kind: flameout}         # no restart
    - {expect: jets_shutdown, rules: [jet_fault, thrust_mismatch], timeout: 0.5}
    - {wait: jets_stopped, timeout: 20}       # jet 0 stays FAULT (its ECU reports the flameout), the others OFF
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]   # checked until the fault step
  progress_period: 1.0
