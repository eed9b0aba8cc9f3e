// Registers every component type this program can launch.
#pragma once

namespace ironflight::cli {
void registerAllComponents();
}  // namespace ironflight::cli
