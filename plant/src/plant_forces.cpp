// Force elements: the joint position loop (PD, torque- and velocity-limited,
// implicit damping) and the limit stops, the jets (ECU, start-up/shut-down,
// thrust), the tether cables; the force element's evaluation (applyForces).
#include "plant_impl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::plant {

namespace {

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

const char* toString(TurbineStatus status) {
  switch (status) {
    case TurbineStatus::Off: return "off";
    case TurbineStatus::Starting: return "starting";
    case TurbineStatus::Running: return "running";
    case TurbineStatus::ShuttingDown: return "shutting_down";
    case TurbineStatus::Failed: return "failed";
  }
  return "?";
}

// ---------------------------------------------------------------------------
void Plant::Impl::buildJointControl() {
  const auto& jc = p.joint_control;
  joint_period = detail::periodSteps(jc.rate, h, "joint_control.rate");
  const size_t nj = model.joints.size();
  effort_limit.assign(nj, jc.max_effort);
  velocity_limit.assign(nj, jc.max_velocity);
  for (size_t i = 0; i < nj; ++i) {
    const auto& j = model.joints[i];
    if (j.effort_limit > 0.0) effort_limit[i] = std::min(j.effort_limit, jc.max_effort);
    if (j.velocity_limit > 0.0) velocity_limit[i] = std::min(j.velocity_limit, jc.max_velocity);
  }
  torque.assign(nj, 0.0);
}

void Plant::Impl::buildJets() {
  jets.clear();
  ecu_period = detail::periodSteps(p.jets.controller_rate, h, "jets.controller_rate");
  for (size_t i = 0; i < p.jets.jets.size(); ++i) {
    const auto& jp = p.jets.jets[i];
    const std::string field = "jets.jets[" + std::to_string(i) + "]";
    Jet jet;
    jet.name = jp.frame;
    jet.frame = frameRef(jp.frame, field + ".frame");
    jet.ft = frameRef(jp.ft_frame.empty() ? jp.frame : jp.ft_frame, field + ".ft_frame");
    const std::string turbine = jp.turbine_link.empty() ? jp.frame : jp.turbine_link;
    frameRef(turbine, field + ".turbine_link");  // throws naming the field if absent
    const RobotLink& tl = model.link(turbine);
    if (tl.body != jet.frame.body) {
      throw std::runtime_error("plant parameters: " + field + ": turbine link '" + turbine +
                               "' is not rigidly attached to the jet frame '" + jp.frame + "'");
    }
    jet.turbine_mass = tl.mass_properties.mass;
    const Eigen::Vector3d com = tl.body_from_link * tl.mass_properties.com;
    jet.turbine_com = toSimTK(com);
    const Eigen::Matrix3d I =
        tl.body_from_link.linear() * tl.mass_properties.inertia_about_com * tl.body_from_link.linear().transpose();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) jet.turbine_inertia(r, c) = I(r, c);
    if (!(jp.thrust_gain > 0.0)) throw std::invalid_argument("plant parameters: " + field + ".thrust_gain must be > 0");
    jet.gain = jp.thrust_gain;
    if (p.jets.start_running) {
      jet.status = TurbineStatus::Running;
      jet.x.thrust = p.jets.model.thrust_min;
      jet.applied_thrust = jet.gain * jet.x.thrust;  // at idle from t = 0, as the ground truth says
    }
    jets.push_back(jet);
  }
}

// Cables (rest lengths need the initial pose: set in placeInitialState).
void Plant::Impl::buildCables() {
  cables.clear();
  for (size_t i = 0; i < p.cables.size(); ++i) {
    const auto& cp = p.cables[i];
    const std::string field = "cables[" + std::to_string(i) + "]";
    if (cp.stiffness <= 0.0 || cp.damping < 0.0) {
      throw std::invalid_argument("plant parameters: " + field + ": stiffness must be > 0, damping >= 0");
    }
    const FrameRef fr = frameRef(cp.attach_frame, field + ".attach_frame");
    Cable cable;
    cable.name = cp.name;
    cable.body = fr.body;
    cable.station = fr.body_from_frame * toSimTK(cp.attach_offset);
    cable.anchor = toSimTK(cp.anchor);
    cable.stiffness = cp.stiffness;
    cable.damping = cp.damping;
    cables.push_back(cable);
  }
}

