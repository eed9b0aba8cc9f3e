// The campaign directory (the contract between `campaign run`, the Slurm verbs
// and the report; docs/campaigns.md, "Campaign directory"): campaign.yaml,
// samples.yaml, samples/<name>/{result.yaml, attempts.log, summary.yaml, ...}.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ironflight/campaign/campaign_file.hpp"

namespace ironflight::campaign {

// A finished sample: DIR/samples/<name>/result.yaml.
struct SampleResult {
  int index = 0;
  std::string name;
  std::string verdict;  // PASS | FAIL | ERROR
  std::string reason;
  ParameterMap parameters;
  std::map<std::string, double> figures;
  std::vector<std::string> fired_rules;
  double wall_time_s = 0.0;
  std::string replay;     // a command that reruns the sample
  std::string recording;  // the bag, kept for FAIL / ERROR samples; empty otherwise
  std::string summary;    // the mission summary
};

// DIR/samples/<name>.
std::string sampleDir(const std::string& dir, const std::string& name);

// DIR/samples/<name>/result.yaml.
std::string resultPath(const std::string& dir, const std::string& name);

// Prepares DIR for `campaign` (the file at campaign.file): copies the campaign file
// to DIR/campaign.yaml and writes DIR/samples.yaml, or, when DIR already holds a
// campaign, checks that it is the same file and the same samples (CampaignError
// otherwise). Returns the sample table.
std::vector<Sample> prepareCampaignDir(const CampaignFile& campaign, const std::string& dir);

// result.yaml's text (doubles written so that they read back bit for bit).
std::string resultToYaml(const SampleResult& r);

// Writes DIR/samples/<name>/result.yaml atomically (a temporary file, then rename).
void writeResult(const std::string& dir, const SampleResult& r);

// Reads a result.yaml; errors name the file and line.
SampleResult readResult(const std::string& path);

// Whether the sample is done (its result.yaml exists).
bool sampleDone(const std::string& dir, const std::string& name);

// The samples of `samples` with index in [first, last) that have no result yet, in index order.
std::vector<Sample> pendingSamples(const std::string& dir, const std::vector<Sample>& samples, int first, int last);

// Appends "time host pid" to DIR/samples/<name>/attempts.log (one line per start of the sample).
void appendAttempt(const std::string& dir, const std::string& name);

// The number of lines of DIR/samples/<name>/attempts.log (0 when absent).
int attemptCount(const std::string& dir, const std::string& name);

}  // namespace ironflight::campaign
