#include "pipeline/batch.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "io/traverse_manifest.h"
#include "store/store.h"

extern char** environ;

namespace rovernav::pipeline::batch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Stages a plan may name, and those that take --sol (a task per sol).
const std::set<std::string> kStages = {"ingest", "vo", "map", "hazard", "roi", "localize"};
const std::set<std::string> kPerSolStages = {"ingest", "vo", "map"};
// Arguments batch itself gives each task.
const std::set<std::string> kReservedArgs = {"--store", "--traverse", "--sol", "--config"};

bool IsUrl(const std::string& store) { return store.find("://") != std::string::npos; }

[[noreturn]] void Fail(const Plan& plan, const std::string& problem) {
  throw InputError(plan.file.string() + ": " + problem);
}

void CheckKeys(const Plan& plan, const json& object, const std::set<std::string>& allowed,
               const std::string& where) {
  for (const auto& [key, value] : object.items()) {
    if (!allowed.contains(key)) Fail(plan, where + "unknown key '" + key + "'");
  }
}

std::vector<std::string> StringList(const Plan& plan, const json& value, const std::string& where) {
  if (!value.is_array()) Fail(plan, where + " must be an array of strings");
  std::vector<std::string> out;
  for (const json& item : value) {
    if (!item.is_string()) Fail(plan, where + " must be an array of strings");
    out.push_back(item.get<std::string>());
  }
  return out;
}

// The stages ordered so that each comes after those it waits for (Kahn); a cycle is an error.
std::vector<PlanStage> OrderStages(const Plan& plan, std::vector<PlanStage> stages) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < stages.size(); ++i) index[stages[i].name] = static_cast<int>(i);
  for (const PlanStage& s : stages) {
    for (const std::string& a : s.after) {
      if (!index.contains(a))
        Fail(plan, "stage '" + s.name + "' is after '" + a + "', which is not a stage of the plan");
    }
  }
  std::vector<PlanStage> ordered;
  std::set<std::string> placed;
  while (ordered.size() < stages.size()) {
    bool progressed = false;
    for (const PlanStage& s : stages) {
      if (placed.contains(s.name)) continue;
      if (std::all_of(s.after.begin(), s.after.end(),
                      [&](const std::string& a) { return placed.contains(a); })) {
        ordered.push_back(s);
        placed.insert(s.name);
        progressed = true;
      }
    }
    if (!progressed) {
      std::string cycle;
      for (const PlanStage& s : stages)
        if (!placed.contains(s.name)) cycle += (cycle.empty() ? "" : ", ") + s.name;
      Fail(plan, "the stages' \"after\" form a cycle (" + cycle + ")");
    }
  }
  return ordered;
}

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

fs::path TaskListPath(const Plan& plan) { return plan.state_dir / "tasks.json"; }
fs::path StatePath(const Plan& plan, int id) {
  return plan.state_dir / "tasks" / (std::to_string(id) + ".json");
}
fs::path LogPath(const Plan& plan, int id) { return plan.state_dir / "logs" / (std::to_string(id) + ".log"); }

// The task's log, opened for appending (an attempt's lines follow the earlier attempts').
int OpenLog(const Plan& plan, int id) {
  const fs::path log = LogPath(plan, id);
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(log.string() + ": cannot open (" + std::strerror(errno) + ")");
  return fd;
}

json TaskJson(const Task& t) {
  json j = {{"id", t.id},       {"name", t.name}, {"stage", t.stage}, {"traverse", t.traverse},
            {"after", t.after}, {"args", t.args}};
  if (t.sol) j["sol"] = t.sol->ToString();
  if (t.chained_after >= 0) j["chained_after"] = t.chained_after;
  return j;
}

void WriteTaskList(const Plan& plan, const std::vector<Task>& tasks) {
  fs::create_directories(plan.state_dir / "tasks");
  fs::create_directories(plan.state_dir / "logs");
  json list = json::array();
  for (const Task& t : tasks) list.push_back(TaskJson(t));
  WriteFileAtomic(TaskListPath(plan), json{{"plan", plan.file.string()}, {"tasks", list}}.dump(2) + "\n");
}

std::vector<Task> ReadTaskList(const Plan& plan) {
  const fs::path path = TaskListPath(plan);
  if (!fs::exists(path)) Fail(plan, "nothing submitted yet (" + path.string() + " is missing)");
  json list;
  try {
    list = json::parse(ReadFileText(path)).at("tasks");
    std::vector<Task> tasks;
    for (const json& j : list) {
      Task t;
      t.id = j.at("id").get<int>();
      t.name = j.at("name").get<std::string>();
      t.stage = j.at("stage").get<std::string>();
      t.traverse = j.at("traverse").get<std::string>();
      if (j.contains("sol")) {
        // "N" or "A-B"; a number is an older submission's one sol.
        const json& sol = j.at("sol");
        t.sol = sol.is_number_integer() ? ParseSolRange(std::to_string(sol.get<int>()))
                                        : ParseSolRange(sol.get<std::string>());
        if (!t.sol) throw InputError(path.string() + ": task " + std::to_string(t.id) + " has a bad \"sol\"");
      }
      t.after = j.at("after").get<std::vector<int>>();
      t.args = j.at("args").get<std::vector<std::string>>();
      t.chained_after = j.value("chained_after", -1);
      tasks.push_back(t);
    }
    return tasks;
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not a task list of rovernav batch (" + e.what() + ")");
  }
}

