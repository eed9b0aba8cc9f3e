#include "ironflight/framework/data_path.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

namespace ironflight::framework {

std::string frameworkLibraryDir() {
  // The shared object that holds this very function: its folder is where the libraries (and plugins) live.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&frameworkLibraryDir), &info) == 0 || !info.dli_fname) return "";
  std::error_code ec;
  const auto file = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? "" : file.parent_path().string();
}

std::string installedDataDir() {
  const std::string lib = frameworkLibraryDir();
  if (lib.empty()) return "";
  const std::filesystem::path share = std::filesystem::path(lib).parent_path() / "share" / "ironflight";
  std::error_code ec;
  return std::filesystem::is_directory(share, ec) ? share.string() : "";
}

std::string resolveDataPath(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, ec)) return path;
  if (const char* root = std::getenv("IRONFLIGHT_SOURCE_DIR")) {
    const std::string p = std::string(root) + "/" + path;
    if (fs::exists(p, ec)) return p;
  }
  if (const std::string share = installedDataDir(); !share.empty()) {
    const std::string p = share + "/" + path;
    if (fs::exists(p, ec)) return p;
  }
  return path;
}

}  // namespace ironflight::framework
