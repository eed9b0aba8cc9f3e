// The framework's DDS tests use the project-wide helpers.
#pragma once

#include "ironflight/testing/dds_test_support.hpp"

namespace ironflight::framework::testing {
using ironflight::testing::eventually;
using ironflight::testing::inGraph;
using ironflight::testing::isolatedDomainId;
using ironflight::testing::isolatedOptions;
using ironflight::testing::lockstepNodeOptions;
using ironflight::testing::SpinThread;
}  // namespace ironflight::framework::testing
