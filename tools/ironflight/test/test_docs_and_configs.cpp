// The shipped launch configs and the generated docs agree with the code:
//  * every launch_configs/**/*.yaml loads with the launcher's own loader
//    (loadLaunchConfig + the mission schema) and names registered types;
//  * docs/parameters.md lists, under each component type, exactly the
//    parameters that type declares (names and types), as `ironflight params`;
//  * every topic of docs/architecture.md's component-graph table is drawn in
//    docs/architecture.dot and in the rendered docs/architecture.svg.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "../components.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/mission/mission_config.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/paths.hpp"

namespace fs = std::filesystem;
using namespace ironflight;

namespace {

using ironflight::testing::sourceDir;

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << "cannot read " << p;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// docs/parameters.md's generated tables: type -> name -> declared type.
std::map<std::string, std::map<std::string, std::string>> documentedParameters() {
  std::map<std::string, std::map<std::string, std::string>> out;
  std::istringstream in(readFile(sourceDir() + "/docs/parameters.md"));
  static const std::regex heading(R"(^### `([^`]+)`\s*$)");
  static const std::regex row(R"(^\| `([^`]+)` \| ([a-z_]+) \|)");
  std::string line, type;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, heading)) type = m[1];
    else if (line.rfind("## ", 0) == 0) type.clear();
    else if (!type.empty() && std::regex_search(line, m, row)) out[type][m[1]] = m[2];
  }
  return out;
}

}  // namespace

TEST(ShippedLaunchConfigs, EveryFileLoadsWithTheLaunchersLoader) {
  cli::registerAllComponents();
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(sourceDir() + "/launch_configs")) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    // launch_configs/params/ holds ROS 2 parameter files the configs include.
    if (e.path().parent_path().filename() == "params") continue;
    // launch_configs/campaigns/ holds campaign files (libs/campaign, test_campaign loads them).
    if (e.path().parent_path().filename() == "campaigns") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    try {
      const auto c = framework::loadLaunchConfig(e.path().string());
      const auto m = mission::missionFromLaunchConfig(c);
      EXPECT_TRUE(m.present || !c.sequence.empty() || c.lifecycle_mode == "manual")
          << "neither a mission nor a lifecycle sequence";
      for (const auto& cc : c.components)
        EXPECT_TRUE(framework::ComponentRegistry::instance().has(cc.type)) << "unknown type " << cc.type;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << ex.what();
    }
    // Each config says at its top what it is for and how to run it.
    const std::string text = readFile(e.path());
    EXPECT_EQ(text.rfind("#", 0), 0u) << "no comment at the top";
    EXPECT_NE(text.find("ironflight launch"), std::string::npos) << "the top comment does not say how to run it";
  }
  EXPECT_GE(files, 5);
}

// Every shared parameter file is included by some config and loads as one
// (the launcher's loader checks the ros__parameters layout).
TEST(ShippedLaunchConfigs, EveryParameterFileIsIncludedAndLoads) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(sourceDir() + "/launch_configs/params")) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    const std::string name = e.path().filename().string();
    std::string includer;
    for (const auto& c : fs::recursive_directory_iterator(sourceDir() + "/launch_configs"))
      if (c.is_regular_file() && c.path().parent_path().filename() != "params" &&
          readFile(c.path()).find("params/" + name) != std::string::npos)
        includer = c.path().string();
    ASSERT_FALSE(includer.empty()) << "no launch config includes it";
    const auto config = framework::loadLaunchConfig(includer);
    bool from_file = false;
    for (const auto& cc : config.components)
      for (const auto& [key, source] : cc.parameters) from_file |= source.file.find(name) != std::string::npos;
    EXPECT_TRUE(from_file) << includer << " takes no value from it";
  }
  EXPECT_GE(files, 1);
}

TEST(ParametersDoc, ListsExactlyTheDeclaredParametersOfEveryType) {
  cli::registerAllComponents();
  const auto documented = documentedParameters();
  framework::Context ctx(ironflight::testing::isolatedOptions("test_docs_params"));
  for (const auto& [type, description] : framework::ComponentRegistry::instance().types()) {
    SCOPED_TRACE(type);
    const auto declared = cli::declaredParameters(ctx, type);
    EXPECT_EQ(declared.error, "") << "configure failed (run from the source dir?)";
    ASSERT_TRUE(documented.count(type)) << "docs/parameters.md has no '### `" << type
                                        << "`' table (regenerate: bash scripts/render_docs.sh)";
    const auto& doc = documented.at(type);
    std::set<std::string> names;
    for (const auto& d : declared.parameters) {
      names.insert(d.name);
      auto it = doc.find(d.name);
      if (it == doc.end()) {
        ADD_FAILURE() << "declared parameter '" << d.name << "' is not in docs/parameters.md";
        continue;
      }
      EXPECT_EQ(it->second, d.type) << "parameter '" << d.name << "'";
    }
    for (const auto& [name, t] : doc)
      EXPECT_TRUE(names.count(name)) << "docs/parameters.md lists '" << name << "', which the code does not declare";
  }
}

