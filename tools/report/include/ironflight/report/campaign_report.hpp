// Campaign report (issue 24): one self-contained HTML page from a campaign
// directory (docs/campaigns.md: DIR/samples.yaml and DIR/samples/<name>/result.yaml):
// the pass rate with its 95 % Wilson score interval, each figure's count,
// mean, standard deviation, min, p50, p90, p99 and max, detection rate and
// latency per fault kind, the worst samples of each figure with their
// parameters and replay commands, a histogram of each figure and scatter
// plots of each figure against each varied parameter (gnuplot PNGs embedded
// as data URIs, also kept as files). Statistics: campaign/statistics.hpp.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ironflight/campaign/statistics.hpp"
#include "ironflight/report/gnuplot.hpp"

namespace ironflight::report {

// One parameter value of a sample: numbers are plotted, strings are categories.
struct ParameterValue {
  std::string text;  // as written in the file
  bool is_number = false;
  double number = 0.0;
};

// One DIR/samples/<name>/result.yaml.
struct SampleResult {
  std::size_t index = 0;
  std::string name;
  std::string verdict;  // PASS, FAIL or ERROR
  std::string reason;
  std::map<std::string, ParameterValue> parameters;
  std::map<std::string, double> figures;
  std::vector<std::string> fired_rules;
  double wall_time_s = 0.0;
  std::string replay, recording, summary;
  std::string file;  // the result.yaml it was read from
};

struct CampaignResults {
  std::string dir;
  std::string name;                   // samples.yaml's campaign
  std::size_t sample_count = 0;       // samples in samples.yaml
  std::vector<SampleResult> results;  // samples with a result.yaml, by index
  std::vector<std::string> pending;   // names of samples without one yet
};

// Reads DIR/samples.yaml and every DIR/samples/<name>/result.yaml there is.
// Throws ReportError: DIR missing, no samples.yaml, a malformed file (file and
// line), a result.yaml whose index or name disagrees with samples.yaml.
CampaignResults readCampaignResults(const std::string& dir);

// Detection of one fault kind over the samples that inject it.
struct FaultKindStats {
  std::string kind;
  std::size_t samples = 0, detected = 0, passed = 0;  // detected: at least one supervisor rule fired
  campaign::Interval detection_interval;              // 95 % Wilson score interval of detected / samples
  campaign::FigureSummary latency;                    // the latency figure over the samples that have it
};

struct CampaignReportOptions {
  std::string campaign_dir;
  std::string output_dir;  // empty: <campaign_dir>/report
  std::string gnuplot = "gnuplot";
  bool plots = true;  // false: no gnuplot, tables only
  // The parameter naming a sample's fault kind; empty: the first of "fault", "fault_kind",
  // or a name starting with "fault" and ending with "kind" (e.g. fault.kind) the samples have.
  std::string fault_parameter;
  std::string latency_figure = "detection_latency_s";
  std::set<std::string> lower_is_worse;  // figures whose smallest values are the worst (default: largest)
  std::size_t worst_count = 5;
  int width_px = 900, height_px = 600;
  std::function<void(const std::string&)> progress;  // called before each plot, when set
};

struct CampaignReportResult {
  std::string output_dir;
  std::string html_file;
  std::vector<std::string> png_files;
  std::size_t results = 0, passed = 0, failed = 0, errors = 0, pending = 0;
  campaign::Interval pass_interval;  // 95 % Wilson score interval of passed / results
  std::map<std::string, campaign::FigureSummary> figures;
  std::string fault_parameter;  // the one used ("" without fault samples)
  std::vector<FaultKindStats> fault_kinds;
};

// Reads the campaign directory, computes the statistics, draws the plots and
// writes <output_dir>/report.html. Throws ReportError naming what went wrong
// (also: a campaign without any result).
CampaignReportResult writeCampaignReport(const CampaignReportOptions& options);

}  // namespace ironflight::report
