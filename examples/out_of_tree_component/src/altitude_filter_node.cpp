// example/AltitudeFilter: the low-pass filter (low_pass.hpp) as a lifecycle
// component in a plugin. A thin module: parameters, endpoints and message
// conversions here; the math in the library.
//
// Ports (relative names resolve in the node's namespace; remap in the launch config):
//   in   /ground_truth/base  nav_msgs/Odometry               the plant's true base pose (pose.position.z)
//   out  altitude            altitude_msgs/AltitudeEstimate  filtered altitude and climb rate, one per input
// Parameters (read on each configure; a set is refused while active, LifecycleNode's rule):
//   time_constant  [s]  the filter's time constant (default 0.2)
//   frame_id            header.frame_id of the output (default "world")
#include <altitude_msgs/msg/AltitudeEstimatePubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <atomic>
#include <mutex>
#include <optional>

#include <ironflight/framework/component_plugin.hpp>
#include <ironflight/framework/msg_conversions.hpp>

#include "altitude_filter/low_pass.hpp"

namespace altitude_filter {

using namespace ironflight::framework;

class AltitudeFilterNode : public LifecycleNode {
 public:
  using LifecycleNode::LifecycleNode;
  ~AltitudeFilterNode() override { IRONFLIGHT_INFO(*this) << "published " << published_ << " altitude estimates"; }

 protected:
  CallbackResult on_configure(LifecycleStateId) override {
    auto& ps = parameters();
    // Declared on the first configure only; every configure re-reads the current values.
    if (!ps.has("time_constant")) {
      ps.declare<double>("time_constant", 0.2, "low-pass time constant [s]", ParameterRange{1e-3, 100.0});
      ps.declare<std::string>("frame_id", "world", "header.frame_id of the output");
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      filter_.emplace(ps.get<double>("time_constant"));
      frame_id_ = ps.get<std::string>("frame_id");
    }
    if (!pub_) pub_ = createPublisher<altitude_msgs::msg::AltitudeEstimatePubSubType>("altitude");  // once
    // Kept by the node, which releases it with the configuration (cleanup, error processing, shutdown).
    createSubscription<nav_msgs::msg::OdometryPubSubType>("/ground_truth/base", QosProfile::sensorData(),
                                                          [this](const nav_msgs::msg::Odometry& m) { onPose(m); });
    return CallbackResult::Success;
  }
  CallbackResult on_cleanup(LifecycleStateId) override {
    std::lock_guard<std::mutex> lock(mutex_);
    filter_.reset();
    return CallbackResult::Success;
  }

 private:
  void onPose(const nav_msgs::msg::Odometry& m) {
    if (currentState().id != LifecycleStateId::Active) return;
    altitude_msgs::msg::AltitudeEstimate out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!filter_) return;
      const double z = m.pose().pose().position().z();
      const LowPassOutput f = filter_->update(toSeconds(m.header().stamp()), z);
      out.header().stamp(m.header().stamp());
      out.header().frame_id(frame_id_);
      out.altitude(f.value);
      out.climb_rate(f.rate);
      out.measured_altitude(z);
    }
    pub_->publish(out);
    ++published_;
  }

  std::mutex mutex_;
  std::optional<LowPassFilter> filter_;
  std::string frame_id_;
  std::atomic<std::uint64_t> published_{0};
  std::shared_ptr<Publisher<altitude_msgs::msg::AltitudeEstimatePubSubType>> pub_;
};

}  // namespace altitude_filter

IRONFLIGHT_REGISTER_COMPONENT(altitude_filter::AltitudeFilterNode, "example/AltitudeFilter",
                              "low-pass-filtered altitude of /ground_truth/base on ~altitude")