TEST(ParametersDoc, NamesEveryKeyAndRuleOfTheSafetyDefaults) {
  const std::string doc = readFile(sourceDir() + "/docs/parameters.md");
  const YAML::Node defaults = YAML::LoadFile(sourceDir() + "/safety/rules/config/safety_defaults.yaml");
  int keys = 0;
  for (const auto& kv : defaults) {
    const std::string key = kv.first.as<std::string>();
    ++keys;
    EXPECT_NE(doc.find("`" + key + "`"), std::string::npos)
        << "rules-file key '" << key << "' not in docs/parameters.md";
    EXPECT_NE(doc.find("\n" + key + ":"), std::string::npos)
        << "key '" << key << "' not in the copied defaults (bash scripts/render_docs.sh)";
  }
  for (const auto& kv : defaults["rules"]) {
    const std::string rule = kv.first.as<std::string>();
    EXPECT_NE(doc.find("`" + rule + "`"), std::string::npos) << "rule '" << rule << "' not in docs/parameters.md";
  }
  EXPECT_GE(keys, 5);
}

TEST(ArchitectureDrawing, EveryTopicOfTheTableIsDrawn) {
  const std::string md = readFile(sourceDir() + "/docs/architecture.md");
  const std::string dot = readFile(sourceDir() + "/docs/architecture.dot");
  const std::string svg = readFile(sourceDir() + "/docs/architecture.svg");
  const auto section = md.find("## Component graph (topics)");
  ASSERT_NE(section, std::string::npos);
  std::istringstream in(md.substr(section));
  std::string line;
  int topics = 0;
  static const std::regex row(R"(^\| `(/[^`]+)` \|)");
  std::smatch m;
  std::getline(in, line);
  while (std::getline(in, line) && line.rfind("## ", 0) != 0) {
    if (!std::regex_search(line, m, row)) continue;
    const std::string topic = m[1];
    ++topics;
    EXPECT_NE(dot.find(topic), std::string::npos) << topic << " is not in docs/architecture.dot";
    std::string escaped;
    for (char c : topic) escaped += c == '<' ? "&lt;" : c == '>' ? "&gt;" : std::string(1, c);
    EXPECT_NE(svg.find(escaped), std::string::npos)
        << topic << " is not in docs/architecture.svg (render it: bash scripts/render_docs.sh)";
  }
  EXPECT_GE(topics, 20);
  EXPECT_NE(md.find("architecture.svg"), std::string::npos) << "the drawing is not embedded";
}

// The other direction: every topic the default mission's components create
// when configured (their publishers and subscriptions, as the ROS graph lists
// them) is in the table and the drawing. Per-jet, ground-truth and per-node
// topics are drawn as /ft/<jet>, /ground_truth/... and /<node>/transition_event.
TEST(ArchitectureDrawing, EveryTopicTheComponentsCreateIsDrawn) {
  cli::registerAllComponents();
  const std::string md = readFile(sourceDir() + "/docs/architecture.md");
  const std::string dot = readFile(sourceDir() + "/docs/architecture.dot");
  const auto launch = framework::loadLaunchConfig(sourceDir() + "/launch_configs/takeoff_square.yaml");
  framework::Context ctx(ironflight::testing::isolatedOptions("test_docs_graph"));
  std::vector<std::unique_ptr<framework::LifecycleNode>> nodes;
  for (const auto& cc : launch.components) {
    framework::NodeOptions o;
    o.name_space = cc.name_space;
    o.remappings = cc.remappings;
    o.parameter_overrides = cc.parameters;
    nodes.push_back(framework::ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o));
    nodes.back()->configure();
    EXPECT_EQ(nodes.back()->currentState().id, framework::LifecycleStateId::Inactive) << cc.name;
  }
  int checked = 0;
  for (const auto& t : ctx.topics()) {
    if (t.is_service || t.name.rfind("/", 0) != 0) continue;
    std::string drawn = t.name;
    if (drawn.rfind("/ft/", 0) == 0) drawn = "/ft/<jet>";
    if (drawn.rfind("/ground_truth/", 0) == 0) drawn = "/ground_truth/...";
    const std::string te = "/transition_event";
    if (drawn.size() > te.size() && drawn.compare(drawn.size() - te.size(), te.size(), te) == 0)
      drawn = "/<node>/transition_event";
    ++checked;
    EXPECT_NE(md.find("`" + drawn + "`"), std::string::npos)
        << t.name << " (" << t.type << ") is not in docs/architecture.md's topic table";
    EXPECT_NE(dot.find("\"" + drawn + "\\n"), std::string::npos) << t.name << " is not in docs/architecture.dot";
  }
  EXPECT_GE(checked, 15);
  for (auto& n : nodes) n->shutdown();
}
