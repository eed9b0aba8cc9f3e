// Shared by the idl tests: every generated type in one X-macro list, helpers to
// serialize/deserialize through the PubSubTypes, and fill() overloads that give
// every field a non-default value.
#pragma once

#include <builtin_interfaces/msg/DurationPubSubTypes.h>
#include <builtin_interfaces/msg/TimePubSubTypes.h>
#include <geometry_msgs/msg/AccelPubSubTypes.h>
#include <geometry_msgs/msg/PointPubSubTypes.h>
#include <geometry_msgs/msg/PosePubSubTypes.h>
#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <geometry_msgs/msg/PoseWithCovariancePubSubTypes.h>
#include <geometry_msgs/msg/QuaternionPubSubTypes.h>
#include <geometry_msgs/msg/TransformPubSubTypes.h>
#include <geometry_msgs/msg/TransformStampedPubSubTypes.h>
#include <geometry_msgs/msg/TwistPubSubTypes.h>
#include <geometry_msgs/msg/TwistStampedPubSubTypes.h>
#include <geometry_msgs/msg/TwistWithCovariancePubSubTypes.h>
#include <geometry_msgs/msg/Vector3PubSubTypes.h>
#include <geometry_msgs/msg/WrenchPubSubTypes.h>
#include <geometry_msgs/msg/WrenchStampedPubSubTypes.h>
#include <ironflight_msgs/msg/ControllerStatusPubSubTypes.h>
#include <ironflight_msgs/msg/EstimatorHealthPubSubTypes.h>
#include <ironflight_msgs/msg/FaultInjectionPubSubTypes.h>
#include <ironflight_msgs/msg/FlightReferencePubSubTypes.h>
#include <ironflight_msgs/msg/HeartbeatPubSubTypes.h>
#include <ironflight_msgs/msg/JetCommandPubSubTypes.h>
#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyEventPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyStatusPubSubTypes.h>
#include <ironflight_msgs/msg/TetherStatePubSubTypes.h>
#include <ironflight_msgs/msg/ThrustEstimatePubSubTypes.h>
#include <ironflight_msgs/srv/InjectFaultPubSubTypes.h>
#include <lifecycle_msgs/msg/StatePubSubTypes.h>
#include <lifecycle_msgs/msg/TransitionDescriptionPubSubTypes.h>
#include <lifecycle_msgs/msg/TransitionEventPubSubTypes.h>
#include <lifecycle_msgs/msg/TransitionPubSubTypes.h>
#include <lifecycle_msgs/srv/ChangeStatePubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableStatesPubSubTypes.h>
#include <lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h>
#include <lifecycle_msgs/srv/GetStatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <rosgraph_msgs/msg/ClockPubSubTypes.h>
#include <sensor_msgs/msg/ImuPubSubTypes.h>
#include <sensor_msgs/msg/JointStatePubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>
#include <std_msgs/msg/StringPubSubTypes.h>

#include <ironflight/idl/ros_distro.hpp>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

