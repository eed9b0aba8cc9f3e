// Multi-rate LPV MPC: sparse stage-wise QP with a fixed pattern.
//
// Decision variables (x₀, q₀ and the throttle segment in force are data):
//   x_k   k = 1..N      26 states (StateIndex)
//   q_k   k = 1..K      8 arm joint positions; Δq_k = q_{k+1} − q_k; q_k = q_K
//                       beyond the joint control horizon K (≤ N)
//   u_s   s = 1..S−1    4 throttles of the 10 Hz segment s (segment 0 = now)
//   σ_k   k = B..N      4 slacks of the soft thrust bounds at node k (B = end
//                       of the fine part)
// Rows: Euler dynamics (26 per step), joint increments (8 per step), joint
// positions (8 per node), throttles (4 per segment), soft thrust bounds (2×4
// per node), slacks (4). Every cycle only values change.
#include "ironflight/flight_control/multi_rate_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ironflight::flight_control {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using SI = StateIndex;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

double wrapNear(double angle, double target) {
  // angle + 2πk closest to target
  const double two_pi = 2.0 * M_PI;
  return angle + two_pi * std::round((target - angle) / two_pi);
}

template <typename M>
void requireFinite(const M& m, const std::string& field) {
  if (!m.allFinite()) throw std::invalid_argument("MpcInput." + field + " must be finite");
}
}  // namespace

const char* toString(MpcStatus status) {
  switch (status) {
    case MpcStatus::Ok: return "ok";
    case MpcStatus::Fallback: return "fallback";
    case MpcStatus::Failed: return "failed";
  }
  return "unknown";
}

Eigen::Matrix3d rpyRateToAngularVelocity(const Eigen::Vector3d& rpy) {
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Eigen::Matrix3d E;
  E << cy * cp, -sy, 0.0,  //
      sy * cp, cy, 0.0,    //
      -sp, 0.0, 1.0;
  return E;
}

struct MultiRateMpc::Impl {
  MpcParameters p;
  bool initialized = false;
  bool has_input = false;
  MpcInput input;
  MpcOutput output;

  std::vector<double> dt, tau;  // step durations, node offsets
  int N = 0, S = 0, n = 0;
  int K = 0;                          // nodes with free joints; q_k = q_K for k > K
  int B = 1;                          // first node with (soft) thrust bounds: the end of the fine part
  std::vector<int> seg_min, seg_max;  // structural throttle segments of each step
  int off_q = 0, off_u = 0, off_slack = 0;
  bool a_mask[kNumStates][kNumStates] = {};

  qp::QpSolver solver;
  qp::QpProblem problem;
  bool solver_ready = false;
  Eigen::VectorXd warm_x, warm_y;
  bool have_warm = false;
  double warm_segment = 0.0;  // throttle segment index (floor(t / Tp)) of the warm start
  int row_u = 0;              // first constraint row of the throttle bounds

  Eigen::Vector3d int_com = Eigen::Vector3d::Zero(), int_rpy = Eigen::Vector3d::Zero();
  double last_time = std::numeric_limits<double>::quiet_NaN();
  double last_alpha = std::numeric_limits<double>::quiet_NaN();

  // Last good plan, for the fallback.
  bool have_plan = false;
  double plan_time = 0.0;
  std::vector<PredictedNode> plan_nodes;
  std::vector<ThrottleSegment> plan_segments;

  int X(int k) const { return (k - 1) * kNumStates; }
  int Q(int k) const { return off_q + (std::min(k, K) - 1) * kNumJoints; }
  int U(int s) const { return off_u + (s - 1) * kJetCount; }
  int Sl(int k) const { return off_slack + (k - B) * kJetCount; }

  // The continuous-time LPV model, frozen at the current point.
  struct LinearModel {
    Eigen::Matrix<double, kNumStates, kNumStates> Ac = Eigen::Matrix<double, kNumStates, kNumStates>::Zero();
    Eigen::Matrix<double, 6, kNumJoints> Bq = Eigen::Matrix<double, 6, kNumJoints>::Zero();  // rows p, L
    JetVector Bu, c_jet;
    Eigen::Matrix<double, 6, 1> c_joint;
  };
  // This cycle's throttle segments: 0 = [.., φ) in force now, s ≥ 1 = [φ + (s−1)Tp, φ + s Tp).
  struct SegmentClock {
    double n_now = 0.0;       // floor(t / Tp): the 10 Hz segment index of now
    double seg0_start = 0.0;  // [s] absolute start of segment 0
    double phi = 0.0;         // [s] time left in segment 0, in (0, Tp]
    double Tp = 0.0;
    int S = 0;
    double start(int s) const { return s == 0 ? -kInf : phi + (s - 1) * Tp; }  // relative to now
    double end(int s) const { return s == S - 1 ? kInf : phi + s * Tp; }
  };
  // Constraint rows under construction: the triplets of A and the bounds.
  struct ConstraintRows {
    std::vector<Eigen::Triplet<double>> t;
    std::vector<double> lo, hi;
    int row = 0;
  };

  void setupStructure();
  void buildCost();
  bool solveCycle(std::string& why);
  void fallback(const std::string& why);

