// MissionMonitor: what the mission runner knows about a flight, from
// time-stamped samples (no DDS here; the runner feeds it from the topics).
//
// Inputs (all times in simulated seconds, the sample's header stamp):
//   setClock(t)                        /clock
//   addReference(t, com, q, alpha, ph) /flight/reference
//   addGroundTruthCom(t, com)          /ground_truth/com
//   addGroundTruthBase(t, q[, p])      /ground_truth/base (orientation, position)
//   addEstimatedBase(t, p, q)          /estimation/base (the base estimator's pose)
//   setControllerStatus(t, status, orientation_error)   /controller/status
//   addControllerTiming(t, timing)                      /controller/status
//   setSafetyStatus(t, armed, action, fired_rules)      /safety/status
//   addSafetyEvent(event)                               /safety/events
//   setJetStates(t, states)                             /jets/telemetry
// Outputs:
//   conditions (jetsLit(), landed(), ...), abortReason(), progressLine(),
//   statistics() -> FlightStatistics.
//
// Tracking errors compare each ground-truth sample with the reference
// interpolated at the sample's time (the reference runs at the controller's
// 200 Hz, ground truth at 1 kHz; samples of either topic can arrive first, so a
// ground-truth sample waits until a reference at or after its time is known).
// Ground-truth samples before the first reference are not scored.
// Thread-safe: every method locks (the runner's callbacks run in DDS threads).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ironflight/mission/mission_config.hpp"

namespace ironflight::mission {

// Values of ironflight_msgs (kept here so that this library needs no IDL; the
// turbine states are jet_model::TurbineState's telemetry bytes).
namespace codes {
constexpr std::uint8_t kPhaseTakeoff = 2, kPhaseDescent = 6, kPhaseLanding = 7, kPhaseLanded = 8;
constexpr std::uint8_t kActionLand = 3;
constexpr std::uint8_t kActionJetsShutdown = 4;
constexpr std::uint8_t kControllerFailed = 2;
}  // namespace codes

std::string phaseName(std::uint8_t phase);     // "takeoff", ...
std::string actionName(std::uint8_t action);   // "NONE", "JETS_SHUTDOWN", ...
std::string jetStateName(std::uint8_t state);  // "RUNNING", ...

struct SafetyEventRecord {
  double t = 0.0;
  std::string rule;
  std::uint8_t action = 0;
  std::string kind;  // fired | cleared | reset
  double value = 0.0;
  double threshold = 0.0;
};

struct FlightStatistics {
  double sim_start_s = 0.0, sim_end_s = 0.0;                // first and last /clock seen
  std::size_t tracked_samples = 0;                          // ground-truth CoM samples scored against the reference
  Eigen::Vector3d com_rmse = Eigen::Vector3d::Zero();       // [m] per axis
  Eigen::Vector3d com_max_error = Eigen::Vector3d::Zero();  // [m] per axis, absolute
  double max_attitude_error_deg = 0.0;                      // ground truth vs reference base orientation
  double max_attitude_error_at_s = 0.0;
  std::size_t attitude_samples = 0;
  double time_airborne_s = 0.0;  // ground-truth CoM z > initial + airborne_margin
  double initial_com_z = 0.0;
  double max_com_z = 0.0;  // [m] world
  bool has_ground_truth = false;
  // Base estimator vs ground truth (the root link pose, ground truth
  // interpolated at each estimate's stamp).
  std::size_t estimate_samples = 0;
  double estimate_position_rmse = 0.0;       // [m] norm of the 3D error
  double estimate_position_max_error = 0.0;  // [m]
  double estimate_orientation_max_error_deg = 0.0;
  std::vector<SafetyEventRecord> safety_events;
  // The flight controller's loop timing (its /controller/status): counts and
  // maxima over every status heard, median and p99 as it last reported them
  // (over its last 600 commands). Lockstep runs on simulated time: no misses.
  std::size_t controller_cycles = 0;  // statuses heard
  std::uint32_t deadline_misses = 0;
  double max_cycle_lateness_s = 0.0;
  std::size_t command_latency_samples = 0;  // statuses with a command
  double command_latency_median_s = 0.0;
  double command_latency_p99_s = 0.0;
  double command_latency_max_s = 0.0;
};

// The timing fields of one /controller/status (ControllerStatus.idl).
struct ControllerTiming {
  std::uint32_t deadline_misses = 0;
  double cycle_lateness = 0.0;                                     // [s]
  double command_latency = 0.0;                                    // [s], NaN: no command this cycle
  double command_latency_median = 0.0, command_latency_p99 = 0.0;  // [s], NaN before the first command
};

class MissionMonitor {
 public:
  // airborne_margin_m [m]: how far above its first ground-truth height the CoM must be to count as airborne.
  explicit MissionMonitor(double airborne_margin_m = 0.05);

