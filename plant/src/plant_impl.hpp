// Internal: the plant's implementation (Plant::Impl) and helpers, shared by
// its sources, one per part of the plant:
//   plant.cpp          core: build() and its sections, the fixed step, the
//                      public accessors and the ground truth
//   plant_forces.cpp   force elements: joint PD and limit stops, jets, tether cables
//   plant_contact.cpp  foot/ground contact (Simbody compliant contact, stiction anchors)
//   plant_wind.cpp     wind: steady force and gusts
//   plant_sensors.cpp  sensors (IMU, camera, jet-mount FT, joint states, RPM), delivery
//   plant_faults.cpp   the fault schedule and its effects
// Includes Simbody: the plant's sources compile without NDEBUG (plant/CMakeLists.txt).
#pragma once

#include "ironflight/plant/plant.hpp"
#include "ironflight/robot_model/simbody_tree.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::plant {

using robot_model::toEigen;
using robot_model::toSimTK;

namespace detail {

// Steps between two events of a periodic task at `rate` with step h.
inline long long periodSteps(double rate, double h, const std::string& field) {
  if (!(rate > 0.0)) throw std::invalid_argument("plant parameters: " + field + " must be > 0");
  return std::max<long long>(1, std::llround(1.0 / (rate * h)));
}

// Throws std::logic_error when initialize() has not been called (impl null).
inline void requireInitialized(const void* impl) {
  if (!impl) throw std::logic_error("Plant: initialize() has not been called");
}

}  // namespace detail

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
    jet_model::JetState x;      // model thrust (before gain/loss)
    double phase_time = 0.0;    // time in Starting
    double start_thrust = 0.0;  // thrust when the start began
    double throttle_command = 0.0;
    double last_command_time = -1.0;  // [s] the last setThrottleCommands (< 0: never: no failsafe yet)
    bool command_lost = false;        // the ECU's failsafe took over (idle, then off)
    double throttle_held = 0.0;
    bool throttle_stuck = false;
    double spool_slowdown = 1.0;  // SlowSpool: the model runs this many times slower
    bool start_will_fail = false;
    double loss_factor = 1.0;  // filtered (1 - loss)
    double loss_target = 1.0;
    double applied_thrust = 0.0;  // [N] acting on the robot
  };

  struct ContactSphere {
    int foot = 0;
    int body = -1;
    SimTK::Vec3 station{0.0};
    int which_surface = 0;               // index among the body's contact surfaces
    SimTK::ContactSurfaceIndex surface;  // in the tracker (set after realizeTopology)
    bool anchored = false;               // touching: tied to `anchor` by the stiction spring
    SimTK::Vec3 anchor{0.0};             // ground point [m]
  };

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
    std::optional<Sample> latest;               // newest delivered
    std::optional<Sample> last_emitted;         // newest produced (for stuck)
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
    void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<SimTK::Vec3>&,
                   SimTK::Vector& mobility_forces) const override {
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
  bool undamped_pass = false;      // applyForces leaves the joint damping out
  std::vector<int> joint_u_index;  // each joint's mobility in the state's u
  // LU of I + h A D of the implicit joint damping (applyJointDampingImplicitly).
  static constexpr long long kDampingRefreshSteps = 10;
  Eigen::PartialPivLU<Eigen::MatrixXd> damping_factor;
  bool damping_factor_valid = false;

  // Jets.
  long long ecu_period = 1;
  std::vector<Jet> jets;

  std::vector<ContactSphere> spheres;
  std::vector<int> sphere_of_surface;  // per tracker surface: sphere index, -1 for the ground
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

  // ------------------------------------------------------------------ setup
  // build() runs the sections below in this order (plant.cpp unless noted).
  void build(const PlantParameters& params);
  void setParameters(const PlantParameters& params);  // p and the step; checks needed before the URDF
  void loadModel();                                   // the URDF with its locked joints welded; joint_names
  void buildSystem();                                 // Simbody system: matter, gravity, the robot, the force element
  void buildJointControl();                           // joint loop period and limits (plant_forces.cpp)
  void buildJets();                                   // turbines (plant_forces.cpp)
  void buildContact();          // ground half-space, foot spheres, contact subsystem (plant_contact.cpp)
  void buildCables();           // tether cables (plant_forces.cpp)
  void buildWind();             // wind frame and update period (plant_wind.cpp)
  void buildSensors();          // sensor frames and periods (plant_sensors.cpp)
  void seedRandomStreams();     // every random stream and the sensor biases, from the one seed
  void indexContactSurfaces();  // tracker surface indices, after realizeTopology (plant_contact.cpp)
  void placeInitialState();     // initial pose, cable rest lengths, joint references
  void computeGains();          // joint PD gains from the mass matrix (plant_forces.cpp)

  // ------------------------------------------------------------------ step
  void updateFaults();                 // fault effects at now (plant_faults.cpp)
  void jointControllerTick();          // joint PD torques (plant_forces.cpp)
  void jetsStep();                     // ECUs and turbine dynamics (plant_forces.cpp)
  void windTick();                     // gust process update (plant_wind.cpp)
  void integrateStep();                // one fixed step of the multibody state
  void applyJointDampingImplicitly();  // backward-Euler joint damping (plant_forces.cpp)
  void updateContactAnchors();         // stiction anchors after a step (plant_contact.cpp)
  void sampleSensors();                // the sensors due at now (plant_sensors.cpp)
  void deliverSamples();               // samples whose latency has passed (plant_sensors.cpp)

  // ------------------------------------------------------------------ forces
  // Joint torques, thrust, cables and wind at `s` into the given force vectors
  // (each may be null); `out` (may be null) gets the diagnostics (plant_forces.cpp).
  void applyForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* body_forces,
                   SimTK::Vector* mobility_forces, Interaction* out) const;
  // The wind force at its link (plant_wind.cpp); arguments as applyForces.
  void applyWindForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* body_forces, Interaction* out) const;

  // ------------------------------------------------------------------ contact (plant_contact.cpp)
  // Force of one foot sphere on the ground (FootGroundContact's law).
  void calcFootContactForce(const SimTK::CircularPointContact& contact, const SimTK::SpatialVec& V_S1S2,
                            SimTK::ContactForce& out) const;
  // Calls visit(sphere_index, force) for each contact force at `s`.
  template <class Visit>
  void forEachFootContact(const SimTK::State& s, Visit visit) const;
  // Per-foot contact wrenches at `s` into in.feet.
  void reportFootContacts(const SimTK::State& s, Interaction& in) const;

  // ------------------------------------------------------------------ sensors (plant_sensors.cpp)
  // Effects of the faults active now on one channel (plant_faults.cpp).
  SensorEffect effectFor(int channel_kind, int index) const;
  // Noise-free jet-mount FT wrenches at `s`.
  std::vector<Vector6d> computeFtWrenches(const SimTK::State& s) const;
  // Produces `sample` on `ch` as the channel's faults `e` let it (`wrong` and
  // `garbage` corrupt it), due `latency` after its stamp.
  template <class Sample>
  void emit(Channel<Sample>& ch, Sample sample, double latency, const SensorEffect& e,
            const std::function<void(Sample&, const SensorEffect&)>& wrong,
            const std::function<void(Sample&, double)>& garbage);
  // Moves the samples of `ch` due by now to its delivered ones.
  template <class Sample>
  void deliver(Channel<Sample>& ch);

  // Noise draws (sensor noise, biases): zero-mean normal of standard deviation `std`.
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

// Channel codes of fault targets (a fault's index is code * 1000 + jet index);
// the sensors come first (code <= kRpm).
constexpr int kImu = 0, kCamera = 1, kJoints = 2, kFt = 3, kRpm = 4, kJet = 5, kTether = 6, kWind = 7;

}  // namespace ironflight::plant
