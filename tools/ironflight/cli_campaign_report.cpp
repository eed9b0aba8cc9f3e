// ironflight campaign report DIR [-o OUT]: the HTML page of a campaign
// directory (tools/report/campaign_report.hpp, docs/campaigns.md).
#include <CLI/CLI.hpp>

#include <iomanip>
#include <iostream>

#include "cli.hpp"
#include "ironflight/report/campaign_report.hpp"

namespace ironflight::cli {

int campaignReportCommand(const std::vector<std::string>& args) {
  const auto app_ptr =
      makeApp("campaign report",
              "Campaign report: one self-contained OUT/report.html from a campaign directory (its samples.yaml and\n"
              "samples/<name>/result.yaml): pass rate with its 95 % Wilson score interval; count, mean, std, min,\n"
              "p50, p90, p99, max of each figure; detection rate and latency per fault kind; the worst samples of\n"
              "each figure with their parameters and replay commands; a histogram of each figure and scatter\n"
              "plots of each figure against each varied parameter (gnuplot PNGs, also kept in OUT).");
  CLI::App& app = *app_ptr;
  std::string dir, output, fault_parameter, latency_figure = "detection_latency_s";
  std::vector<std::string> lower_is_worse;
  std::size_t worst = 5;
  bool no_plots = false;
  app.add_option("DIR", dir, "campaign directory (what 'ironflight campaign run' writes)")->required();
  app.add_option("-o,--output", output, "output directory (default DIR/report)");
  app.add_flag("--no-plots", no_plots, "tables only, without gnuplot");
  app.add_option(
      "--fault-parameter", fault_parameter,
      "parameter naming a sample's fault kind (default: fault, fault_kind or fault...kind, e.g. fault.kind)");
  app.add_option("--latency-figure", latency_figure, "figure holding the detection latency")->capture_default_str();
  app.add_option("--lower-is-worse", lower_is_worse, "figure whose lowest values are the worst (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--worst", worst, "worst samples listed per figure")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  if (!parse(app, args)) return 0;
  report::CampaignReportOptions o;
  o.campaign_dir = dir;
  o.output_dir = output;
  o.plots = !no_plots;
  o.fault_parameter = fault_parameter;
  o.latency_figure = latency_figure;
  o.lower_is_worse.insert(lower_is_worse.begin(), lower_is_worse.end());
  o.worst_count = worst;
  o.progress = [](const std::string& m) { std::cout << "[campaign report] " << m << std::endl; };
  const auto r = report::writeCampaignReport(o);
  std::cout << std::fixed << std::setprecision(1) << "[campaign report] " << r.passed << " of " << r.results
            << " passed (95 % Wilson interval " << 100.0 * r.pass_interval.low << " % - "
            << 100.0 * r.pass_interval.high << " %), " << r.failed << " FAIL, " << r.errors << " ERROR";
  if (r.pending) std::cout << ", " << r.pending << " sample(s) without a result yet";
  std::cout << "\n[campaign report] wrote " << r.html_file << std::endl;
  return 0;
}

}  // namespace ironflight::cli
