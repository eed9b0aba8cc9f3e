# Demo graph (foundation): a managed talker and listener in one process,
# brought up by the lifecycle manager, running for 5 s.
#   build/bin/ironflight launch launch_configs/demo.yaml
name: demo
run:
  duration: 5.0
components:
  - name: talker
    type: demo/Talker
    namespace: /demo
    parameters:
      rate_hz: 20.0
  - name: listener
    type: demo/Listener
    namespace: /demo
    parameters:
      log_every: 20
lifecycle:
  mode: autostart
  transition_timeout: 5.0
  sequence:
    - {transition: configure, components: [listener, talker]}
    - {transition: activate, components: [listener, talker]}
