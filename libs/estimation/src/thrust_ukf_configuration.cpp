#include "ironflight/estimation/thrust_ukf_configuration.hpp"

#include <stdexcept>

namespace ironflight::estimation {

void requireOnePerJet(const std::string& name, std::size_t count, const std::string& entries) {
  if (count != static_cast<std::size_t>(kJetCount))
    throw std::invalid_argument("parameter '" + name + "': expected " + std::to_string(kJetCount) + " " + entries +
                                ", got " + std::to_string(count));
}

void validateJetNames(const std::vector<std::string>& jets) {
  requireOnePerJet("jets", jets.size(), "names");
  for (const auto& j : jets)
    if (j.empty()) throw std::invalid_argument("parameter 'jets': empty jet name");
}

Eigen::Vector3d jetAxisFromList(const std::vector<double>& axis) {
  if (axis.size() != 3) throw std::invalid_argument("parameter 'jet_axis_sensor': expected 3 values [x, y, z]");
  return Eigen::Vector3d(axis[0], axis[1], axis[2]);
}

void validateTurbineMasses(const std::vector<double>& masses) {
  if (!masses.empty()) requireOnePerJet("turbine_masses", masses.size(), "values or none");
}

ThrustUkfParameters buildThrustUkfParameters(ThrustUkfParameters filter, const jet_model::JetModelParameters& model,
                                             const JetSensorParameters& sensor,
                                             const std::vector<double>& turbine_masses) {
  validateTurbineMasses(turbine_masses);
  for (int j = 0; j < kJetCount; ++j) {
    const auto u = static_cast<std::size_t>(j);
    filter.jet_models[u] = model;
    filter.sensors[u] = sensor;
    if (!turbine_masses.empty()) filter.sensors[u].turbine_mass = turbine_masses[u];
  }
  validate(filter);
  return filter;
}

}  // namespace ironflight::estimation
