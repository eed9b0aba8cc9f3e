# URDF -> rigid-body tree (urdfdom) and Simbody kinematics of that tree.
# Shared by the plant (which simulates it) and the flight controller (which
# needs the CoM, centroidal momentum and jet geometry of the current pose).
find_package(Simbody REQUIRED)
find_package(urdfdom REQUIRED)

ironflight_add_library(robot_model
  SOURCES src/robot_model.cpp src/centroidal_kinematics.cpp src/sensor_frame_kinematics.cpp src/joint_patterns.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS ${Simbody_LIBRARIES} urdfdom::urdfdom_model)
# simbody_tree.hpp is public (the plant uses it): users include Simbody too.
target_include_directories(ironflight_robot_model SYSTEM PUBLIC ${Simbody_INCLUDE_DIR} PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(ironflight_robot_model INTERFACE ${Simbody_LIBRARIES})
# Debian's Simbody 3.7 is built without NDEBUG, and its headers change the
# layout of SimTK::CacheEntryInfo with NDEBUG: code including Simbody.h must
# be compiled without it too (else inline State code crashes).
target_compile_options(ironflight_robot_model PRIVATE -UNDEBUG -Wno-deprecated-declarations)

# loadRobotModel's tests live with the plant's (test_plant_model): they use
# the plant's model-folder helpers and the real-URDF skip logic.
ironflight_add_test(test_centroidal_kinematics
  SOURCES test/test_centroidal_kinematics.cpp
  LIBS ironflight_robot_model
  LABEL fast)

ironflight_add_test(test_sensor_frame_kinematics
  SOURCES test/test_sensor_frame_kinematics.cpp
  LIBS ironflight_robot_model
  LABEL fast)

ironflight_add_test(test_joint_patterns
  SOURCES test/test_joint_patterns.cpp
  LIBS ironflight_robot_model
  LABEL fast)
