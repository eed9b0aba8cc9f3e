# Campaigns: many flights over varied parameters, on one machine or on a Slurm cluster
# (docs/campaigns.md). Plain C++ over yaml-cpp; no DDS.
ironflight_add_library(campaign
  SOURCES src/slurm.cpp
  PUBLIC_LIBS ironflight_config yaml-cpp)

# sbatch script text, sbatch/squeue output parsing, jobs.yaml, scanning a campaign directory.
ironflight_add_test(test_campaign_slurm_unit
  SOURCES test/test_slurm.cpp
  LIBS ironflight_campaign
  LABEL fast TIMEOUT 60)
