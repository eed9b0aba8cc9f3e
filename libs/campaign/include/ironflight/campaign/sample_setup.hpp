// Turns a campaign sample into a concrete run: the sample's own launch config
// (the base with the sample's parameters), and where a parameter needs them a
// plant parameter overlay (plant.yaml) and a robot model (robot.urdf) that only
// the plant reads, so the controller does not know them (docs/campaigns.md,
// "Parameters"). Plain C++ over yaml-cpp and tinyxml2.
#pragma once

#include <string>

#include "ironflight/campaign/campaign_file.hpp"

namespace ironflight::campaign {

// Writes launch.yaml (and plant.yaml / robot.urdf when needed) into `sample_dir`
// (created) and returns launch.yaml's path. The launch config keeps only
// loopback networking (no `network` interfaces or peers, no `ros.domain_id`: the
// runner's ROS_DOMAIN_ID decides). Throws CampaignError naming the base file
// (and line) when the base cannot take a parameter (no plant, no fault step, ...).
std::string writeSampleRun(const CampaignFile& campaign, const Sample& sample, const std::string& sample_dir);

}  // namespace ironflight::campaign
