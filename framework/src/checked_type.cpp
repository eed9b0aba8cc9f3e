#include "checked_type.hpp"

namespace ironflight::framework::detail {

namespace {
thread_local std::atomic<std::uint64_t>* t_malformed = nullptr;
}

CheckedType::CheckedType(std::unique_ptr<eprosima::fastdds::dds::TopicDataType> inner) : inner_(std::move(inner)) {
  setName(inner_->getName());
  m_typeSize = inner_->m_typeSize;
  m_isGetKeyDefined = inner_->m_isGetKeyDefined;
  auto_fill_type_object(inner_->auto_fill_type_object());
  auto_fill_type_information(inner_->auto_fill_type_information());
  if (inner_->type_identifier()) type_identifier(inner_->type_identifier());
  if (inner_->type_object()) type_object(inner_->type_object());
  if (inner_->type_information()) type_information(inner_->type_information());
}

bool CheckedType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  return inner_->serialize(data, payload);
}

bool CheckedType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  bool ok = false;
  try {
    ok = inner_->deserialize(payload, data);
  } catch (...) {  // Fast CDR throws on a buffer too short for what the type says comes next
    ok = false;
  }
  if (!ok && t_malformed) t_malformed->fetch_add(1);
  return ok;
}

std::function<uint32_t()> CheckedType::getSerializedSizeProvider(void* data) {
  return inner_->getSerializedSizeProvider(data);
}
void* CheckedType::createData() { return inner_->createData(); }
void CheckedType::deleteData(void* data) { inner_->deleteData(data); }
bool CheckedType::getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) {
  return inner_->getKey(data, handle, force_md5);
}
bool CheckedType::is_bounded() const { return inner_->is_bounded(); }
bool CheckedType::is_plain() const { return inner_->is_plain(); }
bool CheckedType::construct_sample(void* memory) const { return inner_->construct_sample(memory); }

TakeScope::TakeScope(std::atomic<std::uint64_t>* counter) : previous_(t_malformed) { t_malformed = counter; }
TakeScope::~TakeScope() { t_malformed = previous_; }

}  // namespace ironflight::framework::detail
