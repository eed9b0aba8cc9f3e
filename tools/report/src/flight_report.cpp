#include "ironflight/report/flight_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "ironflight/bag/bag.hpp"
#include "ironflight/config/markup.hpp"
#include "ironflight/framework/idl_reflection.hpp"

namespace ironflight::report {

namespace fs = std::filesystem;
using config::escapeMarkup;
using framework::DecodedValue;

namespace {

const char* kComMeasured = "/ground_truth/com";
const char* kComEstimated = "/estimation/com";
const char* kReference = "/flight/reference";
const char* kBaseMeasured = "/ground_truth/base";
const char* kBaseEstimated = "/estimation/base";
const char* kThrustMeasured = "/ground_truth/thrust";
const char* kThrustEstimated = "/estimation/thrust";
const char* kEvents = "/safety/events";
const char* kStatus = "/safety/status";

const DecodedValue* field(const DecodedValue& v, const std::string& path) {
  const DecodedValue* cur = &v;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string token = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (cur->kind != DecodedValue::Kind::Struct) return nullptr;
    const DecodedValue* next = nullptr;
    for (const auto& [name, value] : cur->fields)
      if (name == token) next = &value;
    if (!next) return nullptr;
    cur = next;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return cur;
}

double toNumber(const DecodedValue& v, const std::string& what) {
  if (v.kind != DecodedValue::Kind::Scalar) throw ReportError(what + " is not a number");
  if (v.text == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (v.text == ".inf") return std::numeric_limits<double>::infinity();
  if (v.text == "-.inf") return -std::numeric_limits<double>::infinity();
  if (v.text == "true") return 1.0;
  if (v.text == "false") return 0.0;
  return std::stod(v.text);
}

double number(const DecodedValue& v, const std::string& path) {
  const DecodedValue* f = field(v, path);
  if (!f) throw ReportError("no field '" + path + "'");
  return toNumber(*f, path);
}

std::vector<double> numbers(const DecodedValue& v, const std::string& path) {
  const DecodedValue* f = field(v, path);
  if (!f || f->kind != DecodedValue::Kind::List) throw ReportError("no array field '" + path + "'");
  std::vector<double> out;
  for (const auto& item : f->items) out.push_back(toNumber(item, path));
  return out;
}

std::string text(const DecodedValue& v, const std::string& path) {
  const DecodedValue* f = field(v, path);
  if (!f) throw ReportError("no field '" + path + "'");
  return f->text;
}

// The first of several paths that exists (position of a Pose/PoseStamped/PointStamped/Odometry).
std::string firstPath(const DecodedValue& v, const std::vector<std::string>& paths) {
  for (const auto& p : paths)
    if (field(v, p)) return p;
  return "";
}

std::array<double, 3> xyz(const DecodedValue& v, const std::string& path) {
  return {number(v, path + ".x"), number(v, path + ".y"), number(v, path + ".z")};
}

std::array<double, 4> quaternion(const DecodedValue& v, const std::string& path) {
  return {number(v, path + ".x"), number(v, path + ".y"), number(v, path + ".z"), number(v, path + ".w")};
}

void push(Series& s, double t, std::vector<double> row) {
  s.t.push_back(t);
  s.rows.push_back(std::move(row));
}

// Angle [rad] of the rotation between two unit quaternions (x, y, z, w).
double angleBetween(const std::vector<double>& a, const std::vector<double>& b) {
  double dot = 0, na = 0, nb = 0;
  for (int i = 0; i < 4; ++i) {
    dot += a[i] * b[i];
    na += a[i] * a[i];
    nb += b[i] * b[i];
  }
  if (na <= 0 || nb <= 0) return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::abs(dot) / std::sqrt(na * nb));
  return 2.0 * std::acos(c);
}

// ---- gnuplot ------------------------------------------------------------------

void writeData(const fs::path& file, const Series& s) {
  std::ofstream f(file);
  f << std::setprecision(10);
  f << "# t";
  for (const auto& n : s.names) f << " " << n;
  f << "\n";
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    f << s.t[i];
    for (double v : s.rows[i]) f << " " << v;
    f << "\n";
  }
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// 1, 2 or 5 times a power of ten, at least `raw` (tick spacing of small panels).
double niceStep(double raw) {
  if (!(raw > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

}  // namespace

std::string actionName(int a) {
  static const char* names[] = {"NONE", "WARN", "HOLD", "LAND", "JETS_SHUTDOWN"};
  return a >= 0 && a <= 4 ? names[a] : std::to_string(a);
}

std::array<double, 3> rollPitchYaw(double x, double y, double z, double w) {
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, pitch, yaw};
}

FlightData extractFlightData(bag::BagReader& reader, framework::IdlRegistry& idl) {
  FlightData d;
  d.start_ns = reader.metadata().starting_time_ns;
  d.duration_s = static_cast<double>(reader.metadata().duration_ns) * 1e-9;
  std::map<std::string, std::string> types;
  for (const auto& t : reader.topics()) types[t.name] = t.type;

  d.com_measured = {kComMeasured, {"x", "y", "z"}, {}, {}};
  d.com_estimated = {kComEstimated, {"x", "y", "z"}, {}, {}};
  d.com_reference = {kReference, {"x", "y", "z"}, {}, {}};
  d.rpy_measured = {kBaseMeasured, {"roll", "pitch", "yaw"}, {}, {}};
  d.rpy_estimated = {kBaseEstimated, {"roll", "pitch", "yaw"}, {}, {}};
  d.rpy_reference = {kReference, {"roll", "pitch", "yaw"}, {}, {}};
  d.quat_measured = {kBaseMeasured, {"x", "y", "z", "w"}, {}, {}};
  d.quat_reference = {kReference, {"x", "y", "z", "w"}, {}, {}};
  d.thrust_measured = {kThrustMeasured, {"jet0", "jet1", "jet2", "jet3"}, {}, {}};
  d.thrust_estimated = {kThrustEstimated, {"jet0", "jet1", "jet2", "jet3"}, {}, {}};
  d.alpha = {kReference, {"alpha"}, {}, {}};
  d.safety_action = {kStatus, {"action"}, {}, {}};

  const std::vector<std::string> wanted = {kComMeasured,    kComEstimated,    kReference, kBaseMeasured, kBaseEstimated,
                                           kThrustMeasured, kThrustEstimated, kEvents,    kStatus};
  std::vector<std::string> present;
  for (const auto& w : wanted) {
    if (types.count(w)) present.push_back(w);
    else if (w != kComEstimated) d.notes.push_back("topic " + w + " is not in the bag");
  }
  if (present.empty()) return d;
  reader.setFilter(present);
  std::map<std::string, std::size_t> failures;
  std::map<std::string, std::string> first_failure;
  std::map<std::string, std::string> position_path;
  bag::BagMessage m;
  while (reader.readNext(&m)) {
    const double t = static_cast<double>(m.timestamp_ns - d.start_ns) * 1e-9;
    const std::string& type = types[m.topic];
    try {
      const DecodedValue v = idl.decode(type, m.data);
      auto rpyRow = [](const std::array<double, 4>& q) {
        const auto r = rollPitchYaw(q[0], q[1], q[2], q[3]);
        return std::vector<double>{r[0], r[1], r[2]};
      };
      if (m.topic == kComMeasured || m.topic == kComEstimated) {
        std::string& path = position_path[m.topic];
        if (path.empty()) path = firstPath(v, {"pose.position", "pose.pose.position", "point", "position"});
        if (path.empty()) throw ReportError("type " + type + " has no position");
        const auto p = xyz(v, path);
        push(m.topic == kComMeasured ? d.com_measured : d.com_estimated, t, {p[0], p[1], p[2]});
      } else if (m.topic == kReference) {
        const auto p = xyz(v, "com_position");
        push(d.com_reference, t, {p[0], p[1], p[2]});
        const auto q = quaternion(v, "base_orientation");
        push(d.quat_reference, t, {q[0], q[1], q[2], q[3]});
        push(d.rpy_reference, t, rpyRow(q));
        push(d.alpha, t, {number(v, "alpha")});
      } else if (m.topic == kBaseMeasured || m.topic == kBaseEstimated) {
        const auto q = quaternion(v, "pose.pose.orientation");
        if (m.topic == kBaseMeasured) push(d.quat_measured, t, {q[0], q[1], q[2], q[3]});
        push(m.topic == kBaseMeasured ? d.rpy_measured : d.rpy_estimated, t, rpyRow(q));
      } else if (m.topic == kThrustMeasured || m.topic == kThrustEstimated) {
        push(m.topic == kThrustMeasured ? d.thrust_measured : d.thrust_estimated, t, numbers(v, "thrust"));
      } else if (m.topic == kEvents) {
        SafetyEventRecord e;
        e.t = t;
        e.rule = text(v, "rule");
        e.value = number(v, "value");
        e.threshold = number(v, "threshold");
        e.action = static_cast<int>(number(v, "action"));
        d.events.push_back(e);
      } else if (m.topic == kStatus) {
        push(d.safety_action, t, {number(v, "action")});
      }
    } catch (const std::exception& e) {
      if (failures[m.topic]++ == 0) first_failure[m.topic] = e.what();
    }
  }
  for (const auto& [topic, n] : failures)
    d.notes.push_back(std::to_string(n) + " message(s) on " + topic + " could not be decoded (" + first_failure[topic] +
                      ")");
  return d;
}

FlightSummary summarize(const FlightData& d, double margin) {
  FlightSummary s;
  s.duration_s = d.duration_s;
  if (!d.com_measured.empty()) {
    s.has_com = true;
    s.initial_com_z_m = d.com_measured.rows.front()[2];
    s.max_com_z_m = s.initial_com_z_m;
    for (std::size_t i = 0; i < d.com_measured.t.size(); ++i) {
      const double z = d.com_measured.rows[i][2];
      s.max_com_z_m = std::max(s.max_com_z_m, z);
      // A sample above the threshold counts until the next sample.
      if (z > s.initial_com_z_m + margin && i + 1 < d.com_measured.t.size())
        s.time_airborne_s += d.com_measured.t[i + 1] - d.com_measured.t[i];
    }
    s.max_height_gain_m = s.max_com_z_m - s.initial_com_z_m;
  }
  // Attitude error: each measured orientation against the latest reference
  // received at or before it (the reference is held between its samples).
  const Series& q = d.quat_measured;
  const Series& r = d.quat_reference;
  std::size_t j = 0;
  for (std::size_t i = 0; i < q.t.size() && !r.empty(); ++i) {
    while (j + 1 < r.t.size() && r.t[j + 1] <= q.t[i]) ++j;
    if (r.t[j] > q.t[i]) continue;  // no reference yet
    const double e = angleBetween(q.rows[i], r.rows[j]);
    if (std::isnan(e)) continue;
    if (!s.has_attitude_error || e > s.max_attitude_error_rad) {
      s.max_attitude_error_rad = e;
      s.max_attitude_error_time_s = q.t[i];
    }
    s.has_attitude_error = true;
  }
  s.safety_events = d.events.size();
  for (const auto& e : d.events) s.worst_action = std::max(s.worst_action, e.action);
  for (const auto& row : d.safety_action.rows) s.worst_action = std::max(s.worst_action, static_cast<int>(row[0]));
  return s;
}

ReportResult writeFlightReport(const ReportOptions& o) {
  ReportResult result;
  std::string bag_dir = o.bag_dir;
  while (bag_dir.size() > 1 && bag_dir.back() == '/') bag_dir.pop_back();
  std::unique_ptr<bag::BagReader> reader;
  try {
    reader = std::make_unique<bag::BagReader>(bag_dir);
  } catch (const bag::BagError& e) {
    throw ReportError(e.what());
  }
  result.output_dir = o.output_dir.empty() ? bag_dir + "_report" : o.output_dir;
  const fs::path out(result.output_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw ReportError("cannot create output directory '" + result.output_dir + "'");

  framework::IdlRegistry idl(o.idl_root.empty() ? framework::IdlRegistry::defaultRoot() : o.idl_root);
  const FlightData d = extractFlightData(*reader, idl);
  result.summary = summarize(d, o.airborne_margin_m);
  result.notes = d.notes;

  Plotter plot{out, o.gnuplot, "", o.width_px, o.height_px};
  auto data = [&](const std::string& name, const Series& s) {
    const fs::path p = out / (name + ".dat");
    writeData(p, s);
    return gnuplotQuoted(p.string());
  };
  const std::string xrange = "set xrange [0:" + fmt(std::max(d.duration_s, 1e-3), 6) + "]\n";

  // (a) CoM position vs reference.
  {
    std::ostringstream g;
    g << "set multiplot layout 3,1 title \"CoM position (measured /ground_truth/com, estimated, reference "
         "/flight/reference)\"\n"
      << xrange;
    const std::string m = d.com_measured.empty() ? "" : data("com_measured", d.com_measured);
    const std::string e = d.com_estimated.empty() ? "" : data("com_estimated", d.com_estimated);
    const std::string r = d.com_reference.empty() ? "" : data("com_reference", d.com_reference);
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      g << "set ylabel \"" << axes[k] << " [m]\"\n" << (k == 2 ? "set xlabel \"time [s]\"\n" : "unset xlabel\n");
      std::vector<std::string> parts;
      if (!m.empty()) parts.push_back(m + " using 1:" + std::to_string(k + 2) + " with lines lw 2 title \"measured\"");
      if (!e.empty()) parts.push_back(e + " using 1:" + std::to_string(k + 2) + " with lines title \"estimated\"");
      if (!r.empty())
        parts.push_back(r + " using 1:" + std::to_string(k + 2) + " with lines dt 2 lw 2 title \"reference\"");
      if (parts.empty()) {
        g << gnuplotNoData("no data: /ground_truth/com and /flight/reference are not in the bag");
      } else {
        g << "plot ";
        for (std::size_t i = 0; i < parts.size(); ++i) g << (i ? ", " : "") << parts[i];
        g << "\n";
      }
    }
    g << "unset multiplot\n";
    plot.draw("com", g.str());
  }
  // (b) Base orientation vs reference.
  {
    std::ostringstream g;
    g << "set multiplot layout 3,1 title \"Base orientation (measured /ground_truth/base, estimated "
         "/estimation/base, reference)\"\n"
      << xrange;
    const std::string m = d.rpy_measured.empty() ? "" : data("rpy_measured", d.rpy_measured);
    const std::string e = d.rpy_estimated.empty() ? "" : data("rpy_estimated", d.rpy_estimated);
    const std::string r = d.rpy_reference.empty() ? "" : data("rpy_reference", d.rpy_reference);
    const char* axes[] = {"roll", "pitch", "yaw"};
    for (int k = 0; k < 3; ++k) {
      g << "set ylabel \"" << axes[k] << " [deg]\"\n" << (k == 2 ? "set xlabel \"time [s]\"\n" : "unset xlabel\n");
      const std::string col = "($" + std::to_string(k + 2) + "*180/pi)";
      std::vector<std::string> parts;
      if (!m.empty()) parts.push_back(m + " using 1:" + col + " with lines lw 2 title \"measured\"");
      if (!e.empty()) parts.push_back(e + " using 1:" + col + " with lines title \"estimated\"");
      if (!r.empty()) parts.push_back(r + " using 1:" + col + " with lines dt 2 lw 2 title \"reference\"");
      if (parts.empty()) {
        g << gnuplotNoData("no data: /ground_truth/base, /estimation/base and /flight/reference are not in the bag");
      } else {
        g << "plot ";
        for (std::size_t i = 0; i < parts.size(); ++i) g << (i ? ", " : "") << parts[i];
        g << "\n";
      }
    }
    g << "unset multiplot\n";
    plot.draw("attitude", g.str());
  }
  // (c) Thrust per jet, alpha on the second axis.
  {
    std::ostringstream g;
    g << "set multiplot layout 2,2 title \"Jet thrust (estimated /estimation/thrust, measured "
         "/ground_truth/thrust) and alpha\"\n"
      << xrange << "set xlabel \"time [s]\"\nset ylabel \"thrust [N]\"\nset y2label \"alpha [-]\"\n"
      << "set y2range [0:1.05]\nset y2tics\nset ytics nomirror\nset key inside bottom right opaque\n"
      << "set xtics " << niceStep(d.duration_s / 4.0) << "\n";
    const std::string e = d.thrust_estimated.empty() ? "" : data("thrust_estimated", d.thrust_estimated);
    const std::string m = d.thrust_measured.empty() ? "" : data("thrust_measured", d.thrust_measured);
    const std::string a = d.alpha.empty() ? "" : data("alpha", d.alpha);
    const char* jets[] = {"left arm", "right arm", "left back", "right back"};
    for (int k = 0; k < 4; ++k) {
      g << "set title \"jet " << k << " (" << jets[k] << ")\"\n";
      std::vector<std::string> parts;
      if (!m.empty()) parts.push_back(m + " using 1:" + std::to_string(k + 2) + " with lines lw 2 title \"measured\"");
      if (!e.empty()) parts.push_back(e + " using 1:" + std::to_string(k + 2) + " with lines title \"estimated\"");
      if (!a.empty()) parts.push_back(a + " using 1:2 axes x1y2 with lines dt 2 title \"alpha\"");
      if (parts.empty()) {
        g << gnuplotNoData("no data: no thrust topic and no /flight/reference in the bag");
      } else {
        g << "plot ";
        for (std::size_t i = 0; i < parts.size(); ++i) g << (i ? ", " : "") << parts[i];
        g << "\n";
      }
    }
    g << "unset multiplot\n";
    plot.draw("thrust", g.str());
  }
  // (d) Safety: status action over time, events as points.
  {
    std::ostringstream g;
    g << "set title \"Safety (/safety/status action, /safety/events)\"\n"
      << xrange << "set xlabel \"time [s]\"\nset ylabel \"action\"\nset yrange [-0.5:4.5]\n"
      << "set ytics (\"NONE\" 0, \"WARN\" 1, \"HOLD\" 2, \"LAND\" 3, \"JETS_SHUTDOWN\" 4)\n";
    std::vector<std::string> parts;
    if (!d.safety_action.empty())
      parts.push_back(data("safety_status", d.safety_action) + " using 1:2 with steps lw 2 title \"status action\"");
    if (!d.events.empty()) {
      Series ev{kEvents, {"action"}, {}, {}};
      for (const auto& e : d.events) push(ev, e.t, {static_cast<double>(e.action)});
      parts.push_back(data("safety_events", ev) + " using 1:2 with points pt 7 ps 1.5 title \"events\"");
      int n = 0;
      for (const auto& e : d.events) {
        if (++n > 20) break;  // the list in report.html has them all
        g << "set label " << n + 1 << " " << gnuplotQuoted(e.rule) << " at " << e.t << "," << e.action + 0.25
          << " rotate by 30 font \",8\"\n";
      }
    }
    if (parts.empty()) {
      g << gnuplotNoData("no data: /safety/status and /safety/events are not in the bag");
    } else {
      g << "plot ";
      for (std::size_t i = 0; i < parts.size(); ++i) g << (i ? ", " : "") << parts[i];
      g << "\n";
    }
    plot.draw("safety", g.str());
  }

  // report.html
  const FlightSummary& s = result.summary;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Flight report: " << escapeMarkup(bag_dir)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
       "td,th{border:1px solid #999;padding:4px 8px;text-align:left}img{max-width:100%}</style></head><body>\n";
  h << "<h1>Flight report</h1>\n<p>Bag: <code>" << escapeMarkup(bag_dir) << "</code>, "
    << reader->metadata().message_count << " messages on " << reader->topics().size() << " topics.</p>\n";
  h << "<h2>Summary</h2>\n<table id=\"summary\">\n";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << escapeMarkup(k) << "</th><td>" << escapeMarkup(v) << "</td></tr>\n";
  };
  row("duration", fmt(s.duration_s) + " s");
  if (s.has_com) {
    row("max altitude (CoM z)", fmt(s.max_com_z_m) + " m");
    row("initial CoM z", fmt(s.initial_com_z_m) + " m");
    row("max height gain", fmt(s.max_height_gain_m) + " m");
    row("time airborne (CoM z > initial + " + fmt(o.airborne_margin_m, 2) + " m)", fmt(s.time_airborne_s) + " s");
  } else {
    row("max altitude (CoM z)", "n/a (no /ground_truth/com)");
    row("time airborne", "n/a (no /ground_truth/com)");
  }
  if (s.has_attitude_error)
    row("max attitude error vs reference", fmt(s.max_attitude_error_rad, 4) + " rad (" +
                                               fmt(s.max_attitude_error_rad * 57.29577951308232, 2) +
                                               " deg) at t = " + fmt(s.max_attitude_error_time_s) + " s");
  else row("max attitude error vs reference", "n/a (needs /ground_truth/base and /flight/reference)");
  row("safety events", std::to_string(s.safety_events));
  row("most severe safety action", actionName(s.worst_action));
  h << "</table>\n";
  if (!d.notes.empty()) {
    h << "<h2>Notes</h2>\n<ul>\n";
    for (const auto& n : d.notes) h << "<li>" << escapeMarkup(n) << "</li>\n";
    h << "</ul>\n";
  }
  h << "<h2>Safety events</h2>\n";
  if (d.events.empty()) {
    h << "<p>No safety events recorded.</p>\n";
  } else {
    h << "<table id=\"events\"><tr><th>t [s]</th><th>rule</th><th>value</th><th>threshold</th><th>action</th></tr>\n";
    for (const auto& e : d.events)
      h << "<tr><td>" << fmt(e.t) << "</td><td>" << escapeMarkup(e.rule) << "</td><td>" << e.value << "</td><td>"
        << e.threshold << "</td><td>" << actionName(e.action) << "</td></tr>\n";
    h << "</table>\n";
  }
  const std::pair<const char*, const char*> figures[] = {{"com", "CoM position vs reference"},
                                                         {"attitude", "Base orientation vs reference"},
                                                         {"thrust", "Jet thrust and alpha"},
                                                         {"safety", "Safety"}};
  for (const auto& [name, title] : figures) {
    const fs::path png = out / (std::string(name) + ".png");
    const std::string uri = pngDataUri(png);
    result.png_files.push_back(png.string());
    h << "<h2>" << title << "</h2>\n<img alt=\"" << name << "\" src=\"" << uri << "\">\n";
  }
  result.html_file = writeReportHtml(out, h.str());
  return result;
}

}  // namespace ironflight::report
