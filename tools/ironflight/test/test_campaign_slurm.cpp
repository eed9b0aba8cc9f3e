// A campaign on a real Slurm: a one-node cluster on localhost (scripts/slurm_local.sh: munged, slurmctld and
// slurmd from a temporary folder, loopback only), `ironflight campaign submit` of the four short fault
// flights of quick.yaml as a two-task array, one task cancelled while it flies, `--resubmit`, and `campaign collect`
// proving that every sample's result is there exactly once. Skipped only where Slurm is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "ironflight/campaign/slurm.hpp"
#include "ironflight/testing/dds_test_support.hpp"
#include "ironflight/testing/shell.hpp"

namespace fs = std::filesystem;
namespace cp = ironflight::campaign;
using ironflight::testing::eventually;
using ironflight::testing::runIronflight;
using ironflight::testing::sourceDir;

namespace {

// `cmd` through the shell, stdout+stderr and exit code.
ironflight::testing::ShellRun shell(const std::string& cmd) { return ironflight::testing::runShell(cmd); }

bool onPath(const std::string& program) { return shell("command -v " + program + " >/dev/null").rc == 0; }

}  // namespace

class CampaignSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    // The daemons live in /usr/sbin, which a user's PATH may lack.
    const char* path = std::getenv("PATH");
    setenv("PATH", (std::string(path ? path : "/usr/bin:/bin") + ":/usr/sbin:/sbin").c_str(), 1);
    for (const char* b : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo"})
      if (!onPath(b))
        GTEST_SKIP() << "Slurm cannot run here: '" << b
                     << "' is not installed (Debian: slurm-wlm and munge, see scripts/bootstrap.sh)";
    if (geteuid() != 0) GTEST_SKIP() << "the local one-node Slurm (scripts/slurm_local.sh) runs its daemons as root";
    char tmpl[] = "/tmp/ironflight-slurm-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    cluster_ = root_ / "cluster";
    started_ = true;  // stop even a half-started cluster
    // --stop-with: the daemons go even when this process is killed (a ctest timeout skips TearDown).
    const auto r = shell(script_ + " start " + cluster_.string() + " --stop-with " + std::to_string(getpid()));
    ASSERT_EQ(r.rc, 0) << r.out;
    setenv("SLURM_CONF", (cluster_ / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    if (started_) {
      const auto r = shell(script_ + " stop " + cluster_.string());
      EXPECT_EQ(r.rc, 0) << r.out;
      if (HasFailure()) {
        for (const char* log : {"log/slurmctld.log", "log/slurmd.log"})
          std::cerr << "--- " << log << " (tail)\n" << shell("tail -n 20 " + (cluster_ / log).string()).out;
        const fs::path logs = root_ / "campaign" / "slurm" / "logs";
        if (fs::is_directory(logs))
          for (const auto& e : fs::directory_iterator(logs))
            std::cerr << "--- " << e.path() << "\n" << shell("tail -n 20 " + e.path().string()).out;
      }
      unsetenv("SLURM_CONF");
    }
    std::error_code ec;
    if (!root_.empty()) fs::remove_all(root_, ec);
  }

  // Whether squeue still lists any task of `job` (task -1) or task `task` of it.
  bool queued(const std::string& job, int task = -1) {
    const auto r = shell("squeue -h -r -o '" + std::string(cp::kSqueueFormat) + "'");
    if (r.rc != 0) return true;  // not known: keep waiting
    for (const auto& t : cp::parseSqueue(r.out))
      if (t.array_job_id == job && (task < 0 || std::count(t.tasks.begin(), t.tasks.end(), task))) return true;
    return false;
  }

  const std::string script_ = sourceDir() + "/scripts/slurm_local.sh";
  fs::path root_, cluster_;
  bool started_ = false;
};

TEST_F(CampaignSlurm, EverySampleCollectedOnceAfterACancelledTaskIsResubmitted) {
  // The CI campaign: four short fault flights (launch_configs/campaigns/quick.yaml), as two tasks of two.
  const std::string file = sourceDir() + "/launch_configs/campaigns/quick.yaml";
  const fs::path out = root_ / "campaign";
  auto r = runIronflight("campaign submit " + file + " --out " + out.string() + " --chunks 2 --time 00:10:00");
  ASSERT_EQ(r.rc, 0) << r.out;
  const cp::SlurmJobs jobs = cp::readSlurmJobs((out / "slurm" / "jobs.yaml").string());
  ASSERT_EQ(jobs.submissions.size(), 1u);
  ASSERT_EQ(jobs.submissions[0].tasks, (std::vector<int>{0, 1}));
  const std::string job = jobs.submissions[0].job_id;
  auto samples = cp::scanCampaign(out.string());
  ASSERT_EQ(samples.size(), 4u);

  // Task 1 (samples 2 and 3) cancelled while it flies sample 2.
  const auto attempted = [&](int i) { return fs::exists(out / "samples" / samples[i].name / "attempts.log"); };
  const auto finished = [&](int i) { return fs::exists(out / "samples" / samples[i].name / "result.yaml"); };
  ASSERT_TRUE(eventually([&] { return attempted(2); }, std::chrono::seconds(120))) << "task 1 never started";
  ASSERT_FALSE(finished(3));
  const auto cancel = shell("scancel " + job + "_1");
  ASSERT_EQ(cancel.rc, 0) << cancel.out;
  ASSERT_TRUE(eventually([&] { return !queued(job, 1); }, std::chrono::seconds(60))) << "task 1 not cancelled";
  EXPECT_FALSE(finished(3)) << "the cancelled task went on";

  // Task 0 still flies: status names chunk 1 as the one without a task, collect its missing samples.
  r = runIronflight("campaign status " + out.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("1 with no task queued or running [1]"), std::string::npos) << r.out;
  r = runIronflight("campaign collect " + out.string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("missing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(samples[3].name), std::string::npos) << r.out;

  // Resubmitting runs chunk 1 only (chunk 0's task is still queued or done); what it finished before the
  // cancel is not flown again.
  r = runIronflight("campaign submit " + file + " --out " + out.string() + " --resubmit");
  ASSERT_EQ(r.rc, 0) << r.out;
  const cp::SlurmJobs again = cp::readSlurmJobs((out / "slurm" / "jobs.yaml").string());
  ASSERT_EQ(again.submissions.size(), 2u);
  EXPECT_EQ(again.submissions[1].tasks, (std::vector<int>{1}));
  const std::string job2 = again.submissions[1].job_id;
  ASSERT_TRUE(eventually([&] { return !queued(job) && !queued(job2); }, std::chrono::seconds(240)))
      << "the tasks did not end";
  r = runIronflight("campaign submit " + file + " --out " + out.string() + " --resubmit");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("nothing to resubmit"), std::string::npos) << r.out;

  const fs::path table = out / "results.yaml";
  r = runIronflight("campaign collect " + out.string() + " --output " + table.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("4/4 results collected"), std::string::npos) << r.out;
  const YAML::Node results = YAML::LoadFile(table.string());
  ASSERT_EQ(results["results"].size(), 4u);
  std::multiset<int> indices;
  for (const auto& res : results["results"]) {
    indices.insert(res["index"].as<int>());
    EXPECT_TRUE(res["verdict"].as<std::string>() == "PASS" || res["verdict"].as<std::string>() == "FAIL")
        << res["name"] << ": " << res["verdict"] << " " << res["reason"];
  }
  EXPECT_EQ(indices, (std::multiset<int>{0, 1, 2, 3}));
  samples = cp::scanCampaign(out.string());
  for (int i : {0, 1, 3}) EXPECT_EQ(samples[i].attempts, 1) << samples[i].name << " flew more than once";
  EXPECT_EQ(samples[2].attempts, 2) << "the cancelled sample is started again, once";
  EXPECT_NE(r.out.find(samples[2].name + " (2 starts)"), std::string::npos) << r.out;
  r = runIronflight("campaign collect " + out.string() + " --output " + (out / "results.csv").string());
  EXPECT_EQ(r.rc, 0) << r.out;
}
