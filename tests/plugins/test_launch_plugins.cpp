// `ironflight launch` with plugins: a plugin's type runs in a child process of
// a multi-process launch (each process loads the config's plugins) and talks to
// a built-in component in another; a plugin that fails names the config's line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ironflight/testing/dds_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ironflight::testing::runIronflight;

std::string writeConfig(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("ironflight_launch_plugins_" + std::to_string(getpid()));
  fs::create_directories(d);
  const fs::path f = d / name;
  std::ofstream(f) << text;
  return f.string();
}

class LaunchPlugins : public ::testing::Test {
 protected:
  void SetUp() override { setenv("ROS_DOMAIN_ID", std::to_string(ironflight::testing::isolatedDomainId()).c_str(), 1); }
};

TEST_F(LaunchPlugins, EveryProcessLoadsThePluginsAndTheirTypesTalkToBuiltInOnes) {
  // A bare name: libironflight_test_plugin_ticker.so in the framework's own folder (build/lib).
  const std::string config = writeConfig("multiprocess.yaml",
                                         "name: plugin_multiprocess\n"
                                         "run: {duration: 4.0}\n"
                                         "plugins: [ironflight_test_plugin_ticker]\n"
                                         "components:\n"
                                         "  - {name: ticker, type: test_plugin/Ticker, namespace: /pt}\n"
                                         "  - name: listener\n"
                                         "    type: demo/Listener\n"
                                         "    namespace: /pt\n"
                                         "    remappings: [\"chatter:=ticks\"]\n"
                                         "    parameters: {log_every: 1}\n"
                                         "processes:\n"
                                         "  - {name: plugin_side, components: [ticker]}\n"
                                         "  - {name: builtin_side, components: [listener]}\n");
  const auto r = runIronflight("launch " + config);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("activate /pt/ticker: ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[pt.listener]: I heard: 'tick "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[pt.ticker]: ticked "), std::string::npos) << r.out;
}

TEST_F(LaunchPlugins, ListComponentsWithAConfigShowsItsPluginsTypes) {
  const std::string config = writeConfig("list.yaml",
                                         "name: plugin_list\n"
                                         "plugins: [ironflight_test_plugin_ticker]\n"
                                         "components: [{name: ticker, type: test_plugin/Ticker}]\n");
  const auto r = runIronflight("launch --list-components " + config);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("test_plugin/Ticker\tpublishes std_msgs/Header"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("demo/Talker"), std::string::npos) << r.out;
}

TEST_F(LaunchPlugins, APluginThatFailsNamesTheConfigLineAndTheFile) {
  const std::string config = writeConfig("bad.yaml",
                                         "name: plugin_bad\n"
                                         "plugins:\n"
                                         "  - ironflight_test_plugin_ticker\n"
                                         "  - " IRONFLIGHT_TEST_PLUGIN_BUILTIN_CLASH
                                         "\n"
                                         "components: [{name: talker, type: demo/Talker}]\n");
  const auto r = runIronflight("launch " + config);
  EXPECT_NE(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find(config + ":4: plugin '" IRONFLIGHT_TEST_PLUGIN_BUILTIN_CLASH "'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'demo/Talker', already registered by a built-in component"), std::string::npos) << r.out;
}

}  // namespace
