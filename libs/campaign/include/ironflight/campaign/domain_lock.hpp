// DDS domains for the samples that run at the same time: each child launch gets
// a ROS_DOMAIN_ID of its own, reserved with the same lock files as the tests'
// isolatedDomainId() (framework/testing/.../dds_test_support.hpp), so campaigns
// and tests on one machine never share a domain. Plain POSIX, no DDS.
#pragma once

namespace ironflight::campaign {

// A reserved domain in [first, last]: the lock (flock on
// /tmp/ironflight-test-domain-<id>.lock) is held until release() or destruction.
class DomainLock {
 public:
  // Reserves a free domain in [first, last], trying from a pid-derived start; throws CampaignError when all are taken.
  DomainLock(int first, int last);
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  // The reserved domain id.
  int id() const { return id_; }

 private:
  int id_ = -1;
  int fd_ = -1;
};

}  // namespace ironflight::campaign
