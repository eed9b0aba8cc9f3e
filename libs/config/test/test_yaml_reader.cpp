#include "ironflight/config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "ironflight/config/markup.hpp"

namespace {

using ironflight::config::YamlReader;

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// The message the reader throws for `f`, or "" when it does not throw.
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlReader, SyntaxErrorAndMissingFileNameTheFile) {
  const std::string bad = writeTemp("yaml_reader_bad.yaml", "a: 1\nb: [1, 2\n");
  const YamlReader<ConfigError> r{bad};
  EXPECT_EQ(errorOf([&] { r.load(); }).rfind(bad + ":", 0), 0u) << errorOf([&] { r.load(); });
  const YamlReader<ConfigError> missing{"/nonexistent/x.yaml"};
  EXPECT_EQ(errorOf([&] { missing.load(); }), "/nonexistent/x.yaml: cannot be read");
}

TEST(YamlReader, ErrorsNameTheLineOfTheNode) {
  const std::string f = writeTemp("yaml_reader_lines.yaml", "# comment\nperiod: fast\nlimits:\n  top: 3\n  botom: 1\n");
  const YamlReader<ConfigError> r{f};
  const YAML::Node root = r.load();
  EXPECT_EQ(errorOf([&] { r.num(root, "period", 0.1); }), f + ":2: 'period' must be a number");
  EXPECT_EQ(errorOf([&] {
              r.allowOnly(root["limits"], "limits", {"bottom", "top"});
            }),
            f + ":5: unknown key 'botom' in limits (allowed: bottom, top)");
  EXPECT_EQ(errorOf([&] { r.need(root, "gain", "the file"); }), f + ":2: the file needs 'gain'");
  double top = 0.0;
  EXPECT_TRUE(r.read(root["limits"], "top", "limits.top", top, "a number"));
  EXPECT_EQ(top, 3.0);
  double absent = 7.0;
  EXPECT_FALSE(r.read(root["limits"], "left", "limits.left", absent, "a number"));
  EXPECT_EQ(absent, 7.0);
}

TEST(YamlReader, TypedReadsAndLists) {
  const std::string f = writeTemp("yaml_reader_types.yaml", "on: maybe\nfit: [1, 2, x]\nnames: [a, b]\nname: [1]\n");
  const YamlReader<ConfigError> r{f};
  const YAML::Node root = r.load();
  EXPECT_EQ(errorOf([&] { r.boolean(root, "on", false); }), f + ":1: 'on' must be true or false");
  EXPECT_EQ(errorOf([&] { r.numbers(root["fit"], "fit", 2); }), f + ":2: 'fit' must be a list of 2 numbers");
  EXPECT_EQ(errorOf([&] { r.numbers(root["fit"], "fit", 3); }), f + ":2: 'fit[2]' must be a number");
  EXPECT_EQ(r.list(root, "names"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(errorOf([&] { r.str(root, "name", "the file", true); }), f + ":4: 'name' must be a string");
  EXPECT_EQ(errorOf([&] { r.str(root, "title", "the file", true); }), f + ":1: the file needs 'title'");
  EXPECT_EQ(r.str(root, "title", "the file", false, "none"), "none");
}

TEST(Markup, EscapesTheFourSpecialCharacters) {
  EXPECT_EQ(ironflight::config::escapeMarkup("a<b> & \"c\" 'd'"), "a&lt;b&gt; &amp; &quot;c&quot; 'd'");
  EXPECT_EQ(ironflight::config::escapeMarkup(""), "");
}

}  // namespace
