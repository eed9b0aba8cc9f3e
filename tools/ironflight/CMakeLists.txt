ironflight_add_program(ironflight
  SOURCES main.cpp cli_common.cpp cli_graph.cpp cli_lifecycle.cpp cli_launch.cpp cli_message.cpp cli_param.cpp cli_params.cpp
    cli_security.cpp cli_service.cpp components.cpp launch_policy.cpp cli_campaign.cpp
    cli_campaign_slurm.cpp cli_campaign_report.cpp
  LIBS ironflight_framework ironflight_demo_components ironflight_plant_node ironflight_jet_control_node ironflight_safety_supervisor
    ironflight_base_estimator_node ironflight_thrust_estimator_node ironflight_flight_controller_node
    ironflight_mission ironflight_recorder ironflight_report ironflight_security ironflight_campaign ironflight_campaign_report)

ironflight_add_test(test_cli
  SOURCES test/test_cli.cpp
  LIBS ironflight_test_support
  LABEL integration TIMEOUT 180)
add_dependencies(test_cli ironflight)

# ironflight campaign run on the quick campaign (-j 2, a pre-existing result, resume, replay bit for bit).
ironflight_add_test(test_campaign_run
  SOURCES test/test_campaign_run.cpp
  LIBS ironflight_test_support ironflight_campaign
  LABEL integration TIMEOUT 600)
add_dependencies(test_campaign_run ironflight)

# Shipped launch configs load; docs/parameters.md and docs/architecture.{dot,svg} agree with the code.
ironflight_add_test(test_docs_and_configs
  SOURCES test/test_docs_and_configs.cpp components.cpp
  LIBS ironflight_test_support ironflight_demo_components ironflight_plant_node ironflight_jet_control_node
    ironflight_safety_supervisor ironflight_base_estimator_node ironflight_thrust_estimator_node
    ironflight_flight_controller_node ironflight_mission_core
  LABEL fast TIMEOUT 120)

# Every component type through configure, cleanup, configure ... shutdown (parameters declared once, re-read).
ironflight_add_test(test_component_lifecycle
  SOURCES test/test_component_lifecycle.cpp components.cpp
  LIBS ironflight_test_support ironflight_demo_components ironflight_plant_node ironflight_jet_control_node
    ironflight_safety_supervisor ironflight_base_estimator_node ironflight_thrust_estimator_node
    ironflight_flight_controller_node
  LABEL integration TIMEOUT 180)

# Each component header's Ports block lists exactly the endpoints its node creates.
ironflight_add_test(test_node_ports
  SOURCES test/test_node_ports.cpp components.cpp
  LIBS ironflight_test_support ironflight_demo_components ironflight_plant_node ironflight_jet_control_node
    ironflight_safety_supervisor ironflight_base_estimator_node ironflight_thrust_estimator_node
    ironflight_flight_controller_node
  LABEL integration TIMEOUT 120)

# A campaign on a one-node Slurm on localhost (scripts/slurm_local.sh): submit, cancel a task, resubmit, collect.
ironflight_add_test(test_campaign_slurm
  SOURCES test/test_campaign_slurm.cpp
  LIBS ironflight_test_support ironflight_campaign
  LABEL integration TIMEOUT 420)
add_dependencies(test_campaign_slurm ironflight)
