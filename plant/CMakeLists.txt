ironflight_add_library(plant
  SOURCES src/plant.cpp src/plant_contact.cpp src/plant_faults.cpp src/plant_forces.cpp src/plant_sensors.cpp
          src/plant_wind.cpp src/plant_parameters.cpp
  PUBLIC_LIBS ironflight_jet_model ironflight_robot_model Eigen3::Eigen
  PRIVATE_LIBS yaml-cpp ironflight_config)
# Debian's Simbody 3.7 is built without NDEBUG, and its headers change the
# layout of SimTK::CacheEntryInfo with NDEBUG: code including Simbody.h must
# be compiled without it too (else inline State code crashes). Public headers
# of this library do not include Simbody.
target_compile_options(ironflight_plant PRIVATE -UNDEBUG -Wno-deprecated-declarations)

ironflight_add_test(test_plant_model
  SOURCES test/test_robot_model.cpp
  LIBS ironflight_plant
  LABEL fast)
ironflight_add_test(test_plant_physics
  SOURCES test/test_plant_physics.cpp
  LIBS ironflight_plant
  LABEL integration)
ironflight_add_test(test_plant_sensors_faults
  SOURCES test/test_plant_sensors_faults.cpp
  LIBS ironflight_plant
  LABEL integration)
ironflight_add_test(test_plant_real_model
  SOURCES test/test_plant_real_model.cpp
  LIBS ironflight_plant
  LABEL integration)
ironflight_add_test(test_plant_conservation
  SOURCES test/test_plant_conservation.cpp
  LIBS ironflight_plant
  LABEL fast)

ironflight_add_program(bench_plant
  SOURCES bench/bench_plant.cpp
  LIBS ironflight_plant ironflight_testing_paths)
# The real iRonCub-Mk3 URDF's hover arm posture (static thrust balance; models/ironcub-mk3/).
ironflight_add_program(real_model_hover_posture
  SOURCES bench/real_model_hover_posture.cpp
  LIBS ironflight_robot_model)
add_subdirectory(node)
