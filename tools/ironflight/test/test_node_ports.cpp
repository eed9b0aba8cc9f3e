// Every component header's "Ports" block is machine-read and compared with
// the endpoints the node really creates once configured and active (as the
// default mission configures it): each `in` a subscription, each `out` a
// publication, with the documented type, and nothing more. The endpoints
// every lifecycle node has (lifecycle, parameters, heartbeat, /clock...) are
// those of a bare LifecycleNode with the same options, subtracted.
//
// Block format (one port per line; continuation lines are indented deeper):
//   // Ports ...:
//   //   in   /topic   pkg/Type   what it carries
//   //   out  /topic   pkg/Type   ...
// A segment written <name> in a topic stands for one or more topics (one per
// jet, say): /ft/<jet> matches /ft/l_arm and /ft/r_arm.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "../components.hpp"
#include "ironflight/framework/component_registry.hpp"
#include "ironflight/framework/launch_config.hpp"
#include "ironflight/framework/lifecycle_node.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/paths.hpp"

namespace fs = std::filesystem;
using namespace ironflight;
using framework::Context;
using framework::LifecycleNode;

namespace {

using ironflight::testing::sourceDir;

// One endpoint: direction ("in"/"out"), topic, ROS type (pkg/msg/Name).
using Port = std::tuple<std::string, std::string, std::string>;

struct DocumentedComponent {
  std::string header;
  std::vector<Port> ports;
};

// pkg/Name -> pkg/msg/Name (the block writes the short form, as ros2 interface does not).
std::string fullType(const std::string& t) {
  const auto slash = t.find('/');
  return t.find("/msg/") == std::string::npos ? t.substr(0, slash) + "/msg/" + t.substr(slash + 1) : t;
}

// Every header under components/, plant/ and safety/ that names a component
// type ("// Component `ironflight/X`" or "// ironflight/X:" on its first line).
std::map<std::string, DocumentedComponent> documentedComponents() {
  std::map<std::string, DocumentedComponent> out;
  static const std::regex first(R"(^// (?:Component )?`?(ironflight/[A-Za-z]+)`?:)");
  static const std::regex port(R"(^//\s+(in|out)\s+(/\S+)\s+([A-Za-z_]+/[A-Za-z_/]+)(\s|$))");
  for (const char* dir : {"components", "plant", "safety"}) {
    for (const auto& e : fs::recursive_directory_iterator(sourceDir() + "/" + dir)) {
      if (!e.is_regular_file() || e.path().extension() != ".hpp" ||
          e.path().string().find("/include/") == std::string::npos)
        continue;
      std::ifstream in(e.path());
      std::string line;
      std::getline(in, line);
      std::smatch m;
      if (!std::regex_search(line, m, first)) continue;
      DocumentedComponent& c = out[m[1]];
      c.header = fs::relative(e.path(), sourceDir()).string();
      bool in_block = false;
      while (std::getline(in, line) && line.rfind("//", 0) == 0) {
        if (line.rfind("// Ports", 0) == 0) {
          in_block = true;
        } else if (in_block && std::regex_search(line, m, port)) {
          c.ports.emplace_back(m[1], m[2], fullType(m[3]));
        } else if (in_block && line.rfind("//   ", 0) != 0) {
          in_block = false;  // the next section ("// Parameters:", "// Timing:" ...)
        }
      }
    }
  }
  return out;
}

// The node's topics as the graph sees them: (in|out, topic, type).
std::set<Port> graphPorts(const Context& ctx) {
  std::set<Port> out;
  for (const auto& t : ctx.topics()) {
    if (t.is_service) continue;
    if (t.subscribers > 0) out.emplace("in", t.name, t.type);
    if (t.publishers > 0) out.emplace("out", t.name, t.type);
  }
  return out;
}

// Whether `topic` matches a documented topic with <placeholder> segments.
bool topicMatches(const std::string& documented, const std::string& topic) {
  static const std::regex placeholder(R"(<[^>/]+>)");
  return std::regex_match(topic, std::regex(std::regex_replace(documented, placeholder, "[^/]+")));
}

// Configures and activates `node`; the error when it fails.
std::string bringUp(LifecycleNode& node) {
  if (node.configure().final_state != framework::LifecycleStateId::Inactive) return "configure: " + node.lastError();
  if (node.activate().final_state != framework::LifecycleStateId::Active) return "activate: " + node.lastError();
  return "";
}

}  // namespace

TEST(NodePorts, EveryComponentHeaderDocumentsExactlyTheEndpointsItsNodeCreates) {
  cli::registerAllComponents();
  const auto documented = documentedComponents();
  const auto config = framework::loadLaunchConfig(sourceDir() + "/launch_configs/takeoff_square.yaml");
  std::set<std::string> checked;
  for (const auto& cc : config.components) {
    SCOPED_TRACE(cc.type);
    const auto doc = documented.find(cc.type);
    ASSERT_NE(doc, documented.end()) << "no header names component " << cc.type;
    SCOPED_TRACE(doc->second.header);
    EXPECT_FALSE(doc->second.ports.empty()) << "no Ports block";
    framework::NodeOptions o;
    o.parameter_overrides = cc.parameters;
    o.lockstep = true;  // as in the mission: the lockstep endpoints are the bare node's too

    std::set<Port> baseline;
    {
      Context ctx(ironflight::testing::isolatedOptions("ports_baseline"));
      LifecycleNode bare(ctx, cc.node_name, o);
      ASSERT_EQ(bringUp(bare), "");
      baseline = graphPorts(ctx);
    }
    std::set<Port> created;
    {
      Context ctx(ironflight::testing::isolatedOptions("ports_" + cc.node_name));
      auto node = framework::ComponentRegistry::instance().create(cc.type, ctx, cc.node_name, o);
      ASSERT_EQ(bringUp(*node), "");
      for (const auto& p : graphPorts(ctx))
        if (!baseline.count(p)) created.insert(p);
      node->deactivate();
      node->cleanup();
    }
    // Every created endpoint is documented...
    std::set<std::size_t> used;
    for (const auto& [dir, topic, type] : created) {
      bool found = false;
      for (std::size_t i = 0; i < doc->second.ports.size(); ++i) {
        const auto& [ddir, dtopic, dtype] = doc->second.ports[i];
        if (ddir == dir && dtype == type && topicMatches(dtopic, topic)) {
          found = true;
          used.insert(i);
        }
      }
      EXPECT_TRUE(found) << "undocumented port: " << dir << " " << topic << " " << type;
    }
    // ...and every documented port exists.
    for (std::size_t i = 0; i < doc->second.ports.size(); ++i) {
      const auto& [ddir, dtopic, dtype] = doc->second.ports[i];
      EXPECT_TRUE(used.count(i)) << "documented but not created: " << ddir << " " << dtopic << " " << dtype;
    }
    checked.insert(cc.type);
  }
  // The default mission runs every flight component.
  for (const char* t : {"ironflight/Plant", "ironflight/BasePoseEstimator", "ironflight/ThrustEstimator",
                        "ironflight/FlightController", "ironflight/JetControl", "ironflight/SafetySupervisor"})
    EXPECT_TRUE(checked.count(t)) << t << " not in launch_configs/takeoff_square.yaml";
}
