// Template bodies that need Fast DDS's SampleInfo.
#pragma once

#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace ironflight::framework {

template <class PubSubT>
bool Subscription<PubSubT>::execute() {
  bool any = false;
  Message m;
  eprosima::fastdds::dds::SampleInfo info;
  while (takeRaw(&m, &info)) {
    if (!info.valid_data) continue;
    callback_(m);
    any = true;
  }
  return any;
}

}  // namespace ironflight::framework
