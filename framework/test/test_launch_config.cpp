#include "ironflight/framework/launch_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <ctime>
#include <fstream>

using namespace ironflight::framework;

namespace {
std::string errorOf(const std::string& yaml) {
  try {
    parseLaunchConfig(yaml, "test.yaml");
  } catch (const LaunchError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(LaunchConfig, ParsesComponentsProcessesAndSequence) {
  const auto c = parseLaunchConfig(R"(
name: demo
ros: {domain_id: 7, distro: jazzy}
run: {duration: 2.5, use_sim_time: true}
components:
  - name: talker
    type: demo/Talker
    namespace: /demo
    parameters: {rate_hz: 20.0, nested: {gain: 2}}
    remappings: ["chatter:=/demo/chat"]
  - name: listener
    type: demo/Listener
processes:
  - {name: a, components: [talker]}
  - {name: b, components: [listener]}
lifecycle:
  mode: manual
  sequence:
    - {transition: configure, components: [listener, talker]}
)",
                                   "test.yaml");
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.domain_id, 7);
  EXPECT_EQ(c.distro, "jazzy");
  ASSERT_EQ(c.components.size(), 2u);
  EXPECT_EQ(c.components[0].name_space, "/demo");
  EXPECT_EQ(c.components[0].parameters.at("rate_hz").line, 9);  // the raw string starts with a newline
  EXPECT_EQ(c.components[0].parameters.at("nested.gain").value.as<int>(), 2);
  EXPECT_TRUE(c.components[1].parameters.at("use_sim_time").value.as<bool>());
  EXPECT_EQ(c.processOf("listener")->name, "b");
  EXPECT_EQ(c.lifecycle_mode, "manual");
  ASSERT_EQ(c.sequence.size(), 1u);
  EXPECT_EQ(c.sequence[0].components[0], "listener");
}

TEST(LaunchConfig, DefaultsToOneProcessAndConfigureThenActivate) {
  const auto c = parseLaunchConfig("name: x\ncomponents:\n  - {name: a, type: demo/Talker}\n", "t.yaml");
  ASSERT_EQ(c.processes.size(), 1u);
  ASSERT_EQ(c.sequence.size(), 2u);
  EXPECT_EQ(c.sequence[0].transition, "configure");
  EXPECT_EQ(c.sequence[1].transition, "activate");
}

TEST(LaunchConfig, ErrorsNameFileLineAndProblem) {
  EXPECT_EQ(errorOf("name: x\ncomponents:\n  - {name: a, type: t}\nbogus: 1\n"),
            "test.yaml:4: unknown key 'bogus' in the launch config (allowed: components, description, lifecycle, "
            "mission, name, network, plugins, processes, ros, run, security)");
  EXPECT_EQ(errorOf("name: x\nplugins: [[a]]\ncomponents:\n  - {name: a, type: t}\n"),
            "test.yaml:2: a plugin is a library path or a bare name (lib<name>.so on $IRONFLIGHT_PLUGIN_PATH)");
  EXPECT_EQ(errorOf("name: x\ncomponents:\n  - {name: a}\n"), "test.yaml:3: component 'a' needs 'type'");
  EXPECT_EQ(errorOf("name: x\ncomponents:\n  - {name: a, type: t}\n  - {name: a, type: t}\n"),
            "test.yaml:4: component 'a' is defined twice");
  EXPECT_NE(errorOf("name: x\ncomponents:\n  - {name: a, type: t, namespace: relative}\n").find("test.yaml:3:"),
            std::string::npos);
  EXPECT_EQ(errorOf("name: x\ncomponents:\n  - {name: a, type: t}\nprocesses:\n  - {name: p, components: [b]}\n"),
            "test.yaml:5: process 'p' names unknown component 'b'");
  EXPECT_EQ(errorOf("name: x\ncomponents:\n  - {name: a, type: t}\nlifecycle:\n  sequence:\n    - {transition: fly, "
                    "components: [a]}\n"),
            "test.yaml:6: unknown transition 'fly' (configure, activate, deactivate, cleanup, shutdown)");
  EXPECT_NE(errorOf("name: [unclosed\n").find("test.yaml:"), std::string::npos);
  EXPECT_EQ(errorOf("name: x\nrun: {duration: soon}\ncomponents:\n  - {name: a, type: t}\n"),
            "test.yaml:2: 'duration' must be a number");
}

TEST(LaunchConfig, SecuritySectionGivesEachProcessOneEnclave) {
  const std::string comps = "components:\n  - {name: a, type: t}\n  - {name: b, type: t}\n  - {name: c, type: t}\n";
  const LaunchConfig none = parseLaunchConfig("name: x\n" + comps, "test.yaml");
  EXPECT_FALSE(none.security.present);
  EXPECT_EQ(none.processes[0].enclave, "/");

  setenv("IRONFLIGHT_TEST_KEYSTORE", "/keys", 1);
  const LaunchConfig c = parseLaunchConfig(
      "name: x\nsecurity:\n  keystore: \"$(env IRONFLIGHT_TEST_KEYSTORE k)\"\n  enclave: /stack\n"
      "  enclaves: {a: /stack/a, b: /stack/a}\n" +
          comps + "processes:\n  - {name: p1, components: [a, b]}\n  - {name: p2, components: [c]}\n",
      "test.yaml");
  unsetenv("IRONFLIGHT_TEST_KEYSTORE");
  EXPECT_TRUE(c.security.present);
  EXPECT_EQ(c.security.keystore, "/keys");
  EXPECT_EQ(c.security.strategy, SecurityStrategy::Enforce);  // the default once the section is there
  EXPECT_EQ(c.security.enclave, "/stack");
  EXPECT_EQ(c.processes[0].enclave, "/stack/a");
  EXPECT_EQ(c.processes[1].enclave, "/stack");  // no entry: the launch's enclave

  EXPECT_EQ(errorOf("name: x\nsecurity: {keystore: k, strategy: Lenient}\n" + comps),
            "test.yaml:2: security strategy 'Lenient' is not Enforce or Permissive");
  EXPECT_EQ(errorOf("name: x\nsecurity: {strategy: Enforce}\n" + comps), "test.yaml:2: security needs 'keystore'");
  EXPECT_NE(errorOf("name: x\nsecurity: {keystore: k, enclave: stack}\n" + comps).find("test.yaml:2: enclave 'stack'"),
            std::string::npos);
  EXPECT_EQ(errorOf("name: x\nsecurity: {keystore: k, enclaves: {z: /z}}\n" + comps),
            "test.yaml:2: security enclaves names unknown component 'z'");
  EXPECT_EQ(errorOf("name: x\nsecurity: {keystore: k, enclaves: {a: /a, b: /b}}\n" + comps),
            "test.yaml:2: components of process 'main' name enclaves '/a' and '/b': a process has one participant, "
            "so one enclave");
  EXPECT_EQ(errorOf("name: x\nsecurity: {keystore: k, key: v}\n" + comps),
            "test.yaml:2: unknown key 'key' in security (allowed: enclave, enclaves, keystore, strategy)");
}

TEST(LaunchConfig, RecordSectionIsParsedAndValidatedWithFileAndLine) {
  const auto off = parseLaunchConfig("name: x\ncomponents:\n  - {name: a, type: t}\n", "t.yaml");
  EXPECT_FALSE(off.record.enabled);
  EXPECT_EQ(off.record.path, "recordings/${name}_${stamp}");
  const auto c = parseLaunchConfig(R"(
name: hover
run:
  use_sim_time: true
  record:
    enabled: true
    path: "out/${name}-${stamp}"
    topics: [/ground_truth/com, /flight/reference]
    exclude: "^/lockstep"
components:
  - {name: a, type: t}
)",
                                   "t.yaml");
  EXPECT_TRUE(c.record.enabled);
  EXPECT_EQ(c.record.line, 6);
  EXPECT_EQ(c.record.topics, (std::vector<std::string>{"/ground_truth/com", "/flight/reference"}));
  EXPECT_EQ(c.record.exclude, "^/lockstep");
  EXPECT_FALSE(c.record.include_internal);
  EXPECT_TRUE(parseLaunchConfig(
                  "name: x\nrun: {record: {include_internal: true}}\ncomponents:\n  - {name: a, type: t}\n", "t.yaml")
                  .record.include_internal);
  // 2026-12-12 15:04:05 local time.
  std::tm tm{};
  tm.tm_year = 126;
  tm.tm_mon = 11;
  tm.tm_mday = 12;
  tm.tm_hour = 15;
  tm.tm_min = 4;
  tm.tm_sec = 5;
  tm.tm_isdst = -1;
  EXPECT_EQ(expandRecordPath(c.record.path, c.name, std::mktime(&tm)), "out/hover-2026_12_12-15_04_05");
  // `record: {}` alone means enabled, with the default path.
  EXPECT_TRUE(
      parseLaunchConfig("name: x\nrun: {record: {}}\ncomponents:\n  - {name: a, type: t}\n", "t.yaml").record.enabled);