  // The steps of solveCycle, in order.
  bool pitchInEnvelope(std::string& why) const;
  std::vector<ReferencePoint> nodeReferences() const;
  void updateIntegrals(const ReferencePoint& ref_now);
  StateVector initialState() const;
  LinearModel linearize() const;
  SegmentClock segmentClock() const;
  bool buildConstraints(const std::vector<ReferencePoint>& ref, const StateVector& x0, const LinearModel& model,
                        const SegmentClock& clock, std::string& why);
  bool addDynamicsRows(const std::vector<ReferencePoint>& ref, const StateVector& x0, const LinearModel& model,
                       const SegmentClock& clock, ConstraintRows& c, std::string& why) const;
  void addJointIncrementRows(const std::vector<ReferencePoint>& ref, ConstraintRows& c) const;
  void addJointPositionRows(ConstraintRows& c) const;
  void addThrottleRows(ConstraintRows& c);
  void addThrustBoundRows(ConstraintRows& c) const;
  void buildLinearCost(const std::vector<ReferencePoint>& ref);
  void applyGroundedCosts(const std::vector<ReferencePoint>& ref);
  qp::QpResult solveQp(const SegmentClock& clock);
  void extractPlan(const qp::QpResult& r, const StateVector& x0, const SegmentClock& clock);
  // Horizon node k is grounded: the feet carry part of the weight there.
  bool grounded(const std::vector<ReferencePoint>& ref, int k) const {
    return ref[static_cast<size_t>(k)].alpha < p.grounded_below_alpha - 1e-9;
  }
};

void MultiRateMpc::Impl::setupStructure() {
  dt = horizonStepDurations(p.horizon);
  N = static_cast<int>(dt.size());
  tau.assign(N + 1, 0.0);
  for (int k = 0; k < N; ++k) tau[k + 1] = tau[k] + dt[k];
  const double Tp = p.horizon.throttle_period;
  S = static_cast<int>(std::floor((tau[N] - 1e-9) / Tp)) + 2;
  seg_min.resize(N);
  seg_max.resize(N);
  for (int k = 0; k < N; ++k) {
    seg_min[k] = static_cast<int>(std::floor(tau[k] / Tp + 1e-9));
    seg_max[k] = std::min(S - 1, static_cast<int>(std::floor((tau[k + 1] - 1e-9) / Tp)) + 1);
  }
  off_q = N * kNumStates;
  K = p.horizon.joint_control_nodes > 0 ? p.horizon.joint_control_nodes : N;
  off_u = off_q + K * kNumJoints;
  off_slack = off_u + (S - 1) * kJetCount;
  B = std::min(N, p.horizon.fine_steps);
  n = off_slack + (N - B + 1) * kJetCount;

  // Structural pattern of the continuous-time state matrix (plus identity).
  for (auto& row : a_mask) std::fill(std::begin(row), std::end(row), false);
  for (int i = 0; i < kNumStates; ++i) a_mask[i][i] = true;
  for (int a = 0; a < 3; ++a) {
    a_mask[SI::com_position + a][SI::linear_momentum + a] = true;
    a_mask[SI::com_error_integral + a][SI::com_position + a] = true;
    a_mask[SI::rpy_error_integral + a][SI::rpy + a] = true;
    for (int b = 0; b < 3; ++b) a_mask[SI::rpy + a][SI::angular_momentum + b] = true;
    for (int j = 0; j < kJetCount; ++j) {
      a_mask[SI::linear_momentum + a][SI::thrust + j] = true;
      a_mask[SI::angular_momentum + a][SI::thrust + j] = true;
    }
  }
  for (int j = 0; j < kJetCount; ++j) {
    a_mask[SI::thrust + j][SI::thrust_rate + j] = true;
    a_mask[SI::thrust_rate + j][SI::thrust + j] = true;
  }
}

void MultiRateMpc::Impl::buildCost() {
  const auto& w = p.weights;
  StateVector wx = StateVector::Zero();
  wx.segment<3>(SI::com_position) = w.com_position;
  wx.segment<3>(SI::linear_momentum) = w.linear_momentum;
  wx.segment<3>(SI::rpy) = w.rpy;
  wx.segment<3>(SI::angular_momentum) = w.angular_momentum;
  wx.segment<4>(SI::thrust_rate).setConstant(w.thrust_rate);
  wx.segment<3>(SI::com_error_integral) = w.com_error_integral;
  wx.segment<3>(SI::rpy_error_integral) = w.rpy_error_integral;
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < kNumStates; ++i) t.emplace_back(X(k) + i, X(k) + i, wx[i]);
  // Joints: posture on every node, increments between consecutive nodes.
  for (int k = 1; k <= K; ++k) {
    for (int j = 0; j < kNumJoints; ++j) {
      // Posture counted once per node (q_K stands for nodes K..N).
      double d = (k == K ? N - K + 1 : 1) * w.joint_posture[j] + w.joint_increment[j];  // increment k−1 → k
      if (k < K) d += w.joint_increment[j];                                             // increment k → k+1
      t.emplace_back(Q(k) + j, Q(k) + j, d);
      if (k < K) t.emplace_back(Q(k) + j, Q(k + 1) + j, -w.joint_increment[j]);
    }
  }
  // Throttle smoothness between segments (segment 0 is data).
  for (int s = 1; s < S; ++s) {
    for (int j = 0; j < kJetCount; ++j) {
      double d = w.throttle_smoothness;
      if (s + 1 < S) d += w.throttle_smoothness;
      t.emplace_back(U(s) + j, U(s) + j, d);
      if (s + 1 < S) t.emplace_back(U(s) + j, U(s + 1) + j, -w.throttle_smoothness);
    }
  }
  for (int i = 0; i < (N - B + 1) * kJetCount; ++i)
    t.emplace_back(off_slack + i, off_slack + i, w.thrust_slack_quadratic);
  problem.P.resize(n, n);
  problem.P.setFromTriplets(t.begin(), t.end());
}