  // The latest /clock [s]; it never goes back, and the first one heard is the statistics' sim_start_s.
  void setClock(double t);
  // A reference older than the last one is ignored; ground-truth samples that waited for it are scored now.
  void addReference(double t, const Eigen::Vector3d& com, const Eigen::Quaterniond& base_orientation, double alpha,
                    std::uint8_t phase);
  // Airborne time and height from every sample; tracking error only once a reference was heard.
  void addGroundTruthCom(double t, const Eigen::Vector3d& com);
  // The attitude error (and tipped_over) against the reference; with the position, also the base estimate's truth.
  void addGroundTruthBase(double t, const Eigen::Quaterniond& base_orientation);
  void addGroundTruthBase(double t, const Eigen::Quaterniond& base_orientation, const Eigen::Vector3d& base_position);
  // Scored against the ground-truth base pose interpolated at t; estimates before the first ground truth are dropped.
  void addEstimatedBase(double t, const Eigen::Vector3d& base_position, const Eigen::Quaterniond& base_orientation);
  // The latest status (FAILED: the controller_failed abort); t and the orientation error are not used.
  void setControllerStatus(double t, std::uint8_t status, double orientation_error_rad);
  // Counts and maxima over every status up to endScoringAt; median and p99 as last reported (NaN fields skipped).
  void addControllerTiming(double t, const ControllerTiming& timing);
  // Samples stamped after `t` are no longer scored: the mission's figures end
  // where its last step ended, not where the observation happened to stop (in
  // lockstep the same figures whatever the wall-clock timing of the end).
  void endScoringAt(double t);
  // Whether the ground truth (and the base estimate, once heard) arrived past
  // `t`: every sample before it is in (each topic is delivered in order).
  bool heardPast(double t) const;
  // The latest /safety/status (armed, land and jets_shutdown conditions); t is not used.
  void setSafetyStatus(double t, bool armed, std::uint8_t action, const std::vector<std::string>& fired_rules);
  // Appended to statistics().safety_events (firedSince looks there), whatever its stamp.
  void addSafetyEvent(const SafetyEventRecord& e);
  // The latest state of the four jets (jets_lit, jets_off, jets_stopped, jet_fault); t is not used.
  void setJetStates(double t, const std::array<std::uint8_t, 4>& states);
  // tipped_over: the largest ground-truth attitude error allowed in the
  // phases with the feet on the ground (takeoff, descent, landing, landed) [deg].
  void setTipOverThreshold(double deg);

  // Latest simulated time (nullopt before the first /clock).
  std::optional<double> now() const;
  // Whether `c` holds now (Time never holds: the runner times it).
  bool holds(WaitCondition c) const;
  // Whether /jets/telemetry was heard at all.
  bool hasJetTelemetry() const;
  // The first of `conditions` that holds, as a reason ("safety action JETS_SHUTDOWN (rules: ...)").
  std::optional<std::string> abortReason(const std::vector<AbortCondition>& conditions) const;
  // The first /safety/events record `fired` at or after `since_s` with an
  // action at least `min_action` whose rule matches one of `rules` ("rule"
  // matches "rule" and every "rule[..]"; empty: any rule). `others` (if given)
  // gets every other record fired since then, for a failure message.
  std::optional<SafetyEventRecord> firedSince(double since_s, std::uint8_t min_action,
                                              const std::vector<std::string>& rules,
                                              std::vector<SafetyEventRecord>* others = nullptr) const;
  // `[mission] t=12.3 s  phase takeoff  alpha 0.42  z 0.64 m (ref 0.64)  att.err 1.2 deg  jets RUNNING x4  safety NONE armed`
  std::string progressLine() const;
  // Scores pending ground-truth samples against the last reference (hold) and returns the figures.
  FlightStatistics statistics();

 private:
  struct Reference {
    double t;
    Eigen::Vector3d com;
    Eigen::Quaterniond q;
    std::uint8_t phase = 0;
  };
  struct Pending {
    double t;
    bool is_com;
    Eigen::Vector3d com;
    Eigen::Quaterniond q;
  };
  void addPendingLocked(const Pending& p);
  void scorePendingLocked(bool flush);
  void scoreLocked(const Pending& p, const Reference& ref);
  std::optional<Reference> referenceAtLocked(double t) const;
  struct Pose {
    double t;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };
  void scoreEstimatesLocked();
  std::deque<Pose> gt_base_;    // recent ground-truth base poses
  std::deque<Pose> estimates_;  // estimates waiting for ground truth at their stamp
  double estimate_sq_sum_ = 0.0;

  mutable std::mutex mutex_;
  double scoring_end_ = std::numeric_limits<double>::infinity();  // endScoringAt
  struct LastHeard {
    double gt_com = -std::numeric_limits<double>::infinity();
    double gt_base = -std::numeric_limits<double>::infinity();
    double estimate = -std::numeric_limits<double>::infinity();
    bool estimate_seen = false;
  } last_heard_;  // newest stamps heard, scored or not (heardPast)
  double airborne_margin_;
  std::optional<double> first_clock_, clock_;
  std::deque<Reference> references_;
  std::deque<Pending> pending_;
  // latest values, for conditions and the progress line
  std::optional<std::uint8_t> phase_;
  double alpha_ = 0.0;
  std::optional<Eigen::Vector3d> ref_com_, gt_com_;
  double last_attitude_error_deg_ = 0.0;
  bool have_attitude_error_ = false;
  // Largest attitude error with the feet on the ground, when and in which phase.
  double tip_over_deg_ = 10.0;
  double ground_attitude_error_deg_ = 0.0, ground_attitude_error_t_ = 0.0;
  std::uint8_t ground_attitude_error_phase_ = 0;
  std::optional<std::uint8_t> controller_status_;
  bool armed_ = false, have_safety_ = false;
  std::uint8_t action_ = 0;
  std::vector<std::string> fired_rules_;
  std::optional<std::array<std::uint8_t, 4>> jets_;
  // statistics
  FlightStatistics stats_;
  Eigen::Vector3d sq_sum_ = Eigen::Vector3d::Zero();
  std::optional<double> last_gt_com_t_;
  bool last_airborne_ = false;
};

}  // namespace ironflight::mission
