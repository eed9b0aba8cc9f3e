// Runs a shell command from a test: its exit code and its combined stdout and
// stderr. Header-only, no dependencies (dds_test_support.hpp's runIronflight runs
// the ironflight binary through it).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace ironflight::testing {

struct ShellRun {
  int rc = -1;      // exit code; -1 when the command did not exit normally (or could not start)
  std::string out;  // stdout and stderr
};

// `cmd` through /bin/sh with 2>&1.
inline ShellRun runShell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed: " + cmd};
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace ironflight::testing
