// SO(3) helpers shared by the estimators: hat map, exponential and logarithm
// between rotation vectors and unit quaternions.
//
// Conventions: a quaternion q maps vectors of its child frame to its parent
// frame (v_parent = q * v_child). Perturbations are applied on the right
// (body side): q ⊞ d = q * exp(d), q2 ⊟ q1 = log(q1^-1 * q2).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>

namespace ironflight::estimation::so3 {

// Skew-symmetric (cross-product) matrix of w: hat(w) * v = w x v.
inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

// Unit quaternion of the rotation vector w (angle |w| about w/|w|).
inline Eigen::Quaterniond exp(const Eigen::Vector3d& w) {
  const double angle2 = w.squaredNorm();
  double s, c;
  if (angle2 < 1e-4) {
    // Taylor series (next terms < 1e-16 relative below 0.01 rad): no libm call on the hot path.
    c = 1.0 - angle2 / 8.0 + angle2 * angle2 / 384.0;
    s = 0.5 - angle2 / 48.0 + angle2 * angle2 / 3840.0;
  } else {
    const double angle = std::sqrt(angle2);
    c = std::cos(0.5 * angle);
    s = std::sin(0.5 * angle) / angle;
  }
  return Eigen::Quaterniond(c, s * w.x(), s * w.y(), s * w.z());
}

// Rotation vector of q, angle in [0, pi] (the double cover is resolved by
// taking the shortest rotation).
inline Eigen::Vector3d log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  const double ratio = sin_half / q.w();  // tan(angle / 2)
  if (ratio < 1e-2) {
    // atan(r)/r series (next term r^6/7 < 2e-13 relative): no libm call on the hot path.
    const double r2 = ratio * ratio;
    return (2.0 / q.w()) * (1.0 - r2 / 3.0 + r2 * r2 / 5.0) * v;
  }
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return (angle / sin_half) * v;
}

// Angle [rad] of the rotation between a and b.
inline double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return log(a.conjugate() * b).norm();
}

}  // namespace ironflight::estimation::so3

namespace ironflight::estimation {

// SO(3) as a UKF state or measurement space (see ukf.hpp): unit quaternion
// stored, 3-dof rotation vector tangent, right (body-side) perturbation.
struct RotationSpace {
  static constexpr int kDim = 3;
  static constexpr bool kIsLinear = false;
  using Point = Eigen::Quaterniond;
  using Tangent = Eigen::Vector3d;
  // q ⊞ d = q * exp(d), renormalised; a ⊟ b = log(b^-1 * a) (body-side, see above); finite: no NaN/inf coefficient.
  static Point plus(const Point& q, const Tangent& d) { return (q * so3::exp(d)).normalized(); }
  static Tangent minus(const Point& a, const Point& b) { return so3::log(b.conjugate() * a); }
  static bool isFinite(const Point& q) { return q.coeffs().allFinite(); }
};

}  // namespace ironflight::estimation
