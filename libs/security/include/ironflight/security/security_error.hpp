// The one exception of ironflight::security: every refusal (a bad keystore, an
// enclave that would not authenticate, a malformed policy) names the file and
// the reason, e.g. "/k/enclaves/x/cert.pem: certificate has expired (not after
// 2020-01-01 00:00:00 UTC)" or "policy.xml:12: unknown element <topix>".
#pragma once

#include <stdexcept>
#include <string>

namespace ironflight::security {

struct SecurityError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace ironflight::security
