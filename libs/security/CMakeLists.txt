# SROS2-compatible DDS-Security keystores (create_keystore, create_enclave,
# validation before a participant is created) and SROS2 policies. Plain C++
# over OpenSSL's libcrypto and tinyxml2; no DDS dependency.
find_package(OpenSSL REQUIRED)
find_package(tinyxml2 REQUIRED)

ironflight_add_library(security SHARED
  SOURCES src/keystore.cpp src/policy.cpp
  PRIVATE_LIBS OpenSSL::Crypto tinyxml2::tinyxml2 ironflight_config)

ironflight_add_test(test_security
  SOURCES test/test_keystore.cpp test/test_policy.cpp
  LIBS ironflight_security
  LABEL fast TIMEOUT 120)