// One cycle: the pitch guard, the references and integral states, the model
// linearised at the current point, the QP's constraints and costs, the solve
// and the plan it gives.
bool MultiRateMpc::Impl::solveCycle(std::string& why) {
  if (!pitchInEnvelope(why)) return false;
  const std::vector<ReferencePoint> ref = nodeReferences();
  updateIntegrals(ref[0]);
  const StateVector x0 = initialState();
  const LinearModel model = linearize();
  const SegmentClock clock = segmentClock();
  if (!buildConstraints(ref, x0, model, clock, why)) return false;
  buildLinearCost(ref);
  applyGroundedCosts(ref);
  const qp::QpResult r = solveQp(clock);
  if (r.status != qp::QpStatus::Solved) {
    why = std::string("QP ") + qp::toString(r.status) + (r.message.empty() ? "" : ": " + r.message);
    return false;
  }
  warm_x = r.x;
  warm_y = r.y;
  warm_segment = clock.n_now;
  have_warm = true;
  extractPlan(r, x0, clock);
  return true;
}

bool MultiRateMpc::Impl::pitchInEnvelope(std::string& why) const {
  if (std::abs(input.rpy.y()) > p.max_abs_pitch) {
    std::ostringstream s;
    s << "pitch " << input.rpy.y() << " rad outside the envelope |pitch| <= " << p.max_abs_pitch
      << " (RPY map singular at ±pi/2)";
    why = s.str();
    return false;
  }
  return true;
}

// References at the nodes.
std::vector<ReferencePoint> MultiRateMpc::Impl::nodeReferences() const {
  const MpcInput& in = input;
  std::vector<ReferencePoint> ref(N + 1);
  for (int k = 0; k <= N; ++k) ref[k] = in.reference.size() == 1 ? in.reference[0] : in.reference[k];
  for (auto& r : ref)
    for (int a = 0; a < 3; ++a) r.rpy[a] = wrapNear(r.rpy[a], in.rpy[a]);
  return ref;
}

// Integral states (anti-windup clamp).
void MultiRateMpc::Impl::updateIntegrals(const ReferencePoint& ref_now) {
  const MpcInput& in = input;
  if (std::isfinite(last_time)) {
    // While the feet still carry part of the weight (alpha < 1) the error is
    // the ground's to hold: integrating it fully winds up a push against the
    // feet (seen on the Simbody plant: the robot tipped over backwards at
    // alpha ~0.8). The integrators run at rate alpha.
    const double h =
        std::clamp(in.time - last_time, 0.0, 4.0 * p.horizon.mpc_period) * std::clamp(ref_now.alpha, 0.0, 1.0);
    int_com += h * (in.com_position - ref_now.com_position);
    int_rpy += h * (in.rpy - ref_now.rpy);
    int_com = int_com.cwiseMax(-p.com_integral_limit).cwiseMin(p.com_integral_limit);
    int_rpy = int_rpy.cwiseMax(-p.rpy_integral_limit).cwiseMin(p.rpy_integral_limit);
  }
  // On the way down (alpha falling: the landing ramp) the integrals fade with
  // alpha. What they learnt in flight is a bias the jets carried; on the
  // ground the feet carry it, and pursued further it tilts the robot on the
  // edge of its feet, where the free-flight model's attitude correction makes
  // it worse (seen on the Simbody plant: tipped over at alpha ~0.5).
  const double alpha_now = std::clamp(ref_now.alpha, 0.0, 1.0);
  if (std::isfinite(last_alpha) && alpha_now < last_alpha && last_alpha > 0.0) {
    int_com *= alpha_now / last_alpha;
    int_rpy *= alpha_now / last_alpha;
  }
  last_alpha = alpha_now;
  last_time = in.time;
}

StateVector MultiRateMpc::Impl::initialState() const {
  const MpcInput& in = input;
  StateVector x0;
  x0.segment<3>(SI::com_position) = in.com_position;
  x0.segment<3>(SI::linear_momentum) = in.linear_momentum;
  x0.segment<3>(SI::rpy) = in.rpy;
  x0.segment<3>(SI::angular_momentum) = in.angular_momentum;
  x0.segment<4>(SI::thrust) = in.thrust;
  x0.segment<4>(SI::thrust_rate) = in.thrust_rate;
  x0.segment<3>(SI::com_error_integral) = int_com;
  x0.segment<3>(SI::rpy_error_integral) = int_rpy;
  return x0;
}

