# Safety supervisor: the rules library (plain C++); the supervisor node goes beside it.
add_subdirectory(rules)

# The supervisor lifecycle component over the rules (needs the DDS runtime).
if(TARGET ironflight_framework)
  add_subdirectory(supervisor)
endif()
