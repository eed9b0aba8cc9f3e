# Flight controller: the plain C++ MPC library (lib/); the lifecycle component
# wrapping it goes beside it.
add_subdirectory(lib)
