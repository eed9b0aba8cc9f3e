// Second-order nonlinear model of a JetCat P250-class turbine, as identified
// for iRonCub (L'Erario et al.):
//
//   T'' = K_T T + K_TT T^2 + K_D T' + K_DD T'^2 + K_TD T T' + c
//         + (B_U + B_T T + B_D T') (u + B_UU u^2)
//
// T thrust [N], T' thrust rate [N/s], u throttle [%] (0..100).
// Pure functions of (parameters, state, input): used by the plant to
// integrate the jets, by the thrust UKF as process model and by the MPC,
// linearised every cycle, as its LPV jet dynamics.
#pragma once

#include <array>
#include <string>

namespace ironflight::jet_model {

// Thrust efficiency e = delivered / core thrust: what a damaged nozzle or
// blade leaves of the thrust the shaft speed says (1 for a healthy jet).
// Outside this range a measured e is not a loss a jet can have and still fly
// but a broken sensor. One definition for its users: the thrust UKF resets e
// only to values inside it, the flight controller clamps the estimate to it,
// the MPC refuses anything outside it.
inline constexpr double kThrustEfficiencyMin = 0.2;
inline constexpr double kThrustEfficiencyMax = 1.2;

struct JetModelParameters {
  double K_T = 0.0, K_TT = 0.0, K_D = 0.0, K_DD = 0.0, K_TD = 0.0;
  double B_U = 0.0, B_T = 0.0, B_D = 0.0, B_UU = 0.0, c = 0.0;
  double thrust_min = 0.0;      // [N] idle thrust: the model holds thrust here at u = 0
  double thrust_max = 0.0;      // [N] saturation
  double throttle_max = 100.0;  // [%]
  // T = a r^3 + b r^2 + c r + d with r in thousands of RPM (the RPM-thrust fit).
  std::array<double, 4> rpm_to_thrust{};
  double idle_krpm = 35.0;  // turbine speed at idle [kRPM]
};

struct JetState {
  double thrust = 0.0;       // [N]
  double thrust_rate = 0.0;  // [N/s]
};

// Partial derivatives of T'' with respect to T, T' and u at one point.
struct JetModelJacobian {
  double d_thrust = 0.0;
  double d_thrust_rate = 0.0;
  double d_throttle = 0.0;
  double thrust_acceleration = 0.0;  // T'' at the point itself
};

// Throws std::invalid_argument naming the first inconsistent field.
void validate(const JetModelParameters& p);

// T'' [N/s^2] by the formula above, as is: neither throttle nor thrust is clamped (integrate() applies the limits).
// linearize(): its partial derivatives at (x, throttle), for the MPC's LPV model.
double thrustAcceleration(const JetModelParameters& p, const JetState& x, double throttle);
JetModelJacobian linearize(const JetModelParameters& p, const JetState& x, double throttle);

// Throttle that holds thrust T at equilibrium (T' = 0), clamped to 0..throttle_max.
double steadyStateThrottle(const JetModelParameters& p, double thrust);
// Equilibrium thrust for throttle u (inverse of steadyStateThrottle), clamped to limits.
double steadyStateThrust(const JetModelParameters& p, double throttle);

// The RPM fit: thrust [N] at `krpm` thousand RPM, the cubic as is (not clamped).
double thrustFromKrpm(const JetModelParameters& p, double krpm);
// Inverse of the RPM fit on its monotone branch (idle .. thrust_max).
double krpmFromThrust(const JetModelParameters& p, double thrust);

// Advances the model by dt with classic RK4 on sub-steps of at most max_substep,
// then applies the physical limits: thrust within [thrust_min, thrust_max]
// (rate zeroed when pinned at a limit). Throttle is held over dt (zero-order hold).
JetState integrate(const JetModelParameters& p, const JetState& x, double throttle, double dt,
                   double max_substep = 1e-3);

// Reads a jets YAML group (see models/ironflight-mk3/jets.yaml):
//   coefficients: {K_T: .., K_TT: .., ...}, thrust_min, thrust_max, rpm_to_thrust: [a,b,c,d]
// YAML errors name the file, line and field, validation errors the file and field.
JetModelParameters loadJetModelParameters(const std::string& yaml_file);

}  // namespace ironflight::jet_model
