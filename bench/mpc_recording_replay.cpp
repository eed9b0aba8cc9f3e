#include "mpc_recording_replay.hpp"

#include "ironflight/bag/bag.hpp"
#include "ironflight/flight_control/centroidal_state.hpp"
#include "ironflight/robot_model/robot_model.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>

#include <cstring>
#include <optional>
#include <stdexcept>

namespace ironflight::flight_control::bench {

namespace {

namespace msg = ironflight_msgs::msg;

// CDR bytes of a bag message (with the encapsulation header) -> message.
template <typename PubSubType, typename Message>
Message decode(const bag::BagMessage& m) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.data.size()));
  std::memcpy(payload.data, m.data.data(), m.data.size());
  payload.length = static_cast<std::uint32_t>(m.data.size());
  PubSubType type;
  Message out;
  if (!type.deserialize(&payload, &out)) {
    throw std::runtime_error("recording: cannot decode a message of " + m.topic + " at " +
                             std::to_string(m.timestamp_ns) + " ns (" + std::to_string(m.data.size()) +
                             " bytes): recorded with an older version of its message type? Record the flight again");
  }
  return out;
}

template <typename Stamp>
double seconds(const Stamp& s) {
  return static_cast<double>(s.sec()) + 1e-9 * static_cast<double>(s.nanosec());
}

Eigen::Vector3d vec(const geometry_msgs::msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d vec(const geometry_msgs::msg::Point& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Quaterniond quat(const geometry_msgs::msg::Quaternion& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

}  // namespace

RecordingReplay replayRecording(const MpcParameters& parameters, const RecordingReplayOptions& options) {
  bag::BagReader reader(options.recording);
  const std::vector<std::string> topics = {"/estimation/base",  "/estimation/thrust", "/joint_states",
                                           "/jets/command",     "/joint_references",  "/flight/reference",
                                           "/controller/status"};
  for (const auto& t : topics) {
    bool found = false;
    for (const auto& have : reader.topics()) found = found || have.name == t;
    if (!found) throw std::runtime_error("recording " + options.recording + " has no topic " + t);
  }
  reader.setFilter(topics);

  CentroidalStateBuilder builder;
  builder.initialize(robot_model::loadRobotModel(options.model), options.jet_frames);
  const std::vector<std::string>& model_joints = builder.kinematics().jointNames();

  MultiRateMpc mpc;
  mpc.initialize(parameters);

  std::optional<nav_msgs::msg::Odometry> base;
  std::optional<msg::ThrustEstimate> thrust;
  std::optional<sensor_msgs::msg::JointState> joints;
  std::optional<msg::JetCommand> applied;
  std::optional<msg::FlightReference> reference;
  // The two latest /joint_references (by stamp): the controller plans from
  // the one commanded before the cycle being replayed.
  struct Command {
    double stamp = -1.0;
    JointVector q = JointVector::Zero();
  };
  Command latest_cmd, previous_cmd;

  RecordingReplay out;
  bag::BagMessage m;
  bool first = true;
  while (reader.readNext(&m)) {
    if (m.topic == "/estimation/base") {
      base = decode<nav_msgs::msg::OdometryPubSubType, nav_msgs::msg::Odometry>(m);
    } else if (m.topic == "/estimation/thrust") {
      thrust = decode<msg::ThrustEstimatePubSubType, msg::ThrustEstimate>(m);
    } else if (m.topic == "/joint_states") {
      joints = decode<sensor_msgs::msg::JointStatePubSubType, sensor_msgs::msg::JointState>(m);
    } else if (m.topic == "/jets/command") {
      applied = decode<msg::JetCommandPubSubType, msg::JetCommand>(m);
    } else if (m.topic == "/flight/reference") {
      reference = decode<msg::FlightReferencePubSubType, msg::FlightReference>(m);
    } else if (m.topic == "/joint_references") {
      const auto r = decode<sensor_msgs::msg::JointStatePubSubType, sensor_msgs::msg::JointState>(m);
      Command c;
      c.stamp = seconds(r.header().stamp());
      for (int j = 0; j < kNumJoints; ++j) {
        for (size_t k = 0; k < r.name().size() && k < r.position().size(); ++k)
          if (r.name()[k] == kArmJointNames[static_cast<size_t>(j)]) c.q[j] = r.position()[k];
      }
      if (c.stamp > latest_cmd.stamp) {
        previous_cmd = latest_cmd;
        latest_cmd = c;
      }
    } else if (m.topic == "/controller/status") {
      const auto status = decode<msg::ControllerStatusPubSubType, msg::ControllerStatus>(m);
      if (status.status() == msg::ControllerStatus_Constants::STATUS_WAITING) continue;
      const double now = seconds(status.header().stamp());
      if (!base || !thrust || !joints || !reference) {
        ++out.skipped_cycles;
        continue;
      }
      // As FlightControllerNode::buildInput.
      robot_model::KinematicState ks;
      const Eigen::Quaterniond q = quat(base->pose().pose().orientation()).normalized();
      ks.base_pose.linear() = q.toRotationMatrix();
      ks.base_pose.translation() = vec(base->pose().pose().position());
      ks.base_linear_velocity = q * vec(base->twist().twist().linear());
      ks.base_angular_velocity = q * vec(base->twist().twist().angular());
      const auto nj = static_cast<Eigen::Index>(model_joints.size());
      ks.joint_positions = Eigen::VectorXd::Zero(nj);
      ks.joint_velocities = Eigen::VectorXd::Zero(nj);
      for (size_t k = 0; k < joints->name().size(); ++k) {
        for (Eigen::Index j = 0; j < nj; ++j) {
          if (model_joints[static_cast<size_t>(j)] != joints->name()[k]) continue;
          if (k < joints->position().size()) ks.joint_positions[j] = joints->position()[k];
          if (k < joints->velocity().size()) ks.joint_velocities[j] = joints->velocity()[k];
        }
      }
      MpcInput in;
      builder.compute(ks, in);
      for (int i = 0; i < kJetCount; ++i) {
        in.thrust[i] = thrust->thrust()[static_cast<size_t>(i)];
        in.thrust_rate[i] = thrust->thrust_rate()[static_cast<size_t>(i)];
        in.throttles[i] = applied ? applied->throttle()[static_cast<size_t>(i)] : 0.0;
      }
      const Command& cmd = latest_cmd.stamp < now - 1e-9 ? latest_cmd : previous_cmd;
      if (cmd.stamp >= 0.0 && cmd.stamp < now - 1e-9) in.joint_positions = cmd.q;
      in.time = now;
      ReferencePoint r;
      r.com_position = vec(reference->com_position());
      r.com_velocity = vec(reference->com_velocity());
      r.rpy = rpyFromRotation(quat(reference->base_orientation()).normalized().toRotationMatrix());
      r.alpha = std::clamp(reference->alpha(), 0.0, 1.0);
      in.reference = {r};

      const double cpu0 = testing::threadCpuSeconds();
      mpc.setInput(in);
      mpc.advance();
      const double cpu = testing::threadCpuSeconds() - cpu0;
      if (options.after_cycle) options.after_cycle(mpc);
      const MpcOutput& o = mpc.getOutput();
      out.log.addCycle(now, o, cpu);
      out.recorded_solve_time_s.push_back(status.solve_time());
      out.recorded_iterations.push_back(static_cast<int>(status.qp_iterations()));
      if (first) out.first_time = now;
      first = false;
      out.last_time = now;
      if (options.max_cycles >= 0 && static_cast<int>(out.log.time.size()) >= options.max_cycles) break;
    }
  }
  return out;
}

}  // namespace ironflight::flight_control::bench
