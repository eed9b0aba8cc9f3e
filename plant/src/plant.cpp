#include "ironflight/plant/plant.hpp"

#include "ironflight/robot_model/simbody_tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>

namespace ironflight::plant {

namespace {

using robot_model::toEigen;
using robot_model::toSimTK;

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

bool matchesPattern(const std::string& name, const std::string& pattern) {
  if (!pattern.empty() && pattern.back() == '*') {
    return name.compare(0, pattern.size() - 1, pattern, 0, pattern.size() - 1) == 0;
  }
  return name == pattern;
}

// Steps between two events of a periodic task at `rate` with step h.
long long periodSteps(double rate, double h, const std::string& field) {
  if (!(rate > 0.0)) throw std::invalid_argument("plant parameters: " + field + " must be > 0");
  return std::max<long long>(1, std::llround(1.0 / (rate * h)));
}

constexpr int kGarbageCycle = 4;
double garbageValue(long long n) {
  switch (n % kGarbageCycle) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    default: return 1e9;
  }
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

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::Off: return "off";
    case FaultKind::Stuck: return "stuck";
    case FaultKind::Garbage: return "garbage";
    case FaultKind::Wrong: return "wrong";
    case FaultKind::Delayed: return "delayed";
    case FaultKind::Intermittent: return "intermittent";
    case FaultKind::Flameout: return "flameout";
    case FaultKind::StuckThrottle: return "stuck_throttle";
    case FaultKind::ThrustLoss: return "thrust_loss";
    case FaultKind::StartFailure: return "start_failure";
    case FaultKind::Gust: return "gust";
    case FaultKind::Snag: return "snag";
    case FaultKind::Slow: return "slow";
    case FaultKind::SlowSpool: return "slow_spool";
  }
  return "?";
}

FaultKind faultKindFromString(const std::string& name) {
  for (int k = 0; k <= static_cast<int>(FaultKind::SlowSpool); ++k) {
    if (name == toString(static_cast<FaultKind>(k))) return static_cast<FaultKind>(k);
  }
  throw std::invalid_argument("unknown fault kind '" + name + "'");
}

// ---------------------------------------------------------------------------

struct Plant::Impl {
  // A frame rigidly attached to one Simbody body.
  struct FrameRef {
    int body = -1;
    SimTK::Transform body_from_frame;
  };

  struct Jet {
    std::string name;
    FrameRef frame, ft;
    // Turbine rigid body, in the Simbody body frame.
    double turbine_mass = 0.0;
    SimTK::Vec3 turbine_com{0.0};
    SimTK::Mat33 turbine_inertia{0.0};  // about its COM, body frame
    double gain = 1.0;

    TurbineStatus status = TurbineStatus::Off;
    jet_model::JetState x;        // model thrust (before gain/loss)
    double phase_time = 0.0;      // time in Starting
    double start_thrust = 0.0;    // thrust when the start began
    double throttle_command = 0.0;
    double last_command_time = -1.0;  // [s] the last setThrottleCommands (< 0: never: no failsafe yet)
    bool command_lost = false;        // the ECU's failsafe took over (idle, then off)
    double throttle_held = 0.0;
    bool throttle_stuck = false;
    double spool_slowdown = 1.0;  // SlowSpool: the model runs this many times slower
    bool start_will_fail = false;
    double loss_factor = 1.0;     // filtered (1 - loss)
    double loss_target = 1.0;
    double applied_thrust = 0.0;  // [N] acting on the robot
  };

  struct ContactSphere {
    int foot = 0;
    int body = -1;
    SimTK::Vec3 station{0.0};
    int which_surface = 0;        // index among the body's contact surfaces
    SimTK::ContactSurfaceIndex surface;  // in the tracker (set after realizeTopology)
    bool anchored = false;        // touching: tied to `anchor` by the stiction spring
    SimTK::Vec3 anchor{0.0};      // ground point [m]
  };

  // Force of one foot sphere on the ground half-space, as Simbody's
  // HertzCircular generator computes the normal force (Hertz k = 4/3 E sqrt(R)
  // with Hunt-Crossley dissipation; the ground is rigid, so the sphere's
  // material alone), with the friction of the ground anchor in place of
  // Simbody's Stribeck law: a stiff regularised Coulomb law chatters with the
  // explicit step and a soft one creeps (docs/plant.md "Ground contact").
  // Measured and expressed in the ground surface frame S1, applied to the
  // sphere (surface 2).
  void calcFootContactForce(const SimTK::CircularPointContact& contact, const SimTK::SpatialVec& V_S1S2,
                            SimTK::ContactForce& out) const {
    using SimTK::Vec3;
    const double x = contact.getDepth();
    if (x <= 0.0) {
      out.clear();
      return;
    }
    if (contact.getSurface1() != ground_surface) {
      throw std::logic_error("plant: foot contact without the ground as its first surface");
    }
    const ContactSphere& sphere = spheres[static_cast<size_t>(sphere_of_surface[contact.getSurface2()])];
    const SimTK::ContactMaterial& material = tracker->getContactSurface(contact.getSurface2()).getMaterial();
    const SimTK::UnitVec3& n = contact.getNormal();
    // The contact origin is half way into the overlap; on a rigid ground the
    // contact point is on the ground surface.
    const Vec3 point = contact.getOrigin() + 0.5 * x * Vec3(n);
    const Vec3 vel = V_S1S2[1] + SimTK::cross(V_S1S2[0], point - contact.getTransform().p());
    const double xdot = -SimTK::dot(vel, n);
    const double f_hertz = (4.0 / 3.0) * material.getStiffness() * std::sqrt(contact.getEffectiveRadius() * x) * x;
    const double fn = f_hertz * (1.0 + 1.5 * material.getDissipation() * xdot);
    if (fn <= 0.0) {  // pulling away faster than the material recovers: no force
      out.setTo(contact.getContactId(), point, SimTK::SpatialVec(Vec3(0.0), Vec3(0.0)), 0.0, 0.0);
      return;
    }
    const Vec3 vel_tangent = vel - SimTK::dot(vel, n) * Vec3(n);
    Vec3 friction = -p.contact.tangential_damping * vel_tangent;
    if (sphere.anchored) {
      const Vec3 stretch = point - ~ground_from_surface * sphere.anchor;
      friction -= p.contact.tangential_stiffness * (stretch - SimTK::dot(stretch, n) * Vec3(n));
    }
    const double magnitude = friction.norm();
    if (magnitude > material.getStaticFriction() * fn) friction *= material.getDynamicFriction() * fn / magnitude;
    const double power = f_hertz * 1.5 * material.getDissipation() * xdot * xdot - SimTK::dot(friction, vel_tangent);
    out.setTo(contact.getContactId(), point, SimTK::SpatialVec(Vec3(0.0), fn * Vec3(n) + friction), 0.4 * f_hertz * x,
              power);
  }

