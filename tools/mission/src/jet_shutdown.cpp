#include "ironflight/mission/jet_shutdown.hpp"

#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>

#include <array>
#include <memory>
#include <thread>

#include "ironflight/framework/msg_conversions.hpp"
#include "ironflight/mission/mission_monitor.hpp"

namespace ironflight::mission {

namespace msg = ironflight_msgs::msg;
using namespace framework;
using SteadyClock = std::chrono::steady_clock;

JetShutdownResult shutDownJets(Node& node, std::chrono::milliseconds timeout, const std::function<bool()>& give_up) {
  // The turbine states as the runner keeps them (MissionMonitor::setJetStates).
  MissionMonitor monitor;
  // Not kept by the node: its listener goes with this function's locals.
  auto telemetry = std::make_shared<Subscription<msg::JetTelemetryPubSubType>>(
      node, "/jets/telemetry", QosProfile{}.reliable().keepLast(10), [&monitor](const msg::JetTelemetry& t) {
        std::array<std::uint8_t, 4> states{};
        for (std::size_t i = 0; i < states.size() && i < t.state().size(); ++i) states[i] = t.state()[i];
        monitor.setJetStates(toSeconds(t.header().stamp()), states);
      });
  telemetry->start(telemetry, CallbackThread::Middleware);
  auto stopped = [&monitor] { return monitor.holds(WaitCondition::JetsStopped); };
  auto heard = [&monitor] { return monitor.hasJetTelemetry(); };
  const auto start = SteadyClock::now();
  auto waitFor = [&](const std::function<bool()>& done, std::chrono::milliseconds limit) {
    while (!done()) {
      if (SteadyClock::now() - start > limit || (give_up && give_up())) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  };
  JetShutdownResult r;
  // Telemetry comes at 10 Hz or faster from a running plant.
  if (!waitFor(heard, std::chrono::milliseconds(1000))) {
    r.off = true;
    r.message = "no turbine telemetry: nothing to shut down";
    return r;
  }
  if (stopped()) {
    r.off = true;
    r.message = "the turbines were already off";
    return r;
  }
  auto command = std::make_shared<Publisher<msg::SafetyCommandPubSubType>>(node, "/safety/command",
                                                                           QosProfile{}.reliable().keepLast(10));
  // A reliable volatile sample sent before the supervisor's reader matched would be lost.
  if (!waitFor([&] { return command->matchedSubscriptions() > 0; }, std::chrono::milliseconds(3000))) {
    r.message = "no safety supervisor on /safety/command to shut the jets down";
    return r;
  }
  msg::SafetyCommand c;
  c.command(msg::SafetyCommand_Constants::EMERGENCY_STOP);
  c.reason("ironflight launch interrupted");
  command->publish(c);
  r.commanded = true;
  r.off = waitFor(stopped, timeout);
  r.message = r.off ? "emergency stop sent; every turbine off"
                    : "emergency stop sent, but the turbines were not all off within the wait";
  return r;
}

}  // namespace ironflight::mission