// A task's state file as written; a file of another task (an older submission) is ignored.
struct StateFile {
  std::string task, state;
  int exit_code = 0;
  std::string error, started, ended, host, job_id;
  long pid = 0, child_pid = 0;
  double started_unix = 0, ended_unix = 0;
  int attempts = 0;
};

std::optional<StateFile> ReadStateFile(const Plan& plan, const Task& task) {
  const fs::path path = StatePath(plan, task.id);
  if (!fs::exists(path)) return std::nullopt;
  try {
    const json j = json::parse(ReadFileText(path));
    StateFile s;
    s.task = j.value("task", "");
    if (s.task != task.name) return std::nullopt;
    s.state = j.value("state", "");
    s.exit_code = j.value("exit_code", 0);
    s.error = j.value("error", "");
    s.started = j.value("started", "");
    s.ended = j.value("ended", "");
    s.host = j.value("host", "");
    s.job_id = j.value("job_id", "");
    s.pid = j.value("pid", 0L);
    s.child_pid = j.value("child_pid", 0L);
    s.started_unix = j.value("started_unix", 0.0);
    s.ended_unix = j.value("ended_unix", 0.0);
    s.attempts = j.value("attempts", 0);
    return s;
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not a task state of rovernav batch (" + e.what() + ")");
  }
}

void WriteStateFile(const Plan& plan, int id, const StateFile& s) {
  const json j = {{"task", s.task},
                  {"state", s.state},
                  {"exit_code", s.exit_code},
                  {"error", s.error},
                  {"started", s.started},
                  {"ended", s.ended},
                  {"host", s.host},
                  {"job_id", s.job_id},
                  {"pid", s.pid},
                  {"child_pid", s.child_pid},
                  {"started_unix", s.started_unix},
                  {"ended_unix", s.ended_unix},
                  {"attempts", s.attempts}};
  WriteFileAtomic(StatePath(plan, id), j.dump(2) + "\n");
}

// posix_spawn of argv with stdout and stderr to `log_fd` (-1: inherited); InputError on failure.
pid_t Spawn(const std::vector<std::string>& argv, int log_fd, bool search_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (log_fd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  }
  pid_t pid = -1;
  const int rc = search_path ? posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ)
                             : posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError(argv[0] + ": cannot start (" + std::strerror(rc) + ")");
  return pid;
}

