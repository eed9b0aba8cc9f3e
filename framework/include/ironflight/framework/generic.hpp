// Type-erased endpoints: subscribe to (or publish) any type by its DDS type
// name and move serialized CDR payloads (with the encapsulation header), as
// rclcpp's GenericSubscription does. Used by the CLI (topic echo/hz/pub, service
// call) and the recorder; decode payloads with IdlRegistry.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ironflight/framework/node.hpp"

namespace ironflight::framework {

struct SerializedMessage {
  std::vector<std::uint8_t> data;  // encapsulation header + CDR body
  std::int64_t source_timestamp_ns = 0;
};

class SerializedPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  // Any DDS type by name (e.g. "sensor_msgs::msg::dds_::Imu_"), keyless; samples are SerializedMessage.
  explicit SerializedPubSubType(const std::string& dds_type_name);
  // TopicDataType's interface: payloads are copied unchanged both ways; serialize fails below 4 bytes (no header).
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

class GenericSubscription : public SubscriptionBase {
 public:
  using Callback = std::function<void(const SerializedMessage&)>;
  // Use createGenericSubscription, which keeps and starts it. Throws as SubscriptionBase's constructor.
  GenericSubscription(Node& node, const std::string& topic, const std::string& dds_type_name, const QosProfile& qos,
                      Callback cb);
  ~GenericSubscription() override { detachListener(); }
  // Hands every sample, with its source timestamp, to the callback; unlike a typed subscription's it holds nothing in
  // lockstep. A callback that throws rejects that one sample (counted, logged), as for typed subscriptions.
  bool execute() override;
  // Typed delivery in one process: publishers of this process hand it their samples serialised (docs/architecture.md).
  const std::type_info* intraProcessType() const override { return &typeid(SerializedMessage); }
  void takeIntraProcess(std::int64_t stamp_ns, const void* message, bool reader_first) override;

 protected:
  bool executeIntraProcess() override;

 private:
  Callback callback_;
  std::mutex intra_mutex_;
  std::deque<SerializedMessage> intra_, taking_;  // handed over, not taken yet (as Subscription's)
};

class GenericPublisher : public PublisherBase {
 public:
  // Not registered with the node (never managed by a lifecycle node); throws as PublisherBase's constructor.
  GenericPublisher(Node& node, const std::string& topic, const std::string& dds_type_name, const QosProfile& qos);
  // Writes the bytes unchanged (encapsulation header first); false if disabled, stalled, under 4 bytes or not written.
  bool publish(const SerializedMessage& m);
};

class GenericClient : public ClientBase {
 public:
  // A client of any service by its request and response DDS type names ("lifecycle_msgs::srv::dds_::GetState_Request_");
  // use createGenericClient, which keeps and starts it. Throws as ClientBase's constructor.
  GenericClient(Node& node, const std::string& service, const std::string& request_type,
                const std::string& response_type, const QosProfile& qos = QosProfile::services());
  ~GenericClient() override { detachListener(); }
  // Sends a serialized request and waits for its serialized reply; nullopt when none came within `timeout`.
  std::optional<SerializedMessage> call(const SerializedMessage& request, std::chrono::nanoseconds timeout);
  // Hands each reply taken (in Fast DDS's thread) to the request waiting for it; others are dropped.
  bool execute() override;

 private:
  std::mutex mutex_;
  std::map<std::int64_t, std::promise<SerializedMessage>> pending_;
};

// A GenericClient adopted by the node and started (replies are matched without an executor, as Client's).
std::shared_ptr<GenericClient> createGenericClient(Node& node, const std::string& service,
                                                   const std::string& request_type, const std::string& response_type,
                                                   const QosProfile& qos = QosProfile::services());

// A GenericSubscription adopted by the node and started: its callback runs on the node's executor.
std::shared_ptr<GenericSubscription> createGenericSubscription(Node& node, const std::string& topic,
                                                               const std::string& dds_type_name, const QosProfile& qos,
                                                               GenericSubscription::Callback cb);

}  // namespace ironflight::framework
