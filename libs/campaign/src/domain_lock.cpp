#include "ironflight/campaign/domain_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

#include "ironflight/campaign/campaign_file.hpp"

namespace ironflight::campaign {

DomainLock::DomainLock(int first, int last) {
  if (first < 0 || last < first || last > 232)
    throw CampaignError("domain range " + std::to_string(first) + "-" + std::to_string(last) + " is not within 0-232");
  const int count = last - first + 1;
  static int next = 0;  // successive locks of one process start at different ids
  const int start = static_cast<int>((::getpid() + next++) % count);
  for (int k = 0; k < count; ++k) {
    const int candidate = first + (start + k) % count;
    const std::string path = "/tmp/ironflight-test-domain-" + std::to_string(candidate) + ".lock";
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = candidate;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw CampaignError("no free DDS domain in " + std::to_string(first) + "-" + std::to_string(last) +
                      " (each is locked by a test or another campaign)");
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace ironflight::campaign
