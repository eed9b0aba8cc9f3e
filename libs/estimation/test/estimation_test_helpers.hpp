// Shared helpers for the estimation tests: run the base pose UKF on a synthetic
// truth source and collect its errors.
#pragma once

#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/estimation/synthetic_truth.hpp"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include "ironflight/testing/paths.hpp"

namespace ironflight::estimation::testing {

using ironflight::testing::sourceDir;

inline jet_model::JetModelParameters p250() {
  return jet_model::loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml");
}

inline SyntheticTruthParameters defaultTruth(double duration) {
  SyntheticTruthParameters t;
  t.duration = duration;
  t.jet_model = p250();
  return t;
}

struct BaseRunStats {
  double position_rmse = 0.0, orientation_rmse = 0.0, velocity_rmse = 0.0;
  double max_position_error = 0.0, max_orientation_error = 0.0;
  long samples = 0;
  BasePoseEstimate last;
};

// tamper: edit a frame before it reaches the filter. observe: per-step hook.
inline BaseRunStats runBasePose(const SyntheticTruthParameters& truth, const BasePoseUkfParameters& parameters,
                                double settle_time = 1.0, const std::function<void(TruthFrame&)>& tamper = {},
                                const std::function<void(const TruthFrame&, const BasePoseEstimate&)>& observe = {}) {
  SyntheticTruthSource source(truth);
  BasePoseUkf ukf;
  ukf.initialize(parameters);
  TruthFrame frame;
  BaseRunStats s;
  double sp = 0.0, so = 0.0, sv = 0.0;
  while (source.next(frame)) {
    if (tamper) tamper(frame);
    if (frame.imu) ukf.setImu(*frame.imu);
    for (const auto& c : frame.camera) ukf.setCamera(c);
    ukf.advance(frame.time);
    const BasePoseEstimate& o = ukf.getOutput();
    if (observe) observe(frame, o);
    if (!o.initialized || frame.time < settle_time) continue;
    const double ep = (o.position_world - frame.base.position).norm();
    const double eo = so3::angleBetween(o.orientation_world, frame.base.orientation);
    const double ev = (o.linear_velocity_world - frame.base.velocity).norm();
    sp += ep * ep;
    so += eo * eo;
    sv += ev * ev;
    s.max_position_error = std::max(s.max_position_error, ep);
    s.max_orientation_error = std::max(s.max_orientation_error, eo);
    ++s.samples;
  }
  if (s.samples > 0) {
    s.position_rmse = std::sqrt(sp / s.samples);
    s.orientation_rmse = std::sqrt(so / s.samples);
    s.velocity_rmse = std::sqrt(sv / s.samples);
  }
  s.last = ukf.getOutput();
  return s;
}

}  // namespace ironflight::estimation::testing