// The exit code of a child: its status, or 128 + the signal that ended it.
int WaitExitCode(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 255;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Captured {
  int exit_code = -1;
  std::string out;
};

// Runs a command (searched on PATH) and captures its stdout and stderr.
Captured RunCaptured(const std::vector<std::string>& argv) {
  int fds[2];
  if (pipe(fds) != 0) throw InputError("pipe: " + std::string(std::strerror(errno)));
  Captured result;
  pid_t pid = -1;
  try {
    pid = Spawn(argv, fds[1], true);
  } catch (...) {
    close(fds[0]);
    close(fds[1]);
    throw;
  }
  close(fds[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = read(fds[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0) result.out.append(buffer, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  result.exit_code = WaitExitCode(pid);
  return result;
}

bool HaveCommand(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

// The Slurm jobs queued or running ("JOB_TASK" for array tasks), or nullopt without Slurm.
std::optional<std::set<std::string>> LiveSlurmJobs() {
  if (!HaveCommand("squeue")) return std::nullopt;
  const Captured q = RunCaptured({"squeue", "--noheader", "--array", "--format=%i"});
  if (q.exit_code != 0) return std::nullopt;
  std::set<std::string> jobs;
  std::stringstream lines(q.out);
  std::string line;
  while (std::getline(lines, line)) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (!line.empty()) jobs.insert(line);
  }
  return jobs;
}

// The refusals and failures of the current attempt: its log's last "rovernav ..." line after `offset`.
std::string ErrorLineOf(const fs::path& log, std::uintmax_t offset) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  in.seekg(static_cast<std::streamoff>(offset));
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.rfind("rovernav ", 0) == 0) last = line;
  }
  return OneLine(last);
}

// Refuses a submission while any task of the plan's last submission still runs or waits in Slurm.
void RefuseWhileLive(const Plan& plan) {
  if (!fs::exists(TaskListPath(plan))) return;
  const std::vector<Task> previous = ReadTaskList(plan);
  const std::vector<TaskStatus> status = ReadStatus(plan, previous);
  int live = 0;
  for (const TaskStatus& s : status) live += s.state == TaskState::kRunning || s.state == TaskState::kQueued;
  if (live > 0)
    Fail(plan, std::to_string(live) +
                   " task(s) of the last submission still running or queued; nothing submitted "
                   "(rovernav batch --status lists them)");
}

// One run of a task: its state as recorded, where its part of the log starts, its stage process.
struct Attempt {
  StateFile state;
  std::uintmax_t log_offset = 0;
  pid_t child = -1;
};

// Records the task running (this process supervising it), writes the attempt's first line to
// log_fd and starts the stage process with log_fd as its stdout and stderr.
Attempt StartAttempt(const Plan& plan, const std::string& binary, const Task& task, int log_fd) {
  Attempt a;
  StateFile& s = a.state;
  if (const auto previous = ReadStateFile(plan, task)) s = *previous;
  s.task = task.name;
  s.state = "running";
  s.exit_code = 0;
  s.error.clear();
  s.started = UtcNowIso8601();
  s.started_unix = NowUnix();
  s.ended.clear();
  s.ended_unix = 0;
  s.host = HostName();
  s.pid = getpid();
  s.child_pid = 0;
  // The array task this process runs in (a chained task runs in its chain's first task's).
  const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* array_task = std::getenv("SLURM_ARRAY_TASK_ID");
  s.job_id = array_job != nullptr && array_task != nullptr ? std::string(array_job) + "_" + array_task : "";
  ++s.attempts;
  std::error_code ec;
  const fs::path log = LogPath(plan, task.id);
  a.log_offset = fs::exists(log) ? fs::file_size(log, ec) : 0;
  std::string command = "rovernav";
  for (const std::string& arg : task.args) command += " " + arg;
  dprintf(log_fd, "== rovernav batch: task %d (%s), attempt %d, on %s at %s: %s\n", task.id,
          task.name.c_str(), s.attempts, s.host.c_str(), s.started.c_str(), command.c_str());
  // On SQLite a writing stage holds the store's writer lock for its whole run, so tasks on one
  // store take turns: each waits for the lock as long as it takes (docs/batch.md).
  if (!IsUrl(plan.store) && std::getenv("ROVERNAV_STORE_WAIT_S") == nullptr)
    setenv("ROVERNAV_STORE_WAIT_S", "86400", 1);
  std::vector<std::string> argv = {binary};
  argv.insert(argv.end(), task.args.begin(), task.args.end());
  WriteStateFile(plan, task.id, s);
  a.child = Spawn(argv, log_fd, false);
  s.child_pid = a.child;
  WriteStateFile(plan, task.id, s);
  return a;
}

// Records how the attempt ended: its exit code and, when it failed, the error line of its part of the log.
void FinishAttempt(const Plan& plan, const Task& task, Attempt& a, int exit_code, int log_fd) {
  StateFile& s = a.state;
  s.exit_code = exit_code;
  s.ended = UtcNowIso8601();
  s.ended_unix = NowUnix();
  s.state = exit_code == 0 ? "done" : "failed";
  if (exit_code != 0) {
    s.error = ErrorLineOf(LogPath(plan, task.id), a.log_offset);
    if (s.error.empty())
      s.error = exit_code > 128 ? "killed by signal " + std::to_string(exit_code - 128)
                                : "exit code " + std::to_string(exit_code);
    else if (exit_code > 128)
      s.error = "killed by signal " + std::to_string(exit_code - 128) + " after: " + s.error;
  }
  WriteStateFile(plan, task.id, s);
  dprintf(log_fd, "== rovernav batch: task %d %s (exit %d) at %s\n", task.id, s.state.c_str(), exit_code,
          s.ended.c_str());
}

}  // namespace

Plan ReadPlan(const fs::path& file) {
  Plan plan;
  plan.file = fs::absolute(file).lexically_normal();
  plan.state_dir = fs::path(plan.file.string() + ".d");
  if (!fs::is_regular_file(plan.file)) Fail(plan, "no such plan file");
  json j;
  try {
    j = json::parse(ReadFileText(plan.file));
  } catch (const json::parse_error& e) {
    Fail(plan, std::string("not JSON (") + e.what() + ")");
  }
  if (!j.is_object()) Fail(plan, "the plan must be a JSON object");
  CheckKeys(plan, j, {"store", "traverses", "stages", "config"}, "");
  const fs::path folder = plan.file.parent_path();
  if (!j.contains("store") || !j["store"].is_string() || j["store"].get<std::string>().empty())
    Fail(plan, "\"store\" (a store path or URL) is required");
  plan.store = j["store"].get<std::string>();
  if (!IsUrl(plan.store)) plan.store = (folder / plan.store).lexically_normal().string();
  if (j.contains("traverses")) plan.traverses = StringList(plan, j["traverses"], "\"traverses\"");
  if (j.contains("config")) {
    if (!j["config"].is_string()) Fail(plan, "\"config\" must be a file name");
    plan.config = (folder / j["config"].get<std::string>()).lexically_normal().string();
    if (!fs::is_regular_file(plan.config)) Fail(plan, "config file '" + plan.config + "' does not exist");
  }
  if (!j.contains("stages") || !j["stages"].is_array() || j["stages"].empty())
    Fail(plan, "\"stages\" (a non-empty array) is required");
  std::vector<PlanStage> stages;
  std::set<std::string> names;
  for (std::size_t i = 0; i < j["stages"].size(); ++i) {
    const json& s = j["stages"][i];
    const std::string where = "stages[" + std::to_string(i) + "]: ";
    if (!s.is_object()) Fail(plan, where + "must be an object");
    CheckKeys(plan, s, {"stage", "name", "per", "after", "args", "sols_per_task", "from"}, where);
    PlanStage stage;
    if (!s.contains("stage") || !s["stage"].is_string()) Fail(plan, where + "\"stage\" is required");
    stage.stage = s["stage"].get<std::string>();
    if (!kStages.contains(stage.stage))
      Fail(plan, where + "unknown stage '" + stage.stage + "' (ingest, vo, map, hazard, roi or localize)");
    if (stage.stage == "ingest") {
      if (!s.contains("from")) Fail(plan, where + "stage 'ingest' needs \"from\", its traverse folders");
      for (const std::string& dir : StringList(plan, s["from"], where + "\"from\""))
        stage.from.push_back((folder / dir).lexically_normal().string());
      if (stage.from.empty()) Fail(plan, where + "\"from\" names no traverse folder");
    } else if (s.contains("from")) {
      Fail(plan, where + "\"from\" is for stage 'ingest'");
    }
    stage.name = stage.stage;
    if (s.contains("name")) {
      if (!s["name"].is_string()) Fail(plan, where + "\"name\" must be a string");
      stage.name = s["name"].get<std::string>();
    }
    if (!names.insert(stage.name).second)
      Fail(plan, where + "a second stage named '" + stage.name + "' (give each a \"name\")");
    if (s.contains("per")) {
      if (!s["per"].is_string()) Fail(plan, where + "\"per\" must be \"sol\" or \"traverse\"");
      stage.per = s["per"].get<std::string>();
    }
    if (stage.per != "sol" && stage.per != "traverse")
      Fail(plan, where + "\"per\" must be \"sol\" or \"traverse\"");
    if (stage.per == "sol" && !kPerSolStages.contains(stage.stage))
      Fail(plan,
           where + "stage '" + stage.stage + "' runs per traverse only (\"per\": \"sol\" is for ingest, vo and map)");
    if (s.contains("sols_per_task")) {
      if (!s["sols_per_task"].is_number_integer() || s["sols_per_task"].get<long long>() < 1 ||
          s["sols_per_task"].get<long long>() > 100000)
        Fail(plan, where + "\"sols_per_task\" must be a whole number from 1 to 100000");
      if (stage.per != "sol") Fail(plan, where + "\"sols_per_task\" needs \"per\": \"sol\"");
      stage.sols_per_task = s["sols_per_task"].get<int>();
    }
    if (s.contains("after")) stage.after = StringList(plan, s["after"], where + "\"after\"");
    if (s.contains("args")) stage.args = StringList(plan, s["args"], where + "\"args\"");
    for (const std::string& a : stage.args) {
      const std::string flag = a.substr(0, a.find('='));
      if (kReservedArgs.contains(flag))
        Fail(plan, where + "\"args\" cannot set " + flag + " (batch sets it; see docs/batch.md)");
    }
    stages.push_back(stage);
  }
  plan.stages = OrderStages(plan, stages);
  return plan;
}

namespace {

// The stage's --rig among its arguments (empty: the traverse's primary rig).
std::string RigArgument(const PlanStage& stage) {
  std::string rig_name;
  for (std::size_t i = 0; i < stage.args.size(); ++i) {
    if (stage.args[i] == "--rig" && i + 1 < stage.args.size()) rig_name = stage.args[i + 1];
    if (stage.args[i].rfind("--rig=", 0) == 0) rig_name = stage.args[i].substr(6);
  }
  return rig_name;
}

// Consecutive sols, sols_per_task to a task: no other sol of the set lies inside a range.
std::vector<std::optional<SolRange>> GroupSols(const std::set<int>& distinct, int sols_per_task) {
  std::vector<std::optional<SolRange>> sols;
  int in_task = 0;
  for (int sol : distinct) {
    if (in_task == 0) sols.push_back(SolRange{sol, sol});
    sols.back()->last = sol;
    in_task = (in_task + 1) % sols_per_task;
  }
  return sols;
}

// A traverse the plan runs over: stored, to be ingested by the plan, or both.
struct PlanTraverse {
  std::string name;
  std::optional<store::TraverseRecord> stored;
  const io::TraverseManifest* manifest = nullptr;  // the ingest stage's, when it ingests it
  std::string folder;                               // of that manifest
};

}  // namespace

std::vector<Task> ExpandPlan(const Plan& plan) {
  // The ingest stages' manifests first: a bad one fails the plan before the store is touched.
  std::vector<io::TraverseManifest> manifests;
  std::vector<std::string> manifest_folders;
  for (const PlanStage& stage : plan.stages) {
    for (const std::string& folder : stage.from) {
      try {
        manifests.push_back(io::ReadTraverseManifest(folder));
      } catch (const Error& e) {
        Fail(plan, "stage '" + stage.name + "': " + e.what());
      }
      manifest_folders.push_back(folder);
    }
  }
  const bool ingests = !manifests.empty();
  if (!IsUrl(plan.store) && !fs::exists(plan.store) && !ingests)
    Fail(plan, "store '" + plan.store + "' does not exist");
  std::unique_ptr<store::Store> store;
  try {
    // A plan that ingests may start from no store (a missing file, an empty database): made here as
    // its first ingest task would make it. A store that exists is only read, so that --status and a
    // refused re-submission never wait for the tasks writing it.
    if (ingests && !IsUrl(plan.store) && !fs::exists(plan.store)) store::Store create(plan.store);
    try {
      store = std::make_unique<store::Store>(plan.store, store::OpenMode::kReadOnly);
    } catch (const Error&) {
      if (!ingests || !IsUrl(plan.store)) throw;
      { store::Store create(plan.store); }
      store = std::make_unique<store::Store>(plan.store, store::OpenMode::kReadOnly);
    }
  } catch (const Error& e) {
    Fail(plan, std::string("store: ") + e.what());
  }
  std::vector<PlanTraverse> traverses;
  auto find = [&](const std::string& name) -> PlanTraverse* {
    for (PlanTraverse& t : traverses)
      if (t.name == name) return &t;
    return nullptr;
  };
  for (const store::TraverseRecord& t : store->ListTraverses()) traverses.push_back({t.name, t, nullptr, ""});
  for (std::size_t i = 0; i < manifests.size(); ++i) {
    PlanTraverse* known = find(manifests[i].name);
    if (known == nullptr) {
      traverses.push_back({manifests[i].name, std::nullopt, nullptr, ""});
      known = &traverses.back();
    }
    if (known->manifest != nullptr)
      Fail(plan, "traverse '" + known->name + "' is ingested from two folders (" + known->folder + ", " +
                     manifest_folders[i] + ")");
    known->manifest = &manifests[i];
    known->folder = manifest_folders[i];
  }
  if (!plan.traverses.empty()) {
    std::vector<PlanTraverse> chosen;
    for (const std::string& name : plan.traverses) {
      const PlanTraverse* t = find(name);
      if (t == nullptr) Fail(plan, "traverse '" + name + "' is not in store '" + plan.store + "'");
      chosen.push_back(*t);
    }
    traverses = chosen;
  }
  if (traverses.empty()) Fail(plan, "store '" + plan.store + "' has no traverse");

  std::vector<Task> tasks;
  std::map<std::string, std::vector<int>> tasks_of_stage;
  for (const PlanStage& stage : plan.stages) {
    const bool ingest = stage.stage == "ingest";
    for (const PlanTraverse& traverse : traverses) {
      // ingest runs over the traverses of its own folders.
      if (ingest && (traverse.manifest == nullptr ||
                     std::find(stage.from.begin(), stage.from.end(), traverse.folder) == stage.from.end()))
        continue;
      std::vector<std::optional<SolRange>> sols = {std::nullopt};
      if (stage.per == "sol") {
        // The sols of the rig the stage runs on (its --rig, else the traverse's primary rig), stored
        // or in the manifest the plan ingests; ingest's: of every rig of its manifest.
        const std::string rig_name = RigArgument(stage);
        std::set<int> distinct;
        if (traverse.stored && !ingest) {
          store::RigRecord rig;
          try {
            rig = store->ResolveRig(*traverse.stored, rig_name);
          } catch (const Error& e) {
            if (traverse.manifest == nullptr) Fail(plan, std::string("stage '") + stage.name + "': " + e.what());
          }
          if (rig.id.value != 0)
            for (const store::FrameInfo& f : store->ListFrames(traverse.stored->id, rig.id)) distinct.insert(f.sol);
        }
        if (traverse.manifest != nullptr) {
          const std::string rig = rig_name.empty() ? traverse.manifest->primary_rig : rig_name;
          if (!ingest && traverse.manifest->FindRig(rig) == nullptr)
            Fail(plan, "stage '" + stage.name + "': traverse '" + traverse.name + "' has no rig '" + rig + "'");
          for (const io::ManifestFrame& f : traverse.manifest->frames)
            if (ingest || f.rig == rig) distinct.insert(f.sol);
        }
        sols = GroupSols(distinct, stage.sols_per_task);
      }
      for (const std::optional<SolRange>& sol : sols) {
        Task task;
        task.id = static_cast<int>(tasks.size());
        task.stage = stage.name;
        task.traverse = traverse.name;
        task.sol = sol;
        task.name = stage.name + " traverse " + traverse.name + (sol ? " " + sol->Describe() : "");
        for (const std::string& before : stage.after) {
          for (int id : tasks_of_stage[before]) {
            const Task& t = tasks[static_cast<std::size_t>(id)];
            if (t.traverse == task.traverse && (!t.sol || !task.sol || t.sol->Overlaps(*task.sol)))
              task.after.push_back(id);
          }
        }
        if (ingest) {
          task.args = {"--store", plan.store, "ingest", traverse.folder};
          if (sol) task.args.insert(task.args.end(), {"--sol", sol->ToString()});
        } else {
          task.args = {"--store", plan.store, stage.stage, "--traverse", traverse.name};
          if (sol) task.args.insert(task.args.end(), {"--sol", sol->ToString()});
          if (!plan.config.empty()) task.args.insert(task.args.end(), {"--config", plan.config});
        }
        task.args.insert(task.args.end(), stage.args.begin(), stage.args.end());
        tasks_of_stage[stage.name].push_back(task.id);
        tasks.push_back(task);
      }
    }
  }
  return tasks;
}

const char* ToString(TaskState state) {
  switch (state) {
    case TaskState::kToDo:
      return "to do";
    case TaskState::kQueued:
      return "queued";
    case TaskState::kRunning:
      return "running";
    case TaskState::kDone:
      return "done";
    case TaskState::kFailed:
      return "failed";
  }
  return "?";
}

std::vector<TaskStatus> ReadStatus(const Plan& plan, const std::vector<Task>& tasks) {
  std::vector<TaskStatus> out(tasks.size());
  std::optional<std::optional<std::set<std::string>>> slurm_jobs;  // asked once, when needed
  const std::string host = HostName();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::optional<StateFile> s = ReadStateFile(plan, tasks[i]);
    TaskStatus& status = out[i];
    if (!s) continue;
    status.exit_code = s->exit_code;
    status.error = s->error;
    status.started = s->started;
    status.ended = s->ended;
    status.host = s->host;
    status.job_id = s->job_id;
    status.attempts = s->attempts;
    if (s->ended_unix > 0 && s->started_unix > 0) status.seconds = s->ended_unix - s->started_unix;
    if (s->state == "done") {
      status.state = TaskState::kDone;
    } else if (s->state == "failed") {
      status.state = TaskState::kFailed;
    } else if (s->state == "running" || s->state == "queued") {
      // Is it still alive? A Slurm task: its job in squeue; a local one: its process on this host.
      std::optional<bool> live;
      if (!s->job_id.empty()) {
        if (!slurm_jobs) slurm_jobs = LiveSlurmJobs();
        if (*slurm_jobs) live = (*slurm_jobs)->contains(s->job_id);
      }
      if (!live && s->state == "running" && s->host == host && s->pid > 0)
        live = kill(static_cast<pid_t>(s->pid), 0) == 0;
      const bool alive = live.value_or(true);  // unknown (no Slurm here): as recorded
      if (alive) {
        status.state = s->state == "running" ? TaskState::kRunning : TaskState::kQueued;
      } else if (s->state == "running") {
        status.state = TaskState::kFailed;
        status.error = "ended without a result (its process or job is gone: killed?)";
      } else {
        status.state = TaskState::kToDo;  // a queued job that never ran (cancelled, or a dependency failed)
        status.error = "job " + s->job_id + " left the queue without running";
      }
    }
  }
  return out;
}

