// Base pose UKF on the synthetic flight truth: accuracy, yaw wrap, camera
// dropout and recovery, NaN/outlier rejection, latency compensation, health.
#include "estimation_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>

using namespace ironflight::estimation;
using namespace ironflight::estimation::testing;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(BasePoseUkf, TracksSyntheticFlightWithinBounds) {
  const auto truth = defaultTruth(10.0);
  int ok_steps = 0, steps = 0;
  double worst_normalized = 0.0;
  const auto s =
      runBasePose(truth, basePoseParametersFor(truth), 1.0, {}, [&](const TruthFrame& f, const BasePoseEstimate& o) {
        if (f.time < 1.0) return;
        ++steps;
        ok_steps += o.health == EstimatorHealth::Ok;
        // Position error against its reported standard deviation.
        for (int i = 0; i < 3; ++i) {
          const double e = o.position_world(i) - f.base.position(i);
          worst_normalized = std::max(worst_normalized, std::abs(e) / std::sqrt(o.pose_covariance(i, i)));
        }
      });
  std::printf("rmse: position %.4f m, orientation %.4f deg, velocity %.4f m/s\n", s.position_rmse,
              s.orientation_rmse / kDeg, s.velocity_rmse);
  EXPECT_LT(s.position_rmse, 0.005);
  EXPECT_LT(s.orientation_rmse, 0.3 * kDeg);
  EXPECT_LT(s.velocity_rmse, 0.02);
  EXPECT_EQ(ok_steps, steps);
  EXPECT_LT(worst_normalized, 6.0) << "reported covariance is far too small";
  EXPECT_EQ(s.last.counters.camera_rejected_non_finite, 0);
  // No false alarm from the frozen-sensor and plausibility checks on noisy sensors.
  EXPECT_EQ(s.last.counters.camera_rejected_stuck, 0);
  EXPECT_EQ(s.last.counters.camera_rejected_implausible, 0);
  EXPECT_EQ(s.last.counters.imu_rejected_stuck, 0);
  EXPECT_GT(s.last.counters.camera_accepted, 1500);
  // The biases are observable: the estimate approaches the simulated ones.
  EXPECT_LT((s.last.gyro_bias - truth.sensors.gyro_bias).norm(), 1e-3);
  EXPECT_LT((s.last.accel_bias - truth.sensors.accel_bias).norm(), 0.03);
  // nav_msgs/Odometry covariances: symmetric, positive definite.
  EXPECT_LT((s.last.pose_covariance - s.last.pose_covariance.transpose()).norm(), 1e-12);
  EXPECT_EQ(Eigen::LLT<Matrix6d>(s.last.pose_covariance).info(), Eigen::Success);
  EXPECT_EQ(Eigen::LLT<Matrix6d>(s.last.twist_covariance).info(), Eigen::Success);
}

TEST(BasePoseUkf, OrientationUnitAndContinuousThroughYawWrap) {
  auto truth = defaultTruth(8.0);
  truth.trajectory.yaw_rate = 3.0;  // ~4 crossings of +-pi
  truth.trajectory.initial_yaw = 2.5;
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  bool have_previous = false;
  double max_jump = 0.0, max_norm_error = 0.0, previous_yaw = 0.0;
  int crossings = 0;
  const auto s =
      runBasePose(truth, basePoseParametersFor(truth), 0.5, {}, [&](const TruthFrame&, const BasePoseEstimate& o) {
        if (!o.initialized) return;
        max_norm_error = std::max(max_norm_error, std::abs(o.orientation_world.norm() - 1.0));
        const Eigen::Matrix3d R = o.orientation_world.toRotationMatrix();
        const double yaw = std::atan2(R(1, 0), R(0, 0));
        if (have_previous) {
          max_jump = std::max(max_jump, so3::angleBetween(previous, o.orientation_world));
          if (std::abs(yaw - previous_yaw) > M_PI) ++crossings;
        }
        previous = o.orientation_world;
        previous_yaw = yaw;
        have_previous = true;
      });
  EXPECT_GE(crossings, 3);
  EXPECT_LT(max_norm_error, 1e-9);
  EXPECT_LT(max_jump, 4.0 / 400.0 + 0.01);  // |omega| dt plus a margin: no flips
  EXPECT_LT(s.max_orientation_error, 1.0 * kDeg);
  EXPECT_LT(s.position_rmse, 0.01);
}

