// rovernav batch PLAN: a plan's stages as tasks by traverse and sol, submitted as a Slurm job
// array, run by N local processes, or listed (docs/batch.md).
#include "pipeline/batch.h"

#include <unistd.h>

#include <climits>
#include <cstdio>
#include <string>

#include "commands.h"
#include "core/error.h"

namespace rovernav::cli {
namespace {

// This executable, which the tasks run (the same build as the command that submits them).
std::string SelfPath() {
  char path[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) throw InputError("/proc/self/exe: cannot read the path of the rovernav binary");
  return std::string(path, static_cast<std::size_t>(n));
}

}  // namespace

Command RegisterBatchCommand(CLI::App& root, const GlobalOptions& /*global*/) {
  struct Options {
    std::string plan;
    int local = 0;
    bool status = false;
    int run_task = -1;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand("batch",
                                      "Run a plan's stages as tasks by traverse and sol: a Slurm job array, "
                                      "or N local processes (docs/batch.md)");
  app->add_option("PLAN", o->plan, "Plan file (JSON; its state goes to PLAN.d/)")->required();
  auto* local = app->add_option("--local", o->local, "Run with N local processes instead of Slurm")
                    ->check(CLI::PositiveNumber);
  auto* status = app->add_flag("--status", o->status,
                               "List the tasks: done, running, queued, failed (with errors), to do");
  auto* run_task =
      app->add_option("--run-task", o->run_task, "Run task ID of the last submission (what each job runs)")
          ->check(CLI::NonNegativeNumber);
  local->excludes(status)->excludes(run_task);
  status->excludes(run_task);
  return {app, [o] {
            namespace batch = pipeline::batch;
            const batch::Plan plan = batch::ReadPlan(o->plan);
            if (o->run_task >= 0) return batch::RunTask(plan, SelfPath(), o->run_task) == 0 ? 0 : 1;
            if (o->status) {
              const std::vector<batch::Task> tasks = batch::ExpandPlan(plan);
              std::fputs(batch::FormatStatus(plan, tasks, batch::ReadStatus(plan, tasks)).c_str(), stdout);
              return 0;
            }
            const bool sqlite = plan.store.find("://") == std::string::npos;
            if (o->local > 0) {
              if (sqlite && o->local > 1)
                std::printf(
                    "%s: SQLite store: the tasks take its writer lock one at a time (docs/batch.md)\n",
                    plan.file.c_str());
              const batch::SubmitSummary s = batch::RunLocal(plan, SelfPath(), o->local);
              if (s.submitted == 0) {
                std::printf("%s: all %d tasks done; nothing to run\n", plan.file.c_str(), s.tasks);
                return 0;
              }
              std::printf("%s: %d tasks, %d run now; %d done, %d failed\n", plan.file.c_str(), s.tasks,
                          s.submitted, s.done, s.failed);
              if (s.failed > 0)
                throw InputError(plan.file.string() + ": " + std::to_string(s.failed) + " of " +
                                 std::to_string(s.tasks) +
                                 " tasks failed or did not run (rovernav batch --status " + o->plan + ")");
              return 0;
            }
            const batch::SubmitSummary s = batch::SubmitSlurm(plan, SelfPath());
            if (s.submitted == 0) {
              std::printf("%s: all %d tasks done; nothing submitted\n", plan.file.c_str(), s.tasks);
              return 0;
            }
            std::string jobs;
            for (const std::string& j : s.job_ids) jobs += (jobs.empty() ? "" : " ") + j;
            std::printf("%s: %d of %d tasks submitted (Slurm array jobs %s); %d already done\n",
                        plan.file.c_str(), s.submitted, s.tasks, jobs.c_str(), s.done);
            return 0;
          }};
}

}  // namespace rovernav::cli
