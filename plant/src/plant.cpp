// The plant core: build() and its sections, the fixed step, the public
// accessors and the ground truth. The other parts are in plant_*.cpp
// (plant_impl.hpp lists them).
#include "plant_impl.hpp"
#include "ironflight/robot_model/joint_patterns.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::plant {

// ---------------------------------------------------------------------------
// The sections in order: later ones use what earlier ones built (the random
// streams count the jets), and the first bad section is the one reported.
void Plant::Impl::build(const PlantParameters& params) {
  setParameters(params);
  loadModel();
  buildSystem();
  buildJointControl();
  buildJets();
  buildContact();
  buildCables();
  buildWind();
  buildSensors();
  seedRandomStreams();
  gust.setZero();
  gust_fault_force.setZero();
  faults.clear();

  system->realizeTopology();
  indexContactSurfaces();
  state = system->getDefaultState();
  placeInitialState();
  computeGains();
}

void Plant::Impl::setParameters(const PlantParameters& params) {
  p = params;
  if (!(p.integration_step > 0.0 && p.integration_step <= 0.01)) {
    throw std::invalid_argument("plant parameters: integration_step must be in (0, 0.01] s");
  }
  h = p.integration_step;
  step = 0;
  target_time = 0.0;
  if (!p.jets.jets.empty()) jet_model::validate(p.jets.model);
  const auto& loss = p.jets;
  if (!(loss.command_loss_idle_after >= 0.0) || !(loss.command_loss_off_after >= 0.0) ||
      !std::isfinite(loss.command_loss_idle_after) || !std::isfinite(loss.command_loss_off_after))
    throw std::invalid_argument(
        "plant parameters: jets.command_loss_idle_after and command_loss_off_after must be finite and >= 0 (0: off)");
  if (loss.command_loss_idle_after > 0.0 && loss.command_loss_off_after > 0.0 &&
      loss.command_loss_off_after < loss.command_loss_idle_after)
    throw std::invalid_argument("plant parameters: jets.command_loss_off_after (" +
                                std::to_string(loss.command_loss_off_after) +
                                " s) must not be shorter than command_loss_idle_after (" +
                                std::to_string(loss.command_loss_idle_after) + " s)");
}

// Locked joints: expand prefix patterns against the URDF's movable joints.
void Plant::Impl::loadModel() {
  const RobotModel full = loadRobotModel(p.urdf_file);
  std::set<std::string> locked;
  try {
    locked = robot_model::matchingJoints(full, p.joint_control.locked_joints);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("plant parameters: joint_control.locked_joints: " + std::string(e.what()) + " of '" +
                             p.urdf_file + "'");
  }
  for (const auto& [name, q] : p.initial.joint_positions) {
    bool found = false;
    for (const auto& j : full.joints) found = found || j.name == name;
    if (!found) throw std::runtime_error("plant parameters: initial.joint_positions: no movable joint '" + name + "'");
  }
  model = loadRobotModel(p.urdf_file, locked, p.initial.joint_positions);
  if (!p.root_link.empty() && model.bodies.front().name != p.root_link) {
    throw std::runtime_error("plant parameters: root_link '" + p.root_link + "' is not the URDF root ('" +
                             model.bodies.front().name + "')");
  }
  joint_names.clear();
  for (const auto& j : model.joints) joint_names.push_back(j.name);
}

void Plant::Impl::buildSystem() {
  system = std::make_unique<SimTK::MultibodySystem>();
  mobods.clear();
  matter = std::make_unique<SimTK::SimbodyMatterSubsystem>(*system);
  forces = std::make_unique<SimTK::GeneralForceSubsystem>(*system);
  gravity = SimTK::Vec3(0, 0, -p.gravity);
  SimTK::Force::UniformGravity(*forces, *matter, gravity);
  mobods = robot_model::addRobotToSimbody(model, *matter);
  SimTK::Force::Custom(*forces, new ForceElement(this));
}

// Independent random streams (a sensor's noise does not depend on which
// other sensors are sampled), all derived from the one seed.
void Plant::Impl::seedRandomStreams() {
  const auto& sp = p.sensors;
  std::seed_seq seq{static_cast<unsigned long long>(p.seed), 0x1f0f11e5ULL};
  std::vector<std::uint64_t> seeds(8 + 2 * jets.size());
  seq.generate(seeds.begin(), seeds.end());
  wind_rng.seed(seeds[0]);
  imu = Channel<ImuSample>{};
  imu.name = "imu";
  imu.rng.seed(seeds[1]);
  camera = Channel<CameraSample>{};
  camera.name = "camera";
  camera.rng.seed(seeds[2]);
  joint_sensor = Channel<JointStateSample>{};
  joint_sensor.name = "joints";
  joint_sensor.rng.seed(seeds[3]);
  ft.assign(jets.size(), Channel<FtSample>{});
  rpm.assign(jets.size(), Channel<RpmSample>{});
  std::mt19937_64 bias_rng(seeds[4]);
  gyro_bias = gaussian3(bias_rng, sp.imu.gyro.bias_std);
  accel_bias = gaussian3(bias_rng, sp.imu.accelerometer.bias_std);
  ft_bias.assign(jets.size(), Vector6d::Zero());
  for (size_t i = 0; i < jets.size(); ++i) {
    ft[i].name = "ft_" + std::to_string(i);
    rpm[i].name = "rpm_" + std::to_string(i);
    ft[i].rng.seed(seeds[8 + 2 * i]);
    rpm[i].rng.seed(seeds[9 + 2 * i]);
    ft_bias[i].head<3>() = gaussian3(bias_rng, sp.ft.force.bias_std);
    ft_bias[i].tail<3>() = gaussian3(bias_rng, sp.ft.torque.bias_std);
  }
}