  EXPECT_EQ(errorOf("name: x\nrun:\n  record: {enabled: true, dir: a}\ncomponents:\n  - {name: a, type: t}\n"),
            "test.yaml:3: unknown key 'dir' in run.record (allowed: enabled, exclude, include_internal, path, topics)");
  EXPECT_EQ(errorOf("name: x\nrun:\n  record:\n    path: \"a/${user}\"\ncomponents:\n  - {name: a, type: t}\n"),
            "test.yaml:4: record path: unknown variable '${user}' (${name}, ${stamp})");
  EXPECT_NE(errorOf("name: x\nrun:\n  record:\n    exclude: \"([\"\ncomponents:\n  - {name: a, type: t}\n")
                .find("test.yaml:4: record exclude '([' is not a valid regex"),
            std::string::npos);
  EXPECT_NE(errorOf("name: x\nrun:\n  record:\n    topics: [relative]\ncomponents:\n  - {name: a, type: t}\n")
                .find("test.yaml:4: record topic 'relative'"),
            std::string::npos);
  EXPECT_EQ(errorOf("name: x\nrun:\n  record: {enabled: maybe}\ncomponents:\n  - {name: a, type: t}\n"),
            "test.yaml:3: 'enabled' must be true or false");
}

TEST(Parameters, DeclaredParametersCheckTypeAndRangeAndNameTheSource) {
  const auto c = parseLaunchConfig(
      "name: x\ncomponents:\n  - name: a\n    type: t\n    parameters:\n      rate_hz: 5000.0\n      label: 3\n"
      "      mode: fast\n",
      "p.yaml");
  Parameters p(c.components[0].parameters);
  try {
    p.declare<double>("rate_hz", 200.0, "loop rate", ParameterRange{1.0, 1000.0});
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'rate_hz' (p.yaml:6)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside its range"), std::string::npos) << e.what();
  }
  try {
    p.declare<bool>("mode", false);
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("(p.yaml:8): expected a bool"), std::string::npos) << e.what();
  }
  EXPECT_EQ(p.declare<std::string>("label", "x"), "3");
  EXPECT_EQ(p.declare<double>("missing", 1.5), 1.5);
  EXPECT_EQ(p.get<double>("missing"), 1.5);
  const auto unused = p.undeclaredOverrides();
  ASSERT_EQ(unused.size(), 2u);  // rate_hz and mode failed to declare
}

