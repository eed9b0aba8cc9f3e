#include "ironflight/jet_model/turbine_state.hpp"

namespace ironflight::jet_model {

const char* toString(TurbineState s) {
  switch (s) {
    case TurbineState::Off: return "off";
    case TurbineState::Starting: return "starting";
    case TurbineState::Idle: return "idle";
    case TurbineState::Running: return "running";
    case TurbineState::ShuttingDown: return "shutting_down";
    case TurbineState::Fault: return "fault";
  }
  return "?";
}

}  // namespace ironflight::jet_model
