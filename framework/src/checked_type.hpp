// A topic type that counts the samples it cannot deserialize. Fast DDS skips
// such a sample inside take(); the thread taking is the one deserializing,
// so SubscriptionBase::takeRaw names the counter for the duration of its take
// (TakeScope) and a failure is charged to that subscription.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <atomic>
#include <cstdint>
#include <memory>

namespace ironflight::framework::detail {

class CheckedType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit CheckedType(std::unique_ptr<eprosima::fastdds::dds::TopicDataType> inner);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
  bool is_bounded() const override;
  bool is_plain() const override;
  bool construct_sample(void* memory) const override;

 private:
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> inner_;
};

// While alive, deserialization failures on this thread count into `counter`.
class TakeScope {
 public:
  explicit TakeScope(std::atomic<std::uint64_t>* counter);
  ~TakeScope();
  TakeScope(const TakeScope&) = delete;
  TakeScope& operator=(const TakeScope&) = delete;

 private:
  std::atomic<std::uint64_t>* previous_;
};

}  // namespace ironflight::framework::detail