TEST(BasePoseUkf, CameraDropoutDegradesThenRecovers) {
  auto truth = defaultTruth(9.0);
  truth.sensors.camera_dropouts = {{5.0, 6.0}};
  double std_before = 0.0, std_end_of_dropout = 0.0, max_error_dropout = 0.0, max_error_after = 0.0;
  bool degraded_seen = false, ok_after = false;
  std::string reason;
  const auto s =
      runBasePose(truth, basePoseParametersFor(truth), 1.0, {}, [&](const TruthFrame& f, const BasePoseEstimate& o) {
        const double e = (o.position_world - f.base.position).norm();
        const double sd = std::sqrt(o.pose_covariance.block<3, 3>(0, 0).trace());
        if (f.time > 4.9 && f.time < 5.0) std_before = sd;
        if (f.time > 5.0 && f.time < 6.0 + 0.03) {
          max_error_dropout = std::max(max_error_dropout, e);
          std_end_of_dropout = std::max(std_end_of_dropout, sd);
        }
        if (o.health == EstimatorHealth::Degraded && f.time > 5.0 && f.time < 6.1) {
          degraded_seen = true;
          reason = o.reason;
        }
        if (f.time > 6.5) {
          max_error_after = std::max(max_error_after, e);
          ok_after = o.health == EstimatorHealth::Ok;
        }
      });
  std::printf("dropout: max position error %.4f m, after %.4f m, position std %.4f -> %.4f m\n", max_error_dropout,
              max_error_after, std_before, std_end_of_dropout);
  EXPECT_TRUE(degraded_seen);
  EXPECT_NE(reason.find("camera lost"), std::string::npos) << reason;
  EXPECT_GT(std_end_of_dropout, 3.0 * std_before) << "covariance must grow without the camera";
  EXPECT_LT(max_error_dropout, 0.05);
  EXPECT_LT(max_error_after, 0.01);
  EXPECT_TRUE(ok_after);
  EXPECT_GT(s.last.counters.ahrs_tilt_updates, 50) << "tilt aiding runs while the camera is lost";
}

// The camera's world frame jumps (tracking relocalisation): after the
// configured number of consecutive rejections the filter re-initialises from it.
TEST(BasePoseUkf, ResetsFromCameraAfterPersistentRejections) {
  const auto truth = defaultTruth(6.0);
  const Eigen::Vector3d jump(0.4, 0.0, 0.0);
  double error_to_shifted_end = 1.0;
  const auto s = runBasePose(
      truth, basePoseParametersFor(truth), 1.0,
      [&](TruthFrame& f) {
        for (auto& c : f.camera)
          if (c.stamp >= 3.0) c.position_world += jump;
      },
      [&](const TruthFrame& f, const BasePoseEstimate& o) {
        error_to_shifted_end = (o.position_world - (f.base.position + jump)).norm();
      });
  EXPECT_EQ(s.last.counters.resets_from_camera, 1);
  EXPECT_GE(s.last.counters.camera_gated, basePoseParametersFor(truth).reset_after_consecutive_rejections);
  EXPECT_LT(error_to_shifted_end, 0.01);
  EXPECT_EQ(s.last.health, EstimatorHealth::Ok);
}

// Samples older than the fusion horizon cannot be fused at their stamp: they
// are counted as too late and the camera is reported lost.
TEST(BasePoseUkf, CameraLaterThanFusionDelayIsCountedAndDegrades) {
  auto truth = defaultTruth(3.0);
  truth.sensors.camera_latency = 0.06;
  auto p = basePoseParametersFor(truth);
  p.fusion_delay = 0.03;
  const auto s = runBasePose(truth, p, 1.0);
  EXPECT_GT(s.last.counters.camera_too_late, 300);
  EXPECT_EQ(s.last.counters.camera_accepted, 0);
  EXPECT_EQ(s.last.health, EstimatorHealth::Degraded);
  EXPECT_NE(s.last.reason.find("too late"), std::string::npos) << s.last.reason;
}

