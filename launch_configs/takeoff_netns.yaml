# User story: the robot's computer and the control room as two hosts. Every
# component of the default mission (launch_configs/takeoff_square.yaml) runs in
# one process inside the network namespace ifl_onboard; the launcher (lifecycle
# manager, mission runner: the operator's tools) runs inside ifl_control; they
# talk over a veth pair only (10.232.0.1 <-> 10.232.0.2, shared memory off).
# Needs root: scripts/netns.sh creates the namespaces. A short mission: the
# turbines are lit and the flight controller runs 5 s of its alpha ramp, then
# DISARM, emergency stop, turbines off.
# Run (as root):
#   bash scripts/netns.sh up
#   ip netns exec ifl_control build/bin/ironflight launch launch_configs/takeoff_netns.yaml
#   bash scripts/netns.sh bytes; bash scripts/netns.sh down
# Expect: "[launch] started process 'onboard' (pid N) in network namespace
# ifl_onboard", the mission's progress lines, "result: OK", exit code 0, and the
# veth counters grown by the lifecycle services, /clock and the runner's topics
# (docs/launch.md, "Process layouts with the take-off mission").
name: takeoff_netns
description: "onboard computer and control room in two network namespaces (short mission)"
network:
  interfaces: [10.232.0.2]    # the launcher: the control room's end of the veth
  peers: [10.232.0.1]
  shared_memory: false        # both namespaces see the same /dev/shm: force the traffic onto the veth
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
      takeoff_duration: 25.0
      climb_height: 1.0
      climb_duration: 10.0
      square_side: 0.5
      square_leg_duration: 8.0
      hover_duration: 10.0
      descent_duration: 10.0
      landing_duration: 5.0     # a slow ramp leaves the robot long at alpha 0.7-0.95, where the feet carry too little to hold a torque imbalance: it tipped over at alpha 0.85 in a 25 s ramp
      log_period: 0.0
processes:
  - name: onboard
    components: [plant, base_estimator, thrust_estimator, jet_control, safety_supervisor, flight_controller]
    network_namespace: ifl_onboard
    interfaces: [10.232.0.1]
    peers: [10.232.0.2]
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
    - {wait: time, timeout: 5}                # 5 s of the alpha ramp, on the ground
    - {safety_command: disarm}
    - {safety_command: emergency_stop}
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, controller_failed, jet_fault, tipped_over]
  progress_period: 1.0
