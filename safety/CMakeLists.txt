# Safety supervisor: the rules library (plain C++); the supervisor node goes beside it.
add_subdirectory(rules)
