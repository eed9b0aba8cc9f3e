ironflight_add_program(ironflight
  SOURCES main.cpp cli_common.cpp cli_graph.cpp cli_lifecycle.cpp cli_launch.cpp components.cpp
  LIBS ironflight_framework ironflight_demo_components)
