// `ironflight campaign run` end to end (docs/campaigns.md): the quick campaign
// with -j 2 into a fresh directory where one sample already has a result; every
// sample ends with exactly one result and the others with exactly one start;
// a second run has nothing to do; replaying a sample reproduces its figures bit
// for bit. The children get domains through the tests' lock files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ironflight/campaign/campaign_dir.hpp"
#include "ironflight/campaign/campaign_file.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/paths.hpp"

namespace fs = std::filesystem;
using namespace ironflight::campaign;
using ironflight::testing::runIronflight;
using ironflight::testing::sourceDir;

TEST(CampaignRun, QuickCampaignResumesRunsEachSampleOnceAndReplaysBitForBit) {
  const std::string file = sourceDir() + "/launch_configs/campaigns/quick.yaml";
  const fs::path dir = fs::temp_directory_path() / ("campaign_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CampaignFile c = loadCampaignFile(file);
  const std::vector<Sample> samples = prepareCampaignDir(c, dir.string());
  ASSERT_EQ(samples.size(), 4u);

  // A result from an earlier (interrupted) run: the runner must not run that sample again.
  SampleResult earlier;
  earlier.index = 3;
  earlier.name = samples[3].name;
  earlier.verdict = "PASS";
  earlier.parameters = samples[3].parameters;
  earlier.figures = {{"detection_latency_s", 0.125}};
  writeResult(dir.string(), earlier);

  const std::string run = "campaign run " + file + " --out " + dir.string() + " -j 2";
  const auto first = runIronflight(run);
  ASSERT_EQ(first.rc, 0) << first.out;
  EXPECT_NE(first.out.find("1 done, 3 to run"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("samples per minute"), std::string::npos) << first.out;
  for (const auto& s : samples) {
    SCOPED_TRACE(s.name);
    ASSERT_TRUE(fs::exists(resultPath(dir.string(), s.name)));
    const SampleResult r = readResult(resultPath(dir.string(), s.name));
    EXPECT_EQ(attemptCount(dir.string(), s.name), s.index == 3 ? 0 : 1);
    if (s.index == 3) {
      EXPECT_EQ(r.figures, earlier.figures);  // untouched
      continue;
    }
    EXPECT_EQ(r.verdict, "PASS") << r.reason;
    EXPECT_TRUE(r.figures.count("detection_latency_s"));
    EXPECT_GT(r.figures.count("flight.max_com_z_m"), 0u);
    EXPECT_TRUE(r.recording.empty());  // a PASS keeps no bag
    EXPECT_TRUE(fs::exists(r.summary));
  }

  // Resumed with everything done: nothing runs.
  const auto again = runIronflight(run);
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("4 done, 0 to run"), std::string::npos) << again.out;
  for (const auto& s : samples) EXPECT_EQ(attemptCount(dir.string(), s.name), s.index == 3 ? 0 : 1);

  // A replay reproduces the stored figures bit for bit.
  const auto replay = runIronflight("campaign run " + file + " --out " + dir.string() + " --replay " + samples[1].name);
  EXPECT_EQ(replay.rc, 0) << replay.out;
  EXPECT_NE(replay.out.find("replay identical"), std::string::npos) << replay.out;
  fs::remove_all(dir);
}

TEST(CampaignRun, BadFilesAndOptionsAreClearErrors) {
  const fs::path dir = fs::temp_directory_path() / ("campaign_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bad = (dir / "bad.yaml").string();
  {
    std::ofstream f(bad);
    f << "name: bad\nbase: " << sourceDir() << "/launch_configs/campaign_hover_short.yaml\n"
      << "samples: {count: 2, method: random}\nparameters:\n  wind.speed: {min: 0, max: 1}\nfigures: []\n";
  }
  const auto r = runIronflight("campaign run " + bad + " --out " + (dir / "out").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find(bad + ":5: unknown parameter 'wind.speed'"), std::string::npos) << r.out;
  const auto help = runIronflight("campaign run --help");
  EXPECT_EQ(help.rc, 0);
  EXPECT_NE(help.out.find("--chunks"), std::string::npos) << help.out;
  EXPECT_EQ(runIronflight("campaign run " + bad + " --chunk 2 --chunks 2").rc, 2);
  fs::remove_all(dir);
}
