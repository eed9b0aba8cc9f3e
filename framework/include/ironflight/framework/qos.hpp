// ROS 2 QoS profiles (rmw_qos_profile_t) and their mapping onto Fast DDS
// DataWriter/DataReader QoS, as rmw_fastrtps maps them.
#pragma once

#include <chrono>
#include <cstddef>

namespace eprosima::fastdds::dds {
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace ironflight::framework {

struct QosProfile {
  enum class History { KeepLast, KeepAll } history = History::KeepLast;
  std::size_t depth = 10;
  enum class Reliability { Reliable, BestEffort } reliability = Reliability::Reliable;
  enum class Durability { Volatile, TransientLocal } durability = Durability::Volatile;
  enum class Liveliness { Automatic, ManualByTopic } liveliness = Liveliness::Automatic;
  // Zero means "infinite / not set", as RMW_DURATION_INFINITE.
  std::chrono::nanoseconds deadline{0};
  std::chrono::nanoseconds lifespan{0};
  std::chrono::nanoseconds liveliness_lease{0};

  // Fluent setters, chained as rclcpp::QoS's: QosProfile{}.bestEffort().keepLast(5). keepAll() leaves depth unused.
  QosProfile& keepLast(std::size_t d) {
    history = History::KeepLast;
    depth = d;
    return *this;
  }
  QosProfile& keepAll() {
    history = History::KeepAll;
    return *this;
  }
  QosProfile& reliable() {
    reliability = Reliability::Reliable;
    return *this;
  }
  QosProfile& bestEffort() {
    reliability = Reliability::BestEffort;
    return *this;
  }
  QosProfile& transientLocal() {
    durability = Durability::TransientLocal;
    return *this;
  }
  QosProfile& durabilityVolatile() {
    durability = Durability::Volatile;
    return *this;
  }
  QosProfile& withDeadline(std::chrono::nanoseconds d) {
    deadline = d;
    return *this;
  }

  // rclcpp's predefined profiles.
  static QosProfile defaults() { return QosProfile{}; }  // reliable, volatile, keep last 10
  static QosProfile sensorData() { return QosProfile{}.bestEffort().keepLast(5); }
  static QosProfile services() { return QosProfile{}; }  // reliable, volatile, keep last 10
  static QosProfile parameters() { return QosProfile{}.keepLast(1000); }
  static QosProfile clock() { return QosProfile{}.bestEffort().keepLast(1); }
  static QosProfile latched() { return QosProfile{}.transientLocal().keepLast(1); }
  // rcl's rcl_qos_profile_rosout_default (Humble): reliable, transient local, keep last 1000, lifespan 10 s.
  static QosProfile rosout() {
    QosProfile p = QosProfile{}.transientLocal().keepLast(1000);
    p.lifespan = std::chrono::seconds(10);
    return p;
  }
};

// Fill Fast DDS QoS from p: zero durations infinite, realloc-able preallocated history, data sharing off;
// writers publish synchronously (a sample is on its way when publish() returns, which lockstep relies on).
void toFastDds(const QosProfile& p, eprosima::fastdds::dds::DataWriterQos* q);
void toFastDds(const QosProfile& p, eprosima::fastdds::dds::DataReaderQos* q);

}  // namespace ironflight::framework
