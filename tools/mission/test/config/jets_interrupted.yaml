# Mission for tools/mission's integration test of an interrupted flight: the
# plant, jet control and the safety supervisor in lockstep; configure,
# activate, ARM, wait for the turbines lit, then a long pause that the test
# interrupts with SIGINT or SIGTERM: the runner must have the supervisor shut
# the jets down and wait for the turbines off before the launcher exits.
name: mission_jets_interrupted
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
    - {wait: time, timeout: 600}          # the test interrupts here
  progress_period: 0.5