// ROS 2 parameter files: `/**` and the node's own entry, in file order, then
// the inline parameters; each value keeps its file and line.
TEST(LaunchConfig, ParameterFilesMergeBeforeTheInlineParametersKeepingTheirSource) {
  const std::string dir = ::testing::TempDir() + "ironflight_param_files_" + std::to_string(std::time(nullptr));
  ASSERT_EQ(std::system(("mkdir -p " + dir + "/params").c_str()), 0);
  {
    std::ofstream f(dir + "/params/common.yaml");
    f << "/**:\n  ros__parameters:\n    lockstep: true\n    rate_hz: 100.0\n"
         "/robot/estimator:\n  ros__parameters:\n    rate_hz: 200.0\n    ukf:\n      alpha: 0.5\n"
         "/other:\n  ros__parameters:\n    rate_hz: 1.0\n";
  }
  {
    std::ofstream f(dir + "/flight.yaml");
    f << "name: flight\ncomponents:\n"
         "  - name: estimator\n    type: t\n    namespace: /robot\n"
         "    parameter_files: [params/common.yaml]\n"
         "    parameters: {ukf: {alpha: 0.9}}\n"
         "  - name: lone\n    type: t\n    parameter_files: [params/missing.yaml]\n";
  }
  try {
    loadLaunchConfig(dir + "/flight.yaml");
    FAIL() << "a missing parameter file must fail";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/flight.yaml:10: cannot open parameter file '" + dir +
                                         "/params/missing.yaml'"),
              std::string::npos)
        << e.what();
  }
  {
    std::ofstream f(dir + "/flight.yaml");
    f << "name: flight\ncomponents:\n"
         "  - name: estimator\n    type: t\n    namespace: /robot\n"
         "    parameter_files: [params/common.yaml]\n"
         "    parameters: {ukf: {alpha: 0.9}}\n";
  }
  const LaunchConfig c = loadLaunchConfig(dir + "/flight.yaml");
  const auto& p = c.component("estimator").parameters;
  EXPECT_TRUE(p.at("lockstep").value.as<bool>());        // /**
  EXPECT_EQ(p.at("rate_hz").value.as<double>(), 200.0);  // its own entry, after /**
  EXPECT_EQ(p.at("rate_hz").file, dir + "/params/common.yaml");
  EXPECT_EQ(p.at("rate_hz").line, 7);
  EXPECT_EQ(p.at("ukf.alpha").value.as<double>(), 0.9);  // inline wins
  EXPECT_EQ(p.at("ukf.alpha").file, dir + "/flight.yaml");
  // A file with no entry for the node is an error, not silence.
  {
    std::ofstream f(dir + "/params/only_other.yaml");
    f << "/other:\n  ros__parameters:\n    rate_hz: 1.0\n";
    std::ofstream g(dir + "/flight.yaml");
    g << "name: flight\ncomponents:\n  - {name: lone, type: t, parameter_files: [params/only_other.yaml]}\n";
  }
  try {
    loadLaunchConfig(dir + "/flight.yaml");
    FAIL() << "a parameter file without an entry for the node must fail";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("has no entry for /lone (nor /**)"), std::string::npos) << e.what();
  }
  // Not ros__parameters: named with its file and line.
  {
    std::ofstream f(dir + "/params/bad.yaml");
    f << "/**:\n  parameters:\n    rate_hz: 1.0\n";
    std::ofstream g(dir + "/flight.yaml");
    g << "name: flight\ncomponents:\n  - {name: lone, type: t, parameter_files: [params/bad.yaml]}\n";
  }
  try {
    loadLaunchConfig(dir + "/flight.yaml");
    FAIL() << "a parameter file without ros__parameters must fail";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/params/bad.yaml:2: unknown key 'parameters' in '/**'"),
              std::string::npos)
        << e.what();
  }
}

