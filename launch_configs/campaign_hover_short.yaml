# Base flight of the robustness campaigns (launch_configs/campaigns/robustness.yaml,
# quick.yaml; docs/campaigns.md): the default mission's graph (the Simbody plant and
# the five components in one process, lockstep on simulated time, driven by the
# mission runner) with a short flight: alpha ramp 10 s, climb 0.5 m in 5 s, hover
# 3 s; the mission ends in the hover (about 24 s simulated: no descent and landing,
# to keep a campaign of hundreds of flights short). A campaign sample overlays the
# plant's parameters (wind, masses, jet gains, noise).
# Run:
#   build/bin/ironflight launch launch_configs/campaign_hover_short.yaml [--summary FILE] [--record]
# Expect: "result: OK" and exit code 0, max CoM z about +0.5 m above the initial.
name: campaign_hover_short
description: "short closed-loop mission (take-off, 0.5 m climb, 3 s hover): the robustness campaigns' base"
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
    - {wait: time, timeout: 18}               # alpha ramp 10 s + climb 5 s + 3 s of hover; the mission ends in the hover
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 0.0                        # no progress lines: the campaign runner shows its own