// X(C++ class, PubSubType, ROS 2 interface name). Every type ironflight_idl builds.
#define IRONFLIGHT_IDL_STANDARD_TYPES(X)                                                                               \
  X(builtin_interfaces::msg::Time, builtin_interfaces::msg::TimePubSubType, "builtin_interfaces/msg/Time")             \
  X(builtin_interfaces::msg::Duration, builtin_interfaces::msg::DurationPubSubType, "builtin_interfaces/msg/Duration") \
  X(std_msgs::msg::Header, std_msgs::msg::HeaderPubSubType, "std_msgs/msg/Header")                                     \
  X(std_msgs::msg::dds_::String_, std_msgs::msg::dds_::String_PubSubType, "std_msgs/msg/String")                       \
  X(geometry_msgs::msg::Vector3, geometry_msgs::msg::Vector3PubSubType, "geometry_msgs/msg/Vector3")                   \
  X(geometry_msgs::msg::Point, geometry_msgs::msg::PointPubSubType, "geometry_msgs/msg/Point")                         \
  X(geometry_msgs::msg::Quaternion, geometry_msgs::msg::QuaternionPubSubType, "geometry_msgs/msg/Quaternion")          \
  X(geometry_msgs::msg::Pose, geometry_msgs::msg::PosePubSubType, "geometry_msgs/msg/Pose")                            \
  X(geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType, "geometry_msgs/msg/PoseStamped")       \
  X(geometry_msgs::msg::PoseWithCovariance, geometry_msgs::msg::PoseWithCovariancePubSubType,                          \
    "geometry_msgs/msg/PoseWithCovariance")                                                                            \
  X(geometry_msgs::msg::Twist, geometry_msgs::msg::TwistPubSubType, "geometry_msgs/msg/Twist")                         \
  X(geometry_msgs::msg::TwistStamped, geometry_msgs::msg::TwistStampedPubSubType, "geometry_msgs/msg/TwistStamped")    \
  X(geometry_msgs::msg::TwistWithCovariance, geometry_msgs::msg::TwistWithCovariancePubSubType,                        \
    "geometry_msgs/msg/TwistWithCovariance")                                                                           \
  X(geometry_msgs::msg::Wrench, geometry_msgs::msg::WrenchPubSubType, "geometry_msgs/msg/Wrench")                      \
  X(geometry_msgs::msg::WrenchStamped, geometry_msgs::msg::WrenchStampedPubSubType, "geometry_msgs/msg/WrenchStamped") \
  X(geometry_msgs::msg::Transform, geometry_msgs::msg::TransformPubSubType, "geometry_msgs/msg/Transform")             \
  X(geometry_msgs::msg::TransformStamped, geometry_msgs::msg::TransformStampedPubSubType,                              \
    "geometry_msgs/msg/TransformStamped")                                                                              \
  X(geometry_msgs::msg::Accel, geometry_msgs::msg::AccelPubSubType, "geometry_msgs/msg/Accel")                         \
  X(sensor_msgs::msg::Imu, sensor_msgs::msg::ImuPubSubType, "sensor_msgs/msg/Imu")                                     \
  X(sensor_msgs::msg::JointState, sensor_msgs::msg::JointStatePubSubType, "sensor_msgs/msg/JointState")                \
  X(nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType, "nav_msgs/msg/Odometry")                               \
  X(rosgraph_msgs::msg::Clock, rosgraph_msgs::msg::ClockPubSubType, "rosgraph_msgs/msg/Clock")                         \
  X(lifecycle_msgs::msg::State, lifecycle_msgs::msg::StatePubSubType, "lifecycle_msgs/msg/State")                      \
  X(lifecycle_msgs::msg::Transition, lifecycle_msgs::msg::TransitionPubSubType, "lifecycle_msgs/msg/Transition")       \
  X(lifecycle_msgs::msg::TransitionDescription, lifecycle_msgs::msg::TransitionDescriptionPubSubType,                  \
    "lifecycle_msgs/msg/TransitionDescription")                                                                        \
  X(lifecycle_msgs::msg::TransitionEvent, lifecycle_msgs::msg::TransitionEventPubSubType,                              \
    "lifecycle_msgs/msg/TransitionEvent")                                                                              \
  X(lifecycle_msgs::srv::ChangeState_Request, lifecycle_msgs::srv::ChangeState_RequestPubSubType,                      \
    "lifecycle_msgs/srv/ChangeState_Request")                                                                          \
  X(lifecycle_msgs::srv::ChangeState_Response, lifecycle_msgs::srv::ChangeState_ResponsePubSubType,                    \
    "lifecycle_msgs/srv/ChangeState_Response")                                                                         \
  X(lifecycle_msgs::srv::GetState_Request, lifecycle_msgs::srv::GetState_RequestPubSubType,                            \
    "lifecycle_msgs/srv/GetState_Request")                                                                             \
  X(lifecycle_msgs::srv::GetState_Response, lifecycle_msgs::srv::GetState_ResponsePubSubType,                          \
    "lifecycle_msgs/srv/GetState_Response")                                                                            \
  X(lifecycle_msgs::srv::GetAvailableStates_Request, lifecycle_msgs::srv::GetAvailableStates_RequestPubSubType,        \
    "lifecycle_msgs/srv/GetAvailableStates_Request")                                                                   \
  X(lifecycle_msgs::srv::GetAvailableStates_Response, lifecycle_msgs::srv::GetAvailableStates_ResponsePubSubType,      \
    "lifecycle_msgs/srv/GetAvailableStates_Response")                                                                  \
  X(lifecycle_msgs::srv::GetAvailableTransitions_Request,                                                              \
    lifecycle_msgs::srv::GetAvailableTransitions_RequestPubSubType,                                                    \
    "lifecycle_msgs/srv/GetAvailableTransitions_Request")                                                              \
  X(lifecycle_msgs::srv::GetAvailableTransitions_Response,                                                             \
    lifecycle_msgs::srv::GetAvailableTransitions_ResponsePubSubType,                                                   \
    "lifecycle_msgs/srv/GetAvailableTransitions_Response")                                                             \
  X(rmw_dds_common::msg::Gid, rmw_dds_common::msg::GidPubSubType, "rmw_dds_common/msg/Gid")                            \
  X(rmw_dds_common::msg::NodeEntitiesInfo, rmw_dds_common::msg::NodeEntitiesInfoPubSubType,                            \
    "rmw_dds_common/msg/NodeEntitiesInfo")                                                                             \
  X(rmw_dds_common::msg::ParticipantEntitiesInfo, rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType,              \
    "rmw_dds_common/msg/ParticipantEntitiesInfo")                                                                      \
  X(rmw_dds_common::msg::dds_::Gid_, rmw_dds_common::msg::dds_::Gid_PubSubType, "rmw_dds_common/msg/Gid")              \
  X(rmw_dds_common::msg::dds_::NodeEntitiesInfo_, rmw_dds_common::msg::dds_::NodeEntitiesInfo_PubSubType,              \
    "rmw_dds_common/msg/NodeEntitiesInfo")                                                                             \
  X(rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_,                                                               \
    rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType, "rmw_dds_common/msg/ParticipantEntitiesInfo")

