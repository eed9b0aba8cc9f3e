# The demo graph with one process per component; the launcher drives their
# lifecycles over DDS from its own process.
#   build/bin/ironflight launch launch_configs/demo_multiprocess.yaml
name: demo_multiprocess
run:
  duration: 5.0
components:
  - {name: talker, type: demo/Talker, namespace: /demo, parameters: {rate_hz: 20.0}}
  - {name: listener, type: demo/Listener, namespace: /demo, parameters: {log_every: 20}}
processes:
  - {name: talker_process, components: [talker]}
  - {name: listener_process, components: [listener]}
