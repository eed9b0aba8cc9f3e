#include "ironflight/report/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "ironflight/config/markup.hpp"
#include "ironflight/config/yaml_reader.hpp"

namespace ironflight::report {

namespace fs = std::filesystem;
using campaign::FigureSummary;
using config::escapeMarkup;
using Reader = config::YamlReader<ReportError>;

namespace {

ParameterValue parameterValue(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) r.fail(n, "parameter '" + key + "' must be a number or a string");
  ParameterValue v;
  v.text = n.as<std::string>();
  // Only plain scalars can be numbers; "17" (quoted) stays a string.
  if (n.Tag() != "!") {
    try {
      v.number = n.as<double>();
      v.is_number = std::isfinite(v.number);
    } catch (const YAML::Exception&) {}
  }
  return v;
}

std::map<std::string, ParameterValue> parameters(const Reader& r, const YAML::Node& parent) {
  std::map<std::string, ParameterValue> out;
  const YAML::Node n = parent["parameters"];
  if (!n || n.IsNull()) return out;
  if (!n.IsMap()) r.fail(n, "'parameters' must be a mapping (a flat map of numbers or strings)");
  for (const auto& kv : n) {
    const std::string key = r.scalar(kv.first, "parameter name");
    out[key] = parameterValue(r, kv.second, key);
  }
  return out;
}

SampleResult readResult(const fs::path& file, std::size_t index, const std::string& name) {
  const Reader r{file.string()};
  const YAML::Node root = r.load();
  if (!root.IsMap()) r.fail(root, "a result must be a mapping (index, name, verdict, figures, ...)");
  r.allowOnly(root, "a result",
              {"index", "name", "verdict", "reason", "parameters", "figures", "fired_rules", "wall_time_s", "replay",
               "recording", "summary"});
  SampleResult s;
  s.file = file.string();
  const YAML::Node idx = r.need(root, "index", "a result");
  s.index = r.as<std::size_t>(idx, "index", "a non-negative integer");
  if (s.index != index)
    r.fail(idx, "index " + std::to_string(s.index) + " but samples.yaml has sample '" + name + "' at index " +
                    std::to_string(index));
  s.name = r.str(root, "name", "a result", true);
  if (s.name != name) r.fail(root["name"], "name '" + s.name + "' but the directory is the sample '" + name + "'");
  s.verdict = r.str(root, "verdict", "a result", true);
  if (s.verdict != "PASS" && s.verdict != "FAIL" && s.verdict != "ERROR")
    r.fail(root["verdict"], "verdict must be PASS, FAIL or ERROR (not '" + s.verdict + "')");
  s.reason = r.str(root, "reason", "a result", false);
  s.parameters = parameters(r, root);
  const YAML::Node figures = root["figures"];
  if (figures && !figures.IsNull()) {
    if (!figures.IsMap()) r.fail(figures, "'figures' must be a mapping of numbers");
    for (const auto& kv : figures) {
      const std::string key = r.scalar(kv.first, "figure name");
      s.figures[key] = r.number(kv.second, "figures." + key);
    }
  }
  s.fired_rules = r.list(root, "fired_rules");
  s.wall_time_s = r.num(root, "wall_time_s", 0.0);
  s.replay = r.str(root, "replay", "a result", false);
  s.recording = r.str(root, "recording", "a result", false);
  s.summary = r.str(root, "summary", "a result", false);
  return s;
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

std::string percent(double fraction) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * fraction << " %";
  return s.str();
}

// A file name made of the figure's or parameter's name.
std::string fileName(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return out;
}

bool isNoFault(const std::string& kind) { return kind.empty() || kind == "none" || kind == "nominal"; }

std::string pickFaultParameter(const CampaignResults& c) {
  std::set<std::string> names;
  for (const auto& s : c.results)
    for (const auto& [k, v] : s.parameters) names.insert(k);
  for (const char* exact : {"fault", "fault_kind"})
    if (names.count(exact)) return exact;
  for (const auto& n : names) {
    const std::string tail = "kind";
    if (n.rfind("fault", 0) == 0 && n.size() >= tail.size() &&
        n.compare(n.size() - tail.size(), tail.size(), tail) == 0)
      return n;
  }
  return "";
}

// A parameter that takes more than one value over the results.
struct VariedParameter {
  std::string name;
  bool numeric = true;                  // every value a number: plotted as is
  std::vector<std::string> categories;  // else: the distinct texts, plotted at 0, 1, 2 ...
  double x(const ParameterValue& v) const {
    if (numeric) return v.number;
    const auto it = std::find(categories.begin(), categories.end(), v.text);
    return static_cast<double>(it - categories.begin());
  }
};

std::vector<VariedParameter> variedParameters(const CampaignResults& c) {
  std::map<std::string, std::set<std::string>> texts;
  std::map<std::string, bool> numeric;
  for (const auto& s : c.results)
    for (const auto& [k, v] : s.parameters) {
      texts[k].insert(v.text);
      auto it = numeric.emplace(k, true).first;
      it->second = it->second && v.is_number;
    }
  std::vector<VariedParameter> out;
  for (const auto& [k, values] : texts) {
    if (values.size() < 2) continue;
    VariedParameter p;
    p.name = k;
    p.numeric = numeric[k];
    if (!p.numeric) p.categories.assign(values.begin(), values.end());
    out.push_back(p);
  }
  return out;
}

std::string parameterList(const SampleResult& s) {
  std::string out;
  for (const auto& [k, v] : s.parameters) out += (out.empty() ? "" : ", ") + k + ": " + v.text;
  return out;
}

int verdictCode(const std::string& v) { return v == "PASS" ? 0 : v == "FAIL" ? 1 : 2; }

// Histogram bins: ceil(sqrt(n)) between 5 and 40, over [min, max].
std::string histogramData(const fs::path& file, const std::vector<double>& values, const FigureSummary& s) {
  const std::size_t bins =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(s.count)))), 5, 40);
  const double span = s.max - s.min;
  const double width = span > 0 ? span / static_cast<double>(bins) : std::max(std::abs(s.min) * 0.1, 1e-9);
  std::vector<std::size_t> counts(span > 0 ? bins : 1, 0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    std::size_t b = span > 0 ? static_cast<std::size_t>((v - s.min) / width) : 0;
    counts[std::min(b, counts.size() - 1)]++;  // the maximum falls in the last bin
  }
  std::ofstream f(file);
  f << std::setprecision(12) << "# bin_centre count\n";
  for (std::size_t b = 0; b < counts.size(); ++b)
    f << (span > 0 ? s.min + (static_cast<double>(b) + 0.5) * width : s.min) << " " << counts[b] << "\n";
  std::ostringstream g;
  g << "set boxwidth " << std::setprecision(12) << width * 0.9 << " absolute\n";
  return g.str();
}

}  // namespace