// The project's own types (ironflight_msgs).
#define IRONFLIGHT_IDL_PROJECT_TYPES(X)                                                                                \
  X(ironflight_msgs::msg::JetCommand, ironflight_msgs::msg::JetCommandPubSubType, "ironflight_msgs/msg/JetCommand")    \
  X(ironflight_msgs::msg::JetTelemetry, ironflight_msgs::msg::JetTelemetryPubSubType,                                  \
    "ironflight_msgs/msg/JetTelemetry")                                                                                \
  X(ironflight_msgs::msg::ThrustEstimate, ironflight_msgs::msg::ThrustEstimatePubSubType,                              \
    "ironflight_msgs/msg/ThrustEstimate")                                                                              \
  X(ironflight_msgs::msg::FlightReference, ironflight_msgs::msg::FlightReferencePubSubType,                            \
    "ironflight_msgs/msg/FlightReference")                                                                             \
  X(ironflight_msgs::msg::ControllerStatus, ironflight_msgs::msg::ControllerStatusPubSubType,                          \
    "ironflight_msgs/msg/ControllerStatus")                                                                            \
  X(ironflight_msgs::msg::SafetyStatus, ironflight_msgs::msg::SafetyStatusPubSubType,                                  \
    "ironflight_msgs/msg/SafetyStatus")                                                                                \
  X(ironflight_msgs::msg::SafetyCommand, ironflight_msgs::msg::SafetyCommandPubSubType,                                \
    "ironflight_msgs/msg/SafetyCommand")                                                                               \
  X(ironflight_msgs::msg::SafetyEvent, ironflight_msgs::msg::SafetyEventPubSubType, "ironflight_msgs/msg/SafetyEvent") \
  X(ironflight_msgs::msg::FaultInjection, ironflight_msgs::msg::FaultInjectionPubSubType,                              \
    "ironflight_msgs/msg/FaultInjection")                                                                              \
  X(ironflight_msgs::msg::Heartbeat, ironflight_msgs::msg::HeartbeatPubSubType, "ironflight_msgs/msg/Heartbeat")       \
  X(ironflight_msgs::msg::TetherState, ironflight_msgs::msg::TetherStatePubSubType, "ironflight_msgs/msg/TetherState") \
  X(ironflight_msgs::msg::EstimatorHealth, ironflight_msgs::msg::EstimatorHealthPubSubType,                            \
    "ironflight_msgs/msg/EstimatorHealth")                                                                             \
  X(ironflight_msgs::srv::InjectFault_Request, ironflight_msgs::srv::InjectFault_RequestPubSubType,                    \
    "ironflight_msgs/srv/InjectFault_Request")                                                                         \
  X(ironflight_msgs::srv::InjectFault_Response, ironflight_msgs::srv::InjectFault_ResponsePubSubType,                  \
    "ironflight_msgs/srv/InjectFault_Response")

