# Test helpers that need nothing (the source tree's path); linked into every
# test by ironflight_add_test. The DDS ones are framework/testing's.
ironflight_add_library(testing_paths)