void Plant::Impl::placeInitialState() {
  const auto& init = p.initial;
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const auto& j = model.joints[i];
    double q = 0.0;
    if (auto it = init.joint_positions.find(j.name); it != init.joint_positions.end()) q = it->second;
    if (j.has_position_limits) q = std::clamp(q, j.lower, j.upper);
    mobod(j.child_body).setOneQ(state, 0, q);
  }
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(init.base_rpy.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(init.base_rpy.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(init.base_rpy.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Vector3d position = init.base_position;
  mobods[0].setQToFitTransform(state, SimTK::Transform(toSimTK(R), toSimTK(position)));
  if (init.place_on_ground && !spheres.empty()) {
    system->realize(state, SimTK::Stage::Position);
    std::vector<double> heights;
    for (const auto& s : spheres) heights.push_back(mobod(s.body).findStationLocationInGround(state, s.station)[2]);
    const double lowest = *std::min_element(heights.begin(), heights.end());
    // Sink the lowest spheres by the static penetration of the weight shared
    // among them (fn = k d^1.5), so the robot starts at rest on the ground:
    // placed just touching it would fall freely for the first milliseconds
    // and bounce, a jolt that the IMU and the FT sensors report.
    const auto lowest_count =
        std::count_if(heights.begin(), heights.end(), [&](double z) { return z < lowest + 1e-6; });
    double lift = 0.0;  // the thrust's upward part (idle jets of start_running)
    for (const auto& jet : jets)
      lift +=
          (mobod(jet.frame.body).getBodyRotation(state) * (jet.frame.body_from_frame.R() * SimTK::Vec3(0, 0, -1)))[2] *
          jet.applied_thrust;
    const double load = std::max(0.0, model.total_mass * p.gravity - lift) / static_cast<double>(lowest_count);
    const double penetration = std::pow(load / p.contact.stiffness, 2.0 / 3.0);
    position.z() += p.contact.ground_height + p.contact.sphere_radius - lowest - penetration;
    mobods[0].setQToFitTransform(state, SimTK::Transform(toSimTK(R), toSimTK(position)));
  }
  system->realize(state, SimTK::Stage::Velocity);
  for (size_t i = 0; i < cables.size(); ++i) {
    auto& cable = cables[i];
    const auto& cp = p.cables[i];
    const SimTK::Vec3 point = mobod(cable.body).findStationLocationInGround(state, cable.station);
    if (cp.anchor_above_attach) cable.anchor = SimTK::Vec3(point[0], point[1], cp.anchor.z());
    cable.rest_length = cp.rest_length > 0.0 ? cp.rest_length : (cable.anchor - point).norm() + cp.initial_slack;
    cable.nominal_rest_length = cable.rest_length;
  }
  reference.assign(model.joints.size(), 0.0);
  for (size_t i = 0; i < model.joints.size(); ++i) reference[i] = mobod(model.joints[i].child_body).getOneQ(state, 0);
  setpoint = reference;
}

void Plant::Impl::integrateStep() {
  // Semi-explicit (symplectic) Euler with a fixed step: u* = u + h udot(q, u)
  // without the joint damping, then the damping implicitly (u_new), then
  // q <- q + h qdot(q, u_new); the root quaternion is renormalised.
  state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  undamped_pass = !joint_u_index.empty();
  system->realize(state, SimTK::Stage::Acceleration);
  const SimTK::Vector udot = state.getUDot();
  undamped_pass = false;
  // What a Simbody integrator does after each step: the contact tracker's
  // active contacts of this state become the previous ones of the next, so
  // a touching sphere keeps its ContactId (else every step makes new ones).
  state.autoUpdateDiscreteVariables();
  state.updU() += h * udot;
  applyJointDampingImplicitly();
  system->realize(state, SimTK::Stage::Velocity);
  const SimTK::Vector qdot = state.getQDot();
  state.updQ() += h * qdot;
  ++step;
  state.updTime() = now();
  const int q0 = mobods[0].getFirstQIndex(state);
  SimTK::Vector& q = state.updQ();
  const double norm = std::sqrt(q[q0] * q[q0] + q[q0 + 1] * q[q0 + 1] + q[q0 + 2] * q[q0 + 2] + q[q0 + 3] * q[q0 + 3]);
  for (int i = 0; i < 4; ++i) q[q0 + i] /= norm;
}

// ---------------------------------------------------------------------------
Plant::Plant() = default;
Plant::~Plant() = default;

void Plant::initialize(const PlantParameters& parameters) {
  auto impl = std::make_unique<Impl>();
  impl->build(parameters);
  impl_ = std::move(impl);
  // The first samples (t = 0) so the consumer has data before the first step.
  impl_->sampleSensors();
  impl_->deliverSamples();
}

void Plant::advance(double dt) {
  detail::requireInitialized(impl_.get());
  if (!(dt >= 0.0) || !std::isfinite(dt)) throw std::invalid_argument("advance: dt must be finite and >= 0");
  auto& impl = *impl_;
  impl.target_time += dt;
  const long long target_steps = static_cast<long long>(std::floor(impl.target_time / impl.h + 1e-9));
  while (impl.step < target_steps) {
    impl.updateFaults();
    if (impl.step % impl.joint_period == 0) impl.jointControllerTick();
    if (impl.step % impl.wind_period == 0) impl.windTick();
    impl.jetsStep();
    impl.integrateStep();
    impl.updateContactAnchors();
    impl.sampleSensors();
    impl.deliverSamples();
  }
}

double Plant::time() const { return impl_ ? impl_->now() : 0.0; }
const PlantParameters& Plant::parameters() const {
  detail::requireInitialized(impl_.get());
  return impl_->p;
}
const RobotModel& Plant::robotModel() const {
  detail::requireInitialized(impl_.get());
  return impl_->model;
}
const std::vector<std::string>& Plant::jointNames() const {
  detail::requireInitialized(impl_.get());
  return impl_->joint_names;
}
double Plant::totalMass() const {
  detail::requireInitialized(impl_.get());
  return impl_->model.total_mass;
}

std::vector<std::string> Plant::jetNames() const {
  detail::requireInitialized(impl_.get());
  std::vector<std::string> names;
  for (const auto& j : impl_->jets) names.push_back(j.name);
  return names;
}

GroundTruth Plant::groundTruth() const {
  detail::requireInitialized(impl_.get());
  const auto& impl = *impl_;
  const SimTK::State& s = impl.state;
  impl.system->realize(s, SimTK::Stage::Velocity);
  GroundTruth g;
  g.time = impl.now();
  const auto& base = impl.mobods[0];
  const SimTK::Transform& X = base.getBodyTransform(s);
  g.base_position = toEigen(X.p());
  g.base_orientation = Eigen::Quaterniond(toEigen(X.R()));
  g.base_linear_velocity = toEigen(base.getBodyOriginVelocity(s));
  g.base_angular_velocity = toEigen(base.getBodyAngularVelocity(s));
  g.com_position = toEigen(impl.matter->calcSystemMassCenterLocationInGround(s));
  g.com_velocity = toEigen(impl.matter->calcSystemMassCenterVelocityInGround(s));
  for (const auto& jet : impl.jets) {
    g.thrust.push_back(jet.applied_thrust);
    g.throttle.push_back(jet.throttle_held);
    g.turbine_status.push_back(jet.status);
  }
  Impl::Interaction in;
  impl.applyForces(s, nullptr, nullptr, &in);
  g.feet = in.feet;
  g.cable_tension = in.tension;
  g.cable_stretch = in.stretch;
  g.wind_force = in.wind;
  g.kinetic_energy = impl.matter->calcKineticEnergy(s);
  g.gravity_potential_energy = impl.model.total_mass * impl.p.gravity * g.com_position.z();
  for (size_t i = 0; i < impl.cables.size(); ++i) {
    const double stretch = in.stretch[i];
    if (!impl.cables[i].released && stretch > 0.0) {
      g.cable_elastic_energy += 0.5 * impl.cables[i].stiffness * stretch * stretch;
    }
  }
  for (size_t i = 0; i < impl.model.joints.size(); ++i) {
    const auto& mb = impl.mobod(impl.model.joints[i].child_body);
    g.joint_position.push_back(mb.getOneQ(s, 0));
    g.joint_velocity.push_back(mb.getOneU(s, 0));
    g.joint_torque.push_back(impl.torque[i] + impl.damping_torque[i]);
  }
  return g;
}

Eigen::Isometry3d Plant::framePose(const std::string& link) const {
  detail::requireInitialized(impl_.get());
  const auto f = impl_->frameRef(link, "framePose");
  impl_->system->realize(impl_->state, SimTK::Stage::Position);
  return toEigen(impl_->frameInGround(impl_->state, f));
}

}  // namespace ironflight::plant