  // The sphere each contact force of the current state acts on, with the
  // force (ground frame); `visit(sphere_index, force)`.
  template <class Visit>
  void forEachFootContact(const SimTK::State& s, Visit visit) const {
    const SimTK::ContactSnapshot& active = tracker->getActiveContacts(s);
    const int count = contact_forces->getNumContactForces(s);
    for (int k = 0; k < count; ++k) {
      const SimTK::ContactForce& f = contact_forces->getContactForce(s, k);
      const SimTK::Contact& c = active.getContactById(f.getContactId());
      visit(static_cast<size_t>(sphere_of_surface[c.getSurface2()]), f);
    }
  }

  // After each step: new contacts get an anchor, lost contacts drop it, and
  // anchors slide when the stiction spring exceeds the static friction.
  // Anchors are not Simbody state: when one changes, the contact forces
  // cached at this state (a Velocity-stage cache) are recomputed.
  void updateContactAnchors() {
    const auto& c = p.contact;
    system->realize(state, SimTK::Stage::Velocity);
    std::vector<char> touching(spheres.size(), 0);
    bool changed = false;
    forEachFootContact(state, [&](size_t i, const SimTK::ContactForce& f) {
      const double fn = f.getForceOnSurface2()[1][2];
      if (fn <= 0.0) return;
      touching[i] = 1;
      auto& sphere = spheres[i];
      const SimTK::Vec3& point = f.getContactPoint();
      if (!sphere.anchored) {
        sphere.anchored = true;
        sphere.anchor = point;
        changed = true;
        return;
      }
      const SimTK::Vec3 d = point - sphere.anchor;
      const double stretch = d.norm();
      const SimTK::ContactMaterial& material = tracker->getContactSurface(sphere.surface).getMaterial();
      if (c.tangential_stiffness * stretch > material.getStaticFriction() * fn) {
        sphere.anchor = point - d * (material.getDynamicFriction() * fn / (c.tangential_stiffness * stretch));
        changed = true;
      }
    });
    for (size_t i = 0; i < spheres.size(); ++i) {
      if (spheres[i].anchored && !touching[i]) {
        spheres[i].anchored = false;
        changed = true;
      }
    }
    if (changed) state.invalidateAllCacheAtOrAbove(SimTK::Stage::Velocity);
  }

  struct Cable {
    std::string name;
    int body = -1;
    SimTK::Vec3 station{0.0};
    SimTK::Vec3 anchor{0.0};
    double rest_length = 0.0, nominal_rest_length = 0.0;
    double stiffness = 0.0, damping = 0.0;
    bool released = false;
  };

  struct ScheduledFault {
    FaultRequest request;
    int index = -1;  // jet or cable index, or sensor channel index
    bool triggered = false;
    bool ended = false;
  };

  // Effects of the active faults on one sensor channel.
  struct SensorEffect {
    bool off = false, stuck = false, garbage = false, wrong = false;
    double scale = 1.0, bias = 0.0, extra_delay = 0.0, drop_probability = 0.0;
    double slow_rate = 0.0;  // > 0: Slow fault, produce at most this many samples per second
  };

  template <class Sample>
  struct Channel {
    std::string name;
    std::deque<std::pair<double, Sample>> pending;  // (deliver time, sample)
    std::vector<Sample> delivered;
    std::optional<Sample> latest;        // newest delivered
    std::optional<Sample> last_emitted;  // newest produced (for stuck)
    std::optional<double> last_produced_stamp;  // (for slow)
    long long garbage_count = 0;
    std::mt19937_64 rng;
  };

  // Diagnostics from one evaluation of the interaction forces.
  struct Interaction {
    std::vector<FootContact> feet;
    std::vector<double> tension, stretch;
    Eigen::Vector3d wind = Eigen::Vector3d::Zero();
  };

  class ForceElement : public SimTK::Force::Custom::Implementation {
   public:
    explicit ForceElement(const Impl* impl) : impl_(impl) {}
    void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                   SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
      impl_->applyForces(s, &body_forces, &mobility_forces, nullptr);
    }
    SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

