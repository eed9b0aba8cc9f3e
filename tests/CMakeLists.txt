ironflight_add_subdirectory_if_present(interop)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/estimation_closed_loop/CMakeLists.txt)
  add_subdirectory(estimation_closed_loop)
endif()