// Continuous-time LPV model, frozen at the current point.
MultiRateMpc::Impl::LinearModel MultiRateMpc::Impl::linearize() const {
  const MpcInput& in = input;
  const auto& g = in.geometry;
  const double m = g.mass;
  LinearModel model;
  auto& Ac = model.Ac;
  auto& Bq = model.Bq;
  for (int a = 0; a < 3; ++a) {
    Ac(SI::com_position + a, SI::linear_momentum + a) = 1.0 / m;
    Ac(SI::com_error_integral + a, SI::com_position + a) = 1.0;
    Ac(SI::rpy_error_integral + a, SI::rpy + a) = 1.0;
  }
  const Eigen::Matrix3d E = rpyRateToAngularVelocity(in.rpy);
  Ac.block<3, 3>(SI::rpy, SI::angular_momentum) = E.inverse() * g.centroidal_inertia.inverse();
  for (int i = 0; i < kJetCount; ++i) {
    const Eigen::Vector3d r = g.positions_rel_com.col(i), a = g.axes.col(i);
    Ac.block<3, 1>(SI::linear_momentum, SI::thrust + i) = a;
    Ac.block<3, 1>(SI::angular_momentum, SI::thrust + i) = r.cross(a);
    // ∂(T a)/∂q and ∂(r × T a)/∂q at the current thrust (first-order in q).
    Bq.topRows<3>() += in.thrust[i] * g.d_axis_d_joint[i];
    Bq.bottomRows<3>() += in.thrust[i] * (-skew(a) * g.d_position_d_joint[i] + skew(r) * g.d_axis_d_joint[i]);
    // The jet model gives the core thrust T_c; the state is the delivered
    // thrust T = e T_c (e = thrust efficiency), so T'' = e f(T / e, T' / e, u):
    // ∂/∂T = f_T, ∂/∂T' = f_D, ∂/∂u = e f_u at the core point.
    const double e = in.thrust_efficiency[i];
    const auto J = jet_model::linearize(p.jets, {in.thrust[i] / e, in.thrust_rate[i] / e}, in.throttles[i]);
    Ac(SI::thrust + i, SI::thrust_rate + i) = 1.0;
    Ac(SI::thrust_rate + i, SI::thrust + i) = J.d_thrust;
    Ac(SI::thrust_rate + i, SI::thrust_rate + i) = J.d_thrust_rate;
    model.Bu[i] = e * J.d_throttle;
    model.c_jet[i] = e * J.thrust_acceleration - J.d_thrust * in.thrust[i] - J.d_thrust_rate * in.thrust_rate[i] -
                     model.Bu[i] * in.throttles[i];
  }
  model.c_joint = -Bq * in.joint_positions;
  return model;
}

// Throttle segments: 0 = [.., φ) in force now, s ≥ 1 = [φ + (s−1)Tp, φ + s Tp).
MultiRateMpc::Impl::SegmentClock MultiRateMpc::Impl::segmentClock() const {
  SegmentClock clock;
  clock.Tp = p.horizon.throttle_period;
  clock.S = S;
  clock.n_now = std::floor(input.time / clock.Tp + 1e-9);
  clock.seg0_start = clock.n_now * clock.Tp;
  // In (0, Tp]; the clamp absorbs the rounding of a time sampled on the 10 Hz clock.
  clock.phi = std::clamp(clock.seg0_start + clock.Tp - input.time, 1e-12, clock.Tp);
  return clock;
}

// The rows of A and their bounds, in this order: dynamics, joint increments,
// joint positions, throttles, soft thrust bounds, slacks.
bool MultiRateMpc::Impl::buildConstraints(const std::vector<ReferencePoint>& ref, const StateVector& x0,
                                          const LinearModel& model, const SegmentClock& clock, std::string& why) {
  ConstraintRows c;
  c.t.reserve(N * 200);
  c.lo.reserve(N * 80);
  c.hi.reserve(N * 80);
  if (!addDynamicsRows(ref, x0, model, clock, c, why)) return false;
  addJointIncrementRows(ref, c);
  addJointPositionRows(c);
  addThrottleRows(c);
  addThrustBoundRows(c);
  problem.A.resize(c.row, n);
  problem.A.setFromTriplets(c.t.begin(), c.t.end());
  problem.l = Eigen::Map<Eigen::VectorXd>(c.lo.data(), c.row);
  problem.u = Eigen::Map<Eigen::VectorXd>(c.hi.data(), c.row);
  return true;
}

