#pragma once
// `rovernav batch PLAN` (issue 32 item 2, docs/batch.md): a plan's stages split into independent
// tasks by traverse and sol, each task one child `rovernav STAGE --traverse T [--sol N]` process,
// run as a Slurm job array or by N local processes. State lives beside the plan in PLAN.d/:
// tasks.json (the tasks of the last submission), tasks/<id>.json (each task's state, written
// atomically by the task itself) and logs/<id>.log (one log per task, every attempt appended).
// A task's success is its exit code; a re-run relies on the stage's own resume (a stage commits
// in batches and continues after its last committed rows).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/sol_range.h"

namespace rovernav::pipeline::batch {

struct PlanStage {
  std::string name;                // what "after" refers to; default: the stage
  std::string stage;               // ingest, vo, map, hazard, roi, localize
  std::string per = "traverse";    // "sol" (ingest, vo, map) or "traverse"
  std::vector<std::string> after;  // names of the stages this one waits for
  std::vector<std::string> args;   // extra arguments of the stage command (--rig, --tile, ...)
  int sols_per_task = 1;           // per sol: consecutive sols grouped into one task (--sol A-B)
  std::vector<std::string> from;   // ingest: the traverse folders (absolute)
};

struct Plan {
  std::filesystem::path file;          // the plan
  std::filesystem::path state_dir;     // PLAN.d beside it
  std::string store;                   // SQLite path (relative paths: from the plan's folder) or URL
  std::vector<std::string> traverses;  // empty: every traverse of the store
  std::vector<PlanStage> stages;       // in an order where each stage comes after its "after"
  std::string config;                  // --config of every stage (relative: from the plan's folder)
};

// The plan file, checked: InputError "PLAN: <problem>" (not JSON, an unknown key, an unknown
// stage, a per the stage cannot run, a dependency on a stage not in the plan, a cycle).
Plan ReadPlan(const std::filesystem::path& file);

struct Task {
  int id = 0;         // index in the plan's task list (Slurm's SLURM_ARRAY_TASK_ID)
  std::string name;   // "vo traverse T sol 2", "vo traverse T sols 1-5"
  std::string stage;  // the plan stage's name
  std::string traverse;
  std::optional<SolRange> sol;   // per-sol stages: the task's sol or sols
  std::vector<int> after;         // ids of the tasks it waits for
  std::vector<std::string> args;  // the child command's arguments after the binary
  int chained_after = -1;  // Slurm: runs in this task's array task, after it (-1: an array task of its own)
};

// The tasks of a plan over its store (opened read-only): per-sol stages get a task per sol of the
// traverse's frames (of the stage's --rig, else the primary rig). InputError "PLAN: ..." when the
// store does not exist or a traverse is not in it.
std::vector<Task> ExpandPlan(const Plan& plan);

enum class TaskState { kToDo, kQueued, kRunning, kDone, kFailed };
const char* ToString(TaskState state);

struct TaskStatus {
  TaskState state = TaskState::kToDo;
  int exit_code = 0;
  std::string error;  // the child's error line, or how it ended
  std::string started, ended, host, job_id;
  int attempts = 0;
  double seconds = 0;
};

// Each task's state from its file, with liveness checked: a task recorded running whose process
// (same host) or Slurm job is gone is failed; one queued whose job is gone is to do again.
std::vector<TaskStatus> ReadStatus(const Plan& plan, const std::vector<Task>& tasks);

// rovernav batch --status: one line per task, a summary line first.
std::string FormatStatus(const Plan& plan, const std::vector<Task>& tasks,
                         const std::vector<TaskStatus>& status);

struct SubmitSummary {
  int tasks = 0;                     // in the plan
  int submitted = 0;                 // run locally or submitted to Slurm now
  int done = 0;                      // done after the run (local) or before the submission (Slurm)
  int failed = 0;                    // local: failed, or not run because a task they wait for failed
  std::vector<std::string> job_ids;  // Slurm: one array job per stage submitted
};

// Runs the tasks not done yet, up to `processes` stage processes at a time, in dependency order,
// recording each task's state as --run-task does for a Slurm job. `binary` is the rovernav
// executable. InputError when tasks of the plan are still running or queued.
SubmitSummary RunLocal(const Plan& plan, const std::string& binary, int processes);

// Submits the tasks not done yet as one Slurm array job per stage (`sbatch --array`), a stage
// after the arrays of the stages it waits for (`--dependency=afterok`). A task that waits for one
// task, which no other task waits for, runs in that task's array task after it (a chain of
// per-sol stages is then one array task per sol). Nothing when all are done.
SubmitSummary SubmitSlurm(const Plan& plan, const std::string& binary);

// Runs one task of the last submission (rovernav batch PLAN --run-task ID): records it running,
// runs the child with this process's stdout and stderr (the task's log), records how it ended;
// then, while they succeed, the tasks chained after it, each with its own log. Returns the last
// child's exit code (128 + signal when killed).
int RunTask(const Plan& plan, const std::string& binary, int task_id);

}  // namespace rovernav::pipeline::batch
