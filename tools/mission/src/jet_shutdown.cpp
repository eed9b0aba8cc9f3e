#include "ironflight/mission/jet_shutdown.hpp"

#include <ironflight_msgs/msg/JetTelemetryPubSubTypes.h>
#include <ironflight_msgs/msg/SafetyCommandPubSubTypes.h>

#include <algorithm>
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "ironflight/mission/mission_monitor.hpp"

namespace ironflight::mission {

namespace msg = ironflight_msgs::msg;
using namespace framework;
using SteadyClock = std::chrono::steady_clock;

JetShutdownResult shutDownJets(Node& node, std::chrono::milliseconds timeout, const std::function<bool()>& give_up) {
  std::mutex mutex;
  std::optional<std::vector<std::uint8_t>> states;
  // Not kept by the node: its listener goes with this function's locals.
  auto telemetry = std::make_shared<Subscription<msg::JetTelemetryPubSubType>>(
      node, "/jets/telemetry", QosProfile{}.reliable().keepLast(10), [&](const msg::JetTelemetry& t) {
        std::lock_guard<std::mutex> l(mutex);
        states.emplace(t.state().begin(), t.state().end());
      });
  telemetry->start(telemetry, CallbackThread::Middleware);
  auto stopped = [&] {
    std::lock_guard<std::mutex> l(mutex);
    return states && std::all_of(states->begin(), states->end(),
                                 [](std::uint8_t s) { return s == codes::kJetOff || s == codes::kJetFault; });
  };
  auto heard = [&] {
    std::lock_guard<std::mutex> l(mutex);
    return states.has_value();
  };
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