// Dynamics: x_{k+1} − (I + dt A) x_k − dt Bq q_k − dt Σ f_ks Bu u_s = dt c_k (+ data terms).
bool MultiRateMpc::Impl::addDynamicsRows(const std::vector<ReferencePoint>& ref, const StateVector& x0,
                                         const LinearModel& model, const SegmentClock& clock, ConstraintRows& c,
                                         std::string& why) const {
  const MpcInput& in = input;
  const double m = in.geometry.mass;
  const auto& Ac = model.Ac;
  const auto& Bq = model.Bq;
  const auto& Bu = model.Bu;
  auto& t = c.t;
  int& row = c.row;
  for (int k = 0; k < N; ++k) {
    const double h = dt[k];
    StateVector rhs = StateVector::Zero();
    rhs.segment<3>(SI::linear_momentum) =
        h * (ref[k].alpha * m * Eigen::Vector3d(0, 0, -p.gravity) + model.c_joint.head<3>());
    rhs.segment<3>(SI::angular_momentum) = h * model.c_joint.tail<3>();
    rhs.segment<4>(SI::thrust_rate) = h * model.c_jet;
    rhs.segment<3>(SI::com_error_integral) = -h * ref[k].com_position;
    rhs.segment<3>(SI::rpy_error_integral) = -h * ref[k].rpy;
    for (int i = 0; i < kNumStates; ++i) t.emplace_back(row + i, X(k + 1) + i, 1.0);
    if (k == 0) {
      rhs += x0 + h * Ac * x0;
      rhs.segment<3>(SI::linear_momentum) += h * Bq.topRows<3>() * in.joint_positions;
      rhs.segment<3>(SI::angular_momentum) += h * Bq.bottomRows<3>() * in.joint_positions;
    } else {
      for (int r = 0; r < kNumStates; ++r)
        for (int col = 0; col < kNumStates; ++col)
          if (a_mask[r][col]) t.emplace_back(row + r, X(k) + col, -((r == col ? 1.0 : 0.0) + h * Ac(r, col)));
      for (int r = 0; r < 6; ++r) {
        const int state_row = r < 3 ? SI::linear_momentum + r : SI::angular_momentum + r - 3;
        for (int j = 0; j < kNumJoints; ++j) t.emplace_back(row + state_row, Q(k) + j, -h * Bq(r, j));
      }
    }
    // Fractions of the step under each throttle segment.
    const double a = tau[k], b = tau[k + 1];
    for (int s = 0; s < S; ++s) {
      const double f = std::max(0.0, std::min(b, clock.end(s)) - std::max(a, clock.start(s))) / h;
      const bool structural = s >= seg_min[k] && s <= seg_max[k];
      if (f > 1e-9 && !structural) {
        why = "internal: throttle segment outside the fixed pattern";
        return false;
      }
      if (!structural) continue;
      if (s == 0) {
        rhs.segment<4>(SI::thrust_rate) += h * f * Bu.cwiseProduct(in.throttles);
      } else {
        for (int j = 0; j < kJetCount; ++j) t.emplace_back(row + SI::thrust_rate + j, U(s) + j, -h * f * Bu[j]);
      }
    }
    for (int i = 0; i < kNumStates; ++i) {
      c.lo.push_back(rhs[i]);
      c.hi.push_back(rhs[i]);
    }
    row += kNumStates;
  }
  return true;
}

// Joint increments: |q_{k+1} − q_k| ≤ min(v_max dt, max_increment).
void MultiRateMpc::Impl::addJointIncrementRows(const std::vector<ReferencePoint>& ref, ConstraintRows& c) const {
  const MpcInput& in = input;
  // While the feet carry weight (alpha < grounded_below_alpha) the MPC does
  // not move the arms: the model is free flight, and there a tilted thrust
  // would move the CoM, but on the ground the feet's friction reacts to it
  // and the robot tips over (seen on the Simbody plant at alpha ~0.7). There
  // the increments are fixed: a walk to the posture (jets vertical) at
  // grounded_posture_rate, so that a landing does not freeze the arms where
  // the flight had them, their jets tilted (a sideways thrust the feet must
  // hold; the default mission tipped over in its landing ramp).
  JointVector walk = in.joint_positions;  // the fixed walk's configuration at node k
  int& row = c.row;
  for (int k = 0; k < K; ++k) {
    const bool on_ground = grounded(ref, k);
    for (int j = 0; j < kNumJoints; ++j) {
      double bound = p.joints.velocity_max[j] * dt[k];
      if (p.joints.max_increment > 0.0) bound = std::min(bound, p.joints.max_increment);
      c.t.emplace_back(row, Q(k + 1) + j, 1.0);
      const double base = k == 0 ? in.joint_positions[j] : 0.0;
      if (k > 0) c.t.emplace_back(row, Q(k) + j, -1.0);
      if (on_ground) {
        const double step = std::min(p.grounded_posture_rate * dt[k], bound);
        const double d = std::clamp(p.joints.posture[j] - walk[j], -step, step);
        walk[j] += d;
        c.lo.push_back(base + d);
        c.hi.push_back(base + d);
      } else {
        c.lo.push_back(base - bound);
        c.hi.push_back(base + bound);
      }
      ++row;
    }
  }
}

// Joint positions (widened to the measurement within limit_tolerance).
void MultiRateMpc::Impl::addJointPositionRows(ConstraintRows& c) const {
  const MpcInput& in = input;
  JointVector qmin = p.joints.position_min, qmax = p.joints.position_max;
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = in.joint_positions[j];
    if (q < qmin[j] && q >= qmin[j] - p.joints.limit_tolerance) qmin[j] = q;
    if (q > qmax[j] && q <= qmax[j] + p.joints.limit_tolerance) qmax[j] = q;
  }
  for (int k = 1; k <= K; ++k)
    for (int j = 0; j < kNumJoints; ++j) {
      c.t.emplace_back(c.row++, Q(k) + j, 1.0);
      c.lo.push_back(qmin[j]);
      c.hi.push_back(qmax[j]);
    }
}

