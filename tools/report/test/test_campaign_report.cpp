// Campaign report from a synthetic campaign directory written by the test
// (samples.yaml and samples/<name>/result.yaml as docs/campaigns.md has them):
// the page's pass rate and interval, figure table, fault table, worst samples
// with their replay commands, the PNGs (when gnuplot runs here) and the errors
// for a missing directory, a missing samples.yaml, a malformed result.yaml and
// a campaign without results.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "ironflight/report/campaign_report.hpp"

using namespace ironflight;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    static int n = 0;
    path = fs::temp_directory_path() /
           ("ironflight_campaign_report_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string read(const fs::path& file) {
  std::ifstream f(file, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string name(int i) {
  std::ostringstream s;
  s << "s" << std::setw(5) << std::setfill('0') << i;
  return s.str();
}

bool gnuplotRuns() {
  const fs::path log = fs::temp_directory_path() / ("ironflight_gnuplot_probe_" + std::to_string(::getpid()));
  const int rc = report::runProcess({"gnuplot", "-e", "print 1"}, log);
  fs::remove(log);
  return rc == 0;
}

// Ten samples: wind 0..9, a fault kind parameter (none, jet_flameout, imu_off);
// s00007 fails with the largest attitude error; s00009 has no result yet.
void writeCampaign(const fs::path& dir, int results = 9) {
  std::ostringstream samples;
  samples << "campaign: robustness_test\nsamples:\n";
  const char* faults[] = {"none", "jet_flameout", "imu_off"};
  for (int i = 0; i < 10; ++i)
    samples << "  - index: " << i << "\n    name: " << name(i) << "\n    parameters: {wind.steady_force_x: " << i
            << ", fault.kind: " << faults[i % 3] << ", seed: " << 100 + i << "}\n";
  write(dir / "samples.yaml", samples.str());
  for (int i = 0; i < results; ++i) {
    const bool fail = i == 7;
    const bool fault = i % 3 != 0;
    const bool detected = fault && i != 4;  // s00004 (imu_off) goes undetected
    std::ostringstream r;
    r << "index: " << i << "\nname: " << name(i) << "\nverdict: " << (fail ? "FAIL" : "PASS") << "\nreason: \""
      << (fail ? "attitude error 9.5 deg > 8 deg" : "") << "\"\n"
      << "parameters: {wind.steady_force_x: " << i << ", fault.kind: " << faults[i % 3] << ", seed: " << 100 + i
      << "}\n"
      << "figures: {attitude_error_max_deg: " << (fail ? 9.5 : 0.5 + 0.1 * i) << ", com_rmse_x: " << 0.001 * (i + 1);
    if (detected) r << ", detection_latency_s: " << 0.01 * i;
    r << "}\nfired_rules: [" << (detected ? "jet_health" : "") << "]\nwall_time_s: 4" << i << ".0\n"
      << "replay: \"ironflight campaign run " << dir.string() << "/campaign.yaml --out " << dir.string() << " --replay "
      << name(i) << "\"\n"
      << "recording: \"" << (fail ? dir.string() + "/samples/" + name(i) + "/bag" : "") << "\"\n"
      << "summary: \"" << dir.string() << "/samples/" << name(i) << "/summary.yaml\"\n";
    write(dir / "samples" / name(i) / "result.yaml", r.str());
  }
}

std::string errorOf(const report::CampaignReportOptions& o) {
  try {
    report::writeCampaignReport(o);
  } catch (const report::ReportError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(CampaignReport, ReadsResults) {
  TempDir t;
  writeCampaign(t.path);
  const auto c = report::readCampaignResults(t.path.string());
  EXPECT_EQ(c.name, "robustness_test");
  EXPECT_EQ(c.sample_count, 10u);
  ASSERT_EQ(c.results.size(), 9u);
  ASSERT_EQ(c.pending.size(), 1u);
  EXPECT_EQ(c.pending[0], "s00009");
  const auto& s = c.results[7];
  EXPECT_EQ(s.name, "s00007");
  EXPECT_EQ(s.verdict, "FAIL");
  EXPECT_DOUBLE_EQ(s.figures.at("attitude_error_max_deg"), 9.5);
  EXPECT_TRUE(s.parameters.at("wind.steady_force_x").is_number);
  EXPECT_FALSE(s.parameters.at("fault.kind").is_number);
  EXPECT_EQ(s.fired_rules, std::vector<std::string>{"jet_health"});
}

TEST(CampaignReport, WritesPage) {
  TempDir t;
  writeCampaign(t.path);
  report::CampaignReportOptions o;
  o.campaign_dir = t.path.string();
  o.output_dir = (t.path / "out").string();
  const bool plots = gnuplotRuns();
  o.plots = plots;
  std::vector<std::string> progress;
  o.progress = [&](const std::string& m) { progress.push_back(m); };
  const auto r = report::writeCampaignReport(o);

  // 8 of 9 passed; Wilson 95 %: [0.5650, 0.9801] (hand-computed: centre 0.7726, half 0.2076).
  EXPECT_EQ(r.results, 9u);
  EXPECT_EQ(r.passed, 8u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.pending, 1u);
  EXPECT_NEAR(r.pass_interval.low, 0.5650, 1e-4);
  EXPECT_NEAR(r.pass_interval.high, 0.9801, 1e-4);
  // com_rmse_x = 0.001 .. 0.009: p50 0.005, p90 0.0082 (rank 7.2).
  const auto& rmse = r.figures.at("com_rmse_x");
  EXPECT_EQ(rmse.count, 9u);
  EXPECT_NEAR(rmse.p50, 0.005, 1e-12);
  EXPECT_NEAR(rmse.p90, 0.0082, 1e-12);
  // Fault kinds from fault.kind: imu_off (s00002, s00005, s00008), jet_flameout (s00001, s00004, s00007).
  EXPECT_EQ(r.fault_parameter, "fault.kind");
  ASSERT_EQ(r.fault_kinds.size(), 2u);
  EXPECT_EQ(r.fault_kinds[0].kind, "imu_off");
  EXPECT_EQ(r.fault_kinds[0].detected, 3u);
  EXPECT_EQ(r.fault_kinds[1].kind, "jet_flameout");
  EXPECT_EQ(r.fault_kinds[1].samples, 3u);
  EXPECT_EQ(r.fault_kinds[1].detected, 2u);  // s00004 undetected
  EXPECT_EQ(r.fault_kinds[1].latency.count, 2u);
  EXPECT_NEAR(r.fault_kinds[1].latency.max, 0.07, 1e-12);

  ASSERT_TRUE(fs::exists(r.html_file));
  const std::string html = read(r.html_file);
  EXPECT_NE(html.find("88.9 % (8 of 9)"), std::string::npos);
  EXPECT_NE(html.find("Wilson score"), std::string::npos);
  EXPECT_NE(html.find("56.5 % – 98.0 %"), std::string::npos);
  EXPECT_NE(html.find("1 pending"), std::string::npos);
  // detection_latency_s is in the 5 results whose fault was detected.
  EXPECT_NE(html.find("<td>detection_latency_s</td><td class=\"n\">5 of 9</td>"), std::string::npos);
  EXPECT_EQ(r.figures.at("detection_latency_s").count, 5u);
  // The worst attitude error is s00007's, first in its table, with its replay command.
  const std::size_t table = html.find("data-figure=\"attitude_error_max_deg\"");
  ASSERT_NE(table, std::string::npos);
  const std::size_t worst = html.find("<td>s00007</td>", table);
  ASSERT_NE(worst, std::string::npos);
  EXPECT_LT(worst, html.find("<td>s00006</td>", table));
  const std::string replay =
      "ironflight campaign run " + t.path.string() + "/campaign.yaml --out " + t.path.string() + " --replay s00007";
  EXPECT_NE(html.find(replay, worst), std::string::npos);
  EXPECT_NE(html.find("wind.steady_force_x: 7", worst), std::string::npos);
  EXPECT_NE(html.find("attitude error 9.5 deg &gt; 8 deg"), std::string::npos);  // escaped

  if (!plots) {
    GTEST_LOG_(INFO) << "gnuplot does not run here: the PNGs are not checked";
    return;
  }
  // Three figures: one histogram and one scatter each.
  ASSERT_EQ(r.png_files.size(), 6u);
  EXPECT_EQ(progress.size(), 6u);
  const std::string signature = "\x89PNG\r\n\x1a\n";
  for (const auto& png : r.png_files) {
    const std::string bytes = read(png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(0, 8), signature) << png;
  }
  EXPECT_TRUE(fs::exists(t.path / "out" / "hist_attitude_error_max_deg.png"));
  EXPECT_TRUE(fs::exists(t.path / "out" / "scatter_attitude_error_max_deg.png"));
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);
}

TEST(CampaignReport, DefaultOutputDirAndLowerIsWorse) {
  TempDir t;
  writeCampaign(t.path);
  report::CampaignReportOptions o;
  o.campaign_dir = t.path.string() + "/";
  o.plots = false;
  o.lower_is_worse = {"com_rmse_x"};
  o.worst_count = 2;
  const auto r = report::writeCampaignReport(o);
  EXPECT_EQ(r.html_file, (t.path / "report" / "report.html").string());
  EXPECT_TRUE(r.png_files.empty());
  const std::string html = read(r.html_file);
  const std::size_t table = html.find("data-figure=\"com_rmse_x\"");
  ASSERT_NE(table, std::string::npos);
  const std::string rows = html.substr(table, html.find("</table>", table) - table);
  EXPECT_NE(rows.find("<td>s00000</td>"), std::string::npos);
  EXPECT_NE(rows.find("<td>s00001</td>"), std::string::npos);
  EXPECT_EQ(rows.find("<td>s00002</td>"), std::string::npos);  // top 2 only
}

TEST(CampaignReport, Errors) {
  TempDir t;
  report::CampaignReportOptions o;
  o.plots = false;
  o.campaign_dir = (t.path / "nowhere").string();
  EXPECT_EQ(errorOf(o), "campaign directory '" + o.campaign_dir + "' does not exist");

  o.campaign_dir = t.path.string();
  EXPECT_NE(errorOf(o).find((t.path / "samples.yaml").string() + ": not found"), std::string::npos);

  writeCampaign(t.path, 0);
  EXPECT_EQ(errorOf(o), "campaign 'robustness_test' in " + t.path.string() +
                            " has no results yet: none of its 10 sample(s) has a samples/<name>/result.yaml");

  // A figure that is not a number, on line 6 of the result.
  writeCampaign(t.path, 2);
  const fs::path bad = t.path / "samples" / "s00001" / "result.yaml";
  write(bad,
        "index: 1\nname: s00001\nverdict: PASS\nreason: \"\"\nparameters: {seed: 1}\n"
        "figures: {com_rmse_x: fast}\n");
  EXPECT_EQ(errorOf(o), bad.string() + ":6: 'figures.com_rmse_x' must be a number");
  // A YAML syntax error, with its line.
  write(bad, "index: 1\nname: s00001\nverdict: [PASS\n");
  EXPECT_NE(errorOf(o).find(bad.string() + ":"), std::string::npos);
  // A verdict that is none of PASS, FAIL, ERROR.
  write(bad, "index: 1\nname: s00001\nverdict: OK\n");
  EXPECT_EQ(errorOf(o), bad.string() + ":3: verdict must be PASS, FAIL or ERROR (not 'OK')");
  // A result in the wrong sample's directory.
  write(bad, "index: 2\nname: s00001\nverdict: PASS\n");
  EXPECT_EQ(errorOf(o), bad.string() + ":1: index 2 but samples.yaml has sample 's00001' at index 1");
}
