# The YAML reader every configuration file goes through (errors with file and
# line). Header-only over yaml-cpp; below every other block.
ironflight_add_library(config PUBLIC_LIBS yaml-cpp)

ironflight_add_test(test_yaml_reader
  SOURCES test/test_yaml_reader.cpp
  LIBS ironflight_config
  LABEL fast)