// Throttles.
void MultiRateMpc::Impl::addThrottleRows(ConstraintRows& c) {
  row_u = c.row;
  for (int s = 1; s < S; ++s)
    for (int j = 0; j < kJetCount; ++j) {
      c.t.emplace_back(c.row++, U(s) + j, 1.0);
      c.lo.push_back(p.throttle_min);
      c.hi.push_back(p.throttle_max);
    }
}

// Soft thrust bounds: T + σ ≥ T_min, T − σ ≤ T_max, σ ≥ 0, from node B on
// (within the first 0.1 s the thrust is set by the measured T, Ṫ anyway).
void MultiRateMpc::Impl::addThrustBoundRows(ConstraintRows& c) const {
  const MpcInput& in = input;
  auto& t = c.t;
  int& row = c.row;
  for (int k = B; k <= N; ++k)
    for (int j = 0; j < kJetCount; ++j) {
      t.emplace_back(row, X(k) + SI::thrust + j, 1.0);
      t.emplace_back(row++, Sl(k) + j, 1.0);
      c.lo.push_back(in.thrust_efficiency[j] * p.jets.thrust_min);
      c.hi.push_back(kInf);
      t.emplace_back(row, X(k) + SI::thrust + j, 1.0);
      t.emplace_back(row++, Sl(k) + j, -1.0);
      c.lo.push_back(-kInf);
      c.hi.push_back(in.thrust_efficiency[j] * p.jets.thrust_max);  // a jet that lost thrust delivers less
    }
  for (int i = 0; i < (N - B + 1) * kJetCount; ++i) {
    t.emplace_back(row++, off_slack + i, 1.0);
    c.lo.push_back(0.0);
    c.hi.push_back(kInf);
  }
}

// Linear cost terms.
void MultiRateMpc::Impl::buildLinearCost(const std::vector<ReferencePoint>& ref) {
  const MpcInput& in = input;
  const double m = in.geometry.mass;
  const auto& w = p.weights;
  problem.q = Eigen::VectorXd::Zero(n);
  for (int k = 1; k <= N; ++k) {
    problem.q.segment<3>(X(k) + SI::com_position) = -w.com_position.cwiseProduct(ref[k].com_position);
    problem.q.segment<3>(X(k) + SI::linear_momentum) = -w.linear_momentum.cwiseProduct(m * ref[k].com_velocity);
    problem.q.segment<3>(X(k) + SI::rpy) = -w.rpy.cwiseProduct(ref[k].rpy);
    problem.q.segment<kNumJoints>(Q(k)) -= w.joint_posture.cwiseProduct(p.joints.posture);
  }
  problem.q.segment<kNumJoints>(Q(1)) -= w.joint_increment.cwiseProduct(in.joint_positions);
  problem.q.segment<kJetCount>(U(1)) -= w.throttle_smoothness * in.throttles;
  problem.q.segment(off_slack, (N - B + 1) * kJetCount).setConstant(w.thrust_slack_linear);
}

// Grounded nodes (alpha < grounded_below_alpha): the feet hold the CoM's
// horizontal position, so the free-flight model must not chase it. With an
// xy cost there, the arms' walk to the posture (their jets tilting) made the
// MPC pitch the body to cancel the horizontal force, as it would in flight,
// and on the feet that tipped the robot over (the Simbody plant, landing
// ramps of 15 and 25 s, tipped forward at alpha 0.65-0.78). Height and
// attitude keep their costs: thrust against alpha m g, upright.
void MultiRateMpc::Impl::applyGroundedCosts(const std::vector<ReferencePoint>& ref) {
  const auto& w = p.weights;
  for (int k = 1; k <= N; ++k) {
    const bool on_ground = grounded(ref, k);
    for (int a = 0; a < 2; ++a) {
      const int c_pos = X(k) + SI::com_position + a, c_mom = X(k) + SI::linear_momentum + a,
                c_int = X(k) + SI::com_error_integral + a;
      problem.P.coeffRef(c_pos, c_pos) = on_ground ? 0.0 : w.com_position[a];
      problem.P.coeffRef(c_mom, c_mom) = on_ground ? 0.0 : w.linear_momentum[a];
      problem.P.coeffRef(c_int, c_int) = on_ground ? 0.0 : w.com_error_integral[a];
      if (on_ground) problem.q[c_pos] = problem.q[c_mom] = 0.0;
    }
  }
}

