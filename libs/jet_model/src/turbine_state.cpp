#include "ironflight/jet_model/turbine_state.hpp"

namespace ironflight::jet_model {

const char* toString(TurbineState s) {
  switch (s) {
    case TurbineState::off: return "off";
    case TurbineState::starting: return "starting";
    case TurbineState::idle: return "idle";
    case TurbineState::running: return "running";
    case TurbineState::shutting_down: return "shutting_down";
    case TurbineState::fault: return "fault";
  }
  return "?";
}

}  // namespace ironflight::jet_model
