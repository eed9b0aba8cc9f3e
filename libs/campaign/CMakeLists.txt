# Campaigns (issue 24): Monte Carlo flights and the fault matrix at scale.
# Plain C++ over yaml-cpp, no DDS.
ironflight_add_library(campaign
  SOURCES
    src/statistics.cpp
  PUBLIC_LIBS ironflight_config)

ironflight_add_test(test_campaign_statistics
  SOURCES test/test_statistics.cpp
  LIBS ironflight_campaign
  LABEL fast)