CampaignResults readCampaignResults(const std::string& dir_in) {
  std::string dir = dir_in;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw ReportError("campaign directory '" + dir + "' does not exist");
  if (!fs::is_directory(dir, ec)) throw ReportError("'" + dir + "' is not a directory (expected a campaign directory)");
  const fs::path table = fs::path(dir) / "samples.yaml";
  if (!fs::exists(table, ec))
    throw ReportError(table.string() +
                      ": not found; a campaign directory has the samples.yaml that 'ironflight campaign run' writes");
  CampaignResults c;
  c.dir = dir;
  const Reader r{table.string()};
  const YAML::Node root = r.load();
  if (!root.IsMap()) r.fail(root, "samples.yaml must be a mapping (campaign, samples)");
  c.name = r.str(root, "campaign", "samples.yaml", true);
  const YAML::Node samples = r.need(root, "samples", "samples.yaml");
  if (!samples.IsSequence()) r.fail(samples, "'samples' must be a list");
  std::set<std::string> names;
  for (const auto& entry : samples) {
    if (!entry.IsMap()) r.fail(entry, "each sample must be a mapping (index, name, parameters)");
    const std::size_t index = r.as<std::size_t>(r.need(entry, "index", "a sample"), "index", "a non-negative integer");
    const std::string name = r.str(entry, "name", "a sample", true);
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      r.fail(entry["name"], "sample name '" + name + "' is not a directory name");
    if (!names.insert(name).second) r.fail(entry["name"], "sample name '" + name + "' appears twice");
    ++c.sample_count;
    const fs::path result = fs::path(dir) / "samples" / name / "result.yaml";
    if (fs::exists(result, ec)) c.results.push_back(readResult(result, index, name));
    else c.pending.push_back(name);
  }
  std::sort(c.results.begin(), c.results.end(),
            [](const SampleResult& a, const SampleResult& b) { return a.index < b.index; });
  return c;
}