   private:
    const Impl* impl_;
  };

  // The compliant contact subsystem's generator for sphere-on-half-space
  // (CircularPointContact) contacts.
  class FootGroundContact : public SimTK::ContactForceGenerator {
   public:
    explicit FootGroundContact(const Impl* impl)
        : SimTK::ContactForceGenerator(SimTK::CircularPointContact::classTypeId()), impl_(impl) {}
    void calcContactForce(const SimTK::State&, const SimTK::Contact& overlapping, const SimTK::SpatialVec& V_S1S2,
                          SimTK::ContactForce& force) const override {
      impl_->calcFootContactForce(SimTK::CircularPointContact::getAs(overlapping), V_S1S2, force);
    }
    void calcContactPatch(const SimTK::State& s, const SimTK::Contact& overlapping, const SimTK::SpatialVec& V_S1S2,
                          SimTK::ContactPatch& patch) const override {
      patch.clear();
      calcContactForce(s, overlapping, V_S1S2, patch.m_resultant);
    }

   private:
    const Impl* impl_;
  };

  PlantParameters p;
  RobotModel model;
  std::vector<std::string> joint_names;
  double h = 5e-4;
  long long step = 0;
  double target_time = 0.0;

  std::unique_ptr<SimTK::MultibodySystem> system;
  // Handles declared after the system: destroyed before it.
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> matter;
  std::unique_ptr<SimTK::GeneralForceSubsystem> forces;
  std::unique_ptr<SimTK::ContactTrackerSubsystem> tracker;
  std::unique_ptr<SimTK::CompliantContactSubsystem> contact_forces;
  std::vector<SimTK::MobilizedBody> mobods;  // per RobotBody
  SimTK::State state;
  SimTK::Vec3 gravity{0.0};

  // Joint loop.
  long long joint_period = 1;
  std::vector<double> kp, kd, effort_limit, velocity_limit, reference, setpoint, torque;
  // Joint damping torque -kd u of the last step (implicit, see integrateStep).
  std::vector<double> damping_torque;
  bool undamped_pass = false;  // applyForces leaves the joint damping out
  std::vector<int> joint_u_index;  // each joint's mobility in the state's u
  // LU of I + h A D of the implicit joint damping (applyJointDampingImplicitly).
  static constexpr long long kDampingRefreshSteps = 10;
  Eigen::PartialPivLU<Eigen::MatrixXd> damping_factor;
  bool damping_factor_valid = false;

  // Jets.
  long long ecu_period = 1;
  std::vector<Jet> jets;

  std::vector<ContactSphere> spheres;
  std::vector<int> sphere_of_surface;          // per tracker surface: sphere index, -1 for the ground
  SimTK::ContactSurfaceIndex ground_surface;
  // Ground surface frame: Simbody's half-space fills x > 0 of its frame, so
  // its x axis points down (-z world) and its origin is on the ground.
  SimTK::Transform ground_from_surface;
  std::vector<Cable> cables;

  // Wind.
  FrameRef wind_frame;
  long long wind_period = 1;
  Eigen::Vector3d gust = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_fault_force = Eigen::Vector3d::Zero();
  std::mt19937_64 wind_rng;

  // Sensors.
  FrameRef imu_frame, camera_frame;
  long long imu_period = 1, camera_period = 1, ft_period = 1, joint_sensor_period = 1, rpm_period = 1;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero(), accel_bias = Eigen::Vector3d::Zero();
  std::vector<Vector6d> ft_bias;
  Channel<ImuSample> imu;
  Channel<CameraSample> camera;
  Channel<JointStateSample> joint_sensor;
  std::vector<Channel<FtSample>> ft;
  std::vector<Channel<RpmSample>> rpm;

  std::vector<ScheduledFault> faults;

  double now() const { return static_cast<double>(step) * h; }

  FrameRef frameRef(const std::string& link, const std::string& field) const {
    auto it = model.links.find(link);
    if (it == model.links.end()) {
      throw std::runtime_error("plant parameters: " + field + ": link/frame '" + link + "' is not in the URDF '" +
                               p.urdf_file + "'");
    }
    return FrameRef{it->second.body, toSimTK(it->second.body_from_link)};
  }

  const SimTK::MobilizedBody& mobod(int body) const { return mobods[static_cast<size_t>(body)]; }

  SimTK::Transform frameInGround(const SimTK::State& s, const FrameRef& f) const {
    return mobod(f.body).getBodyTransform(s) * f.body_from_frame;
  }

  double totalThrust() const {
    double t = 0.0;
    for (const auto& j : jets) t += j.applied_thrust;
    return t;
  }

  // ------------------------------------------------------------------ forces
  void applyForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* body_forces,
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
    // Wind: steady + gusts + gust faults at the wind link origin.
    const Eigen::Vector3d wind = p.wind.steady_force + gust + gust_fault_force;
    if (out) out->wind = wind;
    if (body_forces && wind.squaredNorm() > 0.0) {
      mobod(wind_frame.body).applyForceToBodyPoint(s, wind_frame.body_from_frame.p(), toSimTK(wind), *body_forces);
    }
  }

  // Per-foot contact wrench (ground on foot, world frame; torque about the
  // foot's first contact sphere centre) from the contact forces at `s`.
  void reportFootContacts(const SimTK::State& s, Interaction& in) const {
    const auto& feet = p.contact.feet;
    in.feet.assign(feet.size(), FootContact{});
    std::vector<SimTK::Vec3> reference(feet.size(), SimTK::Vec3(0.0));
    for (size_t f = 0; f < feet.size(); ++f) in.feet[f].name = feet[f].name;
    for (auto it = spheres.rbegin(); it != spheres.rend(); ++it) {
      reference[static_cast<size_t>(it->foot)] = mobod(it->body).findStationLocationInGround(s, it->station);
    }
    forEachFootContact(s, [&](size_t i, const SimTK::ContactForce& f) {
      const SimTK::SpatialVec& wrench = f.getForceOnSurface2();
      if (wrench[1][2] <= 0.0) return;
      const size_t foot = static_cast<size_t>(spheres[i].foot);
      auto& out = in.feet[foot];
      out.force += toEigen(wrench[1]);
      out.torque += toEigen(wrench[0] + SimTK::cross(f.getContactPoint() - reference[foot], wrench[1]));
      out.active_points += 1;
    });
  }

  // ------------------------------------------------------------------ setup
  void build(const PlantParameters& params);
  void placeInitialState();
  void computeGains();

  // ------------------------------------------------------------------ step
  void updateFaults();
  void jointControllerTick();
  void jetsStep();
  void windTick();
  void integrateStep();
  void applyJointDampingImplicitly();
  void sampleSensors();
  void deliverSamples();

  SensorEffect effectFor(int channel_kind, int index) const;
  std::vector<Vector6d> computeFtWrenches(const SimTK::State& s) const;

  template <class Sample>
  void emit(Channel<Sample>& ch, Sample sample, double latency, const SensorEffect& e,
            const std::function<void(Sample&, const SensorEffect&)>& wrong,
            const std::function<void(Sample&, double)>& garbage) {
    if (e.off) return;
    if (e.slow_rate > 0.0 && ch.last_produced_stamp &&
        sample.stamp - *ch.last_produced_stamp < 1.0 / e.slow_rate - 1e-9) {
      return;  // rate drop: this sample is not produced
    }
    ch.last_produced_stamp = sample.stamp;
    if (e.drop_probability > 0.0) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      if (u(ch.rng) < e.drop_probability) return;
    }
    if (e.stuck && ch.last_emitted) {
      const double stamp = sample.stamp;
      sample = *ch.last_emitted;
      sample.stamp = stamp;
    } else {
      if (e.wrong) wrong(sample, e);
      if (e.garbage) garbage(sample, garbageValue(ch.garbage_count++));
    }
    ch.last_emitted = sample;
    ch.pending.emplace_back(sample.stamp + latency + e.extra_delay, sample);
  }

  template <class Sample>
  void deliver(Channel<Sample>& ch) {
    const double t = now() + 1e-12;
    while (!ch.pending.empty() && ch.pending.front().first <= t) {
      ch.latest = ch.pending.front().second;
      ch.delivered.push_back(std::move(ch.pending.front().second));
      ch.pending.pop_front();
    }
  }

  double gaussian(std::mt19937_64& rng, double std) {
    if (std <= 0.0) return 0.0;
    std::normal_distribution<double> n(0.0, std);
    return n(rng);
  }
  Eigen::Vector3d gaussian3(std::mt19937_64& rng, double std) {
    return Eigen::Vector3d(gaussian(rng, std), gaussian(rng, std), gaussian(rng, std));
  }
  Eigen::Quaterniond perturb(const Eigen::Quaterniond& q, std::mt19937_64& rng, double std) {
    const Eigen::Vector3d d = gaussian3(rng, std);
    if (d.norm() < 1e-15) return q;
    return (q * Eigen::Quaterniond(Eigen::AngleAxisd(d.norm(), d.normalized()))).normalized();
  }
};

