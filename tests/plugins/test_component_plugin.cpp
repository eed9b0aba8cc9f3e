// Component plugins (component_plugin.hpp): loading one registers its types; a
// file that is no library, a missing symbol, a type registered twice or a
// plugin with no type fail with the file's name; launch configs name plugins
// by path or bare name, and errors carry the config's file and line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ironflight/demo/demo_components.hpp"
#include "ironflight/framework/component_plugin.hpp"
#include "ironflight/testing/dds_test_support.hpp"

namespace {

using namespace ironflight::framework;
namespace fs = std::filesystem;

// Expects `f` to throw E whose message contains every one of `parts`.
template <class E, class F>
void expectError(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

fs::path scratchDir() {
  const fs::path d = fs::temp_directory_path() / ("ironflight_plugin_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

TEST(ComponentPlugin, LoadsItsTypesIntoTheRegistryOnce) {
  const auto types = loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_TICKER);
  EXPECT_EQ(types, std::vector<std::string>{"test_plugin/Ticker"});
  EXPECT_TRUE(ComponentRegistry::instance().has("test_plugin/Ticker"));
  // A second load of the same file (by another path spelling too) is the same plugin, not a duplicate.
  EXPECT_EQ(loadComponentPlugin(fs::path(IRONFLIGHT_TEST_PLUGIN_TICKER).parent_path().string() + "/./" +
                                fs::path(IRONFLIGHT_TEST_PLUGIN_TICKER).filename().string()),
            types);
  // The registered factory builds a working lifecycle node.
  ironflight::framework::Context ctx(ironflight::testing::isolatedOptions("plugin_test"));
  auto node = ComponentRegistry::instance().create("test_plugin/Ticker", ctx, "ticker", NodeOptions{});
  EXPECT_EQ(node->configure().final_state, LifecycleStateId::Inactive);
  node->shutdown();
}

TEST(ComponentPlugin, ATypeAnotherPluginRegisteredIsAnErrorNamingBothFiles) {
  loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_TICKER);
  expectError<PluginError>([] { loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_SAME_TYPE); },
                           {IRONFLIGHT_TEST_PLUGIN_SAME_TYPE, "'test_plugin/Ticker'", "already registered by plugin",
                            fs::path(IRONFLIGHT_TEST_PLUGIN_TICKER).filename().string()});
}

TEST(ComponentPlugin, ABuiltInTypeNameIsAnError) {
  ironflight::demo::registerComponents();
  expectError<PluginError>([] { loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_BUILTIN_CLASH); },
                           {IRONFLIGHT_TEST_PLUGIN_BUILTIN_CLASH, "'demo/Talker'", "a built-in component"});
}

TEST(ComponentPlugin, APluginWithNoTypeIsAnError) {
  expectError<PluginError>([] { loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_EMPTY); },
                           {IRONFLIGHT_TEST_PLUGIN_EMPTY, "registers no component type"});
}

TEST(ComponentPlugin, AMissingSymbolIsDlerrorsText) {
  expectError<PluginError>([] { loadComponentPlugin(IRONFLIGHT_TEST_PLUGIN_UNRESOLVED); },
                           {IRONFLIGHT_TEST_PLUGIN_UNRESOLVED, "cannot be loaded", "undefined symbol"});
  EXPECT_FALSE(ComponentRegistry::instance().has("test_plugin/Broken"));
}

TEST(ComponentPlugin, AFileThatIsNoLibraryIsAnError) {
  const fs::path f = scratchDir() / "libnot_a_library.so";
  std::ofstream(f) << "not an ELF file\n";
  expectError<PluginError>([&] { loadComponentPlugin(f.string()); }, {f.string(), "cannot be loaded"});
}

TEST(ComponentPlugin, BareNamesResolveOnThePluginPathThenTheLibraryDir) {
  const fs::path dir = fs::path(IRONFLIGHT_TEST_PLUGIN_TICKER).parent_path();
  const std::string stem = fs::path(IRONFLIGHT_TEST_PLUGIN_TICKER).stem().string().substr(3);  // without "lib"
  const fs::path elsewhere = scratchDir() / "plugins";
  fs::create_directories(elsewhere);
  fs::copy_file(IRONFLIGHT_TEST_PLUGIN_TICKER, elsewhere / ("lib" + stem + ".so"),
                fs::copy_options::overwrite_existing);
  setenv("IRONFLIGHT_PLUGIN_PATH", ("/nonexistent:" + elsewhere.string()).c_str(), 1);
  EXPECT_EQ(resolvePluginPath(stem, "/anywhere"), (elsewhere / ("lib" + stem + ".so")).string());
  unsetenv("IRONFLIGHT_PLUGIN_PATH");
  // The framework's own folder (build/lib here, an install's lib/) is searched last.
  EXPECT_EQ(fs::canonical(resolvePluginPath(stem, "/anywhere")), fs::canonical(dir / ("lib" + stem + ".so")));
  // A path is taken relative to the launch config's folder.
  EXPECT_EQ(resolvePluginPath("plugins/lib" + stem + ".so", scratchDir().string()),
            (scratchDir() / "plugins" / ("lib" + stem + ".so")).string());
  expectError<PluginError>([] { resolvePluginPath("no_such_plugin", "/anywhere"); },
                           {"libno_such_plugin.so", "IRONFLIGHT_PLUGIN_PATH"});
  expectError<PluginError>([] { resolvePluginPath("./libmissing.so", "/anywhere"); }, {"/anywhere/./libmissing.so"});
}

TEST(ComponentPlugin, LaunchConfigErrorsNameTheConfigsLine) {
  const std::string text =
      "name: t\n"
      "plugins:\n"
      "  - no_such_plugin\n"
      "components:\n"
      "  - {name: a, type: test_plugin/Ticker}\n";
  const LaunchConfig c = parseLaunchConfig(text, "/tmp/plugins.yaml");
  ASSERT_EQ(c.plugins.size(), 1u);
  EXPECT_EQ(c.plugins[0].name, "no_such_plugin");
  EXPECT_EQ(c.plugins[0].line, 3);
  expectError<LaunchError>([&] { loadLaunchPlugins(c); },
                           {"/tmp/plugins.yaml:3: plugin 'no_such_plugin'", "libno_such_plugin.so"});
  expectError<LaunchError>(
      [] { parseLaunchConfig("name: t\nplugins: lib.so\ncomponents: [{name: a, type: b}]\n", "f.yaml"); },
      {"f.yaml:2:", "'plugins' must be a list"});
}

}  // namespace
