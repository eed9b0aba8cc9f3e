# Helpers shared by every CMakeLists.txt of the project: one way to add a
# library, a test or a program.

set(IRONFLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Lets a block be added to the tree before it has a CMakeLists.txt.
# IRONFLIGHT_SKIP_DIRS (a list) leaves blocks out of a developer's build.
set(IRONFLIGHT_SKIP_DIRS "" CACHE STRING "Top-level blocks to leave out of the build (developer use)")
function(ironflight_add_subdirectory_if_present dir)
  if(dir IN_LIST IRONFLIGHT_SKIP_DIRS)
    message(STATUS "ironflight: skipping ${dir} (IRONFLIGHT_SKIP_DIRS)")
  elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endfunction()

# ironflight_add_library(NAME [SHARED] SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Creates target ironflight_<NAME> with include/ as its public include dir.
# SHARED: the runtime a component plugin and the program loading it must share
# (one ComponentRegistry, one copy of the framework); everything else is static.
function(ironflight_add_library name)
  cmake_parse_arguments(A "SHARED" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(target ironflight_${name})
  if(A_SOURCES)
    if(A_SHARED)
      add_library(${target} SHARED ${A_SOURCES})
      # No <target>_EXPORTS define: the objects compile exactly as the static ones did (ccache hits).
      set_target_properties(${target} PROPERTIES DEFINE_SYMBOL "")
    else()
      add_library(${target} STATIC ${A_SOURCES})
    endif()
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} PUBLIC ${A_PUBLIC_LIBS} PRIVATE ${A_PRIVATE_LIBS})
    target_compile_options(${target} PRIVATE ${IRONFLIGHT_WARNINGS})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${A_PUBLIC_LIBS})
  endif()
endfunction()

# ironflight_add_test(NAME SOURCES ... LIBS ... [LABEL fast|integration] [TIMEOUT s] [SHARDS n] [COST c])
# One GoogleTest binary registered with ctest under a label:
#   fast        - unit tests, seconds in total
#   integration - multi-process, DDS, closed-loop lockstep runs
# SHARDS n registers it n times (NAME_shard0 .. NAME_shard<n-1>), each running
# every n-th test (GoogleTest's GTEST_TOTAL_SHARDS / GTEST_SHARD_INDEX), so that
# ctest -j2 runs long parameterised suites side by side.
# COST c (each shard's expected seconds) is ctest's COST property: on a fresh
# build, without ctest's own timing data, the longest tests start first, so
# that the short ones fill the other slot instead of one long test running alone
# at the end.
function(ironflight_add_test name)
  cmake_parse_arguments(A "" "LABEL;TIMEOUT;SHARDS;COST" "SOURCES;LIBS" ${ARGN})
  if(NOT A_LABEL)
    set(A_LABEL fast)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} ironflight_testing_paths GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${IRONFLIGHT_WARNINGS})
  set(env "IRONFLIGHT_SOURCE_DIR=${CMAKE_SOURCE_DIR};IRONFLIGHT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
  if(NOT A_SHARDS)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES LABELS ${A_LABEL} TIMEOUT ${A_TIMEOUT} ENVIRONMENT "${env}")
    if(A_COST)
      set_tests_properties(${name} PROPERTIES COST ${A_COST})
    endif()
    return()
  endif()
  math(EXPR last "${A_SHARDS} - 1")
  foreach(i RANGE ${last})
    add_test(NAME ${name}_shard${i} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(${name}_shard${i} PROPERTIES LABELS ${A_LABEL} TIMEOUT ${A_TIMEOUT}
      ENVIRONMENT "${env};GTEST_TOTAL_SHARDS=${A_SHARDS};GTEST_SHARD_INDEX=${i}")
    if(A_COST)
      set_tests_properties(${name}_shard${i} PROPERTIES COST ${A_COST})
    endif()
  endforeach()
endfunction()

# ironflight_add_program(NAME SOURCES ... LIBS ...)
function(ironflight_add_program name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS})
  target_compile_options(${name} PRIVATE ${IRONFLIGHT_WARNINGS})
endfunction()