TEST(BasePoseUkf, RejectsNonFiniteAndOutlierCameraSamples) {
  const auto truth = defaultTruth(6.0);
  long injected_nan = 0, injected_outliers = 0, camera_count = 0;
  const auto s = runBasePose(truth, basePoseParametersFor(truth), 1.0, [&](TruthFrame& f) {
    for (auto& c : f.camera) {
      ++camera_count;
      if (c.stamp < 1.0) continue;
      if (camera_count % 40 == 0) {
        c.position_world.x() = std::nan("");
        ++injected_nan;
      } else if (camera_count % 40 == 20) {
        c.position_world += Eigen::Vector3d(0.3, -0.2, 0.1);  // a tracking glitch
        ++injected_outliers;
      } else if (camera_count % 40 == 30) {
        c.orientation_world.coeffs() << INFINITY, 0, 0, 1;
        ++injected_nan;
      }
    }
  });
  ASSERT_GT(injected_nan, 10);
  EXPECT_EQ(s.last.counters.camera_rejected_non_finite, injected_nan);
  EXPECT_GE(s.last.counters.camera_gated, injected_outliers);
  EXPECT_LT(s.last.counters.camera_gated, injected_outliers + 20);
  EXPECT_EQ(s.last.counters.resets_from_camera, 0);
  EXPECT_LT(s.max_position_error, 0.02);
  EXPECT_LT(s.position_rmse, 0.005);
  EXPECT_EQ(s.last.health, EstimatorHealth::Ok);
}

// A frozen camera (the plant's `stuck` fault: the last pose repeated, bit for
// bit, with fresh stamps) is no position aiding: rejected, health degraded.
TEST(BasePoseUkf, StuckCameraIsRejectedAndDegrades) {
  const auto truth = defaultTruth(4.5);
  std::optional<CameraSample> frozen;
  auto freeze = [&](TruthFrame& f) {
    for (auto& c : f.camera) {
      if (c.stamp < 3.0) {
        frozen = c;
        continue;
      }
      const double stamp = c.stamp;
      c = *frozen;
      c.stamp = stamp;
    }
  };
  EstimatorHealth health_at_3_3 = EstimatorHealth::Ok;
  const auto s = runBasePose(truth, basePoseParametersFor(truth), 1.0, freeze,
                             [&](const TruthFrame& f, const BasePoseEstimate& o) {
                               if (std::abs(f.time - 3.3) < 1e-9) health_at_3_3 = o.health;
                             });
  EXPECT_GT(s.last.counters.camera_rejected_stuck, 250);
  EXPECT_EQ(health_at_3_3, EstimatorHealth::Degraded);
  EXPECT_EQ(s.last.health, EstimatorHealth::Degraded);
  EXPECT_NE(s.last.reason.find("camera stuck"), std::string::npos) << s.last.reason;
  // Disabled (noise-free synthetic cameras): the frozen pose is not refused as stuck.
  auto p = basePoseParametersFor(truth);
  p.camera_stuck_after = 0;
  EXPECT_EQ(runBasePose(truth, p, 1.0, freeze).last.counters.camera_rejected_stuck, 0);
}