void Plant::Impl::computeGains() {
  system->realize(state, SimTK::Stage::Position);
  SimTK::Matrix M;
  matter->calcM(state, M);
  const double wn = p.joint_control.natural_frequency, zeta = p.joint_control.damping_ratio;
  if (!(wn > 0.0) || !(zeta >= 0.0)) {
    throw std::invalid_argument("plant parameters: joint_control.natural_frequency must be > 0, damping_ratio >= 0");
  }
  const double wn_max = p.joint_control.max_natural_frequency;
  if (!(wn_max >= wn)) {
    throw std::invalid_argument("plant parameters: joint_control.max_natural_frequency (" + std::to_string(wn_max) +
                                ") must be >= natural_frequency (" + std::to_string(wn) + ")");
  }
  kp.assign(model.joints.size(), 0.0);
  kd.assign(model.joints.size(), 0.0);
  damping_factor_valid = false;
  damping_torque.assign(model.joints.size(), 0.0);
  joint_u_index.assign(model.joints.size(), 0);
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const int u = mobod(model.joints[i].child_body).getFirstUIndex(state);
    joint_u_index[i] = u;
    const double inertia = M(u, u);
    // A stance ankle carries the whole robot although its own inertia is a
    // foot's: the stiffness floor keeps such joints from folding.
    // Capped at the 1 kHz loop's stable bandwidth so light links stay stable.
    kp[i] = std::max(inertia * wn * wn, std::min(p.joint_control.min_stiffness, inertia * wn_max * wn_max));
    kd[i] = 2.0 * zeta * std::sqrt(kp[i] * inertia);
  }
}

// ---------------------------------------------------------------------------
void Plant::Impl::applyForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* body_forces,
                              SimTK::Vector* mobility_forces, Interaction* out) const {
  using SimTK::Vec3;
  // Joint torques (zero-order hold from the 1 kHz controller) and limit stops.
  if (mobility_forces) {
    const auto& jc = p.joint_control;
    for (size_t i = 0; i < model.joints.size(); ++i) {
      const auto& joint = model.joints[i];
      const auto& mb = mobod(joint.child_body);
      // Damping: left out of the undamped pass of integrateStep, which
      // applies it implicitly; every other evaluation (sensors, contact
      // and FT accelerations, after the step) adds the torque the step
      // applied, -kd times its end-of-step joint velocity.
      double tau = torque[i] + (undamped_pass ? 0.0 : damping_torque[i]);
      if (joint.has_position_limits) {
        const double q = mb.getOneQ(s, 0), u = mb.getOneU(s, 0);
        if (q > joint.upper) tau -= jc.limit_stiffness * (q - joint.upper) + jc.limit_damping * std::max(u, 0.0);
        if (q < joint.lower) tau += jc.limit_stiffness * (joint.lower - q) - jc.limit_damping * std::min(u, 0.0);
      }
      mb.applyOneMobilityForce(s, 0, tau, *mobility_forces);
    }
  }
  // Thrust along -z of each jet frame, at its origin.
  if (body_forces) {
    for (const auto& jet : jets) {
      if (jet.applied_thrust == 0.0) continue;
      const auto& mb = mobod(jet.frame.body);
      const Vec3 axis_in_body = jet.frame.body_from_frame.R() * Vec3(0, 0, -1);
      const Vec3 force = mb.getBodyRotation(s) * axis_in_body * jet.applied_thrust;
      mb.applyForceToBodyPoint(s, jet.frame.body_from_frame.p(), force, *body_forces);
    }
  }
  // Ground contact is Simbody's CompliantContactSubsystem (calcFootContactForce).
  if (out) reportFootContacts(s, *out);
  // Cables: tension only when stretched; damping only while taut.
  if (out) {
    out->tension.assign(cables.size(), 0.0);
    out->stretch.assign(cables.size(), 0.0);
  }
  for (size_t i = 0; i < cables.size(); ++i) {
    const auto& cable = cables[i];
    const auto& mb = mobod(cable.body);
    const Vec3 point = mb.findStationLocationInGround(s, cable.station);
    const Vec3 to_anchor = cable.anchor - point;
    const double length = to_anchor.norm();
    const double stretch = length - cable.rest_length;
    if (out) out->stretch[i] = stretch;
    if (cable.released || stretch <= 0.0 || length < 1e-9) continue;
    const Vec3 dir = to_anchor / length;
    const double length_rate = -SimTK::dot(mb.findStationVelocityInGround(s, cable.station), dir);
    const double tension = std::max(0.0, cable.stiffness * stretch + cable.damping * length_rate);
    if (out) out->tension[i] = tension;
    if (body_forces) mb.applyForceToBodyPoint(s, cable.station, tension * dir, *body_forces);
  }
  // Wind (plant_wind.cpp).
  applyWindForce(s, body_forces, out);
}

