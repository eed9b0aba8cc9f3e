# The jets-only mission of jets_mission.yaml with one process per component
# (the launcher starts three children; the lifecycle manager and the mission
# runner stay in the launcher's process): test_mission_launch checks that every
# step falls on the same tick as in the one-process layout.
name: mission_jets_only_multiprocess
run:
  use_sim_time: true
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      seed: 1
      tick: 0.001
      lockstep: true
      lockstep_participants: [/jet_control, /safety_supervisor]
      real_time_factor: 0.0
  - name: jet_control
    type: ironflight/JetControl
    parameters: {lockstep: true}
  - name: safety_supervisor
    type: ironflight/SafetySupervisor
    parameters: {lockstep: true, auto_arm: false, rules: tools/mission/test/config/jets_only_rules.yaml}
lifecycle:
  transition_timeout: 30.0
mission:
  steps:
    - {transition: configure, components: [all]}
    - {transition: activate, components: [plant, jet_control]}
    - {transition: activate, components: [safety_supervisor]}
    - {safety_command: arm}
    - {wait: jets_lit, timeout: 20}
    - {safety_command: disarm}            # jets back to idle (jet control does not stop them on disarm)
    - {safety_command: emergency_stop}    # supervisor JETS_SHUTDOWN: jet control stops the turbines
    - {wait: jets_off, timeout: 30}
  abort_on: [jets_shutdown, jet_fault]
  progress_period: 0.5
processes:
  - {name: plant, components: [plant]}
  - {name: jet_control, components: [jet_control]}
  - {name: safety_supervisor, components: [safety_supervisor]}