// Sets the solver up (first cycle) or updates its values, warm-starts it and
// solves; the QP figures go to the output.
qp::QpResult MultiRateMpc::Impl::solveQp(const SegmentClock& clock) {
  if (!solver_ready) {
    solver.setup(problem, p.qp);
    solver_ready = true;
  } else {
    solver.updateValues(problem.q, problem.l, problem.u, problem.P, problem.A);
  }
  if (have_warm) {
    // A throttle boundary passed since the warm start: its segment 1 is now
    // segment 0 (data), so segment s of the new problem is s + 1 of the old
    // one. Shifting keeps the warm start (and its active set) aligned.
    if (clock.n_now == warm_segment + 1.0) {
      for (int s = 1; s + 1 < S; ++s) {
        warm_x.segment<kJetCount>(U(s)) = warm_x.segment<kJetCount>(U(s + 1));
        warm_y.segment<kJetCount>(row_u + (s - 1) * kJetCount) = warm_y.segment<kJetCount>(row_u + s * kJetCount);
      }
    }
    solver.warmStart(warm_x, warm_y);
  }
  qp::QpResult r = solver.solve();
  output.qp_status = r.status;
  output.qp_iterations = r.iterations;
  output.qp_factorizations = r.factorizations;
  output.qp_kkt_solves = r.kkt_solves;
  output.qp_primal_residual = r.primal_residual;
  output.qp_dual_residual = r.dual_residual;
  output.qp_solve_time_s = r.solve_time_s;
  return r;
}

// Plan: the predicted nodes, the throttle segments and the commands; kept for the fallback.
void MultiRateMpc::Impl::extractPlan(const qp::QpResult& r, const StateVector& x0, const SegmentClock& clock) {
  const MpcInput& in = input;
  const double Tp = clock.Tp;
  std::vector<JetVector> seg_u(S);
  seg_u[0] = in.throttles;
  for (int s = 1; s < S; ++s) seg_u[s] = r.x.segment<kJetCount>(U(s));
  output.throttle_plan.resize(S);
  for (int s = 0; s < S; ++s) output.throttle_plan[s] = {clock.seg0_start + s * Tp, seg_u[s]};
  output.predicted.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    auto& node = output.predicted[k];
    node.time = in.time + tau[k];
    node.state = k == 0 ? x0 : StateVector(r.x.segment<kNumStates>(X(k)));
    node.joint_positions = k == 0 ? in.joint_positions : JointVector(r.x.segment<kNumJoints>(Q(k)));
    node.throttle.setZero();
    if (k < N) {
      for (int s = seg_min[k]; s <= seg_max[k]; ++s) {
        const double f = std::max(0.0, std::min(tau[k + 1], clock.end(s)) - std::max(tau[k], clock.start(s))) / dt[k];
        node.throttle += f * seg_u[s];
      }
    } else {
      node.throttle = output.predicted[N - 1].throttle;
    }
  }
  output.joint_position_references = output.predicted[1].joint_positions;
  output.throttle_setpoints = seg_u[1];
  output.throttle_setpoint_time = clock.seg0_start + Tp;
  have_plan = true;
  plan_time = in.time;
  plan_nodes = output.predicted;
  plan_segments = output.throttle_plan;
}

void MultiRateMpc::Impl::fallback(const std::string& why) {
  const double t = input.time;
  const double Tp = p.horizon.throttle_period;
  output.fallback_active = true;
  if (!have_plan) {
    output.status = MpcStatus::Failed;
    output.message = why + "; no previous plan to hold";
    output.joint_position_references = input.joint_positions;
    output.throttle_setpoints = input.throttles;
    output.throttle_setpoint_time = (std::floor(t / Tp + 1e-9) + 1.0) * Tp;
    output.predicted.clear();
    output.throttle_plan.clear();
    return;
  }
  // Last good plan, shifted: joints at t + first step, throttle of the next segment.
  const double tj = t + dt[0];
  JointVector qref = plan_nodes.back().joint_positions;
  for (size_t k = 0; k + 1 < plan_nodes.size(); ++k) {
    if (tj <= plan_nodes[k + 1].time) {
      const double s = std::clamp((tj - plan_nodes[k].time) / (plan_nodes[k + 1].time - plan_nodes[k].time), 0.0, 1.0);
      qref = (1.0 - s) * plan_nodes[k].joint_positions + s * plan_nodes[k + 1].joint_positions;
      break;
    }
  }
  const double next_boundary = (std::floor(t / Tp + 1e-9) + 1.0) * Tp;
  JetVector u = plan_segments.back().throttle;
  for (const auto& seg : plan_segments)
    if (seg.start_time <= next_boundary + 1e-9) u = seg.throttle;
  output.predicted = plan_nodes;
  output.throttle_plan = plan_segments;
  output.throttle_setpoints = u;
  output.throttle_setpoint_time = next_boundary;
  const double held = t - plan_time;
  if (held <= p.fallback_max_duration + 1e-12) {
    output.status = MpcStatus::Fallback;
    output.joint_position_references = qref;
    std::ostringstream s;
    s << why << "; holding the plan of t=" << plan_time << " (" << held << " s of " << p.fallback_max_duration
      << " s allowed)";
    output.message = s.str();
  } else {
    output.status = MpcStatus::Failed;
    output.joint_position_references = input.joint_positions;
    std::ostringstream s;
    s << why << "; last good plan at t=" << plan_time << " is older than fallback_max_duration "
      << p.fallback_max_duration << " s";
    output.message = s.str();
  }
}

MultiRateMpc::MultiRateMpc() : impl_(std::make_unique<Impl>()) {}
MultiRateMpc::~MultiRateMpc() = default;
MultiRateMpc::MultiRateMpc(MultiRateMpc&&) noexcept = default;
MultiRateMpc& MultiRateMpc::operator=(MultiRateMpc&&) noexcept = default;

