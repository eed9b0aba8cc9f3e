# launch_configs/takeoff_netns.yaml's two hosts (the stack in ifl_onboard, the
# launcher: lifecycle manager and mission runner, in ifl_control, over a veth
# pair), lockstep; the plant drops the mission runner when the control room
# stops answering for 3 s. The mission lights the turbines, flies the alpha
# ramp and the climb into the hover, and waits for the turbines off there:
# test_process_crash cuts the veth
# (the onboard supervisor must land alone on the lost operator heartbeat) or
# kills the onboard process (the control room must say so). Needs root.
name: stack_netns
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
    parameter_files: [../../../../launch_configs/params/ironflight_mk3_flight.yaml]
    parameters: {lockstep_on_timeout: drop, lockstep_timeout: 3.0}   # the control room may vanish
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
    parameters:
      takeoff_duration: 10.0    # takeoff_hover_short.yaml's profile: in hover 15 s after the activation
      climb_height: 0.5
      climb_duration: 5.0
      square_side: 0.0
      hover_duration: 10.0
      descent_duration: 5.0
      landing_duration: 5.0
      log_period: 0.0
processes:
  - name: onboard
    components: [plant, base_estimator, thrust_estimator, jet_control, safety_supervisor, flight_controller]
    network_namespace: ifl_onboard
    interfaces: [10.232.0.1]
    peers: [10.232.0.2]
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
    - {wait: time, timeout: 16}               # alpha ramp 10 s, climb 5 s, then 1 s of hover
    - {wait: jets_off, timeout: 60}           # test_process_crash cuts the link or kills the onboard process here
  abort_on: [tipped_over]
  progress_period: 1.0
  clock_stall_timeout: 8.0
