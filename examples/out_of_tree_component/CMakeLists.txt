# An out-of-tree ironflight component: built against an installed ironflight
# (cmake -DCMAKE_PREFIX_PATH=<install prefix>), never against its source tree.
# docs/writing_a_component.md walks through every line.
cmake_minimum_required(VERSION 3.16)
project(altitude_filter LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ironflight REQUIRED)

# The package's own message: C++ types from idl/altitude_msgs/msg/*.idl (it includes std_msgs/msg/Header.idl,
# which ironflight installs).
ironflight_add_idl_library(altitude_msgs
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}/idl
  FILES altitude_msgs/msg/AltitudeEstimate.idl)

# The math, with no DDS in it.
add_library(altitude_filter_core STATIC src/low_pass.cpp)
target_include_directories(altitude_filter_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(altitude_filter_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The plugin a launch config names (plugins: [altitude_filter]): a MODULE library, loaded with dlopen by the
# ironflight launcher, sharing its one copy of the framework.
add_library(altitude_filter MODULE src/altitude_filter_node.cpp)
target_link_libraries(altitude_filter PRIVATE altitude_filter_core altitude_msgs ironflight::framework)

# Installed into the ironflight prefix: the plugin is found by its bare name, and the CLI's
# `topic echo` finds the message's .idl beside ironflight's own.
install(TARGETS altitude_filter LIBRARY DESTINATION lib)
install(DIRECTORY idl/ DESTINATION share/ironflight/idl)
install(DIRECTORY launch/ DESTINATION share/altitude_filter/launch)
