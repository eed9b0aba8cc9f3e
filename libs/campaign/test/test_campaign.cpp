// libs/campaign: the campaign file (parsing, errors with file and line), the
// sample expansion (grid, random, Latin hypercube; deterministic), chunks,
// the campaign directory's bookkeeping (resume), a sample turned into a launch
// config, and the judgement of a mission summary.
#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ironflight/campaign/campaign_dir.hpp"
#include "ironflight/campaign/campaign_file.hpp"
#include "ironflight/campaign/figures.hpp"
#include "ironflight/campaign/sample_setup.hpp"
#include "ironflight/mission/mission_summary.hpp"
#include "ironflight/testing/paths.hpp"

namespace fs = std::filesystem;
using namespace ironflight::campaign;
using ironflight::testing::sourceDir;

namespace {

// A fresh folder under /tmp for one test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("campaign_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

std::string base() { return sourceDir() + "/launch_configs/campaign_hover_short.yaml"; }
std::string faultBase() { return sourceDir() + "/launch_configs/campaign_fault_short.yaml"; }

// The error message of loading `text` as a campaign file.
std::string loadError(const TempDir& t, const std::string& text) {
  const std::string f = t.write("c.yaml", text);
  try {
    loadCampaignFile(f);
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "no error";
}

// The component named `name` of a launch config.
YAML::Node component(const YAML::Node& launch, const std::string& name) {
  for (std::size_t i = 0; i < launch["components"].size(); ++i)
    if (launch["components"][i]["name"].as<std::string>() == name) return launch["components"][i];
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string readText(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(CampaignFile, ParsesEveryField) {
  TempDir t;
  const std::string f = t.write("c.yaml", "name: demo\nbase: " + base() +
                                              "\n"
                                              "samples: {count: 5, method: random, seed: 3}\n"
                                              "parameters:\n"
                                              "  seed: {min: 1, max: 1000}\n"
                                              "  wind.steady_force_x: {min: -10, max: 10}\n"
                                              "  sensors.noise_scale: {values: [0.5, 1, 2]}\n"
                                              "figures: [tracking.com_rmse_m.x, flight.max_com_z_m]\n"
                                              "timeout: 120\n");
  const CampaignFile c = loadCampaignFile(f);
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.base, base());
  EXPECT_EQ(c.method, SampleMethod::Random);
  EXPECT_EQ(c.count, 5);
  EXPECT_EQ(c.seed, 3u);
  EXPECT_EQ(c.timeout_s, 120.0);
  ASSERT_EQ(c.parameters.size(), 3u);
  EXPECT_TRUE(c.parameters[0].integer);
  EXPECT_EQ(c.parameters[1].name, "wind.steady_force_x");
  EXPECT_EQ(c.parameters[1].line, 6);
  EXPECT_EQ(c.parameters[2].values.size(), 3u);
  EXPECT_EQ(c.figures.size(), 2u);
}

TEST(CampaignFile, ErrorsNameTheFileAndLine) {
  TempDir t;
  const std::string head = "name: demo\nbase: " + base() + "\nsamples: {count: 4, method: random}\n";
  const std::string f = (t.path / "c.yaml").string();
  EXPECT_EQ(loadError(t, head + "parameters:\n  wind.speed: {min: 0, max: 1}\nfigures: []\n")
                .rfind(f + ":5: unknown parameter 'wind.speed'", 0),
            0u)
      << loadError(t, head + "parameters:\n  wind.speed: {min: 0, max: 1}\nfigures: []\n");
  EXPECT_NE(loadError(t, head + "parameters:\n  wind.gust_std: {min: 2, max: 1}\nfigures: []\n")
                .find(f + ":5: parameter 'wind.gust_std': min must not exceed max"),
            std::string::npos);
  EXPECT_NE(loadError(t, head + "parameters:\n  seed: {min: 1, max: 9}\nfigures: [tracking.rmse]\n")
                .find(f + ":6: unknown figure 'tracking.rmse'"),
            std::string::npos);
  EXPECT_NE(loadError(t, head + "parameters:\n  fault: {values: [nope]}\nfigures: []\n")
                .find(f + ":5: fault 'nope' is not in the campaign's 'faults:'"),
            std::string::npos);
  EXPECT_NE(loadError(t, "name: demo\nbase: " + base() +
                             "\nsamples: {method: grid}\nparameters:\n  wind.gust_std: {min: 0, max: 1}\nfigures: []\n")
                .find(f + ":5: parameter 'wind.gust_std': a grid needs 'steps'"),
            std::string::npos);
  EXPECT_NE(loadError(t, "name: demo\nbase: " + base() +
                             "\nsamples: {count: 4, method: sobol}\nparameters:\n  seed: {values: [1]}\nfigures: []\n")
                .find(f + ":3: unknown sampling method 'sobol'"),
            std::string::npos);
  EXPECT_NE(loadError(t,
                      "name: demo\nbase: nowhere.yaml\nsamples: {count: 1, method: random}\nparameters: {seed: "
                      "{values: [1]}}\nfigures: []\n")
                .find(f + ":2: base launch config"),
            std::string::npos);
  EXPECT_NE(loadError(t, head + "parameters:\n  seed: {min: 1, max: 9}\nfigures: []\nextra: 1\n")
                .find(f + ":7: unknown key 'extra' in the campaign"),
            std::string::npos);
  EXPECT_NE(loadError(t, head + "parameters:\n  jet_1.time_constant_scale: {min: 0.9, max: 1.2}\nfigures: []\n")
                .find(f + ":5: 'jet_1.time_constant_scale' must be at least 1"),
            std::string::npos);
  EXPECT_NE(loadError(t, head + "parameters:\n  seed: {min: 1.5, max: 9}\nfigures: []\n")
                .find(f + ":5: parameter 'seed' takes whole numbers"),
            std::string::npos);
  EXPECT_NE(loadError(t, "name: demo\nbase: " + base() + "\nsamples: {count: 4, method: random\n").find(f + ":"),
            std::string::npos);  // a YAML syntax error names the file and line too
}

namespace {
CampaignFile gridCampaign(const TempDir& t) {
  return loadCampaignFile(t.write("g.yaml", "name: g\nbase: " + base() +
                                                "\nsamples: {method: grid}\n"
                                                "parameters:\n"
                                                "  seed: {min: 1, max: 3}\n"
                                                "  wind.gust_std: {min: 0, max: 10, steps: 3}\n"
                                                "  fault.onset: {values: [0.5, 1.5]}\n"
                                                "  sensors.noise_scale: {values: [1]}\n"
                                                "figures: []\n"
                                                "faults: {}\n"));
}
}  // namespace

TEST(CampaignSamples, GridIsTheFullProductInOdometerOrder) {
  TempDir t;
  // fault.onset without fault is refused; use camera latency as the list parameter instead.
  const CampaignFile c = loadCampaignFile(t.write("g.yaml", "name: g\nbase: " + base() +
                                                                "\nsamples: {method: grid}\n"
                                                                "parameters:\n"
                                                                "  seed: {min: 1, max: 3}\n"
                                                                "  wind.gust_std: {min: 0, max: 10, steps: 3}\n"
                                                                "  sensors.camera_latency: {values: [0.01, 0.02]}\n"
                                                                "figures: []\n"));
  ASSERT_EQ(c.count, 18);
  const auto s = expandSamples(c);
  ASSERT_EQ(s.size(), 18u);
  std::set<std::tuple<double, double, double>> seen;
  for (const auto& x : s)
    seen.insert({x.parameters.at("seed").number, x.parameters.at("wind.gust_std").number,
                 x.parameters.at("sensors.camera_latency").number});
  EXPECT_EQ(seen.size(), 18u);
  EXPECT_EQ(s[0].parameters.at("seed").number, 1.0);
  EXPECT_EQ(s[1].parameters.at("sensors.camera_latency").number, 0.02);  // the last parameter varies fastest
  EXPECT_EQ(s[2].parameters.at("wind.gust_std").number, 5.0);
  EXPECT_EQ(s[17].parameters.at("seed").number, 3.0);
  EXPECT_EQ(s[17].name, "s00017");
  EXPECT_THROW(gridCampaign(t), CampaignError);  // fault.onset needs fault
}

TEST(CampaignSamples, RandomIsDeterministicWithinRangeAndSeeded) {
  TempDir t;
  const std::string text = "name: r\nbase: " + base() +
                           "\nsamples: {count: 200, method: random, seed: SEED}\n"
                           "parameters:\n"
                           "  seed: {min: 10, max: 20}\n"
                           "  wind.steady_force_y: {min: -5, max: 5}\n"
                           "  sensors.noise_scale: {values: [0.5, 1, 2]}\n"
                           "figures: []\n";
  const auto with = [&](const std::string& seed) {
    std::string s = text;
    s.replace(s.find("SEED"), 4, seed);
    return expandSamples(loadCampaignFile(t.write("r" + seed + ".yaml", s)));
  };
  const auto a = with("7"), b = with("7"), c = with("8");
  ASSERT_EQ(a.size(), 200u);
  EXPECT_EQ(samplesToYaml("r", a), samplesToYaml("r", b));
  EXPECT_NE(samplesToYaml("r", a), samplesToYaml("r", c));
  std::set<double> seeds, scales;
  for (const auto& x : a) {
    const double seed = x.parameters.at("seed").number, f = x.parameters.at("wind.steady_force_y").number;
    EXPECT_EQ(seed, std::floor(seed));
    EXPECT_GE(seed, 10);
    EXPECT_LE(seed, 20);
    EXPECT_GE(f, -5);
    EXPECT_LT(f, 5);
    seeds.insert(seed);
    scales.insert(x.parameters.at("sensors.noise_scale").number);
  }
  EXPECT_EQ(seeds.size(), 11u);  // 200 draws of 11 values: every one appears
  EXPECT_EQ(scales, (std::set<double>{0.5, 1, 2}));
}

TEST(CampaignSamples, LatinHypercubeHitsEveryStratumOnce) {
  TempDir t;
  const int n = 50;
  const auto s =
      expandSamples(loadCampaignFile(t.write("l.yaml", "name: l\nbase: " + base() +
                                                           "\nsamples: {count: 50, method: latin_hypercube, seed: 2}\n"
                                                           "parameters:\n"
                                                           "  wind.gust_std: {min: 0, max: 10}\n"
                                                           "  robot.mass_offset: {min: -1, max: 4}\n"
                                                           "  sensors.noise_scale: {values: [1, 2]}\n"
                                                           "figures: []\n")));
  ASSERT_EQ(static_cast<int>(s.size()), n);
  std::set<int> gust, mass;
  int twos = 0;
  for (const auto& x : s) {
    gust.insert(static_cast<int>(std::floor(x.parameters.at("wind.gust_std").number / 10.0 * n)));
    mass.insert(static_cast<int>(std::floor((x.parameters.at("robot.mass_offset").number + 1.0) / 5.0 * n)));
    twos += x.parameters.at("sensors.noise_scale").number == 2.0;
  }
  EXPECT_EQ(gust.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(mass.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(twos, n / 2);  // a list is stratified too: each value in half the samples
}

TEST(CampaignSamples, SamplesYamlReadsBackBitForBit) {
  TempDir t;
  const auto s =
      expandSamples(loadCampaignFile(t.write("r.yaml", "name: r\nbase: " + base() +
                                                           "\nsamples: {count: 20, method: random, seed: 5}\n"
                                                           "parameters:\n"
                                                           "  seed: {min: 1, max: 99999}\n"
                                                           "  wind.gust_std: {min: 0, max: 3.3}\n"
                                                           "figures: []\n")));
  const std::string path = t.write("samples.yaml", samplesToYaml("r", s));
  const auto back = loadSamplesYaml(path);
  ASSERT_EQ(back.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(back[i].name, s[i].name);
    EXPECT_TRUE(back[i].parameters == s[i].parameters) << i;
  }
}

TEST(CampaignSamples, ChunksAreContiguousDisjointBlocks) {
  for (int n : {0, 1, 7, 200}) {
    for (int m : {1, 2, 3, 8}) {
      int next = 0;
      for (int k = 0; k < m; ++k) {
        const auto [first, last] = chunkRange(n, k, m);
        EXPECT_EQ(first, next);
        EXPECT_LE(last - first, n / m + 1);
        EXPECT_GE(last - first, n / m);
        next = last;
      }
      EXPECT_EQ(next, n);
    }
  }
  EXPECT_EQ(chunkRange(10, 1, 3), std::make_pair(3, 6));
  EXPECT_THROW(chunkRange(10, 3, 3), std::invalid_argument);
}

TEST(CampaignDir, ResumeBookkeeping) {
  TempDir t;
  const std::string file = t.write("r.yaml", "name: r\nbase: " + base() +
                                                 "\nsamples: {count: 6, method: random, seed: 5}\n"
                                                 "parameters:\n  seed: {min: 1, max: 99}\nfigures: []\n");
  const std::string dir = (t.path / "out").string();
  const auto samples = prepareCampaignDir(loadCampaignFile(file), dir);
  EXPECT_EQ(readText(dir + "/campaign.yaml"), readText(file));
  EXPECT_EQ(loadSamplesYaml(dir + "/samples.yaml").size(), 6u);
  EXPECT_EQ(pendingSamples(dir, samples, 0, 6).size(), 6u);

  SampleResult r;
  r.index = 2;
  r.name = samples[2].name;
  r.verdict = "FAIL";
  r.reason = "FAILED: timeout: \"wait\" landed";
  r.parameters = samples[2].parameters;
  r.figures = {{"tracking.com_rmse_m.x", 0.1 + 0.2}, {"flight.max_com_z_m", 1.0 / 3.0}};
  r.fired_rules = {"jet_fault[0]", "thrust_mismatch[0]"};
  r.wall_time_s = 12.5;
  r.replay = "ironflight campaign run x --replay s00002";
  writeResult(dir, r);
  appendAttempt(dir, r.name);
  appendAttempt(dir, r.name);
  EXPECT_EQ(attemptCount(dir, r.name), 2);
  EXPECT_EQ(attemptCount(dir, samples[0].name), 0);
  for (const auto& e : fs::directory_iterator(sampleDir(dir, r.name)))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left behind";
  const SampleResult back = readResult(resultPath(dir, r.name));
  EXPECT_EQ(back.verdict, "FAIL");
  EXPECT_EQ(back.reason, r.reason);
  EXPECT_EQ(back.figures, r.figures);  // bit for bit
  EXPECT_EQ(back.fired_rules, r.fired_rules);
  EXPECT_TRUE(back.parameters == r.parameters);

  const auto pending = pendingSamples(dir, samples, 0, 6);
  ASSERT_EQ(pending.size(), 5u);
  for (const auto& s : pending) EXPECT_NE(s.index, 2);
  EXPECT_EQ(pendingSamples(dir, samples, 2, 3).size(), 0u);  // a chunk with only the done sample

  // The same file again: accepted (resume); another file into the same folder: refused.
  EXPECT_NO_THROW(prepareCampaignDir(loadCampaignFile(file), dir));
  const std::string other = t.write("o.yaml", "name: r\nbase: " + base() +
                                                  "\nsamples: {count: 7, method: random, seed: 5}\n"
                                                  "parameters:\n  seed: {min: 1, max: 99}\nfigures: []\n");
  EXPECT_THROW(prepareCampaignDir(loadCampaignFile(other), dir), CampaignError);
}

TEST(SampleSetup, PlantOverlayRobotModelAndSeed) {
  TempDir t;
  const CampaignFile c = loadCampaignFile(t.write("r.yaml", "name: r\nbase: " + base() +
                                                                "\nsamples: {count: 1, method: random}\n"
                                                                "parameters:\n  seed: {values: [42]}\nfigures: []\n"));
  Sample s;
  s.name = "s00000";
  s.parameters = {{"seed", Value::of(42)},
                  {"wind.steady_force_x", Value::of(3.5)},
                  {"wind.gust_std", Value::of(2.0)},
                  {"jets.thrust_gain", Value::of(0.98)},
                  {"jet_1.thrust_gain", Value::of(1.02)},
                  {"jet_2.time_constant_scale", Value::of(1.25)},
                  {"sensors.noise_scale", Value::of(2.0)},
                  {"sensors.camera_latency", Value::of(0.03)},
                  {"robot.mass_offset", Value::of(1.5)},
                  {"robot.inertia_scale", Value::of(1.1)}};
  const std::string launch = writeSampleRun(c, s, (t.path / "s00000").string());
  const YAML::Node l = YAML::LoadFile(launch);
  const YAML::Node plant = component(l, "plant");
  ASSERT_TRUE(plant.IsDefined());
  EXPECT_EQ(plant["parameters"]["seed"].as<int>(), 42);
  EXPECT_EQ(plant["parameters"]["faults"][0].as<std::string>(), "jet_2:slow_spool:0:0:1.25");
  EXPECT_TRUE(fs::path(plant["parameter_files"][0].as<std::string>()).is_absolute());
  const YAML::Node pl = YAML::LoadFile(plant["parameters"]["plant_config"].as<std::string>());
  EXPECT_EQ(pl["wind"]["steady_force"][0].as<double>(), 3.5);
  EXPECT_EQ(pl["wind"]["gust_std"].as<double>(), 2.0);
  EXPECT_EQ(pl["jets"]["jets"][0]["thrust_gain"].as<double>(), 0.98);
  EXPECT_EQ(pl["jets"]["jets"][1]["thrust_gain"].as<double>(), 0.98 * 1.02);
  EXPECT_EQ(pl["sensors"]["camera"]["latency"].as<double>(), 0.03);
  EXPECT_EQ(pl["sensors"]["camera"]["position_std"].as<double>(), 0.004);
  EXPECT_EQ(pl["sensors"]["imu"]["gyro"]["white_std"].as<double>(), 0.004);
  EXPECT_EQ(pl["sensors"]["imu"]["rate"].as<double>(), 400.0);  // only noise figures scale
  EXPECT_TRUE(fs::exists(pl["urdf_file"].as<std::string>()));
  EXPECT_TRUE(fs::exists(pl["jets"]["model_file"].as<std::string>()));

  // The payload is in the plant's model only; the flight controller keeps the project's URDF.
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(plant["parameters"]["model"].as<std::string>().c_str()), tinyxml2::XML_SUCCESS);
  for (auto* link = doc.FirstChildElement("robot")->FirstChildElement("link"); link;
       link = link->NextSiblingElement("link"))
    if (std::string(link->Attribute("name")) == "chest") {
      EXPECT_NEAR(link->FirstChildElement("inertial")->FirstChildElement("mass")->DoubleAttribute("value"), 7.35 + 1.5,
                  1e-12);
      EXPECT_NEAR(link->FirstChildElement("inertial")->FirstChildElement("inertia")->DoubleAttribute("ixx"),
                  0.09653 * 1.1, 1e-12);
    }
  for (const auto& comp : l["components"]) {
    if (comp["name"].as<std::string>() != "plant") {
      EXPECT_FALSE(comp["parameters"] && comp["parameters"]["model"]);
    }
  }
}

TEST(SampleSetup, FaultStepPhaseAndOnset) {
  TempDir t;
  const CampaignFile c = loadCampaignFile(t.write(
      "f.yaml",
      "name: f\nbase: " + faultBase() +
          "\nsamples: {method: grid}\n"
          "parameters:\n"
          "  fault: {values: [imu_off]}\n"
          "  fault.phase: {values: [hover]}\n"
          "faults:\n"
          "  imu_off: {target: imu, kind: \"off\", expect: jets_shutdown, rules: [estimator_stale], timeout: 0.5}\n"
          "figures: [detection_latency_s]\n"));
  const auto samples = expandSamples(c);
  ASSERT_EQ(samples.size(), 1u);
  const YAML::Node l = YAML::LoadFile(writeSampleRun(c, samples[0], (t.path / "s").string()));
  const YAML::Node steps = l["mission"]["steps"];
  std::size_t fi = 0;
  while (fi < steps.size() && !steps[fi]["fault"]) ++fi;
  ASSERT_LT(fi, steps.size());
  EXPECT_EQ(steps[fi]["fault"].as<std::string>(), "imu");
  EXPECT_EQ(steps[fi]["kind"].as<std::string>(), "off");
  EXPECT_EQ(steps[fi + 1]["expect"].as<std::string>(), "jets_shutdown");
  EXPECT_EQ(steps[fi + 1]["rules"][0].as<std::string>(), "estimator_stale");
  // hover starts after the alpha ramp and the climb of the base's flight controller; 1 s in by default
  const YAML::Node fc = component(l, "flight_controller");
  const double takeoff = fc["parameters"]["takeoff_duration"].as<double>();
  const double climb = fc["parameters"]["climb_duration"].as<double>();
  EXPECT_EQ(steps[fi - 1]["timeout"].as<double>(), takeoff + climb + 1.0);
  EXPECT_FALSE(l["ros"] && l["ros"]["domain_id"]);
}

TEST(Figures, JudgesSummaries) {
  TempDir t;
  const CampaignFile c = loadCampaignFile(
      t.write("f.yaml", "name: f\nbase: " + faultBase() +
                            "\nsamples: {method: grid}\n"
                            "parameters:\n  fault: {values: [jet]}\n"
                            "faults:\n  jet: {target: jet_0, kind: flameout, expect: jets_shutdown}\n"
                            "figures: [tracking.com_rmse_m.x, detection_latency_s, safety_events.count]\n"));
  Sample s;
  s.parameters = {{"fault", Value::of(std::string("jet"))}};
  const std::string ok = t.write(
      "ok.yaml",
      "result: OK\nreason: \"\"\ntracking: {com_rmse_m: {x: 0.0125, y: 0, z: 0}}\n"
      "safety_events: {count: 1, events: [{t: 21.1, kind: fired, rule: \"jet_fault[0]\", action: JETS_SHUTDOWN}]}\n"
      "steps:\n  - {step: fault jet_0 flameout, ok: true}\n"
      "  - {step: expect jets_shutdown, ok: true, message: \"jet_fault[0] JETS_SHUTDOWN at t=21.1 s, 0.105 s after the "
      "fault\"}\n");
  Judgement j = judgeSummary(ok, c, s);
  EXPECT_EQ(j.verdict, "PASS");
  EXPECT_EQ(j.figures.at("tracking.com_rmse_m.x"), 0.0125);
  EXPECT_EQ(j.figures.at("detection_latency_s"), 0.105);
  EXPECT_EQ(j.figures.at("safety_events.count"), 1.0);
  EXPECT_EQ(j.fired_rules, std::vector<std::string>{"jet_fault[0]"});
  const std::string failed = t.write("failed.yaml",
                                     "result: FAILED\nreason: \"timeout: expect jets_shutdown\"\n"
                                     "steps:\n  - {step: expect jets_shutdown, ok: false}\n");
  j = judgeSummary(failed, c, s);
  EXPECT_EQ(j.verdict, "FAIL");
  EXPECT_EQ(j.reason, "FAILED: timeout: expect jets_shutdown");
  EXPECT_EQ(j.figures.count("detection_latency_s"), 0u);
  EXPECT_EQ(judgeSummary((t.path / "missing.yaml").string(), c, s).verdict, "ERROR");
}

// Every figure a campaign may name is a numeric key of the mission summary's YAML.
TEST(Figures, KnownFiguresAreSummaryKeys) {
  ironflight::mission::MissionSummary m;
  const YAML::Node n = YAML::Load(ironflight::mission::summaryToYaml(m));
  for (const auto& name : knownFigures()) {
    if (name == "detection_latency_s") continue;
    YAML::Node x = YAML::Clone(n);
    std::stringstream parts(name);
    std::string key;
    while (std::getline(parts, key, '.')) {
      ASSERT_TRUE(x.IsMap() && x[key]) << name;
      x = x[key];
    }
    EXPECT_NO_THROW(x.as<double>()) << name;
  }
}

// The shipped campaigns load, expand, and each of their first samples becomes a launch config.
TEST(ShippedCampaigns, LoadExpandAndSetUp) {
  TempDir t;
  int files = 0;
  for (const auto& e : fs::directory_iterator(sourceDir() + "/launch_configs/campaigns")) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    const CampaignFile c = loadCampaignFile(e.path().string());
    const auto samples = expandSamples(c);
    EXPECT_EQ(static_cast<int>(samples.size()), c.count);
    for (std::size_t i = 0; i < std::min<std::size_t>(samples.size(), 3); ++i)
      EXPECT_NO_THROW(writeSampleRun(c, samples[i], (t.path / c.name / samples[i].name).string()));
    EXPECT_EQ(readText(e.path().string()).rfind("#", 0), 0u) << "no comment at the top";
  }
  EXPECT_EQ(files, 3);
}
