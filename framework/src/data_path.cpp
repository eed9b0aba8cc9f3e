#include "ironflight/framework/data_path.hpp"

#include <cstdlib>
#include <filesystem>

namespace ironflight::framework {

std::string resolveDataPath(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, ec)) return path;
  if (const char* root = std::getenv("IRONFLIGHT_SOURCE_DIR")) {
    const std::string p = std::string(root) + "/" + path;
    if (fs::exists(p, ec)) return p;
  }
  return path;
}

}  // namespace ironflight::framework