std::string FormatStatus(const Plan& plan, const std::vector<Task>& tasks,
                         const std::vector<TaskStatus>& status) {
  std::map<TaskState, int> count;
  for (const TaskStatus& s : status) ++count[s.state];
  char line[1024];
  std::snprintf(line, sizeof line, "%s: %zu tasks: %d done, %d running, %d queued, %d failed, %d to do\n",
                plan.file.c_str(), tasks.size(), count[TaskState::kDone], count[TaskState::kRunning],
                count[TaskState::kQueued], count[TaskState::kFailed], count[TaskState::kToDo]);
  std::string out = line;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskStatus& s = status[i];
    std::string detail;
    if (s.state == TaskState::kDone || s.state == TaskState::kFailed) {
      char seconds[64];
      std::snprintf(seconds, sizeof seconds, "%.1f s", s.seconds);
      detail = std::string(seconds) + ", " + s.host;
    } else if (s.state == TaskState::kRunning) {
      detail = "since " + s.started + ", " + s.host;
    }
    if (!s.job_id.empty()) detail += (detail.empty() ? "" : ", ") + std::string("job ") + s.job_id;
    if (s.attempts > 1) detail += ", attempt " + std::to_string(s.attempts);
    std::snprintf(line, sizeof line, "  %3d %-8s %s%s%s\n", tasks[i].id, ToString(s.state),
                  tasks[i].name.c_str(), detail.empty() ? "" : (" (" + detail + ")").c_str(), "");
    out += line;
    if (s.state == TaskState::kFailed || (s.state == TaskState::kToDo && !s.error.empty())) {
      out += "      " + (s.state == TaskState::kFailed ? "exit " + std::to_string(s.exit_code) + ": " : "") +
             s.error + "\n      log: " + LogPath(plan, tasks[i].id).string() + "\n";
    }
  }
  return out;
}

