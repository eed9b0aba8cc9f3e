# cmake --install build --prefix DIR: what a component outside this repository
# builds against, and what the installed `ironflight` program needs at run time.
#
#   DIR/bin/ironflight                     the CLI (RPATH $ORIGIN/../lib: the tree can be moved)
#   DIR/lib/libironflight_*.so             the shared runtime: framework, messages, security
#   DIR/include/...                        public headers and the generated message headers
#   DIR/lib/cmake/ironflight/              find_package(ironflight): ironflight::framework, ironflight::msgs, ...,
#                                          ironflight_add_idl_library() (IronflightIdl.cmake)
#   DIR/share/ironflight/idl/              the .idl files (IRONFLIGHT_IDL_DIR; the CLI's type reflection)
#   DIR/share/ironflight/{launch_configs,models,...}  the data the shipped launch configs name
#                                          (framework::resolveDataPath finds it from the library's location)
include(CMakePackageConfigHelpers)

set(IRONFLIGHT_INSTALL_CMAKE_DIR lib/cmake/ironflight)
set(IRONFLIGHT_INSTALL_DATA_DIR share/ironflight)

set(_ironflight_exported ironflight_config ironflight_security ironflight_framework_core ironflight_idl
  ironflight_framework)
set_target_properties(ironflight_config PROPERTIES EXPORT_NAME config)
set_target_properties(ironflight_security PROPERTIES EXPORT_NAME security)
set_target_properties(ironflight_framework_core PROPERTIES EXPORT_NAME framework_core)
set_target_properties(ironflight_idl PROPERTIES EXPORT_NAME msgs)
set_target_properties(ironflight_framework PROPERTIES EXPORT_NAME framework)
install(TARGETS ${_ironflight_exported} EXPORT ironflightTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin
  INCLUDES DESTINATION include)
install(TARGETS ironflight RUNTIME DESTINATION bin)

install(DIRECTORY framework/include/ libs/config/include/ libs/security/include/ idl/include/
  DESTINATION include)
# The generated message headers (idl/CMakeLists.txt generates into <its binary dir>/generated).
get_target_property(_ironflight_idl_binary_dir ironflight_idl BINARY_DIR)
if(NOT _ironflight_idl_binary_dir)
  message(FATAL_ERROR "IronflightInstall.cmake: no binary dir for ironflight_idl")
endif()
install(DIRECTORY ${_ironflight_idl_binary_dir}/generated/ DESTINATION include
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(DIRECTORY idl/ DESTINATION ${IRONFLIGHT_INSTALL_DATA_DIR}/idl
  FILES_MATCHING PATTERN "*.idl" PATTERN "*.msg" PATTERN "*.srv"
  PATTERN "test" EXCLUDE PATTERN "cmake" EXCLUDE PATTERN "include" EXCLUDE)
# ironflight_msgs' .idl, converted from its .msg/.srv at configure time (idl/CMakeLists.txt), beside them.
install(DIRECTORY ${IRONFLIGHT_MSG_IDL_DIR}/ DESTINATION ${IRONFLIGHT_INSTALL_DATA_DIR}/idl FILES_MATCHING PATTERN "*.idl")

# Run-time data, at the same relative paths as in the repository (the parameters' defaults name them so).
install(DIRECTORY launch_configs models DESTINATION ${IRONFLIGHT_INSTALL_DATA_DIR})
install(FILES components/flight_controller/lib/config/mpc.yaml
  DESTINATION ${IRONFLIGHT_INSTALL_DATA_DIR}/components/flight_controller/lib/config)
install(FILES safety/rules/config/safety_defaults.yaml DESTINATION ${IRONFLIGHT_INSTALL_DATA_DIR}/safety/rules/config)

install(EXPORT ironflightTargets NAMESPACE ironflight:: DESTINATION ${IRONFLIGHT_INSTALL_CMAKE_DIR})
configure_package_config_file(cmake/ironflightConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ironflightConfig.cmake
  INSTALL_DESTINATION ${IRONFLIGHT_INSTALL_CMAKE_DIR}
  PATH_VARS IRONFLIGHT_INSTALL_DATA_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ironflightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ironflightConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ironflightConfigVersion.cmake
  idl/cmake/IronflightIdl.cmake idl/cmake/FastddsgenOne.cmake
  DESTINATION ${IRONFLIGHT_INSTALL_CMAKE_DIR})
