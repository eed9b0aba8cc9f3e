// Generic Unscented Kalman Filter on a manifold (header-only template).
//
// The state lives on a space described by a traits type `Space`:
//   static constexpr int kDim;            // dimension of the tangent space
//   static constexpr bool kIsLinear;      // true: plain vector space (mean is a weighted sum)
//   using Point = ...;                    // the stored state (e.g. position + quaternion)
//   static Point plus(const Point& x, const Tangent& d);    // x ⊞ d
//   static Tangent minus(const Point& y, const Point& x);   // y ⊟ x, with x ⊞ (y ⊟ x) = y
//                                                           // and (x ⊞ d) ⊟ x = d for |d| within the chart
//   static bool isFinite(const Point& x);
// Measurements are described by a traits type of the same shape, so that a
// measured orientation is compared through ⊟ rather than by subtracting quaternions.
//
// Sigma points: scaled unscented transform (Merwe), parameters alpha, beta, kappa:
//   lambda = alpha^2 (n + kappa) - n,  X_0 = x,  X_±i = x ⊞ ±(sqrt((n + lambda) P))_i.
// Mean of sigma points on a manifold: iterative intrinsic (Karcher-style) averaging
//   m <- m ⊞ sum_i w_i (X_i ⊟ m)   until the step is below mean_tolerance,
// never a weighted average of quaternions. Covariances are formed from the
// tangent deviations X_i ⊟ m at the converged mean.
//
// Noise is additive in the tangent space (process Q, measurement R).
//
// Inputs:  predict(f, Q)   f: Point -> Point, the process model over one step
//          update<MSpace>(h, z, R, gate)   h: Point -> MSpace::Point
// Outputs: state(), covariance(), UpdateResult (innovation, its covariance, NIS,
//          accepted or the reason of the rejection), diagnostics() (Cholesky
//          failures and jitter applied).
// Robustness: the covariance is symmetrised after every step; when its Cholesky
// factorisation fails the filter records it and retries with growing diagonal jitter.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ironflight::estimation {

template <int N>
struct EuclideanSpace {
  static constexpr int kDim = N;
  static constexpr bool kIsLinear = true;
  using Point = Eigen::Matrix<double, N, 1>;
  using Tangent = Eigen::Matrix<double, N, 1>;
  // Plain vector arithmetic: x ⊞ d = x + d, y ⊟ x = y - x; finite: every coefficient finite.
  static Point plus(const Point& x, const Tangent& d) { return x + d; }
  static Tangent minus(const Point& y, const Point& x) { return y - x; }
  static bool isFinite(const Point& x) { return x.allFinite(); }
};

struct UkfParameters {
  double alpha = 0.5;             // spread of the sigma points (0 < alpha <= 1)
  double beta = 2.0;              // prior knowledge of the distribution (2 is optimal for Gaussians)
  double kappa = 0.0;             // secondary scaling; n + kappa > 0 required
  int mean_max_iterations = 10;   // intrinsic averaging on manifolds
  double mean_tolerance = 1e-9;   // [tangent units] stop when the averaging step is below
  double initial_jitter = 1e-12;  // relative to the mean diagonal, grown x100 per retry
  int max_jitter_attempts = 6;
};

// Throws std::invalid_argument ("ukf parameters: ...") at the first bad field; n: state (tangent) dimension.
inline void validate(const UkfParameters& p, int n) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("ukf parameters: " + what); };
  if (!(p.alpha > 0.0 && p.alpha <= 1.0)) fail("alpha must be in (0, 1]");
  if (!std::isfinite(p.beta) || p.beta < 0.0) fail("beta must be finite and >= 0");
  if (!std::isfinite(p.kappa) || n + p.kappa <= 0.0) fail("kappa must satisfy n + kappa > 0");
  if (p.mean_max_iterations < 1) fail("mean_max_iterations must be >= 1");
  if (!(p.mean_tolerance > 0.0)) fail("mean_tolerance must be > 0");
  if (!(p.initial_jitter > 0.0)) fail("initial_jitter must be > 0");
  if (p.max_jitter_attempts < 1) fail("max_jitter_attempts must be >= 1");
}

enum class UpdateOutcome {
  Accepted,
  NonFiniteMeasurement,  // z or R contains NaN/inf: rejected before any computation
  Gated,                 // NIS above the gate threshold
  SingularInnovation,    // innovation covariance not positive definite
  NotInitialized,
};

// Short English description of o, e.g. "gated (NIS above threshold)", for logs and health reasons.
inline const char* toString(UpdateOutcome o) {
  switch (o) {
    case UpdateOutcome::Accepted: return "accepted";
    case UpdateOutcome::NonFiniteMeasurement: return "non-finite measurement";
    case UpdateOutcome::Gated: return "gated (NIS above threshold)";
    case UpdateOutcome::SingularInnovation: return "singular innovation covariance";
    case UpdateOutcome::NotInitialized: return "filter not initialized";
  }
  return "unknown";
}