TEST(LaunchConfig, ParameterValuesTakeEnvironmentVariablesWithDefaults) {
  setenv("IRONFLIGHT_TEST_SHARED", "/data/shared", 1);
  unsetenv("IRONFLIGHT_TEST_UNSET");
  const auto c = parseLaunchConfig(R"(
name: env
components:
  - name: plant
    type: ironflight/Plant
    parameters:
      model: "$(env IRONFLIGHT_TEST_SHARED ../shared)/models/m.urdf"
      other: "$(env IRONFLIGHT_TEST_UNSET ../shared)/models/m.urdf"
      frames: ["$(env IRONFLIGHT_TEST_UNSET a)_x", b]
      rate: 5
)",
                                   "test.yaml");
  const auto& p = c.components[0].parameters;
  EXPECT_EQ(p.at("model").value.as<std::string>(), "/data/shared/models/m.urdf");
  EXPECT_EQ(p.at("model").line, 7);
  EXPECT_EQ(p.at("other").value.as<std::string>(), "../shared/models/m.urdf");  // unset: the default
  EXPECT_EQ(p.at("frames").value[0].as<std::string>(), "a_x");
  EXPECT_EQ(p.at("frames").value[1].as<std::string>(), "b");
  EXPECT_EQ(p.at("rate").value.as<int>(), 5);
  const std::string e = errorOf(
      "name: env\ncomponents:\n  - name: a\n    type: t\n    parameters:\n      model: \"$(env "
      "IRONFLIGHT_TEST_UNSET)/m\"\n");
  EXPECT_NE(e.find("parameter 'model' (test.yaml:6): environment variable IRONFLIGHT_TEST_UNSET is not set"),
            std::string::npos)
      << e;
  EXPECT_NE(
      errorOf("name: env\ncomponents:\n  - {name: a, type: t, parameters: {m: \"$(env X\"}}\n").find("unterminated"),
      std::string::npos);
}
