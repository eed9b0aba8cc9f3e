// Registers every component type this program can launch.
#pragma once

#include <string>
#include <vector>

#include "ironflight/framework/context.hpp"
#include "ironflight/framework/parameters.hpp"

namespace ironflight::cli {
void registerAllComponents();

// The parameters a component type declares: an instance (node name
// params_<type>) is created in `ctx` and configured with no overrides
// (components declare in on_configure), then shut down. `error` is the
// configure error, if any (the list then holds what was declared before it).
struct DeclaredParameters {
  std::vector<framework::ParameterDescriptor> parameters;
  std::string error;
};
DeclaredParameters declaredParameters(framework::Context& ctx, const std::string& type);
}  // namespace ironflight::cli
