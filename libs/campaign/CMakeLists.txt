# Monte Carlo campaigns (issue 24; docs/campaigns.md): the campaign file, its
# deterministic sample table, turning a sample into a launch config (plant
# overlay, robot model), judging a sample's mission summary, the campaign
# directory's bookkeeping (results, attempts, resume). Plain C++ over yaml-cpp
# and tinyxml2, no DDS; `ironflight campaign` (tools/ironflight/cli_campaign.cpp) runs it.
find_package(tinyxml2 REQUIRED)

ironflight_add_library(campaign
  SOURCES src/campaign_file.cpp src/figures.cpp src/sample_setup.cpp src/campaign_dir.cpp src/domain_lock.cpp
    src/slurm.cpp src/statistics.cpp
  PUBLIC_LIBS yaml-cpp
  PRIVATE_LIBS ironflight_config tinyxml2::tinyxml2)

ironflight_add_test(test_campaign
  SOURCES test/test_campaign.cpp
  LIBS ironflight_campaign ironflight_mission_core
  LABEL fast)

# Slurm side: sbatch script text, sbatch/squeue output parsing, jobs.yaml, scanning a campaign directory.
ironflight_add_test(test_campaign_slurm_unit
  SOURCES test/test_slurm.cpp
  LIBS ironflight_campaign ironflight_config
  LABEL fast TIMEOUT 60)

ironflight_add_test(test_campaign_statistics
  SOURCES test/test_statistics.cpp
  LIBS ironflight_campaign
  LABEL fast)
