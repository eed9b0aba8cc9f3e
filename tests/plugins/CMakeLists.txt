# Component plugins (framework/component_plugin.hpp): five test plugins (a good
# one, one naming its type again, one naming a built-in type, one with no type,
# one needing a symbol nobody defines), the loader's unit tests and the
# launcher's (multi-process, errors with the config's line).
set(_plugin_defs "")
foreach(p ticker same_type builtin_clash empty unresolved)
  add_library(ironflight_test_plugin_${p} MODULE plugins/${p}_plugin.cpp)
  target_link_libraries(ironflight_test_plugin_${p} PRIVATE ironflight_framework)
  target_compile_options(ironflight_test_plugin_${p} PRIVATE ${IRONFLIGHT_WARNINGS})
  string(TOUPPER ${p} P)
  list(APPEND _plugin_defs IRONFLIGHT_TEST_PLUGIN_${P}="$<TARGET_FILE:ironflight_test_plugin_${p}>")
endforeach()

ironflight_add_test(test_component_plugin
  SOURCES test_component_plugin.cpp
  LIBS ironflight_framework ironflight_demo_components ironflight_test_support
  LABEL fast TIMEOUT 60)
target_compile_definitions(test_component_plugin PRIVATE ${_plugin_defs})

ironflight_add_test(test_launch_plugins
  SOURCES test_launch_plugins.cpp
  LIBS ironflight_test_support
  LABEL integration TIMEOUT 120)
target_compile_definitions(test_launch_plugins PRIVATE ${_plugin_defs})
add_dependencies(test_launch_plugins ironflight)

foreach(p ticker same_type builtin_clash empty unresolved)
  add_dependencies(test_component_plugin ironflight_test_plugin_${p})
  add_dependencies(test_launch_plugins ironflight_test_plugin_${p})
endforeach()
