# rosbag2 (sqlite3 storage, Humble layout) writer/reader: plain C++, no DDS.
find_package(SQLite3 REQUIRED)  # libsqlite3-dev (scripts/bootstrap.sh)

ironflight_add_library(bag
  SOURCES src/bag.cpp
  PUBLIC_LIBS yaml-cpp
  PRIVATE_LIBS SQLite::SQLite3)

ironflight_add_test(test_bag
  SOURCES test/test_bag.cpp
  LIBS ironflight_bag SQLite::SQLite3 yaml-cpp
  LABEL fast)

# The recorder: subscribes to the graph with the framework and writes a bag.
if(TARGET ironflight_framework)
  ironflight_add_library(recorder
    SOURCES src/recorder.cpp
    PUBLIC_LIBS ironflight_bag ironflight_framework)

  ironflight_add_test(test_recorder
    SOURCES test/test_recorder.cpp
    LIBS ironflight_recorder ironflight_test_support
    LABEL integration TIMEOUT 120)
endif()

# The commands end to end through the ironflight binary (defined in tools/ironflight).
if(TARGET ironflight_recorder AND EXISTS ${CMAKE_SOURCE_DIR}/tools/ironflight/CMakeLists.txt)
  ironflight_add_test(test_record_cli
    SOURCES test/test_record_cli.cpp
    LIBS ironflight_bag ironflight_test_support
    LABEL integration TIMEOUT 120)
  add_dependencies(test_record_cli ironflight)
endif()
