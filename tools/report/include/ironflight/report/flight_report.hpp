// Flight report from a recording (a rosbag2 bag, tools/bag): plots and a
// self-contained HTML page. Every message is decoded with the run-time IDL
// reflection (framework::IdlRegistry), so the report reads any field of any
// recorded type without a hand-written decoder.
//
// Inputs (topics; any may be missing, the plot then says so):
//   /ground_truth/com   geometry_msgs/PoseStamped      measured CoM (pose.position)
//   /estimation/com     PoseStamped / PointStamped      estimated CoM, if recorded
//   /flight/reference   ironflight_msgs/FlightReference com_position, base_orientation, alpha
//   /ground_truth/base  nav_msgs/Odometry               measured base orientation
//   /estimation/base    nav_msgs/Odometry               estimated base orientation
//   /ground_truth/thrust, /estimation/thrust  ironflight_msgs/ThrustEstimate (thrust[4])
//   /safety/events      ironflight_msgs/SafetyEvent
//   /safety/status      ironflight_msgs/SafetyStatus    (action)
// Time axis: bag receive time (simulated time for lockstep recordings) minus
// the bag's starting time, in seconds.
// Outputs (in ReportOptions::output_dir): com.png, attitude.png, thrust.png,
// safety.png (gnuplot, pngcairo or png terminal), report.html with the images
// embedded as base64 data URIs and a summary table (FlightSummary).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "ironflight/report/gnuplot.hpp"

namespace ironflight::bag {
class BagReader;
}
namespace ironflight::framework {
class IdlRegistry;
}

namespace ironflight::report {

// Samples of a few named columns over time.
struct Series {
  std::string topic;  // where they came from
  std::vector<std::string> names;
  std::vector<double> t;                  // [s] since the bag start
  std::vector<std::vector<double>> rows;  // rows[i][column]
  // No sample: the topic was not recorded, or none of its messages decoded.
  bool empty() const { return t.empty(); }
};

struct SafetyEventRecord {
  double t = 0.0;  // [s] since the bag start
  std::string rule;
  double value = 0.0, threshold = 0.0;
  int action = 0;  // SafetyStatus ACTION_*
};

struct FlightData {
  double duration_s = 0.0;
  std::int64_t start_ns = 0;
  Series com_measured, com_estimated, com_reference;  // x, y, z [m]
  Series rpy_measured, rpy_estimated, rpy_reference;  // roll, pitch, yaw [rad]
  Series quat_measured, quat_reference;               // x, y, z, w
  Series thrust_measured, thrust_estimated;           // 4 jets [N]
  Series alpha;                                       // [-]
  Series safety_action;                               // SafetyStatus.action
  std::vector<SafetyEventRecord> events;
  std::vector<std::string> notes;  // missing topics, undecodable messages
};

// Reads and decodes the report's topics from a bag.
FlightData extractFlightData(bag::BagReader& reader, framework::IdlRegistry& idl);

struct FlightSummary {
  double duration_s = 0.0;
  bool has_com = false;
  double initial_com_z_m = 0.0;
  double max_com_z_m = 0.0;        // max altitude: highest ground-truth CoM z
  double max_height_gain_m = 0.0;  // max CoM z - initial CoM z
  double time_airborne_s = 0.0;    // time with CoM z > initial + airborne_margin
  bool has_attitude_error = false;
  double max_attitude_error_rad = 0.0;  // angle between measured and reference base orientation
  double max_attitude_error_time_s = 0.0;
  std::size_t safety_events = 0;
  int worst_action = 0;
};

// airborne_margin_m: 0.05 m above the initial CoM height counts as airborne.
FlightSummary summarize(const FlightData& data, double airborne_margin_m = 0.05);

// "NONE", "WARN", "HOLD", "LAND", "JETS_SHUTDOWN" (else the number).
std::string actionName(int action);
// Roll, pitch, yaw (ZYX) [rad] of a unit quaternion (x, y, z, w).
std::array<double, 3> rollPitchYaw(double x, double y, double z, double w);

struct ReportOptions {
  std::string bag_dir;
  std::string output_dir;  // empty: <bag_dir>_report
  std::string idl_root;    // empty: IdlRegistry::defaultRoot()
  std::string gnuplot = "gnuplot";
  double airborne_margin_m = 0.05;
  int width_px = 1200, height_px = 800;
};

struct ReportResult {
  std::string output_dir;
  std::string html_file;
  std::vector<std::string> png_files;
  FlightSummary summary;
  std::vector<std::string> notes;
};

// Reads the bag, runs gnuplot, writes the PNGs and report.html.
// Throws ReportError (bag errors included) naming what went wrong.
ReportResult writeFlightReport(const ReportOptions& options);

}  // namespace ironflight::report
