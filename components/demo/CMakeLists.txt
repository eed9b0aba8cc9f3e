ironflight_add_library(demo_components
  SOURCES src/demo_components.cpp
  PUBLIC_LIBS ironflight_framework)