template <int M>
struct UpdateResult {
  UpdateOutcome outcome = UpdateOutcome::NotInitialized;
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();  // z ⊟ z_pred
  Eigen::Matrix<double, M, M> innovation_covariance = Eigen::Matrix<double, M, M>::Zero();
  double nis = std::numeric_limits<double>::quiet_NaN();  // innovation' S^-1 innovation
  // True when the update was applied to the state.
  bool accepted() const { return outcome == UpdateOutcome::Accepted; }
};

struct UkfDiagnostics {
  long cholesky_failures = 0;         // factorisations that needed jitter
  long unrecoverable_covariance = 0;  // jitter did not help: covariance reset to its diagonal
  long mean_not_converged = 0;        // intrinsic averaging hit mean_max_iterations
  double last_jitter = 0.0;
};

template <class Space>
class UnscentedKalmanFilter {
 public:
  static constexpr int N = Space::kDim;
  static constexpr int kSigmaCount = 2 * N + 1;
  using Point = typename Space::Point;
  using Tangent = Eigen::Matrix<double, N, 1>;
  using Covariance = Eigen::Matrix<double, N, N>;

  // Sets the sigma-point weights, the state x0 and covariance P0 (symmetrised), clears the diagnostics; throws
  // std::invalid_argument for bad parameters (as validate does) or a non-finite x0 or P0.
  void initialize(const UkfParameters& parameters, const Point& x0, const Covariance& P0) {
    validate(parameters, N);
    if (!Space::isFinite(x0)) throw std::invalid_argument("ukf: initial state is not finite");
    if (!P0.allFinite()) throw std::invalid_argument("ukf: initial covariance is not finite");
    parameters_ = parameters;
    const double n = N;
    const double lambda = parameters.alpha * parameters.alpha * (n + parameters.kappa) - n;
    spread_ = std::sqrt(n + lambda);
    wm0_ = lambda / (n + lambda);
    wc0_ = wm0_ + (1.0 - parameters.alpha * parameters.alpha + parameters.beta);
    wi_ = 1.0 / (2.0 * (n + lambda));
    weights_.setConstant(wi_);
    weights_(0) = wc0_;
    x_ = x0;
    P_ = symmetrized(P0);
    diagnostics_ = {};
    initialized_ = true;
  }

  // Accessors; state() and covariance() (over the tangent space at the state) are meaningful once initialized().
  bool initialized() const { return initialized_; }
  const Point& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  const UkfDiagnostics& diagnostics() const { return diagnostics_; }
  const UkfParameters& parameters() const { return parameters_; }

  // Replaces the estimate (e.g. after a reset from an absolute measurement).
  void setState(const Point& x, const Covariance& P) {
    x_ = x;
    P_ = symmetrized(P);
  }

  // Propagates every sigma point through f and recomputes mean and covariance.
  template <class F>
  void predict(F&& f, const Covariance& Q) {
    if (!initialized_) throw std::logic_error("ukf: predict before initialize");
    std::array<Point, kSigmaCount> sigma;
    makeSigmaPoints(sigma);
    for (auto& s : sigma) s = f(static_cast<const Point&>(s));
    Eigen::Matrix<double, N, kSigmaCount> dev;
    x_ = mean<Space>(sigma, dev);
    // Weighted outer products as one matrix product: P = D W D'.
    const Eigen::Matrix<double, N, kSigmaCount> weighted = dev * weights_.asDiagonal();
    Covariance P;
    P.noalias() = weighted * dev.transpose();
    P_ = symmetrized(Covariance(P + Q));
  }

  // Measurement update with measurement model h and additive noise R.
  // Rejected (state untouched) if z or R is not finite, or NIS > gate_threshold.
  template <class MSpace, class H>
  UpdateResult<MSpace::kDim> update(H&& h, const typename MSpace::Point& z,
                                    const Eigen::Matrix<double, MSpace::kDim, MSpace::kDim>& R,
                                    double gate_threshold = std::numeric_limits<double>::infinity()) {
    constexpr int M = MSpace::kDim;
    UpdateResult<M> result;
    if (!initialized_) return result;
    if (!MSpace::isFinite(z) || !R.allFinite()) {
      result.outcome = UpdateOutcome::NonFiniteMeasurement;
      return result;
    }
    std::array<Point, kSigmaCount> sigma;
    const Covariance L = makeSigmaPoints(sigma);
    std::array<typename MSpace::Point, kSigmaCount> zs;
    for (int i = 0; i < kSigmaCount; ++i) zs[i] = h(static_cast<const Point&>(sigma[i]));
    Eigen::Matrix<double, M, kSigmaCount> zdev;
    const typename MSpace::Point z_pred = mean<MSpace>(zs, zdev);
    // State deviations from the current mean: the sigma points are x_ ⊞ (0, +L, -L).
    Eigen::Matrix<double, N, kSigmaCount> xdev;
    xdev.col(0).setZero();
    xdev.template middleCols<N>(1) = L;
    xdev.template rightCols<N>() = -L;
    const Eigen::Matrix<double, M, kSigmaCount> zweighted = zdev * weights_.asDiagonal();
    Eigen::Matrix<double, M, M> S;
    S.noalias() = zweighted * zdev.transpose();
    Eigen::Matrix<double, N, M> Pxz;
    Pxz.noalias() = xdev * zweighted.transpose();
    S = symmetrized(Eigen::Matrix<double, M, M>(S + R));
    result.innovation = MSpace::minus(z, z_pred);
    result.innovation_covariance = S;
    Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    if (llt.info() != Eigen::Success || !result.innovation.allFinite()) {
      result.outcome = UpdateOutcome::SingularInnovation;
      return result;
    }
    result.nis = result.innovation.dot(llt.solve(result.innovation));
    if (!(result.nis <= gate_threshold)) {
      result.outcome = UpdateOutcome::Gated;
      return result;
    }
    // K = Pxz S^-1, computed as (S^-1 Pxz')'.
    const Eigen::Matrix<double, N, M> K = llt.solve(Pxz.transpose()).transpose();
    x_ = Space::plus(x_, K * result.innovation);
    P_ = symmetrized(Covariance(P_ - K * Pxz.transpose()));  // K S K' = K Pxz'
    result.outcome = UpdateOutcome::Accepted;
    return result;
  }

