// The Slurm side of campaigns without a cluster: the job script, sbatch's and squeue's output, chunks,
// jobs.yaml, and reading a campaign directory (results, attempts, the collected table).
#include "ironflight/campaign/slurm.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ironflight/campaign/campaign_file.hpp"

namespace fs = std::filesystem;
using namespace ironflight::campaign;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/ironflight-slurm-unit-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A campaign directory of `n` samples s00000.. as the runner lays it out.
void makeCampaign(const fs::path& dir, int n) {
  std::string table = "campaign: unit\nsamples:\n";
  for (int i = 0; i < n; ++i)
    table += "  - index: " + std::to_string(i) + "\n    name: s0000" + std::to_string(i) +
             "\n    parameters: {seed: " + std::to_string(10 + i) + "}\n";
  write(dir / "samples.yaml", table);
}

void finish(const fs::path& dir, int i, const std::string& verdict) {
  const std::string name = "s0000" + std::to_string(i);
  write(dir / "samples" / name / "result.yaml", "index: " + std::to_string(i) + "\nname: " + name +
                                                    "\nverdict: " + verdict +
                                                    "\nreason: \"\"\nparameters: {seed: " + std::to_string(10 + i) +
                                                    "}\nfigures: {com_rmse_x: 0.5}\nwall_time_s: 2.5\n");
}

void attempt(const fs::path& dir, int i) {
  std::ofstream(dir / "samples" / ("s0000" + std::to_string(i)) / "attempts.log", std::ios::app)
      << "host=h pid=1 time=t\n";
}

}  // namespace

TEST(SlurmScript, RunsTheChunkOfTheArrayTask) {
  SlurmJobSpec spec;
  spec.ironflight = "/opt/if/bin/ironflight";
  spec.campaign_file = "/data/it's.yaml";
  spec.out_dir = "/data/out";
  spec.work_dir = "/data";
  spec.job_name = "ironflight-quick";
  spec.chunks = 4;
  spec.time_limit = "00:10:00";
  const std::string s = sbatchScript(spec);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_NE(s.find("#SBATCH --job-name=ironflight-quick\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --output=/data/out/slurm/logs/task_%A_%a.out\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --time=00:10:00\n"), std::string::npos);
  EXPECT_EQ(s.find("--partition"), std::string::npos);
  EXPECT_NE(s.find("exec '/opt/if/bin/ironflight' campaign run '/data/it'\\''s.yaml' --out '/data/out' -j "
                   "\"${SLURM_CPUS_PER_TASK:-1}\" --chunk \"${SLURM_ARRAY_TASK_ID}\" --chunks 4\n"),
            std::string::npos)
      << s;
  spec.chunks = 0;
  EXPECT_THROW(sbatchScript(spec), SlurmError);
}