#define IRONFLIGHT_IDL_ALL_TYPES(X) IRONFLIGHT_IDL_STANDARD_TYPES(X) IRONFLIGHT_IDL_PROJECT_TYPES(X)

namespace ironflight::idl::test {

using Bytes = std::vector<std::uint8_t>;

// Serializes through the PubSubType exactly as a DataWriter does (encapsulation
// header included). The payload buffer is calloc'ed, so alignment padding is zero.
template <class PubSubType, class Message>
Bytes serialize(const Message& message) {
  PubSubType type;
  Message copy = message;  // serialize() takes a non-const void*
  const std::uint32_t size = type.getSerializedSizeProvider(&copy)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!type.serialize(&copy, &payload)) {
    throw std::runtime_error(std::string("serialize failed for ") + type.getName());
  }
  return Bytes(payload.data, payload.data + payload.length);
}

// Deserializes as a DataReader does; returns what PubSubType::deserialize returns.
template <class PubSubType, class Message>
bool deserialize(const Bytes& bytes, Message& out) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      static_cast<std::uint32_t>(std::max<std::size_t>(bytes.size(), 1)));
  if (!bytes.empty()) std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  return type.deserialize(&payload, &out);
}

// Deterministic source of distinct, exactly representable, non-default values.
class ValueGenerator {
 public:
  double real() { return 0.125 * static_cast<double>(next()) - 3.0; }
  std::uint8_t u8() { return static_cast<std::uint8_t>(1 + next() % 200); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(1000 + next()); }
  std::uint32_t u32() { return 100000u + next(); }
  std::int32_t i32() { return -100000 - static_cast<std::int32_t>(next()); }
  std::uint64_t u64() { return 0x1234567800000000ull + next(); }
  char ch() { return static_cast<char>(0x41 + next() % 26); }
  std::string text(const std::string& stem) { return stem + "_" + std::to_string(next()); }

 private:
  std::uint32_t next() { return ++counter_; }
  std::uint32_t counter_ = 0;
};

template <class Array, class F>
void fillArray(Array& array, F&& value) {
  for (auto& element : array) element = value();
}