SubmitSummary RunLocal(const Plan& plan, const std::string& binary, int processes) {
  if (processes < 1) Fail(plan, "--local needs at least 1 process");
  std::vector<Task> tasks = ExpandPlan(plan);
  RefuseWhileLive(plan);
  WriteTaskList(plan, tasks);
  std::vector<TaskStatus> status = ReadStatus(plan, tasks);
  SubmitSummary summary;
  summary.tasks = static_cast<int>(tasks.size());
  std::vector<TaskState> state(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i)
    state[i] = status[i].state == TaskState::kDone ? TaskState::kDone : TaskState::kToDo;
  struct Running {
    int task_id = 0;
    int log_fd = -1;
    Attempt attempt;
  };
  std::map<pid_t, Running> running;  // by the stage process's pid
  auto ready = [&](const Task& t) {
    return std::all_of(t.after.begin(), t.after.end(),
                       [&](int id) { return state[static_cast<std::size_t>(id)] == TaskState::kDone; });
  };
  auto blocked = [&](const Task& t) {
    return std::any_of(t.after.begin(), t.after.end(),
                       [&](int id) { return state[static_cast<std::size_t>(id)] == TaskState::kFailed; });
  };
  while (true) {
    for (Task& t : tasks) {
      const std::size_t i = static_cast<std::size_t>(t.id);
      if (state[i] != TaskState::kToDo) continue;
      if (blocked(t)) {
        state[i] = TaskState::kFailed;
        std::printf("task %d %s: not run (a task it waits for failed)\n", t.id, t.name.c_str());
        continue;
      }
      if (static_cast<int>(running.size()) >= processes || !ready(t)) continue;
      const int fd = OpenLog(plan, t.id);
      Attempt attempt = StartAttempt(plan, binary, t, fd);
      running[attempt.child] = {t.id, fd, attempt};
      state[i] = TaskState::kRunning;
      ++summary.submitted;
    }
    if (running.empty()) break;
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Running finished = it->second;
    running.erase(it);
    const Task& t = tasks[static_cast<std::size_t>(finished.task_id)];
    const int exit_code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    FinishAttempt(plan, t, finished.attempt, exit_code, finished.log_fd);
    close(finished.log_fd);
    const StateFile& s = finished.attempt.state;
    state[static_cast<std::size_t>(t.id)] = exit_code == 0 ? TaskState::kDone : TaskState::kFailed;
    if (exit_code == 0) {
      std::printf("task %d %s: done (%.1f s)\n", t.id, t.name.c_str(), s.ended_unix - s.started_unix);
    } else {
      std::printf("task %d %s: failed: %s\n", t.id, t.name.c_str(), s.error.c_str());
    }
    std::fflush(stdout);
  }
  for (TaskState s : state) {
    summary.done += s == TaskState::kDone;
    summary.failed += s == TaskState::kFailed;
  }
  return summary;
}

