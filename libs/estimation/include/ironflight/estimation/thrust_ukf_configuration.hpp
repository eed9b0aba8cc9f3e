// ThrustUkfParameters from a component's flat parameters: one jet model and
// one sensor description shared by the four jets, optional per-jet turbine
// masses, and lists given per jet (names, links). The checks throw
// std::invalid_argument naming the parameter ("parameter 'jets': ..."), the
// messages the thrust estimator component reports when its configure fails.
#pragma once

#include "ironflight/estimation/thrust_ukf.hpp"

#include <Eigen/Dense>

#include <cstddef>
#include <string>
#include <vector>

namespace ironflight::estimation {

// Throws unless count == kJetCount: "parameter '<name>': expected 4 <entries>, got <count>".
void requireOnePerJet(const std::string& name, std::size_t count, const std::string& entries);
// Throws unless `jets` holds kJetCount names, none empty (parameter 'jets').
void validateJetNames(const std::vector<std::string>& jets);
// The thrust direction in the sensor frame from [x, y, z] (parameter 'jet_axis_sensor'); throws unless 3 values.
Eigen::Vector3d jetAxisFromList(const std::vector<double>& axis);
// Throws unless `masses` is empty or holds one mass per jet (parameter 'turbine_masses').
void validateTurbineMasses(const std::vector<double>& masses);
// `filter` (its noise, timeouts and options) with `model` and `sensor` for every jet, each jet's
// turbine_mass from turbine_masses (JET_* order) unless it is empty; validated (throws as validate does).
ThrustUkfParameters buildThrustUkfParameters(ThrustUkfParameters filter, const jet_model::JetModelParameters& model,
                                             const JetSensorParameters& sensor,
                                             const std::vector<double>& turbine_masses);

}  // namespace ironflight::estimation