void MultiRateMpc::initialize(const MpcParameters& parameters) {
  validate(parameters);
  auto fresh = std::make_unique<Impl>();
  fresh->p = parameters;
  fresh->setupStructure();
  fresh->buildCost();
  fresh->initialized = true;
  impl_ = std::move(fresh);
}

void MultiRateMpc::setInput(const MpcInput& in) {
  if (!impl_->initialized) throw std::logic_error("MultiRateMpc::setInput before initialize()");
  if (!std::isfinite(in.time)) throw std::invalid_argument("MpcInput.time must be finite");
  requireFinite(in.com_position, "com_position");
  requireFinite(in.linear_momentum, "linear_momentum");
  requireFinite(in.rpy, "rpy");
  requireFinite(in.angular_momentum, "angular_momentum");
  requireFinite(in.thrust, "thrust");
  requireFinite(in.thrust_rate, "thrust_rate");
  for (int i = 0; i < kJetCount; ++i)
    if (!(in.thrust_efficiency[i] >= jet_model::kThrustEfficiencyMin &&
          in.thrust_efficiency[i] <= jet_model::kThrustEfficiencyMax)) {
      std::ostringstream s;
      s << "MpcInput.thrust_efficiency[" << i << "] must be in [" << jet_model::kThrustEfficiencyMin << ", "
        << jet_model::kThrustEfficiencyMax << "] (got " << in.thrust_efficiency[i] << ")";
      throw std::invalid_argument(s.str());
    }
  requireFinite(in.joint_positions, "joint_positions");
  requireFinite(in.throttles, "throttles");
  const auto& g = in.geometry;
  requireFinite(g.positions_rel_com, "geometry.positions_rel_com");
  requireFinite(g.axes, "geometry.axes");
  for (int i = 0; i < kJetCount; ++i) {
    requireFinite(g.d_position_d_joint[i], "geometry.d_position_d_joint[" + std::to_string(i) + "]");
    requireFinite(g.d_axis_d_joint[i], "geometry.d_axis_d_joint[" + std::to_string(i) + "]");
    if (std::abs(g.axes.col(i).norm() - 1.0) > 1e-3)
      throw std::invalid_argument("MpcInput.geometry.axes column " + std::to_string(i) + " must be a unit vector");
  }
  requireFinite(g.centroidal_inertia, "geometry.centroidal_inertia");
  if (!(g.mass > 0.0) || !std::isfinite(g.mass)) throw std::invalid_argument("MpcInput.geometry.mass must be > 0");
  Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (g.centroidal_inertia + g.centroidal_inertia.transpose()));
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("MpcInput.geometry.centroidal_inertia must be symmetric positive definite");
  const size_t nodes = impl_->tau.size();
  if (in.reference.size() != 1 && in.reference.size() != nodes)
    throw std::invalid_argument("MpcInput.reference must have 1 or " + std::to_string(nodes) + " points (got " +
                                std::to_string(in.reference.size()) + ")");
  for (size_t k = 0; k < in.reference.size(); ++k) {
    const auto& r = in.reference[k];
    const std::string f = "MpcInput.reference[" + std::to_string(k) + "]";
    if (!r.com_position.allFinite() || !r.com_velocity.allFinite() || !r.rpy.allFinite())
      throw std::invalid_argument(f + " must be finite");
    if (!(r.alpha >= 0.0 && r.alpha <= 1.0)) throw std::invalid_argument(f + ".alpha must be in [0, 1]");
  }
  impl_->input = in;
  impl_->has_input = true;
}

bool MultiRateMpc::advance() {
  auto& I = *impl_;
  if (!I.initialized || !I.has_input) throw std::logic_error("MultiRateMpc::advance needs initialize() and setInput()");
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  I.output.qp_iterations = 0;
  I.output.qp_factorizations = 0;
  I.output.qp_kkt_solves = 0;
  I.output.qp_solve_time_s = 0.0;
  bool ok = false;
  try {
    ok = I.solveCycle(why);
  } catch (const std::exception& e) {
    why = std::string("exception: ") + e.what();
  }
  if (ok) {
    I.output.status = MpcStatus::Ok;
    I.output.fallback_active = false;
    I.output.message = "ok";
  } else {
    I.fallback(why);
  }
  I.output.cycle_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ok;
}

const MpcOutput& MultiRateMpc::getOutput() const { return impl_->output; }
const std::vector<double>& MultiRateMpc::stepDurations() const { return impl_->dt; }
const std::vector<double>& MultiRateMpc::horizonNodeTimes() const { return impl_->tau; }
const qp::QpProblem& MultiRateMpc::qpProblem() const { return impl_->problem; }
int MultiRateMpc::symbolicAnalysisCount() const { return impl_->solver.symbolicAnalysisCount(); }
Eigen::Vector3d MultiRateMpc::comErrorIntegral() const { return impl_->int_com; }
Eigen::Vector3d MultiRateMpc::rpyErrorIntegral() const { return impl_->int_rpy; }

}  // namespace ironflight::flight_control