namespace {

// Marks the tasks to be run in the array task of the one they wait for (Task::chained_after). A
// task is chained when it waits for exactly one task, which is to be run now and waited for by no other
// task, so that running both in one array task delays nothing and saves Slurm a launch (about a
// second each on docs/batch.md's cluster) and the wait for the whole array before it.
void ChainTasks(const std::vector<TaskStatus>& status, std::vector<Task>* tasks) {
  std::map<int, int> waiting_for;  // task -> how many tasks wait for it
  for (const Task& t : *tasks)
    for (int before : t.after) ++waiting_for[before];
  for (Task& t : *tasks) {
    if (status[static_cast<std::size_t>(t.id)].state == TaskState::kDone || t.after.size() != 1) continue;
    const int before = t.after.front();
    if (status[static_cast<std::size_t>(before)].state != TaskState::kDone && waiting_for[before] == 1)
      t.chained_after = before;
  }
}

}  // namespace

SubmitSummary SubmitSlurm(const Plan& plan, const std::string& binary) {
  std::vector<Task> tasks = ExpandPlan(plan);
  if (!HaveCommand("sbatch"))
    Fail(plan, "sbatch is not on PATH (Slurm is not installed here; use --local N)");
  RefuseWhileLive(plan);
  const std::vector<TaskStatus> status = ReadStatus(plan, tasks);
  SubmitSummary summary;
  summary.tasks = static_cast<int>(tasks.size());
  for (const TaskStatus& s : status) summary.done += s.state == TaskState::kDone;
  if (summary.done == summary.tasks) return summary;
  ChainTasks(status, &tasks);
  WriteTaskList(plan, tasks);
  std::map<int, std::string> job_of_task;         // this submission's array job per task
  std::map<int, std::string> array_task_of_task;  // ... and the array task ("JOB_INDEX") it runs in
  auto queue = [&](const Task& t, const std::string& job, const std::string& array_task) {
    job_of_task[t.id] = job;
    array_task_of_task[t.id] = array_task;
    StateFile s;
    if (const auto previous = ReadStateFile(plan, t)) s = *previous;
    s.task = t.name;
    s.state = "queued";
    s.job_id = array_task;
    s.pid = 0;
    WriteStateFile(plan, t.id, s);
    ++summary.submitted;
  };
  for (const PlanStage& stage : plan.stages) {
    std::vector<int> ids;
    std::set<std::string> dependencies;
    for (const Task& t : tasks) {
      if (t.stage != stage.name || status[static_cast<std::size_t>(t.id)].state == TaskState::kDone) continue;
      if (t.chained_after >= 0) {  // runs in the array task of the task before it (an earlier stage)
        queue(t, job_of_task.at(t.chained_after), array_task_of_task.at(t.chained_after));
        continue;
      }
      ids.push_back(t.id);
      for (int before : t.after)
        if (job_of_task.contains(before)) dependencies.insert(job_of_task[before]);
    }
    if (ids.empty()) continue;
    std::string array;
    for (int id : ids) array += (array.empty() ? "" : ",") + std::to_string(id);
    std::vector<std::string> argv = {"sbatch",
                                     "--parsable",
                                     "--job-name=rovernav-" + stage.name,
                                     "--array=" + array,
                                     "--output=" + (plan.state_dir / "logs" / "%a.log").string(),
                                     "--open-mode=append"};
    if (!dependencies.empty()) {
      std::string after = "--dependency=afterok";
      for (const std::string& job : dependencies) after += ":" + job;
      argv.push_back(after);
      argv.push_back("--kill-on-invalid-dep=yes");
    }
    argv.push_back("--wrap=exec " + ShellQuoted(binary) + " batch " + ShellQuoted(plan.file.string()) +
                   " --run-task \"$SLURM_ARRAY_TASK_ID\"");
    const Captured submitted = RunCaptured(argv);
    std::string job = OneLine(submitted.out);
    job = job.substr(0, job.find(';'));  // --parsable: "JOBID" or "JOBID;CLUSTER"
    if (submitted.exit_code != 0 || job.empty() || !std::all_of(job.begin(), job.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        }))
      Fail(plan, "sbatch failed for stage '" + stage.name + "' (exit " + std::to_string(submitted.exit_code) +
                     "): " + OneLine(submitted.out));
    summary.job_ids.push_back(job);
    for (int id : ids) queue(tasks[static_cast<std::size_t>(id)], job, job + "_" + std::to_string(id));
  }
  return summary;
}

