// Conversions between message types and the plain types the libraries use
// (nanoseconds, seconds, Eigen). One place for them, so components stay thin.
#pragma once

#include <Eigen/Dense>
#include <builtin_interfaces/msg/Time.h>
#include <geometry_msgs/msg/Point.h>
#include <geometry_msgs/msg/Quaternion.h>
#include <geometry_msgs/msg/Vector3.h>

#include <cmath>
#include <cstdint>

namespace ironflight::framework {

// ns (or s) since the epoch to a Time; negative times floor, so nanosec stays in [0, 1e9). Seconds round to the ns.
inline builtin_interfaces::msg::Time toTimeMsg(std::int64_t ns) {
  builtin_interfaces::msg::Time t;
  const std::int64_t sec = ns >= 0 ? ns / 1000000000 : (ns - 999999999) / 1000000000;
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(ns - sec * 1000000000));
  return t;
}
inline builtin_interfaces::msg::Time toTimeMsg(double seconds) {
  return toTimeMsg(static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}
// A Time to ns (or s) since the epoch.
inline std::int64_t toNanoseconds(const builtin_interfaces::msg::Time& t) {
  return static_cast<std::int64_t>(t.sec()) * 1000000000LL + t.nanosec();
}
inline double toSeconds(const builtin_interfaces::msg::Time& t) { return static_cast<double>(toNanoseconds(t)) * 1e-9; }

// Vectors between messages and Eigen, component by component (no frame change).
inline geometry_msgs::msg::Vector3 toVector3Msg(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}
inline Eigen::Vector3d toEigen(const geometry_msgs::msg::Vector3& m) { return {m.x(), m.y(), m.z()}; }

// The same for points.
inline geometry_msgs::msg::Point toPointMsg(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Point m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}
inline Eigen::Vector3d toEigen(const geometry_msgs::msg::Point& m) { return {m.x(), m.y(), m.z()}; }

// Quaternions between messages and Eigen, component by component (not normalised).
inline geometry_msgs::msg::Quaternion toQuaternionMsg(const Eigen::Quaterniond& q) {
  geometry_msgs::msg::Quaternion m;
  m.x(q.x());
  m.y(q.y());
  m.z(q.z());
  m.w(q.w());
  return m;
}
inline Eigen::Quaterniond toEigen(const geometry_msgs::msg::Quaternion& m) {
  return Eigen::Quaterniond(m.w(), m.x(), m.y(), m.z());
}

}  // namespace ironflight::framework