// Channel kinds for fault targets.
enum ChannelKind { kImu = 0, kCamera, kJoints, kFt, kRpm, kJet, kTether, kWind };

// ---------------------------------------------------------------------------
void Plant::Impl::build(const PlantParameters& params) {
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
    throw std::invalid_argument("plant parameters: jets.command_loss_idle_after and command_loss_off_after must be finite and >= 0 (0: off)");
  if (loss.command_loss_idle_after > 0.0 && loss.command_loss_off_after > 0.0 &&
      loss.command_loss_off_after < loss.command_loss_idle_after)
    throw std::invalid_argument("plant parameters: jets.command_loss_off_after (" + std::to_string(loss.command_loss_off_after) +
                                " s) must not be shorter than command_loss_idle_after (" +
                                std::to_string(loss.command_loss_idle_after) + " s)");

  // Locked joints: expand prefix patterns against the URDF's movable joints.
  const RobotModel full = loadRobotModel(p.urdf_file);
  std::set<std::string> locked;
  for (const auto& pattern : p.joint_control.locked_joints) {
    bool any = false;
    for (const auto& j : full.joints) {
      if (matchesPattern(j.name, pattern)) {
        locked.insert(j.name);
        any = true;
      }
    }
    if (!any) throw std::runtime_error("plant parameters: joint_control.locked_joints: '" + pattern +
                                       "' matches no movable joint of '" + p.urdf_file + "'");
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

  // Simbody system.
  system = std::make_unique<SimTK::MultibodySystem>();
  mobods.clear();
  matter = std::make_unique<SimTK::SimbodyMatterSubsystem>(*system);
  forces = std::make_unique<SimTK::GeneralForceSubsystem>(*system);
  gravity = SimTK::Vec3(0, 0, -p.gravity);
  SimTK::Force::UniformGravity(*forces, *matter, gravity);
  mobods = robot_model::addRobotToSimbody(model, *matter);
  SimTK::Force::Custom(*forces, new ForceElement(this));

  // Joint control limits.
  const auto& jc = p.joint_control;
  joint_period = periodSteps(jc.rate, h, "joint_control.rate");
  const size_t nj = model.joints.size();
  effort_limit.assign(nj, jc.max_effort);
  velocity_limit.assign(nj, jc.max_velocity);
  for (size_t i = 0; i < nj; ++i) {
    const auto& j = model.joints[i];
    if (j.effort_limit > 0.0) effort_limit[i] = std::min(j.effort_limit, jc.max_effort);
    if (j.velocity_limit > 0.0) velocity_limit[i] = std::min(j.velocity_limit, jc.max_velocity);
  }
  torque.assign(nj, 0.0);

  // Jets.
  jets.clear();
  ecu_period = periodSteps(p.jets.controller_rate, h, "jets.controller_rate");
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
    const Eigen::Matrix3d I = tl.body_from_link.linear() * tl.mass_properties.inertia_about_com *
                              tl.body_from_link.linear().transpose();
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

  // Ground contact: Simbody's contact tracker finds the foot spheres that
  // overlap the ground half-space; its compliant contact subsystem applies
  // calcFootContactForce to them.
  spheres.clear();
  const auto& cp = p.contact;
  if (!(cp.sphere_radius > 0.0)) throw std::invalid_argument("plant parameters: contact.sphere_radius must be > 0");
  if (!(cp.stiffness > 0.0) || cp.dissipation < 0.0) {
    throw std::invalid_argument("plant parameters: contact.stiffness must be > 0, dissipation >= 0");
  }
  if (!(cp.dynamic_friction >= 0.0) || !(cp.static_friction >= cp.dynamic_friction)) {
    throw std::invalid_argument("plant parameters: contact friction needs static_friction >= dynamic_friction >= 0");
  }
  if (cp.tangential_stiffness < 0.0 || cp.tangential_damping < 0.0) {
    throw std::invalid_argument("plant parameters: contact.tangential_stiffness/damping must be >= 0");
  }
  tracker = std::make_unique<SimTK::ContactTrackerSubsystem>(*system);
  contact_forces = std::make_unique<SimTK::CompliantContactSubsystem>(*system, *tracker);
  contact_forces->adoptForceGenerator(new FootGroundContact(this));
  // Hertz: k delta^1.5 = 4/3 E sqrt(R) delta^1.5 for a sphere on a rigid plane.
  const SimTK::ContactMaterial sphere_material(3.0 * cp.stiffness / (4.0 * std::sqrt(cp.sphere_radius)), cp.dissipation,
                                               cp.static_friction, cp.dynamic_friction);
  ground_from_surface = SimTK::Transform(SimTK::Rotation(0.5 * SimTK::Pi, SimTK::YAxis), SimTK::Vec3(0, 0, cp.ground_height));
  matter->updGround().updBody().addContactSurface(ground_from_surface,
                                                  SimTK::ContactSurface(SimTK::ContactGeometry::HalfSpace(), sphere_material));
  const SimTK::ContactCliqueId feet_clique = SimTK::ContactSurface::createNewContactClique();  // spheres touch only the ground
  for (size_t f = 0; f < cp.feet.size(); ++f) {
    const auto& foot = cp.feet[f];
    if (foot.points.empty()) throw std::invalid_argument("plant parameters: contact.feet[" + std::to_string(f) + "] has no points");
    for (size_t k = 0; k < foot.points.size(); ++k) {
      const auto& pt = foot.points[k];
      const FrameRef fr = frameRef(pt.frame, "contact.feet[" + std::to_string(f) + "].points[" + std::to_string(k) + "]");
      ContactSphere sphere;
      sphere.foot = static_cast<int>(f);
      sphere.body = fr.body;
      sphere.station = fr.body_from_frame * toSimTK(pt.offset);
      SimTK::ContactSurface surface(SimTK::ContactGeometry::Sphere(cp.sphere_radius), sphere_material);
      surface.joinClique(feet_clique);
      sphere.which_surface = mobods[static_cast<size_t>(fr.body)].updBody().addContactSurface(SimTK::Transform(sphere.station), surface);
      spheres.push_back(sphere);
    }
  }

  // Cables (rest lengths need the initial pose: set in placeInitialState).
  cables.clear();
  for (size_t i = 0; i < p.cables.size(); ++i) {
    const auto& cp = p.cables[i];
    const std::string field = "cables[" + std::to_string(i) + "]";
    if (cp.stiffness <= 0.0 || cp.damping < 0.0) throw std::invalid_argument("plant parameters: " + field + ": stiffness must be > 0, damping >= 0");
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

  // Wind and sensors frames.
  wind_frame = frameRef(p.wind.link, "wind.link");
  wind_period = periodSteps(p.wind.update_rate, h, "wind.update_rate");
  const auto& sp = p.sensors;
  imu_frame = frameRef(sp.imu.frame, "sensors.imu.frame");
  camera_frame = frameRef(sp.camera.frame, "sensors.camera.frame");
  imu_period = periodSteps(sp.imu.rate, h, "sensors.imu.rate");
  camera_period = periodSteps(sp.camera.rate, h, "sensors.camera.rate");
  ft_period = periodSteps(sp.ft.rate, h, "sensors.ft.rate");
  joint_sensor_period = periodSteps(sp.joints.rate, h, "sensors.joints.rate");
  rpm_period = periodSteps(sp.rpm.rate, h, "sensors.rpm.rate");
  if (sp.camera.latency < 0.0) throw std::invalid_argument("plant parameters: sensors.camera.latency must be >= 0");

  // Independent random streams (a sensor's noise does not depend on which
  // other sensors are sampled), all derived from the one seed.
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
  gust.setZero();
  gust_fault_force.setZero();
  faults.clear();

  system->realizeTopology();
  ground_surface = tracker->getContactSurfaceIndex(matter->getGround().getMobilizedBodyIndex(), 0);
  sphere_of_surface.assign(static_cast<size_t>(tracker->getNumSurfaces()), -1);
  for (size_t i = 0; i < spheres.size(); ++i) {
    spheres[i].surface = tracker->getContactSurfaceIndex(mobod(spheres[i].body).getMobilizedBodyIndex(), spheres[i].which_surface);
    sphere_of_surface[spheres[i].surface] = static_cast<int>(i);
  }
  state = system->getDefaultState();
  placeInitialState();
  computeGains();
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
    const auto lowest_count = std::count_if(heights.begin(), heights.end(), [&](double z) { return z < lowest + 1e-6; });
    double lift = 0.0;  // the thrust's upward part (idle jets of start_running)
    for (const auto& jet : jets)
      lift += (mobod(jet.frame.body).getBodyRotation(state) * (jet.frame.body_from_frame.R() * SimTK::Vec3(0, 0, -1)))[2] *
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
Plant::Impl::SensorEffect Plant::Impl::effectFor(int kind, int index) const {
  SensorEffect e;
  const double t = now();
  for (const auto& f : faults) {
    const auto& r = f.request;
    if (f.index != kind * 1000 + index) continue;
    if (t < r.start_time || (r.duration > 0.0 && t >= r.start_time + r.duration)) continue;
    switch (r.kind) {
      case FaultKind::Off: e.off = true; break;
      case FaultKind::Stuck: e.stuck = true; break;
      case FaultKind::Garbage: e.garbage = true; break;
      case FaultKind::Wrong:
        e.wrong = true;
        e.scale *= r.scale;
        e.bias += r.magnitude;
        break;
      case FaultKind::Delayed: e.extra_delay += r.magnitude; break;
      case FaultKind::Intermittent: e.drop_probability = std::max(e.drop_probability, r.magnitude); break;
      case FaultKind::Slow: e.slow_rate = e.slow_rate > 0.0 ? std::min(e.slow_rate, r.magnitude) : r.magnitude; break;
      default: break;
    }
  }
  return e;
}

void Plant::Impl::updateFaults() {
  const double t = now() + 1e-12;
  gust_fault_force.setZero();
  for (auto& jet : jets) {
    jet.throttle_stuck = false;
    jet.loss_target = 1.0;
    jet.spool_slowdown = 1.0;
  }
  for (auto& c : cables) c.released = false;
  for (auto& f : faults) {
    const auto& r = f.request;
    const int kind = f.index / 1000, index = f.index % 1000;
    const bool started = t >= r.start_time;
    const bool active = started && (r.duration <= 0.0 || t < r.start_time + r.duration);
    const bool first = started && !f.triggered;
    if (first) f.triggered = true;
    if (kind == kJet) {
      auto& jet = jets[static_cast<size_t>(index)];
      if (r.kind == FaultKind::Flameout && first) {
        if (jet.status != TurbineStatus::Off) jet.status = TurbineStatus::Failed;
        jet.start_will_fail = true;  // a flamed-out turbine does not restart
      }
      if (r.kind == FaultKind::Off && first && jet.status != TurbineStatus::Off && jet.status != TurbineStatus::Failed) {
        jet.status = TurbineStatus::ShuttingDown;
      }
      if (r.kind == FaultKind::StartFailure && first) jet.start_will_fail = true;
      if (r.kind == FaultKind::StuckThrottle && active) jet.throttle_stuck = true;
      if (r.kind == FaultKind::ThrustLoss && active) jet.loss_target *= std::clamp(1.0 - r.magnitude, 0.0, 1.0);
      if (r.kind == FaultKind::SlowSpool && active) jet.spool_slowdown *= r.magnitude;
    } else if (kind == kTether) {
      auto& cable = cables[static_cast<size_t>(index)];
      if (r.kind == FaultKind::Off && active) cable.released = true;
      if (r.kind == FaultKind::Snag) {
        if (first) {
          system->realize(state, SimTK::Stage::Position);
          const double length = (cable.anchor - mobod(cable.body).findStationLocationInGround(state, cable.station)).norm();
          cable.rest_length = std::max(0.01, std::min(cable.rest_length, length) - r.magnitude);
        }
        if (!active && started && !f.ended) {
          f.ended = true;
          cable.rest_length = cable.nominal_rest_length;
        }
      }
    } else if (kind == kWind) {
      if (r.kind == FaultKind::Gust && active) gust_fault_force += r.magnitude * r.direction.normalized();
    }
  }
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
      case TurbineStatus::Off:
        jet.x = {};
        break;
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

void Plant::Impl::windTick() {
  const auto& w = p.wind;
  if (w.gust_std <= 0.0) return;
  const double dt = static_cast<double>(wind_period) * h;
  const double a = std::exp(-dt / std::max(w.gust_time_constant, 1e-6));
  const double b = std::sqrt(1.0 - a * a);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d sigma(w.gust_std, w.gust_std, w.gust_std * w.vertical_ratio);
  for (int i = 0; i < 3; ++i) gust(i) = a * gust(i) + b * sigma(i) * n(wind_rng);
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

std::vector<Vector6d> Plant::Impl::computeFtWrenches(const SimTK::State& s) const {
  using SimTK::Vec3;
  system->realize(s, SimTK::Stage::Acceleration);
  std::vector<Vector6d> out(jets.size(), Vector6d::Zero());
  for (size_t i = 0; i < jets.size(); ++i) {
    const auto& jet = jets[i];
    const auto& mb = mobod(jet.frame.body);
    const SimTK::Transform& X_GB = mb.getBodyTransform(s);
    const SimTK::Transform X_GS = X_GB * jet.ft.body_from_frame;
    const Vec3 nozzle = X_GB * jet.frame.body_from_frame.p();
    const Vec3 thrust = X_GB.R() * (jet.frame.body_from_frame.R() * Vec3(0, 0, -1)) * jet.applied_thrust;
    const Vec3 com = X_GB * jet.turbine_com;
    const Vec3 a_com = mb.findStationAccelerationInGround(s, jet.turbine_com);
    const Vec3 w = mb.getBodyAngularVelocity(s), alpha = mb.getBodyAngularAcceleration(s);
    const SimTK::Mat33 I_G = X_GB.R() * jet.turbine_inertia * ~X_GB.R();
    // Newton-Euler on the turbine: what it does not get from thrust and
    // gravity it gets from the mount; the sensor reports the reaction.
    const Vec3 inertial = jet.turbine_mass * (gravity - a_com);
    const Vec3 force = thrust + inertial;
    const Vec3 torque = SimTK::cross(nozzle - X_GS.p(), thrust) + SimTK::cross(com - X_GS.p(), inertial) -
                        (I_G * alpha + SimTK::cross(w, I_G * w));
    out[i].head<3>() = toEigen(~X_GS.R() * force);
    out[i].tail<3>() = toEigen(~X_GS.R() * torque);
  }
  return out;
}

void Plant::Impl::sampleSensors() {
  const double t = now();
  const auto& sp = p.sensors;
  const bool imu_due = step % imu_period == 0, camera_due = step % camera_period == 0;
  const bool ft_due = step % ft_period == 0 && !jets.empty();
  const bool joints_due = step % joint_sensor_period == 0, rpm_due = step % rpm_period == 0;
  if (!(imu_due || camera_due || ft_due || joints_due || rpm_due)) return;
  // Accelerations (one more force evaluation) only for the IMU and FT
  // sensors; joint states, camera and RPM need positions and velocities.
  if (imu_due || ft_due) {
    state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
    system->realize(state, SimTK::Stage::Acceleration);
  } else {
    system->realize(state, SimTK::Stage::Velocity);
  }
  const double thrust = totalThrust();

  if (imu_due) {
    const auto& mb = mobod(imu_frame.body);
    const SimTK::Transform X_GI = frameInGround(state, imu_frame);
    const Eigen::Matrix3d R = toEigen(X_GI.R());
    ImuSample s;
    s.stamp = t;
    s.orientation = Eigen::Quaterniond(R);
    s.angular_velocity = R.transpose() * toEigen(mb.getBodyAngularVelocity(state));
    s.linear_acceleration =
        R.transpose() * toEigen(mb.findStationAccelerationInGround(state, imu_frame.body_from_frame.p()) - gravity);
    const auto& g = sp.imu.gyro;
    const auto& a = sp.imu.accelerometer;
    s.orientation = perturb(s.orientation, imu.rng, sp.imu.orientation_std);
    s.angular_velocity += gyro_bias + gaussian3(imu.rng, g.white_std + g.vibration_std_per_newton * thrust);
    s.linear_acceleration += accel_bias + gaussian3(imu.rng, a.white_std + a.vibration_std_per_newton * thrust);
    emit<ImuSample>(imu, s, 0.0, effectFor(kImu, 0),
                    [](ImuSample& x, const SensorEffect& e) {
                      x.angular_velocity = x.angular_velocity * e.scale + Eigen::Vector3d::Constant(e.bias);
                      x.linear_acceleration = x.linear_acceleration * e.scale + Eigen::Vector3d::Constant(e.bias);
                    },
                    [](ImuSample& x, double v) {
                      x.angular_velocity.setConstant(v);
                      x.linear_acceleration.setConstant(v);
                      x.orientation.coeffs().setConstant(v);
                    });
  }
  if (camera_due) {
    const auto& mb = mobod(camera_frame.body);
    const SimTK::Transform X_GC = frameInGround(state, camera_frame);
    const auto& cp = sp.camera;
    CameraSample s;
    s.stamp = t;
    s.position = toEigen(X_GC.p()) + gaussian3(camera.rng, cp.position_std);
    s.orientation = perturb(Eigen::Quaterniond(toEigen(X_GC.R())), camera.rng, cp.orientation_std);
    s.linear_velocity = toEigen(mb.findStationVelocityInGround(state, camera_frame.body_from_frame.p())) +
                        gaussian3(camera.rng, cp.linear_velocity_std);
    s.angular_velocity = toEigen(mb.getBodyAngularVelocity(state)) + gaussian3(camera.rng, cp.angular_velocity_std);
    emit<CameraSample>(camera, s, cp.latency, effectFor(kCamera, 0),
                       [](CameraSample& x, const SensorEffect& e) {
                         x.position = x.position * e.scale + Eigen::Vector3d::Constant(e.bias);
                         x.linear_velocity = x.linear_velocity * e.scale + Eigen::Vector3d::Constant(e.bias);
                         x.angular_velocity = x.angular_velocity * e.scale;
                       },
                       [](CameraSample& x, double v) {
                         x.position.setConstant(v);
                         x.linear_velocity.setConstant(v);
                         x.angular_velocity.setConstant(v);
                         x.orientation.coeffs().setConstant(v);
                       });
  }
  if (ft_due) {
    const auto wrenches = computeFtWrenches(state);
    const auto& fp = sp.ft;
    for (size_t i = 0; i < jets.size(); ++i) {
      FtSample s;
      s.stamp = t;
      s.jet = static_cast<int>(i);
      s.wrench = wrenches[i] + ft_bias[i];
      s.wrench.head<3>() += gaussian3(ft[i].rng, fp.force.white_std + fp.force.vibration_std_per_newton * thrust);
      s.wrench.tail<3>() += gaussian3(ft[i].rng, fp.torque.white_std + fp.torque.vibration_std_per_newton * thrust);
      emit<FtSample>(ft[i], s, 0.0, effectFor(kFt, static_cast<int>(i)),
                     [](FtSample& x, const SensorEffect& e) {
                       x.wrench = x.wrench * e.scale + Vector6d::Constant(e.bias);
                     },
                     [](FtSample& x, double v) { x.wrench.setConstant(v); });
    }
  }
  if (joints_due) {
    const auto& jp = sp.joints;
    JointStateSample s;
    s.stamp = t;
    for (size_t i = 0; i < model.joints.size(); ++i) {
      const auto& mb = mobod(model.joints[i].child_body);
      s.position.push_back(mb.getOneQ(state, 0) + gaussian(joint_sensor.rng, jp.position_std));
      s.velocity.push_back(mb.getOneU(state, 0) + gaussian(joint_sensor.rng, jp.velocity_std));
      s.effort.push_back(torque[i] + damping_torque[i] + gaussian(joint_sensor.rng, jp.effort_std));
    }
    emit<JointStateSample>(joint_sensor, s, 0.0, effectFor(kJoints, 0),
                           [](JointStateSample& x, const SensorEffect& e) {
                             for (auto& v : x.position) v = v * e.scale + e.bias;
                           },
                           [](JointStateSample& x, double v) {
                             std::fill(x.position.begin(), x.position.end(), v);
                             std::fill(x.velocity.begin(), x.velocity.end(), v);
                           });
  }
  if (rpm_due) {
    const auto& m = p.jets.model;
    for (size_t i = 0; i < jets.size(); ++i) {
      const auto& jet = jets[i];
      // RPM follows the turbine's own (model) thrust: a thrust-gain mismatch
      // is invisible in the RPM, as on the real engine.
      double krpm = 0.0;
      if (jet.status == TurbineStatus::Starting) {
        krpm = m.idle_krpm * (m.thrust_min > 0.0 ? jet.x.thrust / m.thrust_min : 1.0);
      } else if (jet.x.thrust >= m.thrust_min && jet.x.thrust > 0.0) {
        krpm = jet_model::krpmFromThrust(m, jet.x.thrust);
      } else if (m.thrust_min > 0.0) {
        krpm = m.idle_krpm * jet.x.thrust / m.thrust_min;
      }
      RpmSample s;
      s.stamp = t;
      s.jet = static_cast<int>(i);
      s.krpm = krpm + (krpm > 0.0 ? gaussian(rpm[i].rng, sp.rpm.std_krpm) : 0.0);
      emit<RpmSample>(rpm[i], s, 0.0, effectFor(kRpm, static_cast<int>(i)),
                      [](RpmSample& x, const SensorEffect& e) { x.krpm = x.krpm * e.scale + e.bias; },
                      [](RpmSample& x, double v) { x.krpm = v; });
    }
  }
}

void Plant::Impl::deliverSamples() {
  deliver(imu);
  deliver(camera);
  deliver(joint_sensor);
  for (auto& c : ft) deliver(c);
  for (auto& c : rpm) deliver(c);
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

namespace {
void requireInitialized(const void* impl) {
  if (!impl) throw std::logic_error("Plant: initialize() has not been called");
}
}  // namespace

void Plant::setJointReferences(const std::vector<std::string>& names, const std::vector<double>& positions) {
  requireInitialized(impl_.get());
  if (names.size() != positions.size()) throw std::invalid_argument("setJointReferences: names and positions differ in size");
  for (size_t k = 0; k < names.size(); ++k) {
    const int i = impl_->model.jointIndex(names[k]);
    if (i < 0) throw std::invalid_argument("setJointReferences: no controlled joint '" + names[k] + "'");
    const auto& j = impl_->model.joints[static_cast<size_t>(i)];
    if (!std::isfinite(positions[k])) throw std::invalid_argument("setJointReferences: non-finite reference for '" + names[k] + "'");
    impl_->reference[static_cast<size_t>(i)] = j.has_position_limits ? std::clamp(positions[k], j.lower, j.upper) : positions[k];
  }
}

void Plant::setJointReferences(const std::vector<double>& positions) {
  requireInitialized(impl_.get());
  if (positions.size() != impl_->joint_names.size()) {
    throw std::invalid_argument("setJointReferences: expected " + std::to_string(impl_->joint_names.size()) + " positions");
  }
  setJointReferences(impl_->joint_names, positions);
}

void Plant::setThrottleCommands(const std::vector<double>& throttle) {
  requireInitialized(impl_.get());
  if (throttle.size() != impl_->jets.size()) {
    throw std::invalid_argument("setThrottleCommands: expected " + std::to_string(impl_->jets.size()) + " throttles");
  }
  for (size_t i = 0; i < throttle.size(); ++i) {
    if (!std::isfinite(throttle[i])) throw std::invalid_argument("setThrottleCommands: non-finite throttle for jet " + std::to_string(i));
    impl_->jets[i].throttle_command = throttle[i];
    impl_->jets[i].last_command_time = impl_->now();
    impl_->jets[i].command_lost = false;
  }
}

void Plant::setJetPower(const std::vector<bool>& on) {
  requireInitialized(impl_.get());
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

void Plant::injectFault(const FaultRequest& fault) {
  requireInitialized(impl_.get());
  auto& impl = *impl_;
  const std::string& t = fault.target;
  auto jetIndex = [&](const std::string& key) -> int {
    for (size_t i = 0; i < impl.jets.size(); ++i) {
      if (impl.jets[i].name == key || std::to_string(i) == key) return static_cast<int>(i);
    }
    throw std::invalid_argument("injectFault: target '" + t + "' names no jet (use 0.." +
                                std::to_string(static_cast<int>(impl.jets.size()) - 1) + " or a jet frame name)");
  };
  auto startsWith = [&](const char* prefix) { return t.rfind(prefix, 0) == 0; };
  int kind = -1, index = 0;
  if (t == "imu") kind = kImu;
  else if (t == "camera") kind = kCamera;
  else if (t == "joints") kind = kJoints;
  else if (startsWith("ft_")) { kind = kFt; index = jetIndex(t.substr(3)); }
  else if (startsWith("rpm_")) { kind = kRpm; index = jetIndex(t.substr(4)); }
  else if (startsWith("jet_")) { kind = kJet; index = jetIndex(t.substr(4)); }
  else if (t == "tether" || startsWith("cable_")) {
    kind = kTether;
    index = t == "tether" ? 0 : std::atoi(t.substr(6).c_str());
    if (index < 0 || index >= static_cast<int>(impl.cables.size())) throw std::invalid_argument("injectFault: no cable for target '" + t + "'");
  } else if (t == "wind") kind = kWind;
  else throw std::invalid_argument("injectFault: unknown target '" + t + "'");

  const FaultKind k = fault.kind;
  const bool sensor_kind = k == FaultKind::Off || k == FaultKind::Stuck || k == FaultKind::Garbage || k == FaultKind::Wrong ||
                           k == FaultKind::Delayed || k == FaultKind::Intermittent || k == FaultKind::Slow;
  bool ok = false;
  if (kind <= kRpm) ok = sensor_kind;
  else if (kind == kJet) ok = k == FaultKind::Off || k == FaultKind::Flameout || k == FaultKind::StuckThrottle ||
                              k == FaultKind::ThrustLoss || k == FaultKind::StartFailure || k == FaultKind::SlowSpool;
  else if (kind == kTether) ok = k == FaultKind::Off || k == FaultKind::Snag;
  else if (kind == kWind) ok = k == FaultKind::Gust;
  if (!ok) throw std::invalid_argument(std::string("injectFault: kind '") + toString(k) + "' does not apply to target '" + t + "'");
  if (!(fault.start_time >= 0.0) || !(fault.duration >= 0.0) || !std::isfinite(fault.magnitude)) {
    throw std::invalid_argument("injectFault: start_time and duration must be >= 0 and magnitude finite");
  }
  if (k == FaultKind::Gust && fault.direction.norm() < 1e-9) throw std::invalid_argument("injectFault: gust direction is zero");
  if (k == FaultKind::Slow && !(fault.magnitude > 0.0)) {
    throw std::invalid_argument("injectFault: slow: magnitude is the reduced rate [Hz] and must be > 0");
  }
  if (k == FaultKind::SlowSpool && !(fault.magnitude >= 1.0)) {
    throw std::invalid_argument("injectFault: slow_spool: magnitude is the slow-down factor and must be >= 1");
  }
  Impl::ScheduledFault f;
  f.request = fault;
  f.index = kind * 1000 + index;
  impl.faults.push_back(f);
}

void Plant::advance(double dt) {
  requireInitialized(impl_.get());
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
const PlantParameters& Plant::parameters() const { requireInitialized(impl_.get()); return impl_->p; }
const RobotModel& Plant::robotModel() const { requireInitialized(impl_.get()); return impl_->model; }
const std::vector<std::string>& Plant::jointNames() const { requireInitialized(impl_.get()); return impl_->joint_names; }
double Plant::totalMass() const { requireInitialized(impl_.get()); return impl_->model.total_mass; }

std::vector<std::string> Plant::jetNames() const {
  requireInitialized(impl_.get());
  std::vector<std::string> names;
  for (const auto& j : impl_->jets) names.push_back(j.name);
  return names;
}

namespace {
template <class Sample>
std::vector<Sample> drain(std::vector<Sample>& v) {
  std::vector<Sample> out;
  out.swap(v);
  return out;
}
}  // namespace

std::vector<ImuSample> Plant::takeImuSamples() { requireInitialized(impl_.get()); return drain(impl_->imu.delivered); }
std::vector<CameraSample> Plant::takeCameraSamples() { requireInitialized(impl_.get()); return drain(impl_->camera.delivered); }
std::vector<JointStateSample> Plant::takeJointStateSamples() {
  requireInitialized(impl_.get());
  return drain(impl_->joint_sensor.delivered);
}
std::vector<FtSample> Plant::takeFtSamples() {
  requireInitialized(impl_.get());
  std::vector<FtSample> out;
  for (auto& c : impl_->ft) {
    for (auto& s : c.delivered) out.push_back(s);
    c.delivered.clear();
  }
  std::stable_sort(out.begin(), out.end(), [](const FtSample& a, const FtSample& b) { return a.stamp < b.stamp; });
  return out;
}
std::vector<RpmSample> Plant::takeRpmSamples() {
  requireInitialized(impl_.get());
  std::vector<RpmSample> out;
  for (auto& c : impl_->rpm) {
    for (auto& s : c.delivered) out.push_back(s);
    c.delivered.clear();
  }
  std::stable_sort(out.begin(), out.end(), [](const RpmSample& a, const RpmSample& b) { return a.stamp < b.stamp; });
  return out;
}
std::optional<ImuSample> Plant::latestImu() const { requireInitialized(impl_.get()); return impl_->imu.latest; }
std::optional<CameraSample> Plant::latestCamera() const { requireInitialized(impl_.get()); return impl_->camera.latest; }
std::optional<JointStateSample> Plant::latestJointState() const {
  requireInitialized(impl_.get());
  return impl_->joint_sensor.latest;
}

GroundTruth Plant::groundTruth() const {
  requireInitialized(impl_.get());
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
    if (!impl.cables[i].released && stretch > 0.0) g.cable_elastic_energy += 0.5 * impl.cables[i].stiffness * stretch * stretch;
  }
  for (size_t i = 0; i < impl.model.joints.size(); ++i) {
    const auto& mb = impl.mobod(impl.model.joints[i].child_body);
    g.joint_position.push_back(mb.getOneQ(s, 0));
    g.joint_velocity.push_back(mb.getOneU(s, 0));
    g.joint_torque.push_back(impl.torque[i] + impl.damping_torque[i]);
  }
  return g;
}

std::vector<Vector6d> Plant::trueFtWrenches() const {
  requireInitialized(impl_.get());
  impl_->state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  return impl_->computeFtWrenches(impl_->state);
}

Eigen::Isometry3d Plant::framePose(const std::string& link) const {
  requireInitialized(impl_.get());
  const auto f = impl_->frameRef(link, "framePose");
  impl_->system->realize(impl_->state, SimTK::Stage::Position);
  return toEigen(impl_->frameInGround(impl_->state, f));
}

}  // namespace ironflight::plant