// camera_stuck_after / imu_stuck_after are a debounce: a shorter run of
// bit-identical samples (a driver repeating a frame) is fused as before.
TEST(BasePoseUkf, ShortRunsOfIdenticalSamplesAreNotStuck) {
  const auto truth = defaultTruth(5.0);
  const auto p0 = basePoseParametersFor(truth);
  ASSERT_EQ(p0.camera_stuck_after, 3);
  ASSERT_EQ(p0.imu_stuck_after, 10);
  for (int camera_repeats : {p0.camera_stuck_after - 1, p0.camera_stuck_after}) {
    const int imu_repeats = camera_repeats == p0.camera_stuck_after ? p0.imu_stuck_after : p0.imu_stuck_after - 1;
    SCOPED_TRACE("camera repeats " + std::to_string(camera_repeats) + ", IMU repeats " + std::to_string(imu_repeats));
    long camera_count = 0, imu_count = 0, events = 0, imu_events = 0;
    CameraSample last_camera;
    ImuSample last_imu;
    const auto s = runBasePose(truth, p0, 1.0, [&](TruthFrame& f) {
      if (f.imu) {
        // Every 200th IMU sample starts a run of imu_repeats copies.
        const long k = imu_count++ % 200;
        if (k >= 1 && k <= imu_repeats && f.time > 1.0) {
          const double stamp = f.imu->stamp;
          *f.imu = last_imu;
          f.imu->stamp = stamp;
          if (k == 1) ++imu_events;
        } else {
          last_imu = *f.imu;
        }
      }
      for (auto& c : f.camera) {
        const long k = camera_count++ % 50;
        if (k >= 1 && k <= camera_repeats && c.stamp > 1.0) {
          const double stamp = c.stamp;
          c = last_camera;
          c.stamp = stamp;
          if (k == 1) ++events;
        } else {
          last_camera = c;
        }
      }
    });
    ASSERT_GT(events, 10);
    ASSERT_GT(imu_events, 5);
    if (camera_repeats < p0.camera_stuck_after) {
      EXPECT_EQ(s.last.counters.camera_rejected_stuck, 0);
      EXPECT_EQ(s.last.counters.imu_rejected_stuck, 0);
    } else {
      EXPECT_EQ(s.last.counters.camera_rejected_stuck, events);  // the last copy of each run
      EXPECT_EQ(s.last.counters.imu_rejected_stuck, imu_events);
    }
    EXPECT_EQ(s.last.health, EstimatorHealth::Ok) << s.last.reason;
    EXPECT_LT(s.max_position_error, 0.02);
  }
}

// Garbage camera samples (the plant's cycle NaN, +inf, -inf, 1e9 on every
// field): the finite 1e9 ones are implausible and refused outright. They used
// to be gated, and after reset_after_consecutive_rejections the filter
// re-initialised at 1e9 m with health OK.
TEST(BasePoseUkf, ImplausibleCameraSamplesAreRefusedAndNeverReinitialise) {
  const auto truth = defaultTruth(4.0);
  long n = 0;
  double max_error_after = 0.0;
  EstimatorHealth health_at_3_5 = EstimatorHealth::Ok;
  long gated_before = -1;
  const auto s = runBasePose(
      truth, basePoseParametersFor(truth), 1.0,
      [&](TruthFrame& f) {
        for (auto& c : f.camera) {
          if (c.stamp < 3.0) continue;
          const double v = (n % 4 == 0) ? NAN : (n % 4 == 1) ? INFINITY : (n % 4 == 2) ? -INFINITY : 1e9;
          ++n;
          c.position_world.setConstant(v);
          c.linear_velocity_world.setConstant(v);
          c.angular_velocity_world.setConstant(v);
          c.orientation_world.coeffs().setConstant(v);
        }
      },
      [&](const TruthFrame& f, const BasePoseEstimate& o) {
        if (f.time > 3.0) max_error_after = std::max(max_error_after, (o.position_world - f.base.position).norm());
        if (std::abs(f.time - 3.5) < 1e-9) health_at_3_5 = o.health;
        if (f.time <= 3.0) gated_before = o.counters.camera_gated;
      });
  ASSERT_GT(n, 100);
  EXPECT_EQ(s.last.counters.resets_from_camera, 0);
  EXPECT_GE(s.last.counters.camera_rejected_implausible, n / 4);
  EXPECT_EQ(s.last.counters.camera_gated, gated_before) << "no garbage sample reaches the gate";
  EXPECT_EQ(health_at_3_5, EstimatorHealth::Degraded);
  EXPECT_LT(max_error_after, 1.0) << "the estimate stays the IMU-only prediction, not the garbage";
  EXPECT_NE(s.last.reason.find("implausible"), std::string::npos) << s.last.reason;
  // A camera beyond the workspace bound is implausible even when the rest of the sample is fine.
  auto p = basePoseParametersFor(truth);
  p.camera_workspace_bound = 0.05;
  const auto far = runBasePose(truth, p, 1.0);
  EXPECT_EQ(far.last.counters.camera_accepted, 0);
  EXPECT_GT(far.last.counters.camera_rejected_implausible, 0);
}