inline void fill(builtin_interfaces::msg::Time& m, ValueGenerator& g) {
  m.sec(g.i32());
  m.nanosec(g.u32());
}
inline void fill(builtin_interfaces::msg::Duration& m, ValueGenerator& g) {
  m.sec(g.i32());
  m.nanosec(g.u32());
}
inline void fill(std_msgs::msg::Header& m, ValueGenerator& g) {
  fill(m.stamp(), g);
  m.frame_id(g.text("frame"));
}
inline void fill(std_msgs::msg::dds_::String_& m, ValueGenerator& g) { m.data(g.text("data")); }
template <class Xyz>
void fillXyz(Xyz& m, ValueGenerator& g) {
  m.x(g.real());
  m.y(g.real());
  m.z(g.real());
}
inline void fill(geometry_msgs::msg::Vector3& m, ValueGenerator& g) { fillXyz(m, g); }
inline void fill(geometry_msgs::msg::Point& m, ValueGenerator& g) { fillXyz(m, g); }
inline void fill(geometry_msgs::msg::Quaternion& m, ValueGenerator& g) {
  fillXyz(m, g);
  m.w(g.real());
}
inline void fill(geometry_msgs::msg::Pose& m, ValueGenerator& g) {
  fill(m.position(), g);
  fill(m.orientation(), g);
}
inline void fill(geometry_msgs::msg::PoseStamped& m, ValueGenerator& g) {
  fill(m.header(), g);
  fill(m.pose(), g);
}
inline void fill(geometry_msgs::msg::PoseWithCovariance& m, ValueGenerator& g) {
  fill(m.pose(), g);
  fillArray(m.covariance(), [&] { return g.real(); });
}
inline void fill(geometry_msgs::msg::Twist& m, ValueGenerator& g) {
  fill(m.linear(), g);
  fill(m.angular(), g);
}
inline void fill(geometry_msgs::msg::TwistStamped& m, ValueGenerator& g) {
  fill(m.header(), g);
  fill(m.twist(), g);
}
inline void fill(geometry_msgs::msg::TwistWithCovariance& m, ValueGenerator& g) {
  fill(m.twist(), g);
  fillArray(m.covariance(), [&] { return g.real(); });
}
inline void fill(geometry_msgs::msg::Wrench& m, ValueGenerator& g) {
  fill(m.force(), g);
  fill(m.torque(), g);
}
inline void fill(geometry_msgs::msg::WrenchStamped& m, ValueGenerator& g) {
  fill(m.header(), g);
  fill(m.wrench(), g);
}
inline void fill(geometry_msgs::msg::Transform& m, ValueGenerator& g) {
  fill(m.translation(), g);
  fill(m.rotation(), g);
}
inline void fill(geometry_msgs::msg::TransformStamped& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.child_frame_id(g.text("child"));
  fill(m.transform(), g);
}
inline void fill(geometry_msgs::msg::Accel& m, ValueGenerator& g) {
  fill(m.linear(), g);
  fill(m.angular(), g);
}
inline void fill(sensor_msgs::msg::Imu& m, ValueGenerator& g) {
  fill(m.header(), g);
  fill(m.orientation(), g);
  fillArray(m.orientation_covariance(), [&] { return g.real(); });
  fill(m.angular_velocity(), g);
  fillArray(m.angular_velocity_covariance(), [&] { return g.real(); });
  fill(m.linear_acceleration(), g);
  fillArray(m.linear_acceleration_covariance(), [&] { return g.real(); });
}
inline void fill(sensor_msgs::msg::JointState& m, ValueGenerator& g) {
  fill(m.header(), g);
  for (int i = 0; i < 3; ++i) {
    m.name().push_back(g.text("joint"));
    m.position().push_back(g.real());
    m.velocity().push_back(g.real());
    m.effort().push_back(g.real());
  }
}
inline void fill(nav_msgs::msg::Odometry& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.child_frame_id(g.text("base"));
  fill(m.pose(), g);
  fill(m.twist(), g);
}
inline void fill(rosgraph_msgs::msg::Clock& m, ValueGenerator& g) { fill(m.clock(), g); }
inline void fill(lifecycle_msgs::msg::State& m, ValueGenerator& g) {
  m.id(g.u8());
  m.label(g.text("state"));
}
inline void fill(lifecycle_msgs::msg::Transition& m, ValueGenerator& g) {
  m.id(g.u8());
  m.label(g.text("transition"));
}
inline void fill(lifecycle_msgs::msg::TransitionDescription& m, ValueGenerator& g) {
  fill(m.transition(), g);
  fill(m.start_state(), g);
  fill(m.goal_state(), g);
}
inline void fill(lifecycle_msgs::msg::TransitionEvent& m, ValueGenerator& g) {
  m.timestamp(g.u64());
  fill(m.transition(), g);
  fill(m.start_state(), g);
  fill(m.goal_state(), g);
}
inline void fill(lifecycle_msgs::srv::ChangeState_Request& m, ValueGenerator& g) { fill(m.transition(), g); }
inline void fill(lifecycle_msgs::srv::ChangeState_Response& m, ValueGenerator&) { m.success(true); }
inline void fill(lifecycle_msgs::srv::GetState_Request& m, ValueGenerator& g) {
  m.structure_needs_at_least_one_member(g.u8());
}
inline void fill(lifecycle_msgs::srv::GetState_Response& m, ValueGenerator& g) { fill(m.current_state(), g); }
inline void fill(lifecycle_msgs::srv::GetAvailableStates_Request& m, ValueGenerator& g) {
  m.structure_needs_at_least_one_member(g.u8());
}
inline void fill(lifecycle_msgs::srv::GetAvailableStates_Response& m, ValueGenerator& g) {
  m.available_states().resize(3);
  for (auto& s : m.available_states()) fill(s, g);
}
inline void fill(lifecycle_msgs::srv::GetAvailableTransitions_Request& m, ValueGenerator& g) {
  m.structure_needs_at_least_one_member(g.u8());
}
inline void fill(lifecycle_msgs::srv::GetAvailableTransitions_Response& m, ValueGenerator& g) {
  m.available_transitions().resize(2);
  for (auto& t : m.available_transitions()) fill(t, g);
}
// Humble and Jazzy discovery types share field names: one template each.
template <class Gid>
void fillGid(Gid& m, ValueGenerator& g) {
  fillArray(m.data(), [&] { return g.ch(); });
}
template <class NodeEntitiesInfo>
void fillNodeEntitiesInfo(NodeEntitiesInfo& m, ValueGenerator& g) {
  m.node_namespace(g.text("/ns"));
  m.node_name(g.text("node"));
  m.reader_gid_seq().resize(2);
  m.writer_gid_seq().resize(3);
  for (auto& gid : m.reader_gid_seq()) fillGid(gid, g);
  for (auto& gid : m.writer_gid_seq()) fillGid(gid, g);
}
template <class ParticipantEntitiesInfo>
void fillParticipantEntitiesInfo(ParticipantEntitiesInfo& m, ValueGenerator& g) {
  fillGid(m.gid(), g);
  m.node_entities_info_seq().resize(2);
  for (auto& node : m.node_entities_info_seq()) fillNodeEntitiesInfo(node, g);
}
inline void fill(rmw_dds_common::msg::Gid& m, ValueGenerator& g) { fillGid(m, g); }
inline void fill(rmw_dds_common::msg::dds_::Gid_& m, ValueGenerator& g) { fillGid(m, g); }
inline void fill(rmw_dds_common::msg::NodeEntitiesInfo& m, ValueGenerator& g) { fillNodeEntitiesInfo(m, g); }
inline void fill(rmw_dds_common::msg::dds_::NodeEntitiesInfo_& m, ValueGenerator& g) { fillNodeEntitiesInfo(m, g); }
inline void fill(rmw_dds_common::msg::ParticipantEntitiesInfo& m, ValueGenerator& g) {
  fillParticipantEntitiesInfo(m, g);
}
inline void fill(rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_& m, ValueGenerator& g) {
  fillParticipantEntitiesInfo(m, g);
}