void Plant::Impl::jointControllerTick() {
  const double dt = static_cast<double>(joint_period) * h;
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const auto& j = model.joints[i];
    const double max_step = velocity_limit[i] * dt;
    setpoint[i] += std::clamp(reference[i] - setpoint[i], -max_step, max_step);
    const auto& mb = mobod(j.child_body);
    const double q = mb.getOneQ(state, 0);
    // The stiffness part is the digital loop's (held for the tick); the
    // damping part is applied implicitly in integrateStep.
    torque[i] = std::clamp(kp[i] * (setpoint[i] - q), -effort_limit[i], effort_limit[i]);
  }
}

void Plant::Impl::applyJointDampingImplicitly() {
  // Backward Euler on the joint damping: (M + h Kd) u_new = M u*, with u* the
  // velocity after the undamped step. An explicit -kd u at the 1 kHz tick goes
  // unstable once h kd exceeds twice a joint's *effective* inertia (a shoulder
  // yaw's is a few g m^2, far below its mass-matrix diagonal), which is what
  // kept the arms soft; implicit damping is unconditionally stable. The real
  // joints' damping (motor back-EMF, current loop) is continuous as well.
  // Solved in joint space without forming M: with P selecting the damped
  // mobilities, D = diag(kd) and A = P M^-1 P^T, the joint velocities
  // y = P u_new solve (I + h A D) y = P u*, and the damping torque -D y is
  // applied through the exact dynamics, u_new = u* - h M^-1 P^T D y (one
  // articulated-body sweep). A (J sweeps) is refreshed every
  // kDampingRefreshSteps: a lagged Jacobian, as in Rosenbrock-W methods; the
  // torque stays internal (momentum exact), only its implicitness lags.
  const size_t nj = joint_u_index.size();
  if (nj == 0) return;
  const int n = state.getNU();
  const auto J = static_cast<Eigen::Index>(nj);
  SimTK::Vector f(n, 0.0), du(n);
  if (step % kDampingRefreshSteps == 0 || !damping_factor_valid) {
    Eigen::MatrixXd system_matrix = Eigen::MatrixXd::Identity(J, J);
    for (Eigen::Index j = 0; j < J; ++j) {
      f[joint_u_index[j]] = 1.0;
      matter->multiplyByMInv(state, f, du);
      f[joint_u_index[j]] = 0.0;
      for (Eigen::Index i = 0; i < J; ++i) system_matrix(i, j) += h * du[joint_u_index[i]] * kd[j];
    }
    damping_factor.compute(system_matrix);
    damping_factor_valid = true;
  }
  const SimTK::Vector& u = state.getU();
  Eigen::VectorXd joint_u_star(J);
  for (Eigen::Index i = 0; i < J; ++i) joint_u_star[i] = u[joint_u_index[i]];
  const Eigen::VectorXd y = damping_factor.solve(joint_u_star);
  for (Eigen::Index j = 0; j < J; ++j) {
    damping_torque[j] = -kd[j] * y[j];
    f[joint_u_index[j]] = h * damping_torque[j];
  }
  matter->multiplyByMInv(state, f, du);
  state.updU() += du;
}

