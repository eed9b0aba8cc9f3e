// A campaign file (docs/campaigns.md): a base launch config, the parameters to
// vary, how to draw the samples (grid, random, Latin hypercube) and the figures
// to collect; and its deterministic expansion into a sample table
// (samples.yaml). Plain C++ over yaml-cpp, no DDS.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::campaign {

// A bad campaign file, samples.yaml or result: the message names the file and line.
struct CampaignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One parameter value of a sample: a number or a string (a fault's name, a phase).
struct Value {
  bool is_text = false;
  double number = 0.0;
  std::string text;
  static Value of(double v) { return Value{false, v, {}}; }
  static Value of(std::string s) { return Value{true, 0.0, std::move(s)}; }
  bool operator==(const Value& o) const {
    return is_text == o.is_text && (is_text ? text == o.text : number == o.number);
  }
};

// A sample's parameters, by name (flat; the names of docs/campaigns.md, "Parameters").
using ParameterMap = std::map<std::string, Value>;

enum class SampleMethod { Grid, Random, LatinHypercube };

// One varied parameter: a range {min, max} (grid: `steps` points) or a `values:` list.
struct ParameterSpec {
  std::string name;
  bool is_range = false;
  double min = 0.0, max = 0.0;
  int steps = 0;              // grid points of a range (integer parameters: default max - min + 1)
  std::vector<Value> values;  // the list form
  bool integer = false;       // integer parameter (seed): drawn values are whole numbers
  int line = 0;               // 1-based line in the campaign file
};

// A named fault of the campaign's `faults:` table: the mission's fault step and the answer it expects.
struct FaultSpec {
  std::string name;
  std::string target;  // plant fault target (jet_0, imu, tether) or a node (/flight_controller)
  std::string kind;    // plant or component fault kind (flameout, off, ...)
  double magnitude = 0.0;
  double duration = 0.0;  // 0 = permanent
  std::string expect;     // land | jets_shutdown
  std::vector<std::string> rules;
  double timeout = 0.5;  // [s] simulated, for the expected answer
  int line = 0;
};

struct CampaignFile {
  std::string file;  // the campaign file as given
  std::string name;
  std::string base;  // the base launch config, absolute
  SampleMethod method = SampleMethod::Random;
  int count = 0;  // samples (grid: the product of the parameters' points)
  std::uint64_t seed = 1;
  std::vector<ParameterSpec> parameters;
  std::vector<std::string> figures;  // dotted keys of the mission summary (tracking.com_rmse_m.x), detection_latency_s
  std::map<std::string, FaultSpec> faults;
  double timeout_s = 600.0;  // wall seconds a sample may take before it is killed (ERROR)
};

// One expanded sample.
struct Sample {
  int index = 0;
  std::string name;  // s00000
  ParameterMap parameters;
};

// The parameter names a campaign may vary (docs/campaigns.md, "Parameters").
const std::vector<std::string>& knownParameters();

// Reads and validates a campaign file; errors name the file and line.
CampaignFile loadCampaignFile(const std::string& path);

// The sample table of a campaign: a pure function of the file (same file, same samples).
std::vector<Sample> expandSamples(const CampaignFile& c);

// samples.yaml's text for `samples` (doubles written so that they read back bit for bit).
std::string samplesToYaml(const std::string& campaign_name, const std::vector<Sample>& samples);

// A flat parameter map read from `n` (samples.yaml, result.yaml); errors name `file` and the line.
ParameterMap readParameterMap(const std::string& file, const YAML::Node& n);

// A parameter value as a YAML node: whole numbers as integers, other numbers as doubles, names as strings.
YAML::Node valueNode(const Value& v);

// Reads samples.yaml back; errors name the file and line.
std::vector<Sample> loadSamplesYaml(const std::string& path);

// The sample's name for an index: s00000.
std::string sampleName(int index);

// Indices [first, last) of chunk k of m over n samples: [floor(k n / m), floor((k + 1) n / m)).
std::pair<int, int> chunkRange(int n, int k, int m);

}  // namespace ironflight::campaign