// ironflight_msgs
inline void fill(ironflight_msgs::msg::JetCommand& m, ValueGenerator& g) {
  fill(m.header(), g);
  fillArray(m.throttle(), [&] { return g.real(); });
  m.turbine_command() = {ironflight_msgs::msg::JetCommand_Constants::TURBINE_START,
                         ironflight_msgs::msg::JetCommand_Constants::TURBINE_STOP,
                         ironflight_msgs::msg::JetCommand_Constants::TURBINE_NO_CHANGE,
                         ironflight_msgs::msg::JetCommand_Constants::TURBINE_START};
}
inline void fill(ironflight_msgs::msg::JetTelemetry& m, ValueGenerator& g) {
  fill(m.header(), g);
  fillArray(m.state(), [&] { return g.u8(); });
  fillArray(m.throttle(), [&] { return g.real(); });
  fillArray(m.rpm(), [&] { return g.real(); });
  fillArray(m.thrust_measured(), [&] { return g.real(); });
  m.thrust_measured_valid() = {true, false, true, true};
  fillArray(m.fault_code(), [&] { return g.u16(); });
}
inline void fill(ironflight_msgs::msg::ThrustEstimate& m, ValueGenerator& g) {
  fill(m.header(), g);
  fillArray(m.thrust(), [&] { return g.real(); });
  fillArray(m.thrust_rate(), [&] { return g.real(); });
  fillArray(m.thrust_variance(), [&] { return g.real(); });
  fillArray(m.thrust_rate_variance(), [&] { return g.real(); });
  fillArray(m.efficiency(), [&] { return g.real(); });
  fillArray(m.health(), [&] { return g.u8(); });
}
inline void fill(ironflight_msgs::msg::FlightReference& m, ValueGenerator& g) {
  fill(m.header(), g);
  fill(m.com_position(), g);
  fill(m.com_velocity(), g);
  fill(m.base_orientation(), g);
  m.alpha(g.real());
  m.phase(ironflight_msgs::msg::FlightReference_Constants::PHASE_HOVER);
}
inline void fill(ironflight_msgs::msg::ControllerStatus& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.phase(ironflight_msgs::msg::FlightReference_Constants::PHASE_LANDING);
  m.alpha(g.real());
  m.qp_status(ironflight_msgs::msg::ControllerStatus_Constants::QP_INFEASIBLE);
  m.qp_iterations(g.u32());
  m.solve_time(g.real());
  m.fallback_active(true);
  fill(m.com_position_error(), g);
  fill(m.com_velocity_error(), g);
  m.orientation_error(g.real());
  m.status(ironflight_msgs::msg::ControllerStatus_Constants::STATUS_FALLBACK);
  m.message(g.text("qp failed"));
  m.deadline_misses(g.u32());
  m.deadline_miss_ratio(g.real());
  m.cycle_lateness(g.real());
  m.command_latency(g.real());
  m.command_latency_median(g.real());
  m.command_latency_p99(g.real());
}
inline void fill(ironflight_msgs::msg::SafetyStatus& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.armed(true);
  m.action(ironflight_msgs::msg::SafetyStatus_Constants::ACTION_LAND);
  m.latched(true);
  m.fired_rules() = {g.text("attitude"), g.text("tether")};
  m.message(g.text("landing"));
}
inline void fill(ironflight_msgs::msg::SafetyCommand& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.command(ironflight_msgs::msg::SafetyCommand_Constants::EMERGENCY_STOP);
  m.reason(g.text("operator"));
}
inline void fill(ironflight_msgs::msg::SafetyEvent& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.rule(g.text("tilt"));
  m.value(g.real());
  m.threshold(g.real());
  m.action(ironflight_msgs::msg::SafetyStatus_Constants::ACTION_HOLD);
}
inline void fill(ironflight_msgs::msg::FaultInjection& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.target(g.text("jet/2"));
  m.kind(g.text("flameout"));
  fill(m.start_time(), g);
  fill(m.duration(), g);
  m.magnitude(g.real());
}
inline void fill(ironflight_msgs::msg::Heartbeat& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.node_name(g.text("controller"));
  m.lifecycle_state_id(lifecycle_msgs::msg::State_Constants::PRIMARY_STATE_ACTIVE);
  m.sequence_number(g.u64());
  m.rejected_inputs(g.u64());
}
inline void fill(ironflight_msgs::msg::TetherState& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.tension(g.real());
  m.length(g.real());
  m.taut(true);
}
inline void fill(ironflight_msgs::msg::EstimatorHealth& m, ValueGenerator& g) {
  fill(m.header(), g);
  m.estimator(g.text("base"));
  m.status(ironflight_msgs::msg::EstimatorHealth_Constants::STATUS_DEGRADED);
  m.message(g.text("imu disagreement"));
}
inline void fill(ironflight_msgs::srv::InjectFault_Request& m, ValueGenerator& g) { fill(m.fault(), g); }
inline void fill(ironflight_msgs::srv::InjectFault_Response& m, ValueGenerator& g) {
  m.accepted(true);
  m.message(g.text("scheduled"));
}

