# The install tree and an out-of-tree component built against it: cmake --install
# into build/test-install (moved once: the tree must be relocatable), then
# examples/out_of_tree_component (a copy, away from the source tree) configured
# with find_package(ironflight), built, and launched with the installed CLI.
# Needs the ironflight program and the shared runtime built (it installs, never builds them).
ironflight_add_test(test_install_out_of_tree
  SOURCES test_install_out_of_tree.cpp
  LIBS ironflight_test_support
  LABEL integration TIMEOUT 300)
target_compile_definitions(test_install_out_of_tree PRIVATE
  IRONFLIGHT_TEST_CMAKE="${CMAKE_COMMAND}"
  IRONFLIGHT_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}"
  IRONFLIGHT_TEST_CXX_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER}")
add_dependencies(test_install_out_of_tree ironflight)
