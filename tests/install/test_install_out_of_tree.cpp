// cmake --install, find_package(ironflight) and an out-of-tree component plugin,
// end to end: the installed tree (moved after installing) holds the CLI, the
// shared runtime, headers, IDL and the CMake package; the example project
// builds against it alone and its component runs beside the installed plant.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "ironflight/testing/dds_test_support.hpp"

#include "ironflight/testing/shell.hpp"

namespace {

namespace fs = std::filesystem;

using ironflight::testing::ShellRun;
ShellRun sh(const std::string& cmd) { return ironflight::testing::runShell(cmd); }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string readAll(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(InstallOutOfTree, TheExampleBuildsAgainstTheMovedInstallAndRunsBesideTheBuiltInComponents) {
  const fs::path build = IRONFLIGHT_TEST_BUILD_DIR;
  const fs::path source = ironflight::testing::sourceDir();
  const fs::path work = build / "test-install";
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string cmake = IRONFLIGHT_TEST_CMAKE;

  // 1. Install, then move the tree: nothing in it may point back to where it was installed (or to the build).
  const fs::path installed = work / "installed", moved = work / "prefix";
  ShellRun r = sh(q(cmake) + " --install " + q(build) + " --prefix " + q(installed));
  ASSERT_EQ(r.rc, 0) << r.out;
  fs::rename(installed, moved);
  for (const char* f : {"bin/ironflight", "lib/libironflight_framework.so", "lib/libironflight_idl.so",
                        "lib/cmake/ironflight/ironflightConfig.cmake", "lib/cmake/ironflight/IronflightIdl.cmake",
                        "include/ironflight/framework/component_plugin.hpp", "include/std_msgs/msg/HeaderPubSubTypes.h",
                        "share/ironflight/idl/std_msgs/msg/Header.idl", "share/ironflight/launch_configs/demo.yaml",
                        "share/ironflight/models/ironflight-mk3/ironflight_mk3.urdf"})
    EXPECT_TRUE(fs::exists(moved / f)) << f;

  // 2. The example, copied away from the source tree, configured and built against the moved install only.
  const fs::path example_src = work / "example", example_build = work / "example-build";
  fs::copy(source / "examples/out_of_tree_component", example_src, fs::copy_options::recursive);
  std::string launcher = IRONFLIGHT_TEST_CXX_LAUNCHER;
  r = sh(q(cmake) + " -S " + q(example_src) + " -B " + q(example_build) + " -DCMAKE_PREFIX_PATH=" + q(moved) +
         " -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON" +
         (launcher.empty() ? "" : " -DCMAKE_CXX_COMPILER_LAUNCHER=" + launcher));
  ASSERT_EQ(r.rc, 0) << r.out;
  r = sh(q(cmake) + " --build " + q(example_build) + " -j1");
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string commands = readAll(example_build / "compile_commands.json");
  // (The work folder is inside the build tree, itself inside the source tree: look for the project's own folders.)
  for (const fs::path& tree : {source / "framework", source / "idl", source / "libs", build / "idl", build / "lib"})
    EXPECT_EQ(commands.find(tree.string() + "/"), std::string::npos) << "the example's build saw " << tree;
  ASSERT_TRUE(fs::exists(example_build / "libaltitude_filter.so"));

  // 3. The installed CLI, from an unrelated folder, with no hint of the source tree: it loads the plugin named in
  //    the config, finds the plant's model in the install's share/ironflight, and runs both components.
  const fs::path run_dir = work / "run";
  fs::create_directories(run_dir);
  const std::string env =
      "cd " + q(run_dir) +
      " && env -u IRONFLIGHT_SOURCE_DIR -u IRONFLIGHT_IDL_DIR -u IRONFLIGHT_BIN_DIR ROS_DOMAIN_ID=" +
      std::to_string(ironflight::testing::isolatedDomainId()) + " IRONFLIGHT_PLUGIN_PATH=" + q(example_build) + " ";
  const fs::path config = example_src / "launch/altitude_filter.yaml";
  r = sh(env + q(moved / "bin/ironflight") + " launch --list-components " + q(config));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("example/AltitudeFilter\t"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ironflight/Plant\t"), std::string::npos) << r.out;

  r = sh(env + q(moved / "bin/ironflight") + " launch " + q(config) + " --duration 3");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("activate /altitude_filter: ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("activate /plant: ok"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(\[altitude_filter\]: published (\d+) altitude estimates)")))
      << r.out;
  EXPECT_GT(std::stoi(m[1].str()), 10) << r.out;
}

}  // namespace
