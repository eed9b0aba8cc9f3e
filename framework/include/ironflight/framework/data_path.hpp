// Where a file named in a parameter (a URDF, a model YAML, a rules file) is
// found. Components are launched from the repository root (ironflight launch,
// scripts/run.sh), but tests run from wherever ctest puts them; so a relative
// path is tried from the working directory first, then from
// $IRONFLIGHT_SOURCE_DIR (set by ctest and the scripts).
#pragma once

#include <string>

namespace ironflight::framework {

// `path` itself when it is empty, absolute, or exists relative to the working
// directory; else $IRONFLIGHT_SOURCE_DIR/path when that exists; else `path`
// unchanged (the loader's own "cannot open" error then names it).
std::string resolveDataPath(const std::string& path);

}  // namespace ironflight::framework
