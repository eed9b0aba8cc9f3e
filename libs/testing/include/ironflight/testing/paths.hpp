// Where a test finds the source tree: ctest sets IRONFLIGHT_SOURCE_DIR for every
// test (cmake/IronflightHelpers: ironflight_add_test), and runs it from there.
// Header-only, no dependencies: every test links it (DDS tests get it through
// dds_test_support.hpp too).
#pragma once

#include <cstdlib>
#include <string>

namespace ironflight::testing {

// IRONFLIGHT_SOURCE_DIR, or "." (the working directory ctest runs tests in).
inline std::string sourceDir() {
  const char* d = std::getenv("IRONFLIGHT_SOURCE_DIR");
  return d && *d ? d : ".";
}

}  // namespace ironflight::testing