// One generated type for typed tests: its class, its PubSubType, its ROS 2 name.
template <class MessageT, class PubSubT>
struct TypeEntry {
  using Message = MessageT;
  using PubSub = PubSubT;
  static const char* rosName();
};
#define IRONFLIGHT_IDL_ROS_NAME(M, P, N)          \
  template <>                                     \
  inline const char* TypeEntry<M, P>::rosName() { \
    return N;                                     \
  }
IRONFLIGHT_IDL_ALL_TYPES(IRONFLIGHT_IDL_ROS_NAME)
#undef IRONFLIGHT_IDL_ROS_NAME

// ::testing::Types<...> from an X-macro list (the leading void absorbs the first comma).
template <class Tuple>
struct DropFirst;
template <class First, class... Rest>
struct DropFirst<std::tuple<First, Rest...>> {
  template <template <class...> class List>
  using As = List<Rest...>;
};
#define IRONFLIGHT_IDL_TYPE_ENTRY(M, P, N) , ::ironflight::idl::test::TypeEntry<M, P>
using AllTypeEntries = std::tuple<void IRONFLIGHT_IDL_ALL_TYPES(IRONFLIGHT_IDL_TYPE_ENTRY)>;
using ProjectTypeEntries = std::tuple<void IRONFLIGHT_IDL_PROJECT_TYPES(IRONFLIGHT_IDL_TYPE_ENTRY)>;
#undef IRONFLIGHT_IDL_TYPE_ENTRY

// The ROS 2 rule: "pkg/msg/Name" -> "pkg::msg::dds_::Name_" (srv likewise).
inline std::string rosToDdsTypeName(const std::string& ros_name) {
  const auto first = ros_name.find('/');
  const auto second = ros_name.find('/', first + 1);
  if (first == std::string::npos || second == std::string::npos) {
    throw std::invalid_argument("rosToDdsTypeName: '" + ros_name + "' is not pkg/kind/Name");
  }
  return ros_name.substr(0, first) + "::" + ros_name.substr(first + 1, second - first - 1) +
         "::dds_::" + ros_name.substr(second + 1) + "_";
}

}  // namespace ironflight::idl::test
