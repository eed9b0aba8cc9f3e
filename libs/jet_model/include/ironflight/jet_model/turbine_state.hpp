// The operating state of one turbine: what its ECU reports (ironflight_msgs/JetTelemetry
// `state`) and what jet control's state machine tracks for it. One definition for jet
// control, the safety rules and the nodes that read the telemetry byte.
#pragma once

#include <cstdint>

namespace ironflight::jet_model {

// Values are the JetTelemetry STATE_* wire values (STATE_STOPPING is shutting_down).
enum class TurbineState : std::uint8_t { Off = 0, Starting = 1, Idle = 2, Running = 3, ShuttingDown = 4, Fault = 5 };

// A lit turbine burns fuel and pushes (idle thrust is not 0): idle or running.
constexpr bool isLit(TurbineState s) { return s == TurbineState::Idle || s == TurbineState::Running; }

// The enumerator's name: "off", "starting", "idle", "running", "shutting_down", "fault".
const char* toString(TurbineState s);

// The state a JetTelemetry `state` byte reports; a byte above STATE_FAULT reads as off (the
// nodes refuse such a sample before converting it).
constexpr TurbineState turbineStateFromTelemetry(std::uint8_t state) {
  return state <= static_cast<std::uint8_t>(TurbineState::Fault) ? static_cast<TurbineState>(state) : TurbineState::Off;
}

// The JetTelemetry `state` byte that reports `s`.
constexpr std::uint8_t toTelemetryByte(TurbineState s) { return static_cast<std::uint8_t>(s); }

// True when the JetTelemetry STATE_* constants, passed in the enum's order (OFF, STARTING,
// IDLE, RUNNING, STOPPING, FAULT), are the enum's values: a node reading the byte
// static_asserts it against the generated message header.
constexpr bool matchesTelemetryStates(std::uint8_t off, std::uint8_t starting, std::uint8_t idle, std::uint8_t running,
                                      std::uint8_t stopping, std::uint8_t fault) {
  return off == static_cast<std::uint8_t>(TurbineState::Off) &&
         starting == static_cast<std::uint8_t>(TurbineState::Starting) &&
         idle == static_cast<std::uint8_t>(TurbineState::Idle) &&
         running == static_cast<std::uint8_t>(TurbineState::Running) &&
         stopping == static_cast<std::uint8_t>(TurbineState::ShuttingDown) &&
         fault == static_cast<std::uint8_t>(TurbineState::Fault);
}

}  // namespace ironflight::jet_model