int RunTask(const Plan& plan, const std::string& binary, int task_id) {
  const std::vector<Task> tasks = ReadTaskList(plan);
  if (task_id < 0 || task_id >= static_cast<int>(tasks.size()))
    Fail(plan, "no task " + std::to_string(task_id) + " (the last submission has " +
                   std::to_string(tasks.size()) + " tasks)");
  const Task& task = tasks[static_cast<std::size_t>(task_id)];
  std::fflush(stdout);
  Attempt attempt = StartAttempt(plan, binary, task, STDOUT_FILENO);
  int exit_code = WaitExitCode(attempt.child);
  FinishAttempt(plan, task, attempt, exit_code, STDOUT_FILENO);
  // The tasks SubmitSlurm chained after this one, each into its own log.
  for (int previous = task_id; exit_code == 0;) {
    const auto next =
        std::find_if(tasks.begin(), tasks.end(), [&](const Task& t) { return t.chained_after == previous; });
    if (next == tasks.end()) break;
    const int fd = OpenLog(plan, next->id);
    dprintf(STDOUT_FILENO, "== rovernav batch: task %d (%s) runs next in this array task; its log: %s\n",
            next->id, next->name.c_str(), LogPath(plan, next->id).c_str());
    Attempt chained = StartAttempt(plan, binary, *next, fd);
    exit_code = WaitExitCode(chained.child);
    FinishAttempt(plan, *next, chained, exit_code, fd);
    close(fd);
    previous = next->id;
  }
  return exit_code;
}

}  // namespace rovernav::pipeline::batch
