// ironflight launch FILE
#include <iostream>

#include "cli.hpp"

namespace ironflight::cli {

int launchCommand(const std::vector<std::string>& argv) {
  (void)argv;
  throw std::runtime_error("launch is not available yet");
}

}  // namespace ironflight::cli
