// Brings lit turbines to off when a run without a mission runner is
// interrupted (Ctrl-C or SIGTERM to `ironflight launch`): EMERGENCY_STOP on
// /safety/command, as an operator's e-stop, then waits for /jets/telemetry to
// show every turbine OFF or FAULT. The mission runner does the same inside its
// lockstep loop (MissionRunOptions::stop_requested); here the components run
// the loop by themselves.
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include "ironflight/framework/node.hpp"

namespace ironflight::mission {

struct JetShutdownResult {
  bool commanded = false;  // an e-stop was sent
  bool off = false;        // every turbine reported OFF or FAULT (or none was lit)
  std::string message;     // what happened, for the terminal
};

// `give_up`: polled while waiting (e.g. a second Ctrl-C). Blocks the caller until every turbine is off, at most
// `timeout` of wall time from the call; the node need not be spun (its subscription runs in the middleware's thread).
JetShutdownResult shutDownJets(framework::Node& node, std::chrono::milliseconds timeout,
                               const std::function<bool()>& give_up);

}  // namespace ironflight::mission
