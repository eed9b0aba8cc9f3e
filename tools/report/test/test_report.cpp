// Flight report from a synthetic bag written with the bag writer: messages
// serialized by the generated PubSubTypes, decoded by the report through the
// IDL reflection. Checks the PNGs, the embedded images and the summary figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "ironflight/bag/bag.hpp"
#include "ironflight/report/flight_report.hpp"
#include "ironflight_msgs/msg/FlightReferencePubSubTypes.h"
#include "ironflight_msgs/msg/SafetyEventPubSubTypes.h"
#include "ironflight_msgs/msg/SafetyStatusPubSubTypes.h"
#include "ironflight_msgs/msg/ThrustEstimatePubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"

using namespace ironflight;
namespace fs = std::filesystem;

namespace {

template <class PubSubT>
std::vector<std::uint8_t> cdr(const typename PubSubT::type& message) {
  PubSubT type;
  auto copy = message;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&copy)());
  EXPECT_TRUE(type.serialize(&copy, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

bag::TopicMetadata topic(const std::string& name, const std::string& type) {
  return {name, type, "cdr", bag::offeredQosToYaml({bag::OfferedQos{}})};
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string fixed(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

struct TempDir {
  static int next() {
    static int n = 0;
    return n++;
  }
  fs::path path =
      fs::temp_directory_path() / ("ironflight_test_report_" + std::to_string(getpid()) + "_" + std::to_string(next()));
  TempDir() { fs::remove_all(path); }
  // IRONFLIGHT_KEEP_TEST_OUTPUT=1 keeps the bags and reports for a look.
  ~TempDir() {
    if (!std::getenv("IRONFLIGHT_KEEP_TEST_OUTPUT")) fs::remove_all(path);
  }
};

// A 4 s flight at 100 Hz: CoM rises from 0.6 m to 1.4 m between t = 1 and 2 s,
// holds, comes back down between 3 and 3.5 s; the base rolls by up to 0.2 rad
// around t = 2.5 s while the reference stays level; one safety event.
struct Synthetic {
  std::int64_t t0 = 1700000000LL * 1000000000LL;
  std::vector<double> t, z, roll;
  double expected_airborne = 0, expected_max_z = 0, expected_max_roll = 0;

  double zAt(double s) const {
    if (s < 1.0) return 0.6;
    if (s < 2.0) return 0.6 + 0.8 * (s - 1.0);
    if (s < 3.0) return 1.4;
    if (s < 3.5) return 1.4 - 1.6 * (s - 3.0);
    return 0.6;
  }
  double rollAt(double s) const { return 0.2 * std::exp(-std::pow((s - 2.5) / 0.1, 2)); }

  void write(const std::string& dir) {
    bag::BagWriter w(dir);
    w.createTopic(topic("/ground_truth/com", "geometry_msgs/msg/PoseStamped"));
    w.createTopic(topic("/ground_truth/base", "nav_msgs/msg/Odometry"));
    w.createTopic(topic("/flight/reference", "ironflight_msgs/msg/FlightReference"));
    w.createTopic(topic("/estimation/thrust", "ironflight_msgs/msg/ThrustEstimate"));
    w.createTopic(topic("/safety/events", "ironflight_msgs/msg/SafetyEvent"));
    w.createTopic(topic("/safety/status", "ironflight_msgs/msg/SafetyStatus"));
    for (int i = 0; i <= 400; ++i) {
      const double s = i * 0.01;
      const std::int64_t ns = t0 + static_cast<std::int64_t>(i) * 10000000LL;
      t.push_back(s);
      z.push_back(zAt(s));
      roll.push_back(rollAt(s));

      geometry_msgs::msg::PoseStamped com;
      com.pose().position().x(0.01 * s);
      com.pose().position().z(z.back());
      w.write("/ground_truth/com", ns, cdr<geometry_msgs::msg::PoseStampedPubSubType>(com));

      nav_msgs::msg::Odometry base;
      base.pose().pose().orientation().x(std::sin(roll.back() / 2));
      base.pose().pose().orientation().w(std::cos(roll.back() / 2));
      w.write("/ground_truth/base", ns + 1, cdr<nav_msgs::msg::OdometryPubSubType>(base));

      if (i % 2 == 0) {  // 50 Hz, sent just before the measurement it applies to
        ironflight_msgs::msg::FlightReference ref;
        ref.com_position().z(zAt(s));
        ref.base_orientation().w(1.0);
        ref.alpha(std::min(1.0, s / 1.5));
        w.write("/flight/reference", ns - 1, cdr<ironflight_msgs::msg::FlightReferencePubSubType>(ref));

        ironflight_msgs::msg::ThrustEstimate thrust;
        for (int j = 0; j < 4; ++j) thrust.thrust()[j] = 40.0 + 10.0 * j + 50.0 * std::min(1.0, s / 1.5);
        w.write("/estimation/thrust", ns, cdr<ironflight_msgs::msg::ThrustEstimatePubSubType>(thrust));

        ironflight_msgs::msg::SafetyStatus status;
        status.armed(true);
        status.action(s >= 2.5 ? 1 : 0);
        w.write("/safety/status", ns, cdr<ironflight_msgs::msg::SafetyStatusPubSubType>(status));
      }
      if (i == 250) {
        ironflight_msgs::msg::SafetyEvent ev;
        ev.rule("attitude_limit");
        ev.value(0.2);
        ev.threshold(0.15);
        ev.action(1);
        w.write("/safety/events", ns + 2, cdr<ironflight_msgs::msg::SafetyEventPubSubType>(ev));
      }
    }
    w.close();
    // The figures the report must find, from the samples themselves.
    expected_max_z = *std::max_element(z.begin(), z.end());
    for (std::size_t i = 0; i + 1 < z.size(); ++i)
      if (z[i] > z.front() + 0.05) expected_airborne += t[i + 1] - t[i];
    expected_max_roll = *std::max_element(roll.begin(), roll.end());
  }
};

}  // namespace

TEST(FlightReport, PlotsAndSummaryFromASyntheticFlight) {
  TempDir tmp;
  const std::string dir = (tmp.path / "flight").string();
  Synthetic flight;
  flight.write(dir);

  report::ReportOptions o;
  o.bag_dir = dir;
  o.output_dir = (tmp.path / "out").string();
  o.width_px = 800;
  o.height_px = 600;
  const auto r = report::writeFlightReport(o);

  // Summary figures computed from the data.
  EXPECT_NEAR(r.summary.duration_s, 4.0 + 2e-9, 1e-9);
  EXPECT_TRUE(r.summary.has_com);
  EXPECT_DOUBLE_EQ(r.summary.initial_com_z_m, 0.6);
  EXPECT_DOUBLE_EQ(r.summary.max_com_z_m, flight.expected_max_z);
  EXPECT_NEAR(r.summary.time_airborne_s, flight.expected_airborne, 1e-6);
  EXPECT_GT(r.summary.time_airborne_s, 2.0);  // the flight is airborne about 2.4 s
  EXPECT_LT(r.summary.time_airborne_s, 2.6);
  ASSERT_TRUE(r.summary.has_attitude_error);
  EXPECT_NEAR(r.summary.max_attitude_error_rad, flight.expected_max_roll, 1e-9);
  EXPECT_NEAR(r.summary.max_attitude_error_time_s, 2.5, 0.011);
  EXPECT_EQ(r.summary.safety_events, 1u);
  EXPECT_EQ(r.summary.worst_action, 1);

  // PNG files with the PNG signature.
  ASSERT_EQ(r.png_files.size(), 4u);
  const std::string signature = "\x89PNG\r\n\x1a\n";
  for (const auto& png : r.png_files) {
    const std::string bytes = readFile(png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(0, 8), signature) << png;
  }
  // report.html embeds exactly these images and shows the figures.
  const std::string page = readFile(r.html_file);
  for (const auto& png : r.png_files) {
    const std::string bytes = readFile(png);
    const std::string b64 = report::base64(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    EXPECT_NE(page.find("data:image/png;base64," + b64 + "\""), std::string::npos) << png;
  }
  EXPECT_NE(page.find(fixed(flight.expected_max_z, 3) + " m"), std::string::npos);
  EXPECT_NE(page.find(fixed(flight.expected_airborne, 3) + " s"), std::string::npos);
  EXPECT_NE(page.find(fixed(flight.expected_max_roll, 4) + " rad"), std::string::npos);
  EXPECT_NE(page.find("<td>attitude_limit</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>WARN</td>"), std::string::npos);
  // /estimation/base and /ground_truth/thrust were not recorded: said, not fatal.
  EXPECT_NE(page.find("topic /estimation/base is not in the bag"), std::string::npos);
  EXPECT_NE(page.find("topic /ground_truth/thrust is not in the bag"), std::string::npos);
}

TEST(FlightReport, MissingTopicsGiveEmptyPlotsThatSaySoAndBadBagsClearErrors) {
  TempDir tmp;
  const std::string dir = (tmp.path / "events_only").string();
  {
    bag::BagWriter w(dir);
    w.createTopic(topic("/safety/events", "ironflight_msgs/msg/SafetyEvent"));
    ironflight_msgs::msg::SafetyEvent ev;
    ev.rule("tether_slack");
    ev.action(3);
    w.write("/safety/events", 5, cdr<ironflight_msgs::msg::SafetyEventPubSubType>(ev));
    // A payload that is not a SafetyEvent: reported, not fatal.
    w.write("/safety/events", 6, {0, 1, 0, 0, 1});
  }
  report::ReportOptions o;
  o.bag_dir = dir;
  const auto r = report::writeFlightReport(o);
  EXPECT_EQ(r.output_dir, dir + "_report");
  EXPECT_FALSE(r.summary.has_com);
  EXPECT_FALSE(r.summary.has_attitude_error);
  EXPECT_EQ(r.summary.safety_events, 1u);
  EXPECT_EQ(r.summary.worst_action, 3);
  ASSERT_EQ(r.png_files.size(), 4u);
  for (const auto& png : r.png_files) EXPECT_EQ(readFile(png).substr(0, 4), "\x89PNG") << png;
  const std::string com_script = readFile(fs::path(r.output_dir) / "com.gp");
  EXPECT_NE(com_script.find("no data: /ground_truth/com"), std::string::npos);
  const std::string page = readFile(r.html_file);
  EXPECT_NE(page.find("n/a (no /ground_truth/com)"), std::string::npos);
  EXPECT_NE(page.find("1 message(s) on /safety/events could not be decoded"), std::string::npos);
  EXPECT_NE(page.find("<td>LAND</td>"), std::string::npos);

  o.bag_dir = (tmp.path / "nothing_here").string();
  try {
    report::writeFlightReport(o);
    FAIL();
  } catch (const report::ReportError& e) {
    EXPECT_NE(std::string(e.what()).find("no such bag directory"), std::string::npos) << e.what();
  }
}

TEST(FlightReport, HelpersAgreeWithTheirDefinitions) {
  EXPECT_EQ(report::base64({}), "");
  EXPECT_EQ(report::base64({'f'}), "Zg==");
  EXPECT_EQ(report::base64({'f', 'o'}), "Zm8=");
  EXPECT_EQ(report::base64({'f', 'o', 'o', 'b', 'a', 'r'}), "Zm9vYmFy");
  // roll 0.3, pitch -0.2, yaw 1.0 (ZYX) back from its quaternion.
  const double r = 0.3, p = -0.2, y = 1.0;
  const double cr = std::cos(r / 2), sr = std::sin(r / 2), cp = std::cos(p / 2), sp = std::sin(p / 2),
               cy = std::cos(y / 2), sy = std::sin(y / 2);
  const auto rpy = report::rollPitchYaw(sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                                        cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy);
  EXPECT_NEAR(rpy[0], r, 1e-12);
  EXPECT_NEAR(rpy[1], p, 1e-12);
  EXPECT_NEAR(rpy[2], y, 1e-12);
}
