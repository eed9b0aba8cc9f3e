// Campaigns on a Slurm cluster: the job-array script `campaign submit` hands
// to sbatch (array task K runs chunk K of M of the campaign with the same
// runner as on one machine), the parsing of sbatch's and squeue's output, the
// record of submitted arrays (DIR/slurm/jobs.yaml), and the reading of a
// campaign directory for `campaign status` and `campaign collect`.
// Plain C++ over yaml-cpp: running sbatch/squeue is the caller's business.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::campaign {

// A malformed campaign directory, jobs.yaml or Slurm output (message names the file and line where known).
struct SlurmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What the job-array script runs: all paths absolute, since the tasks start on other machines' shells.
struct SlurmJobSpec {
  std::string ironflight;     // the ironflight binary
  std::string campaign_file;  // the campaign file given to `campaign submit`
  std::string out_dir;        // the campaign directory
  std::string work_dir;       // where each task runs (the submitter's working directory)
  std::string job_name;       // Slurm job name
  int chunks = 1;             // M: the array has tasks 0..M-1, task K runs chunk K
  std::string partition;      // empty: the cluster's default partition
  std::string time_limit;     // empty: the partition's default (sbatch --time syntax otherwise)
};

// The text of DIR/slurm/job.sh: #SBATCH lines, then `ironflight campaign run FILE --out DIR --chunk K --chunks M`.
std::string sbatchScript(const SlurmJobSpec& spec);

// A POSIX shell single-quoted word for `s`.
std::string shellQuote(const std::string& s);

// sbatch's --array value for `tasks` ("0-3,5,7-8"); tasks need not be sorted, duplicates are dropped.
std::string arraySpec(std::vector<int> tasks);

// The task ids of an array spec or squeue's %K field ("0-3,5", "[0-3%2]", "7"); throws SlurmError when malformed.
std::vector<int> parseArraySpec(const std::string& spec);

// The job id in sbatch's output ("Submitted batch job 12", or --parsable's "12" / "12;cluster").
std::string parseSbatchJobId(const std::string& out);

// One line of `squeue -h -r -o '%F|%K|%T'`: an array's job id, one task id (or several while pending), a state.
struct ArrayTaskState {
  std::string array_job_id;
  std::vector<int> tasks;
  std::string state;  // PENDING, RUNNING, COMPLETING, ...
};

// The format string to give squeue (-o) for parseSqueue.
inline const char* kSqueueFormat = "%F|%K|%T";

// Parses squeue's output in kSqueueFormat; lines of jobs that are not arrays (%K "N/A") are skipped.
std::vector<ArrayTaskState> parseSqueue(const std::string& out);

// Whether a task in this squeue state may still run or write results (anything squeue lists but a final state).
bool isActiveState(const std::string& state);

// The chunk of m holding sample `index` of n (chunkRange's blocks, campaign_file.hpp).
int chunkOfIndex(int index, int n, int m);

// One array submitted by `campaign submit` (the first one, or a --resubmit).
struct SlurmSubmission {
  std::string job_id;
  std::vector<int> tasks;
  std::string submitted;  // local time, ISO 8601
};

// DIR/slurm/jobs.yaml: what `campaign status` and `--resubmit` need to find the campaign's tasks.
struct SlurmJobs {
  std::string campaign_file;
  int chunks = 1;
  std::string script;
  std::vector<SlurmSubmission> submissions;
};

// Reads jobs.yaml (errors with file and line).
SlurmJobs readSlurmJobs(const std::string& path);
// Writes jobs.yaml atomically (tmp file + rename).
void writeSlurmJobs(const std::string& path, const SlurmJobs& jobs);

// One sample of DIR/samples.yaml and what its directory holds.
struct SampleState {
  int index = 0;
  std::string name;
  bool done = false;      // samples/<name>/result.yaml is there
  std::string verdict;    // its verdict (PASS, FAIL, ERROR) when done
  int attempts = 0;       // lines of samples/<name>/attempts.log
  YAML::Node parameters;  // as in samples.yaml
  YAML::Node result;      // result.yaml's content when done
};

// The campaign directory's samples in index order, with their results and attempts; throws SlurmError
// when samples.yaml is missing or malformed, or a result.yaml does not belong to its sample.
std::vector<SampleState> scanCampaign(const std::string& dir);

// The campaign name in DIR/samples.yaml.
std::string campaignName(const std::string& dir);

// The chunks (of m) holding a sample without a result, minus those in `active` (tasks queued or running).
std::vector<int> incompleteChunks(const std::vector<SampleState>& samples, int m, const std::vector<int>& active = {});

// Every done sample's result.yaml as one YAML document: campaign, total, collected, missing, results: [...].
std::string resultsTableYaml(const std::string& campaign, const std::vector<SampleState>& samples);

// The same table as CSV: index, name, verdict, reason, wall_time_s, then one column per parameter and figure
// (union over the samples, sorted; "parameters.X", "figures.X"); missing samples are left out.
std::string resultsTableCsv(const std::vector<SampleState>& samples);

// Counts per verdict of the done samples ({"PASS": 3, "FAIL": 1}).
std::map<std::string, int> verdictCounts(const std::vector<SampleState>& samples);

}  // namespace ironflight::campaign
