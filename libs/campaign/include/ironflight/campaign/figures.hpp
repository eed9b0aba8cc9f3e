// The figures a campaign collects from each sample's mission summary
// (tools/mission, "Progress and summary" in docs/mission.md) and the sample's
// verdict. Plain C++ over yaml-cpp.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ironflight/campaign/campaign_file.hpp"

namespace ironflight::campaign {

// The figure names a campaign file may list: the summary's numeric keys, dotted
// (tracking.com_rmse_m.x), and detection_latency_s (the expect step's latency after the fault).
const std::vector<std::string>& knownFigures();

// Figures measured on the wall clock (wall_duration_s, real_time_factor): not part of a bit-for-bit replay.
bool isWallClockFigure(const std::string& name);

// What a finished sample's mission summary says, judged.
struct Judgement {
  std::string verdict;  // PASS | FAIL | ERROR
  std::string reason;   // why FAIL / ERROR
  std::map<std::string, double> figures;
  std::vector<std::string> fired_rules;  // rules of the summary's safety events (kind fired), in order, unique
};

// Judges the summary at `summary_path` of a sample of `campaign`: PASS when the
// result is OK and, for a fault sample, the expect step succeeded; FAIL otherwise;
// ERROR when the summary is missing or unreadable. `figures` holds the campaign's
// figures found in the summary (detection_latency_s only for fault samples).
Judgement judgeSummary(const std::string& summary_path, const CampaignFile& campaign, const Sample& sample);

}  // namespace ironflight::campaign
