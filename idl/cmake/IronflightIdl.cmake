# C++ types from ROS 2-layout .idl files (<root>/<pkg>/<msg|srv>/<Name>.idl) with
# fastddsgen, one rule per file (FastddsgenOne.cmake). Used by idl/CMakeLists.txt
# for ironflight's own messages and installed with the CMake package, so that an
# out-of-tree component builds its messages the same way:
#
#   find_package(ironflight REQUIRED)
#   ironflight_add_idl_library(my_msgs ROOT ${CMAKE_CURRENT_SOURCE_DIR}/idl
#     FILES my_msgs/msg/AltitudeEstimate.idl)      # may #include "std_msgs/msg/Header.idl"
#   target_link_libraries(my_plugin PRIVATE my_msgs)

set(_IRONFLIGHT_IDL_CMAKE_DIR ${CMAKE_CURRENT_LIST_DIR})

# ironflight_generate_idl(ROOT dir GENERATED_DIR dir FILES rel... [INCLUDE_ROOTS dir...]
#                         SOURCES_VAR var HEADERS_VAR var)
# Adds the fastddsgen rules; `#include "pkg/msg/X.idl"` lines resolve in ROOT, then INCLUDE_ROOTS.
function(ironflight_generate_idl)
  cmake_parse_arguments(A "" "ROOT;GENERATED_DIR;SOURCES_VAR;HEADERS_VAR" "FILES;INCLUDE_ROOTS" ${ARGN})
  find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
  set(roots ${A_ROOT} ${A_INCLUDE_ROOTS})
  string(REPLACE ";" "," roots_arg "${roots}")
  set(generated_sources "")
  set(generated_headers "")
  foreach(rel ${A_FILES})
    set(idl ${A_ROOT}/${rel})
    get_filename_component(name ${rel} NAME_WE)
    get_filename_component(subdir ${rel} DIRECTORY)
    set(out_dir ${A_GENERATED_DIR}/${subdir})
    string(REPLACE "/" "_" work_name "${subdir}_${name}")
    set(work_dir ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_work/${work_name})
    # Files that spell the ROS 2 DDS name themselves (module dds_ { struct Name_ })
    # are generated without -typeros2, which would otherwise add a second dds_.
    file(STRINGS ${idl} explicit_dds REGEX "module[ \t]+dds_")
    if(explicit_dds)
      set(typeros2 OFF)
    else()
      set(typeros2 ON)
    endif()
    # Direct #include "x/y/Z.idl" lines, as absolute paths (rebuild dependencies).
    file(STRINGS ${idl} lines REGEX "^[ \t]*#include[ \t]+\"[^\"]+\"")
    set(deps "")
    foreach(line ${lines})
      string(REGEX REPLACE "^[ \t]*#include[ \t]+\"([^\"]+)\".*" "\\1" inc "${line}")
      foreach(r ${roots})
        if(EXISTS ${r}/${inc})
          list(APPEND deps ${r}/${inc})
          break()
        endif()
      endforeach()
    endforeach()
    set(outputs ${out_dir}/${name}.h ${out_dir}/${name}.cxx
      ${out_dir}/${name}PubSubTypes.h ${out_dir}/${name}PubSubTypes.cxx)
    add_custom_command(
      OUTPUT ${outputs}
      COMMAND ${CMAKE_COMMAND}
        -DFASTDDSGEN=${FASTDDSGEN_EXECUTABLE} -DIDL_ROOT=${roots_arg}
        -DIDL_FILE=${idl} -DNAME=${name} -DOUT_DIR=${out_dir} -DWORK_DIR=${work_dir}
        -DTYPEROS2=${typeros2}
        -P ${_IRONFLIGHT_IDL_CMAKE_DIR}/FastddsgenOne.cmake
      DEPENDS ${idl} ${deps} ${_IRONFLIGHT_IDL_CMAKE_DIR}/FastddsgenOne.cmake
      COMMENT "fastddsgen ${rel}"
      VERBATIM)
    list(APPEND generated_sources ${out_dir}/${name}.cxx ${out_dir}/${name}PubSubTypes.cxx)
    list(APPEND generated_headers ${out_dir}/${name}.h ${out_dir}/${name}PubSubTypes.h)
  endforeach()
  # Generated code is not ours to clean up: keep the build log readable.
  set_source_files_properties(${generated_sources} PROPERTIES COMPILE_OPTIONS -w)
  set(${A_SOURCES_VAR} ${generated_sources} PARENT_SCOPE)
  set(${A_HEADERS_VAR} ${generated_headers} PARENT_SCOPE)
endfunction()

# ironflight_add_idl_library(TARGET ROOT dir FILES rel... [INCLUDE_ROOTS dir...])
# A static, position-independent library of the generated types (it can go into a component plugin),
# linked to ironflight::msgs (the types an .idl may include) when that target exists; its headers
# are included as <pkg/msg/Name.h> and <pkg/msg/NamePubSubTypes.h>.
function(ironflight_add_idl_library target)
  cmake_parse_arguments(A "" "ROOT" "FILES;INCLUDE_ROOTS" ${ARGN})
  set(roots ${A_INCLUDE_ROOTS})
  if(DEFINED IRONFLIGHT_IDL_DIR)
    list(APPEND roots ${IRONFLIGHT_IDL_DIR})
  endif()
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/${target}_generated)
  ironflight_generate_idl(ROOT ${A_ROOT} GENERATED_DIR ${gen} FILES ${A_FILES} INCLUDE_ROOTS ${roots}
    SOURCES_VAR sources HEADERS_VAR headers)
  add_library(${target} STATIC ${sources} ${headers})
  target_include_directories(${target} PUBLIC ${gen})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(TARGET ironflight::msgs)
    target_link_libraries(${target} PUBLIC ironflight::msgs)
  endif()
endfunction()
