# Hostile input against live nodes (docs/safety.md, "Hostile input"): the whole
# stack in a launcher child process, attacked from another participant.
if(NOT TARGET ironflight)
  return()
endif()
ironflight_add_test(test_hostile_input SOURCES test_hostile_input.cpp LIBS ironflight_test_support
  LABEL integration TIMEOUT 300)
add_dependencies(test_hostile_input ironflight)