TEST(SlurmArray, SpecsRoundTrip) {
  EXPECT_EQ(arraySpec({5, 0, 1, 2, 3, 8, 7, 3}), "0-3,5,7-8");
  EXPECT_EQ(arraySpec({2}), "2");
  EXPECT_EQ(parseArraySpec("0-3,5,7-8"), (std::vector<int>{0, 1, 2, 3, 5, 7, 8}));
  EXPECT_EQ(parseArraySpec("[1-3%2]"), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(parseArraySpec("0-6:3"), (std::vector<int>{0, 3, 6}));
  EXPECT_THROW(parseArraySpec("a-b"), SlurmError);
  EXPECT_THROW(parseArraySpec("3-1"), SlurmError);
}

TEST(SlurmOutput, SbatchJobId) {
  EXPECT_EQ(parseSbatchJobId("Submitted batch job 1234\n"), "1234");
  EXPECT_EQ(parseSbatchJobId("77\n"), "77");
  EXPECT_EQ(parseSbatchJobId("77;cluster\n"), "77");
  EXPECT_THROW(parseSbatchJobId("sbatch: error: Batch job submission failed\n"), SlurmError);
}

TEST(SlurmOutput, SqueueArrayTasks) {
  const auto states = parseSqueue("12|[2-3]|PENDING\n12|0|RUNNING\n15|N/A|RUNNING\n\n12|1|COMPLETING\n");
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(states[0].array_job_id, "12");
  EXPECT_EQ(states[0].tasks, (std::vector<int>{2, 3}));
  EXPECT_EQ(states[0].state, "PENDING");
  EXPECT_EQ(states[1].tasks, (std::vector<int>{0}));
  EXPECT_EQ(states[2].state, "COMPLETING");
  EXPECT_TRUE(isActiveState("COMPLETING"));
  EXPECT_FALSE(isActiveState("CANCELLED"));
  EXPECT_THROW(parseSqueue("garbage\n"), SlurmError);
}

TEST(SlurmChunks, BlocksCoverEverySampleOnce) {
  for (int n : {1, 5, 7, 100})
    for (int m : {1, 2, 3, 7}) {
      std::vector<int> seen(n, 0);
      for (int k = 0; k < m; ++k) {
        const auto [first, last] = chunkRange(n, k, m);
        for (int i = first; i < last; ++i) {
          ++seen[i];
          EXPECT_EQ(chunkOfIndex(i, n, m), k);
        }
      }
      for (int c : seen) EXPECT_EQ(c, 1) << "n=" << n << " m=" << m;
    }
  EXPECT_EQ(chunkRange(5, 1, 2), std::make_pair(2, 5));
}

TEST(SlurmJobsFile, RoundTripsAndNamesTheLineOfAnError) {
  TempDir t;
  SlurmJobs jobs;
  jobs.campaign_file = "/data/quick.yaml";
  jobs.chunks = 3;
  jobs.script = "/data/out/slurm/job.sh";
  jobs.submissions = {{"12", {0, 1, 2}, "2026-01-01T00:00:00"}, {"15", {1}, "2026-01-01T00:05:00"}};
  const std::string path = (t.path / "jobs.yaml").string();
  writeSlurmJobs(path, jobs);
  const SlurmJobs back = readSlurmJobs(path);
  EXPECT_EQ(back.campaign_file, jobs.campaign_file);
  EXPECT_EQ(back.chunks, 3);
  ASSERT_EQ(back.submissions.size(), 2u);
  EXPECT_EQ(back.submissions[1].job_id, "15");
  EXPECT_EQ(back.submissions[0].tasks, (std::vector<int>{0, 1, 2}));
  write(t.path / "bad.yaml", "campaign_file: x\nchunks: 2\nsubmissions:\n  - job_id: 3\n    tasks: 4\n");
  try {
    readSlurmJobs((t.path / "bad.yaml").string());
    FAIL() << "expected an error";
  } catch (const SlurmError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:5:"), std::string::npos) << e.what();
  }
}

TEST(SlurmCampaignDir, ScansResultsAttemptsAndIncompleteChunks) {
  TempDir t;
  makeCampaign(t.path, 5);
  finish(t.path, 0, "PASS");
  finish(t.path, 1, "FAIL");
  finish(t.path, 3, "PASS");
  attempt(t.path, 0);
  attempt(t.path, 1);
  attempt(t.path, 1);
  attempt(t.path, 3);
  const auto samples = scanCampaign(t.path.string());
  ASSERT_EQ(samples.size(), 5u);
  EXPECT_EQ(campaignName(t.path.string()), "unit");
  EXPECT_TRUE(samples[0].done);
  EXPECT_FALSE(samples[2].done);
  EXPECT_EQ(samples[1].attempts, 2);
  EXPECT_EQ(samples[4].attempts, 0);
  EXPECT_EQ(verdictCounts(samples), (std::map<std::string, int>{{"FAIL", 1}, {"PASS", 2}}));
  // Chunks of 5 in 2: [0,2) done, [2,5) misses 2 and 4.
  EXPECT_EQ(incompleteChunks(samples, 2), (std::vector<int>{1}));
  EXPECT_EQ(incompleteChunks(samples, 2, {1}), (std::vector<int>{}));
  EXPECT_EQ(incompleteChunks(samples, 5), (std::vector<int>{2, 4}));

  const YAML::Node table = YAML::Load(resultsTableYaml("unit", samples));
  EXPECT_EQ(table["total"].as<int>(), 5);
  EXPECT_EQ(table["collected"].as<int>(), 3);
  EXPECT_EQ(table["missing"].size(), 2u);
  EXPECT_EQ(table["results"][2]["name"].as<std::string>(), "s00003");
  const std::string csv = resultsTableCsv(samples);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "index,name,verdict,reason,wall_time_s,parameters.seed,figures.com_rmse_x");
  EXPECT_NE(csv.find("\n1,s00001,FAIL,,2.5,11,0.5\n"), std::string::npos) << csv;
}

TEST(SlurmCampaignDir, RefusesAResultInTheWrongSample) {
  TempDir t;
  makeCampaign(t.path, 2);
  finish(t.path, 0, "PASS");
  fs::create_directories(t.path / "samples/s00001");
  fs::copy_file(t.path / "samples/s00000/result.yaml", t.path / "samples/s00001/result.yaml");
  EXPECT_THROW(scanCampaign(t.path.string()), SlurmError);
  EXPECT_THROW(scanCampaign((t.path / "nowhere").string()), SlurmError);
}
