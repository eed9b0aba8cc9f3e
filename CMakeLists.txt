cmake_minimum_required(VERSION 3.16)
project(ironflight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# Programs (tools, components, tests, benchmarks) all land in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The shared runtime (framework, messages) and component plugins land in build/lib.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Installed programs and libraries find each other relative to themselves: an install can be moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(IRONFLIGHT_TSAN "Build with ThreadSanitizer" OFF)
if(IRONFLIGHT_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()

include(cmake/IronflightHelpers.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

# Shared math libraries: plain C++, no DDS.
ironflight_add_subdirectory_if_present(libs/testing)
ironflight_add_subdirectory_if_present(libs/config)
ironflight_add_subdirectory_if_present(libs/jet_model)
ironflight_add_subdirectory_if_present(libs/security)
ironflight_add_subdirectory_if_present(libs/robot_model)
ironflight_add_subdirectory_if_present(libs/qp)
ironflight_add_subdirectory_if_present(libs/estimation)
ironflight_add_subdirectory_if_present(libs/campaign)
# Messages and the node runtime.
ironflight_add_subdirectory_if_present(idl)
ironflight_add_subdirectory_if_present(framework)
# The plant, the components and the safety supervisor.
ironflight_add_subdirectory_if_present(plant)
ironflight_add_subdirectory_if_present(components)
ironflight_add_subdirectory_if_present(safety)
ironflight_add_subdirectory_if_present(tools)
ironflight_add_subdirectory_if_present(tests)
ironflight_add_subdirectory_if_present(bench)
# cmake --install: libraries, headers, IDL, the CLI and its data, the CMake package (docs/writing_a_component.md).
include(cmake/IronflightInstall.cmake)
