# Jet control: the plain C++ library; a node wrapping it can go beside it.
add_subdirectory(lib)