// A frozen IMU (the last sample repeated with fresh stamps) is no IMU: the
// samples are rejected, the IMU times out and the health is failed.
TEST(BasePoseUkf, StuckImuIsRejectedAndFails) {
  const auto truth = defaultTruth(3.5);
  std::optional<ImuSample> frozen;
  double failed_at = -1.0;
  const auto s = runBasePose(
      truth, basePoseParametersFor(truth), 1.0,
      [&](TruthFrame& f) {
        if (!f.imu) return;
        if (f.imu->stamp < 3.0) {
          frozen = *f.imu;
          return;
        }
        const double stamp = f.imu->stamp;
        *f.imu = *frozen;
        f.imu->stamp = stamp;
      },
      [&](const TruthFrame& f, const BasePoseEstimate& o) {
        if (failed_at < 0.0 && f.time > 3.0 && o.health == EstimatorHealth::Failed) failed_at = f.time;
      });
  EXPECT_GT(s.last.counters.imu_rejected_stuck, 100);
  EXPECT_EQ(s.last.health, EstimatorHealth::Failed);
  EXPECT_NE(s.last.reason.find("IMU stuck"), std::string::npos) << s.last.reason;
  // imu_stuck_after samples at 400 Hz, then imu_timeout.
  const auto p = basePoseParametersFor(truth);
  EXPECT_GT(failed_at, 3.0 + p.imu_timeout);
  EXPECT_LT(failed_at, 3.0 + p.imu_stuck_after / p.nominal_imu_rate_hz + p.imu_timeout + 0.01);
}

TEST(BasePoseUkf, LatencyCompensationBeatsFusingOnArrival) {
  auto truth = defaultTruth(8.0);
  truth.sensors.camera_latency = 0.03;
  auto compensated = basePoseParametersFor(truth);
  auto uncompensated = compensated;
  uncompensated.compensate_latency = false;
  // Without compensation the delayed samples look like outliers: widen the gates
  // so the comparison is about accuracy, not rejection.
  uncompensated.camera_pose_twist_gate_nis = 1e9;
  const auto a = runBasePose(truth, compensated, 1.0);
  const auto b = runBasePose(truth, uncompensated, 1.0);
  std::printf("position rmse: compensated %.4f m, fused on arrival %.4f m\n", a.position_rmse, b.position_rmse);
  EXPECT_LT(a.position_rmse, 0.006);
  EXPECT_LT(a.orientation_rmse, 0.3 * kDeg);
  EXPECT_LT(a.position_rmse, 0.5 * b.position_rmse) << "uncompensated " << b.position_rmse;
  EXPECT_LT(a.velocity_rmse, b.velocity_rmse);
}

TEST(BasePoseUkf, ReportsFailureWhenImuStops) {
  const auto truth = defaultTruth(4.0);
  std::string reason_at_end;
  EstimatorHealth health_at_end = EstimatorHealth::Ok;
  EstimatorHealth health_before = EstimatorHealth::Failed;
  runBasePose(
      truth, basePoseParametersFor(truth), 1.0,
      [](TruthFrame& f) {
        if (f.time > 3.0) f.imu.reset();
      },
      [&](const TruthFrame& f, const BasePoseEstimate& o) {
        if (f.time > 2.9 && f.time < 3.0) health_before = o.health;
        health_at_end = o.health;
        reason_at_end = o.reason;
      });
  EXPECT_EQ(health_before, EstimatorHealth::Ok);
  EXPECT_EQ(health_at_end, EstimatorHealth::Failed);
  EXPECT_NE(reason_at_end.find("no IMU"), std::string::npos) << reason_at_end;
}