 private:
  template <int K>
  static Eigen::Matrix<double, K, K> symmetrized(const Eigen::Matrix<double, K, K>& A) {
    return 0.5 * (A + A.transpose());
  }

  // Lower Cholesky factor of P, with jitter when P lost positive definiteness.
  Covariance factor() {
    Eigen::LLT<Covariance> llt(P_);
    if (llt.info() == Eigen::Success) return llt.matrixL();
    ++diagnostics_.cholesky_failures;
    const double scale = std::max(P_.diagonal().cwiseAbs().mean(), 1e-300);
    double jitter = parameters_.initial_jitter * scale;
    for (int attempt = 0; attempt < parameters_.max_jitter_attempts; ++attempt, jitter *= 100.0) {
      Covariance Pj = P_;
      Pj.diagonal().array() += jitter;
      llt.compute(Pj);
      if (llt.info() == Eigen::Success) {
        P_ = Pj;
        diagnostics_.last_jitter = jitter;
        return llt.matrixL();
      }
    }
    // Last resort: keep the variances, drop the correlations.
    ++diagnostics_.unrecoverable_covariance;
    Covariance D = Covariance::Zero();
    D.diagonal() = P_.diagonal().cwiseAbs().cwiseMax(parameters_.initial_jitter * scale);
    P_ = D;
    return D.cwiseSqrt();
  }

  // Fills the sigma points and returns the scaled square root L they were built from.
  Covariance makeSigmaPoints(std::array<Point, kSigmaCount>& sigma) {
    const Covariance L = spread_ * factor();
    sigma[0] = x_;
    for (int i = 0; i < N; ++i) {
      sigma[1 + i] = Space::plus(x_, L.col(i));
      sigma[1 + N + i] = Space::plus(x_, -L.col(i));
    }
    return L;
  }

  // Weighted mean of points of space S, and the deviations (columns) of the points from it.
  template <class S, class Points, class Devs>
  typename S::Point mean(const Points& pts, Devs& dev) {
    using P = typename S::Point;
    if constexpr (S::kIsLinear) {
      P m = wm0_ * pts[0];
      for (int i = 1; i < kSigmaCount; ++i) m += wi_ * pts[i];
      for (int i = 0; i < kSigmaCount; ++i) dev.col(i) = S::minus(pts[i], m);
      return m;
    } else {
      P m = pts[0];
      bool converged = false;
      for (int it = 0; it < parameters_.mean_max_iterations; ++it) {
        for (int i = 0; i < kSigmaCount; ++i) dev.col(i) = S::minus(pts[i], m);
        const auto step = (wm0_ * dev.col(0) + wi_ * dev.rightCols(kSigmaCount - 1).rowwise().sum()).eval();
        m = S::plus(m, step);
        if (step.norm() < parameters_.mean_tolerance) {
          // The step is negligible: shifting the deviations is exact to O(step^2).
          dev.colwise() -= step;
          converged = true;
          break;
        }
      }
      if (!converged) {
        ++diagnostics_.mean_not_converged;
        for (int i = 0; i < kSigmaCount; ++i) dev.col(i) = S::minus(pts[i], m);
      }
      return m;
    }
  }

  UkfParameters parameters_;
  bool initialized_ = false;
  double spread_ = 1.0, wm0_ = 0.0, wc0_ = 0.0, wi_ = 0.0;
  Eigen::Matrix<double, kSigmaCount, 1> weights_ = Eigen::Matrix<double, kSigmaCount, 1>::Zero();  // covariance weights
  Point x_{};
  Covariance P_ = Covariance::Zero();
  UkfDiagnostics diagnostics_;
};

}  // namespace ironflight::estimation