CampaignReportResult writeCampaignReport(const CampaignReportOptions& o) {
  const CampaignResults c = readCampaignResults(o.campaign_dir);
  if (c.results.empty())
    throw ReportError("campaign '" + c.name + "' in " + c.dir + " has no results yet: none of its " +
                      std::to_string(c.sample_count) + " sample(s) has a samples/<name>/result.yaml");
  CampaignReportResult result;
  result.output_dir = o.output_dir.empty() ? (fs::path(c.dir) / "report").string() : o.output_dir;
  const fs::path out(result.output_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw ReportError("cannot create output directory '" + result.output_dir + "'");

  // ---- statistics
  result.results = c.results.size();
  result.pending = c.pending.size();
  for (const auto& s : c.results) {
    if (s.verdict == "PASS") ++result.passed;
    else if (s.verdict == "FAIL") ++result.failed;
    else ++result.errors;
  }
  result.pass_interval = campaign::wilsonInterval(result.passed, result.results);
  std::map<std::string, std::vector<double>> values;  // figure -> value per result (NaN where missing)
  for (const auto& s : c.results)
    for (const auto& [k, v] : s.figures) values.emplace(k, std::vector<double>());
  std::map<std::string, std::size_t> without;  // figure -> results that do not have it
  for (auto& [k, vs] : values) {
    std::vector<double> present;
    for (const auto& s : c.results) {
      const auto it = s.figures.find(k);
      vs.push_back(it == s.figures.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
      if (it != s.figures.end()) present.push_back(it->second);
    }
    without[k] = c.results.size() - present.size();
    result.figures[k] = campaign::summarizeFigure(present);
  }
  result.fault_parameter = o.fault_parameter.empty() ? pickFaultParameter(c) : o.fault_parameter;
  if (!result.fault_parameter.empty()) {
    std::map<std::string, std::vector<const SampleResult*>> by_kind;
    for (const auto& s : c.results) {
      const auto it = s.parameters.find(result.fault_parameter);
      if (it != s.parameters.end() && !isNoFault(it->second.text)) by_kind[it->second.text].push_back(&s);
    }
    for (const auto& [kind, samples] : by_kind) {
      FaultKindStats k;
      k.kind = kind;
      k.samples = samples.size();
      std::vector<double> latencies;
      for (const SampleResult* s : samples) {
        if (!s->fired_rules.empty()) ++k.detected;
        if (s->verdict == "PASS") ++k.passed;
        const auto it = s->figures.find(o.latency_figure);
        if (it != s->figures.end()) latencies.push_back(it->second);
      }
      k.detection_interval = campaign::wilsonInterval(k.detected, k.samples);
      k.latency = campaign::summarizeFigure(latencies);
      result.fault_kinds.push_back(k);
    }
  }

  // ---- plots
  const std::vector<VariedParameter> varied = variedParameters(c);
  std::map<std::string, std::string> histogram_png, scatter_png;
  if (o.plots) {
    Plotter plot{out, o.gnuplot, "", o.width_px, o.height_px};
    std::size_t done = 0;
    const std::size_t total = values.size() * (varied.empty() ? 1 : 2);
    auto progress = [&](const std::string& what) {
      if (o.progress) o.progress("plot " + std::to_string(++done) + "/" + std::to_string(total) + ": " + what);
    };
    for (const auto& [figure, vs] : values) {
      const FigureSummary& s = result.figures[figure];
      const std::string base = fileName(figure);
      progress("histogram of " + figure);
      {
        std::ostringstream g;
        g << "set title " << gnuplotQuoted("Histogram of " + figure + " (" + std::to_string(s.count) + " samples)")
          << "\nset xlabel " << gnuplotQuoted(figure) << "\nset ylabel \"samples\"\nunset key\n";
        if (s.count == 0) {
          g << gnuplotNoData("no finite value of " + figure);
        } else {
          const fs::path data = out / ("hist_" + base + ".dat");
          g << histogramData(data, vs, s) << "set style fill solid 0.6 border -1\nset yrange [0:*]\n"
            << "plot " << gnuplotQuoted(data.string()) << " using 1:2 with boxes notitle\n";
        }
        histogram_png[figure] = plot.draw("hist_" + base, g.str()).string();
      }
      if (varied.empty()) continue;
      progress("scatter of " + figure);
      {
        // Columns: verdict code (0 PASS, 1 FAIL, 2 ERROR), the figure, then one x per varied parameter.
        const fs::path data = out / ("scatter_" + base + ".dat");
        std::ofstream f(data);
        f << std::setprecision(12) << "# verdict " << figure;
        for (const auto& p : varied) f << " " << p.name;
        f << "\n";
        for (std::size_t i = 0; i < c.results.size(); ++i) {
          const SampleResult& r = c.results[i];
          f << verdictCode(r.verdict) << " " << (std::isfinite(vs[i]) ? num(vs[i]) : "NaN");
          for (const auto& p : varied) {
            const auto it = r.parameters.find(p.name);
            f << " " << (it == r.parameters.end() ? "NaN" : num(p.x(it->second)));
          }
          f << "\n";
        }
        f.close();
        const std::size_t n = varied.size();
        const std::size_t cols = n <= 1 ? 1 : n <= 4 ? 2 : 3;
        const std::size_t rows = (n + cols - 1) / cols;
        std::ostringstream g;
        g << "set multiplot layout " << rows << "," << cols << " title "
          << gnuplotQuoted(figure + " against each varied parameter") << "\nset ylabel " << gnuplotQuoted(figure)
          << "\nset key inside top right opaque\n";
        const std::string file = gnuplotQuoted(data.string());
        for (std::size_t k = 0; k < n; ++k) {
          const VariedParameter& p = varied[k];
          const std::string x = std::to_string(k + 3);
          g << "set xlabel " << gnuplotQuoted(p.name) << "\n";
          if (p.numeric) {
            g << "set xtics autofreq\nset autoscale x\n";
          } else {
            g << "set xrange [-0.5:" << static_cast<double>(p.categories.size()) - 0.5 << "]\nset xtics (";
            for (std::size_t j = 0; j < p.categories.size(); ++j)
              g << (j ? ", " : "") << gnuplotQuoted(p.categories[j]) << " " << j;
            g << ") rotate by 30 right\n";
          }
          g << "plot " << file << " using " << x << ":($1==0?$2:NaN) with points pt 7 ps 0.8 lc rgb \"#2e8b57\" "
            << "title \"PASS\", " << file << " using " << x << ":($1==1?$2:NaN) with points pt 5 ps 0.9 "
            << "lc rgb \"#d62728\" title \"FAIL\", " << file << " using " << x
            << ":($1==2?$2:NaN) with points pt 9 ps 0.9 lc rgb \"black\" title \"ERROR\"\n"
            << "unset key\n";  // the first panel's key names the colours of all
        }
        g << "unset multiplot\n";
        Plotter wide = plot;  // one panel per parameter: a taller page for many
        wide.height = static_cast<int>(o.height_px * std::max<std::size_t>(1, rows) / std::min<std::size_t>(rows, 2));
        scatter_png[figure] = wide.draw("scatter_" + base, g.str()).string();
        plot.terminal = wide.terminal;
      }
    }
  }

  // ---- report.html
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Campaign report: " << escapeMarkup(c.name)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin-bottom:1em}"
       "td,th{border:1px solid #999;padding:4px 8px;text-align:left}td.n{text-align:right}img{max-width:100%}"
       "code{white-space:pre-wrap}</style></head><body>\n";
  h << "<h1>Campaign report: " << escapeMarkup(c.name) << "</h1>\n<p>Directory: <code>" << escapeMarkup(c.dir)
    << "</code>. " << result.results << " of " << c.sample_count << " samples have a result";
  if (!c.pending.empty()) h << " (" << c.pending.size() << " pending: statistics cover the finished samples only)";
  h << ".</p>\n";

  h << "<h2>Pass rate</h2>\n<table id=\"pass_rate\">\n";
  h << "<tr><th>pass rate</th><td id=\"pass_rate_value\">"
    << percent(static_cast<double>(result.passed) / result.results) << " (" << result.passed << " of " << result.results
    << ")</td></tr>\n";
  h << "<tr><th>95 % confidence interval (Wilson score)</th><td>" << percent(result.pass_interval.low) << " – "
    << percent(result.pass_interval.high) << "</td></tr>\n";
  h << "<tr><th>FAIL</th><td>" << result.failed << "</td></tr>\n<tr><th>ERROR</th><td>" << result.errors
    << "</td></tr>\n</table>\n";
  h << "<p>PASS: the mission summary's result is OK and, in fault samples, the expected rule fired. The interval is "
       "the Wilson score interval at z = 1.96; ERROR samples count as not passed.</p>\n";

  h << "<h2>Figures</h2>\n";
  if (values.empty()) {
    h << "<p>No result has figures.</p>\n";
  } else {
    h << "<table id=\"figures\"><tr><th>figure</th><th>count</th><th>mean</th><th>std</th><th>min</th><th>p50</th>"
         "<th>p90</th><th>p99</th><th>max</th></tr>\n";
    for (const auto& [figure, s] : result.figures) {
      h << "<tr><td>" << escapeMarkup(figure) << "</td><td class=\"n\">" << s.count;
      if (without[figure]) h << " of " << c.results.size();
      if (s.non_finite) h << " (" << s.non_finite << " non-finite left out)";
      h << "</td>";
      for (double v : {s.mean, s.std, s.min, s.p50, s.p90, s.p99, s.max})
        h << "<td class=\"n\">" << (s.count ? num(v) : "–") << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n<p>count: results with a finite value of the figure (k of n: only k of the n results have it); "
         "std: sample standard deviation (n − 1); "
         "percentiles: linear interpolation between closest ranks (rank (n − 1)·p/100, numpy's default).</p>\n";
  }

  if (!result.fault_kinds.empty()) {
    h << "<h2>Faults</h2>\n<p>Fault kind: parameter <code>" << escapeMarkup(result.fault_parameter)
      << "</code>; detected: at least one supervisor rule fired; latency: figure <code>"
      << escapeMarkup(o.latency_figure) << "</code>.</p>\n";
    h << "<table id=\"faults\"><tr><th>fault kind</th><th>samples</th><th>detected</th><th>detection rate (95 % "
         "Wilson)</th><th>passed</th><th>latency n</th><th>p50</th><th>p90</th><th>p99</th><th>max</th></tr>\n";
    for (const auto& k : result.fault_kinds) {
      h << "<tr><td>" << escapeMarkup(k.kind) << "</td><td class=\"n\">" << k.samples << "</td><td class=\"n\">"
        << k.detected << "</td><td>" << percent(static_cast<double>(k.detected) / k.samples) << " ("
        << percent(k.detection_interval.low) << " – " << percent(k.detection_interval.high) << ")</td><td class=\"n\">"
        << k.passed << "</td><td class=\"n\">" << k.latency.count << "</td>";
      for (double v : {k.latency.p50, k.latency.p90, k.latency.p99, k.latency.max})
        h << "<td class=\"n\">" << (k.latency.count ? num(v) : "–") << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n";
  }

  h << "<h2>Worst samples</h2>\n";
  for (const auto& [figure, vs] : values) {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < vs.size(); ++i)
      if (std::isfinite(vs[i])) order.push_back(i);
    const bool lower = o.lower_is_worse.count(figure) > 0;
    const std::vector<double>& v = vs;  // a structured binding cannot be captured in C++17
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return lower ? v[a] < v[b] : v[a] > v[b]; });
    if (order.size() > o.worst_count) order.resize(o.worst_count);
    if (order.empty()) continue;
    h << "<h3>" << escapeMarkup(figure) << " (" << (lower ? "lowest" : "highest") << ")</h3>\n<table class=\"worst\" "
      << "data-figure=\"" << escapeMarkup(figure) << "\"><tr><th>#</th><th>sample</th><th>value</th><th>verdict</th>"
      << "<th>parameters</th><th>replay</th></tr>\n";
    for (std::size_t rank = 0; rank < order.size(); ++rank) {
      const SampleResult& s = c.results[order[rank]];
      h << "<tr><td class=\"n\">" << rank + 1 << "</td><td>" << escapeMarkup(s.name) << "</td><td class=\"n\">"
        << num(vs[order[rank]]) << "</td><td>" << escapeMarkup(s.verdict) << "</td><td>"
        << escapeMarkup(parameterList(s)) << "</td><td><code>" << escapeMarkup(s.replay) << "</code></td></tr>\n";
    }
    h << "</table>\n";
  }

  std::vector<const SampleResult*> not_passed;
  for (const auto& s : c.results)
    if (s.verdict != "PASS") not_passed.push_back(&s);
  if (!not_passed.empty()) {
    h << "<h2>Failed samples</h2>\n<table id=\"failed\"><tr><th>sample</th><th>verdict</th><th>reason</th>"
         "<th>fired rules</th><th>recording</th><th>replay</th></tr>\n";
    for (const SampleResult* s : not_passed) {
      std::string rules;
      for (const auto& r : s->fired_rules) rules += (rules.empty() ? "" : ", ") + r;
      h << "<tr><td>" << escapeMarkup(s->name) << "</td><td>" << escapeMarkup(s->verdict) << "</td><td>"
        << escapeMarkup(s->reason) << "</td><td>" << escapeMarkup(rules) << "</td><td><code>"
        << escapeMarkup(s->recording) << "</code></td><td><code>" << escapeMarkup(s->replay) << "</code></td></tr>\n";
    }
    h << "</table>\n";
  }

  if (o.plots) {
    h << "<h2>Plots</h2>\n";
    if (varied.empty()) h << "<p>No parameter varies over the samples: no scatter plot.</p>\n";
    else {
      h << "<p>Varied parameters:";
      for (const auto& p : varied)
        h << " <code>" << escapeMarkup(p.name) << "</code>" << (p.numeric ? "" : " (categories)");
      h << ".</p>\n";
    }
    for (const auto& [figure, vs] : values) {
      h << "<h3>" << escapeMarkup(figure) << "</h3>\n";
      for (const auto* pngs : {&histogram_png, &scatter_png}) {
        const auto it = pngs->find(figure);
        if (it == pngs->end()) continue;
        result.png_files.push_back(it->second);
        h << "<img alt=\"" << escapeMarkup(fs::path(it->second).stem().string()) << "\" src=\""
          << pngDataUri(it->second) << "\">\n";
      }
    }
  }
  result.html_file = writeReportHtml(out, h.str());
  return result;
}

}  // namespace ironflight::report
