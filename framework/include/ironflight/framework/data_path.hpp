// Where a file named in a parameter (a URDF, a model YAML, a rules file) is
// found. Components are launched from the repository root (ironflight launch,
// scripts/run.sh), but tests run from wherever ctest puts them, and an
// installed `ironflight` runs from anywhere; so a relative path is tried from
// the working directory first, then from $IRONFLIGHT_SOURCE_DIR (set by ctest
// and the scripts), then from the install's data folder.
#pragma once

#include <string>

namespace ironflight::framework {

// `path` itself when it is empty, absolute, or exists relative to the working
// directory; else $IRONFLIGHT_SOURCE_DIR/path when that exists; else
// installedDataDir()/path when that exists; else `path` unchanged (the
// loader's own "cannot open" error then names it).
std::string resolveDataPath(const std::string& path);

// The folder holding the framework's own shared library (an install's lib/, or the build tree's lib/).
std::string frameworkLibraryDir();

// The install's data folder, <prefix>/share/ironflight (launch_configs/, models/, idl/), found from
// frameworkLibraryDir() so that an install can be moved; empty when there is none (a build tree).
std::string installedDataDir();

}  // namespace ironflight::framework