void Plant::Impl::jetsStep() {
  const auto& jp = p.jets;
  const bool ecu_tick = step % ecu_period == 0;
  const double t = now();
  for (auto& jet : jets) {
    // The ECU's failsafe on command loss: idle, then off (a real ECU's
    // "failsafe time" on a lost throttle signal); a new command ends it.
    const double silent = jet.last_command_time < 0.0 ? 0.0 : t - jet.last_command_time;
    const bool to_idle = jp.command_loss_idle_after > 0.0 && silent > jp.command_loss_idle_after;
    if (jp.command_loss_off_after > 0.0 && silent > jp.command_loss_off_after && !jet.command_lost &&
        (jet.status == TurbineStatus::Running || jet.status == TurbineStatus::Starting)) {
      jet.command_lost = true;
      jet.status = TurbineStatus::ShuttingDown;
    }
    if (ecu_tick && !jet.throttle_stuck)
      jet.throttle_held = to_idle ? 0.0 : std::clamp(jet.throttle_command, 0.0, jp.model.throttle_max);
    switch (jet.status) {
      case TurbineStatus::Off: jet.x = {}; break;
      case TurbineStatus::Starting: {
        jet.phase_time += h;
        if (jet.start_will_fail && jet.phase_time >= jp.start_failure_time) {
          jet.status = TurbineStatus::Failed;
          break;
        }
        const double s = jet.phase_time / jp.startup_time;
        const double previous = jet.x.thrust;
        jet.x.thrust = jet.start_thrust + (jp.model.thrust_min - jet.start_thrust) * smoothstep(s);
        jet.x.thrust_rate = (jet.x.thrust - previous) / h;
        if (s >= 1.0) {
          jet.status = TurbineStatus::Running;
          jet.x = {jp.model.thrust_min, 0.0};
        }
        break;
      }
      case TurbineStatus::Running:
        if (jet.spool_slowdown == 1.0) {
          jet.x = jet_model::integrate(jp.model, jet.x, jet.throttle_held, h);
        } else {
          // Slow spool: T_slow(t) = T(t / f). In model time the rate is f T'_slow
          // and the step h / f; the rate is converted back to real time.
          const double f = jet.spool_slowdown;
          jet_model::JetState model_time{jet.x.thrust, jet.x.thrust_rate * f};
          model_time = jet_model::integrate(jp.model, model_time, jet.throttle_held, h / f);
          jet.x = {model_time.thrust, model_time.thrust_rate / f};
        }
        break;
      case TurbineStatus::ShuttingDown:
      case TurbineStatus::Failed: {
        const double tau = jet.status == TurbineStatus::Failed ? jp.flameout_time_constant : jp.shutdown_time_constant;
        const double previous = jet.x.thrust;
        jet.x.thrust *= std::exp(-h / tau);
        jet.x.thrust_rate = (jet.x.thrust - previous) / h;
        if (jet.x.thrust < 0.05) {
          jet.x = {};
          if (jet.status == TurbineStatus::ShuttingDown) jet.status = TurbineStatus::Off;
        }
        break;
      }
    }
    jet.loss_factor += (jet.loss_target - jet.loss_factor) * (1.0 - std::exp(-h / 0.1));
    jet.applied_thrust = jet.gain * jet.loss_factor * jet.x.thrust;
  }
}

// ---------------------------------------------------------------------------
void Plant::setJointReferences(const std::vector<std::string>& names, const std::vector<double>& positions) {
  detail::requireInitialized(impl_.get());
  if (names.size() != positions.size()) {
    throw std::invalid_argument("setJointReferences: names and positions differ in size");
  }
  for (size_t k = 0; k < names.size(); ++k) {
    const int i = impl_->model.jointIndex(names[k]);
    if (i < 0) throw std::invalid_argument("setJointReferences: no controlled joint '" + names[k] + "'");
    const auto& j = impl_->model.joints[static_cast<size_t>(i)];
    if (!std::isfinite(positions[k])) {
      throw std::invalid_argument("setJointReferences: non-finite reference for '" + names[k] + "'");
    }
    impl_->reference[static_cast<size_t>(i)] =
        j.has_position_limits ? std::clamp(positions[k], j.lower, j.upper) : positions[k];
  }
}

void Plant::setJointReferences(const std::vector<double>& positions) {
  detail::requireInitialized(impl_.get());
  if (positions.size() != impl_->joint_names.size()) {
    throw std::invalid_argument("setJointReferences: expected " + std::to_string(impl_->joint_names.size()) +
                                " positions");
  }
  setJointReferences(impl_->joint_names, positions);
}

void Plant::setThrottleCommands(const std::vector<double>& throttle) {
  detail::requireInitialized(impl_.get());
  if (throttle.size() != impl_->jets.size()) {
    throw std::invalid_argument("setThrottleCommands: expected " + std::to_string(impl_->jets.size()) + " throttles");
  }
  for (size_t i = 0; i < throttle.size(); ++i) {
    if (!std::isfinite(throttle[i])) {
      throw std::invalid_argument("setThrottleCommands: non-finite throttle for jet " + std::to_string(i));
    }
    impl_->jets[i].throttle_command = throttle[i];
    impl_->jets[i].last_command_time = impl_->now();
    impl_->jets[i].command_lost = false;
  }
}

void Plant::setJetPower(const std::vector<bool>& on) {
  detail::requireInitialized(impl_.get());
  if (on.size() != impl_->jets.size()) throw std::invalid_argument("setJetPower: expected one flag per jet");
  for (size_t i = 0; i < on.size(); ++i) {
    auto& jet = impl_->jets[i];
    if (on[i] && (jet.status == TurbineStatus::Off || jet.status == TurbineStatus::ShuttingDown)) {
      jet.status = TurbineStatus::Starting;
      jet.phase_time = 0.0;
      jet.start_thrust = jet.x.thrust;
    } else if (!on[i] && (jet.status == TurbineStatus::Running || jet.status == TurbineStatus::Starting)) {
      jet.status = TurbineStatus::ShuttingDown;
    }
  }
}

}  // namespace ironflight::plant
