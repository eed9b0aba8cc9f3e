// The hover arm posture of the real iRonCub-Mk3 URDF (models/ironcub-mk3/):
// four thrusts along -z of the jet frames must hold m g with no torque about
// the CoM, the base level, both arms alike. Prints the static balance of a
// posture (default: the shipped one) and, with --search, the best postures of
// a grid over shoulder pitch/roll/yaw and elbow inside the URDF limits
// (docs/flight_controller.md, "Flying the real iRonCub-Mk3 URDF").
//   build/bin/real_model_hover_posture [URDF] [--search] [pitch roll yaw elbow]
// URDF default: $IRONFLIGHT_SHARED_DIR or ../shared, models/ironcub-mk3/model.urdf.
#include <Eigen/Dense>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "ironflight/robot_model/centroidal_kinematics.hpp"
#include "ironflight/robot_model/robot_model.hpp"

using namespace ironflight::robot_model;

namespace {
const char* kArm[8] = {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                       "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"};
const char* kJets[4] = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine", "chest_r_jet_turbine"};

struct Balance {
  Eigen::Vector4d thrust;        // [N] least-squares split
  double force_residual = 0.0;   // [N]
  double torque_residual = 0.0;  // [N m]
  double arm_axis_z = 0.0;       // smallest world z of the arm jets' thrust axes
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};

Balance balance(CentroidalKinematics& k, const double q[4]) {
  KinematicState s;
  s.joint_positions = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(k.jointNames().size()));
  for (int j = 0; j < 8; ++j) s.joint_positions[k.jointIndex(kArm[j])] = q[j % 4];
  k.setState(s);
  Balance b;
  b.com = k.comPosition();
  b.arm_axis_z = 1.0;
  Eigen::Matrix<double, 6, 4> A;
  for (int i = 0; i < 4; ++i) {
    const auto X = k.framePose(kJets[i]);
    const Eigen::Vector3d a = -X.linear().col(2), r = X.translation() - b.com;
    if (i < 2) b.arm_axis_z = std::min(b.arm_axis_z, a.z());
    A.block<3, 1>(0, i) = a;
    A.block<3, 1>(3, i) = r.cross(a);
  }
  Eigen::Matrix<double, 6, 1> w;
  w << 0, 0, k.totalMass() * 9.81, 0, 0, 0;
  b.thrust = A.colPivHouseholderQr().solve(w);
  const Eigen::Matrix<double, 6, 1> e = A * b.thrust - w;
  b.force_residual = e.head<3>().norm();
  b.torque_residual = e.tail<3>().norm();
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  std::string urdf;
  bool search = false;
  std::vector<double> q;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--search")) search = true;
    else if (std::strtod(argv[i], nullptr) != 0.0 || argv[i][0] == '0' || argv[i][0] == '-')
      q.push_back(std::atof(argv[i]));
    else urdf = argv[i];
  }
  if (urdf.empty()) {
    const char* shared = std::getenv("IRONFLIGHT_SHARED_DIR");
    urdf = std::string(shared && *shared ? shared : "../shared") + "/models/ironcub-mk3/model.urdf";
  }
  if (q.empty()) q = {0.175, 0.36, 1.3, 0.45};  // models/ironcub-mk3/mpc.yaml posture
  if (q.size() != 4) {
    std::cerr << "usage: real_model_hover_posture [URDF] [--search] [pitch roll yaw elbow]\n";
    return 2;
  }
  std::set<std::string> locked;
  for (const char* j : {"l_hip_pitch", "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll",
                        "r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch", "r_ankle_roll",
                        "torso_roll", "torso_pitch", "torso_yaw", "neck_pitch", "neck_roll", "neck_yaw"})
    locked.insert(j);
  RobotModel model;
  try {
    model = loadRobotModel(urdf, locked);
  } catch (const std::exception& e) {
    std::cerr << "cannot load " << urdf << ": " << e.what() << "\n";
    return 1;
  }
  CentroidalKinematics k;
  k.initialize(model);
  const double q0[4] = {q[0], q[1], q[2], q[3]};
  const Balance b = balance(k, q0);
  std::cout << "posture: " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\nmass_kg: " << k.totalMass()
            << "\ncom_in_root_m: " << b.com.transpose() << "\nthrust_n: " << b.thrust.transpose()
            << "\nforce_residual_n: " << b.force_residual << "\ntorque_residual_nm: " << b.torque_residual
            << "\narm_jet_axis_min_z: " << b.arm_axis_z << "\n";
  for (const char* f : {"realsense_imu"}) {
    const auto X = k.framePose(f);
    const Eigen::Quaterniond qq(X.linear());
    std::cout << f << "_in_root: " << X.translation().transpose() << " q_xyzw " << qq.x() << " " << qq.y() << " "
              << qq.z() << " " << qq.w() << "\n";
  }
  if (!search) return 0;
  // Grid inside the URDF limits (roll from its 0.21 stop, yaw to 1.3 of 1.40);
  // balance first: score |F| + 10 |tau| + 0.01 max thrust, kept when the
  // balance residual is below 3 and the CoM over the soles (x in [-0.02, 0.09]).
  struct Candidate {
    double score;
    double q[4];
    Balance b;
  };
  std::vector<Candidate> best;
  for (double sp = -0.6; sp <= 0.35; sp += 0.025)
    for (double sr = 0.21; sr <= 0.6; sr += 0.05)
      for (double sy = -0.2; sy <= 1.39; sy += 0.1)
        for (double el = -0.05; el <= 1.3; el += 0.025) {
          const double qq[4] = {sp, sr, sy, el};
          const Balance c = balance(k, qq);
          const double res = c.force_residual + 10.0 * c.torque_residual;
          if (res > 3.0 || c.com.x() < -0.02 || c.com.x() > 0.09 || c.thrust.minCoeff() < 0.0) continue;
          best.push_back({res + 0.01 * c.thrust.maxCoeff(), {sp, sr, sy, el}, c});
        }
  std::sort(best.begin(), best.end(), [](const Candidate& a, const Candidate& c) { return a.score < c.score; });
  std::cout << "candidates: " << best.size() << "\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, best.size()); ++i) {
    const auto& c = best[i];
    std::cout << "best_" << i << ": q " << c.q[0] << " " << c.q[1] << " " << c.q[2] << " " << c.q[3] << " thrust "
              << c.b.thrust.transpose() << " residual " << c.b.force_residual << " N " << c.b.torque_residual
              << " N m, arm axis z " << c.b.arm_axis_z << "\n";
  }
  return 0;
}