TEST(BasePoseUkf, WaitsForCameraBeforeInitialising) {
  const auto truth = defaultTruth(1.0);
  BasePoseUkf ukf;
  ukf.initialize(basePoseParametersFor(truth));
  ukf.advance(0.0);
  EXPECT_FALSE(ukf.getOutput().initialized);
  EXPECT_EQ(ukf.getOutput().health, EstimatorHealth::Failed);
  EXPECT_NE(ukf.getOutput().reason.find("not initialised"), std::string::npos);
  ImuSample imu;
  imu.angular_velocity.x() = std::nan("");
  ukf.setImu(imu);
  EXPECT_EQ(ukf.getOutput().counters.imu_rejected_non_finite, 1);
}

TEST(BasePoseUkf, ValidatesParametersNamingTheField) {
  BasePoseUkfParameters p;
  p.gyro_noise_density = -1.0;
  try {
    validate(p);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_noise_density"), std::string::npos);
  }
  p = {};
  p.camera_in_base.orientation.coeffs() << 0.0, 0.0, 0.0, 2.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.imu_buffer_capacity = 8;  // cannot hold the fusion delay at 400 Hz
  EXPECT_THROW(validate(p), std::invalid_argument);
}

// A corrupted but finite IMU frame (the plant's `garbage` fault sends 1e9) must
// not be integrated: one such gyro sample would spin the attitude by 2.5e6 rad.
TEST(BasePoseUkf, RejectsOutOfRangeImuSamples) {
  const auto truth = defaultTruth(6.0);
  long imu_count = 0, injected = 0;
  const auto s = runBasePose(truth, basePoseParametersFor(truth), 1.0, [&](TruthFrame& f) {
    if (!f.imu) return;
    ++imu_count;
    if (f.time < 1.0) return;
    if (imu_count % 100 == 0) {
      f.imu->angular_velocity.y() = 1e9;
      ++injected;
    } else if (imu_count % 100 == 50) {
      f.imu->linear_acceleration.x() = -1e9;
      ++injected;
    }
  });
  ASSERT_GT(injected, 20);
  EXPECT_EQ(s.last.counters.imu_rejected_out_of_range, injected);
  EXPECT_EQ(s.last.counters.imu_rejected_non_finite, 0);
  EXPECT_LT(s.position_rmse, 0.005);
  EXPECT_LT(s.max_position_error, 0.02);
  EXPECT_EQ(s.last.health, EstimatorHealth::Ok);
}

// A failed IMU (gyro and accelerometer biased by 0.3 on every axis from t = 3 s):
// the camera is gated sample after sample, the filter re-initialises from it
// again and again; the second re-initialisation within the window reports
// the estimator failed (a single one, a relocalisation, does not: above).
TEST(BasePoseUkf, BiasedImuIsReportedInconsistentWithTheCameraAndFails) {
  const auto truth = defaultTruth(5.0);
  const double fault_at = 3.0;
  double failed_at = -1.0;
  bool failed_before = false;
  std::string reason;
  const auto s = runBasePose(
      truth, basePoseParametersFor(truth), 1.0,
      [&](TruthFrame& f) {
        if (f.time >= fault_at && f.imu) {
          f.imu->angular_velocity += Eigen::Vector3d::Constant(0.3);
          f.imu->linear_acceleration += Eigen::Vector3d::Constant(0.3);
        }
      },
      [&](const TruthFrame& f, const BasePoseEstimate& o) {
        if (!o.initialized || o.health != EstimatorHealth::Failed) return;
        if (f.time < fault_at) failed_before = true;
        if (failed_at < 0.0) {
          failed_at = f.time;
          reason = o.reason;
        }
      });
  std::printf("biased IMU: failed %.3f s after the fault, %ld re-initialisations: %s\n", failed_at - fault_at,
              s.last.counters.resets_from_camera, reason.c_str());
  EXPECT_FALSE(failed_before);
  ASSERT_GE(failed_at, fault_at) << "a biased IMU must be reported";
  EXPECT_LT(failed_at - fault_at, 0.6);
  EXPECT_NE(reason.find("IMU and camera inconsistent"), std::string::npos) << reason;
  EXPECT_EQ(s.last.health, EstimatorHealth::Failed) << "the failure lasts while the IMU stays biased";
}
