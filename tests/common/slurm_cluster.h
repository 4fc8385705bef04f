#pragma once
// A single-node Slurm cluster in a temporary directory, for the tests that submit real job arrays
// (tests/cli/batch_test.cpp): munged with its own key and socket, slurmctld and slurmd in the
// foreground (-D) with a generated slurm.conf (one node of 2 CPUs and the machine's memory, one
// default partition `test`), all stopped by the destructor. SLURM_CONF is set for this process
// and its children (sbatch, squeue) while the cluster is up.
#include <sys/types.h>

#include <filesystem>
#include <string>

namespace rovernav::testing {

class SlurmCluster {
 public:
  // What is missing to start one (munged, slurmctld, slurmd, sbatch, squeue, sinfo on PATH or in
  // /usr/sbin), or empty: the caller skips with this message.
  static std::string Missing();

  // Starts the daemons under `dir` and waits (up to 60 s) for the node to be idle; `error()` says
  // why when it is not.
  explicit SlurmCluster(const std::filesystem::path& dir);
  ~SlurmCluster();
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;

  bool up() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  const std::filesystem::path& conf() const { return conf_; }

  // Waits (up to timeout_s) until no job is pending or running; false on timeout.
  bool WaitForEmptyQueue(double timeout_s) const;

 private:
  std::filesystem::path dir_, conf_;
  pid_t munged_ = -1, slurmctld_ = -1, slurmd_ = -1;
  std::string error_;
};

}  // namespace rovernav::testing
