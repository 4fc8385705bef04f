#include "common/slurm_cluster.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace rovernav::testing {
namespace fs = std::filesystem;

namespace {

// The program's path on PATH or in /usr/sbin (where Debian puts the daemons), or empty.
std::string FindProgram(const std::string& name) {
  std::string dirs = std::getenv("PATH") ? std::getenv("PATH") : "";
  dirs += ":/usr/sbin:/sbin";
  std::stringstream in(dirs);
  std::string dir;
  while (std::getline(in, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / name).c_str(), X_OK) == 0)
      return (fs::path(dir) / name).string();
  }
  return "";
}

pid_t SpawnLogged(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// 'PROGRAM' ARGS, the program found by FindProgram. Built by append: GCC 12 -O2 warns (-Wrestrict)
// on "'" + std::string&& here.
std::string ShellCommand(const std::string& program, const std::string& args) {
  std::string command = "'";
  command += FindProgram(program);
  command += "' ";
  command += args;
  return command;
}

std::string Output(const std::string& command) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  pclose(pipe);
  return out;
}

std::string ShortHostName() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  std::string host = name;
  return host.substr(0, host.find('.'));
}

long MemoryMb() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  long kb = 0;
  while (in >> key >> kb) {
    if (key == "MemTotal:") return kb / 1024;
    in.ignore(256, '\n');
  }
  return 1024;
}

void Stop(pid_t& pid) {
  if (pid <= 0) return;
  kill(pid, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid, nullptr, WNOHANG) == pid) {
      pid = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  pid = -1;
}

}  // namespace

std::string SlurmCluster::Missing() {
  std::string missing;
  for (const char* program : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"}) {
    if (FindProgram(program).empty()) missing += std::string(missing.empty() ? "" : ", ") + program;
  }
  return missing.empty()
             ? ""
             : "Slurm is not installed (missing: " + missing + "; Debian packages slurm-wlm and munge)";
}

SlurmCluster::SlurmCluster(const fs::path& dir) : dir_(dir), conf_(dir / "slurm.conf") {
  fs::create_directories(dir_ / "state");
  fs::create_directories(dir_ / "spool");
  // A key of our own, so that the cluster needs nothing of the machine's munge setup.
  {
    std::ifstream random("/dev/urandom", std::ios::binary);
    std::string key(1024, '\0');
    random.read(key.data(), static_cast<std::streamsize>(key.size()));
    std::ofstream(dir_ / "munge.key", std::ios::binary) << key;
    fs::permissions(dir_ / "munge.key", fs::perms::owner_read | fs::perms::owner_write);
  }
  const fs::path socket = dir_ / "munge.sock";
  munged_ = SpawnLogged(
      {FindProgram("munged"), "--foreground", "--force", "--socket=" + socket.string(),
       "--key-file=" + (dir_ / "munge.key").string(), "--pid-file=" + (dir_ / "munged.pid").string(),
       "--log-file=" + (dir_ / "munged.log").string(), "--seed-file=" + (dir_ / "munge.seed").string()},
      dir_ / "munged.out");
  for (int i = 0; i < 100 && !fs::exists(socket); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (!fs::exists(socket)) {
    error_ = "munged did not start (" + (dir_ / "munged.out").string() + ")";
    return;
  }
  // Ports of this process's own, so that concurrent test processes each get their cluster.
  const int port = 20000 + static_cast<int>(getpid() % 10000) * 2;
  const std::string host = ShortHostName();
  std::ofstream conf(conf_);
  conf << "ClusterName=rovernavtest\n"
       << "SlurmctldHost=" << host << "\n"
       << "SlurmctldPort=" << port << "\nSlurmdPort=" << port + 1 << "\n"
       << "SlurmUser=root\nSlurmdUser=root\n"
       << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << socket.string() << "\n"
       << "StateSaveLocation=" << (dir_ / "state").string() << "\n"
       << "SlurmdSpoolDir=" << (dir_ / "spool").string() << "\n"
       << "SlurmctldPidFile=" << (dir_ / "slurmctld.pid").string() << "\n"
       << "SlurmdPidFile=" << (dir_ / "slurmd.pid").string() << "\n"
       << "SlurmctldLogFile=" << (dir_ / "slurmctld.log").string() << "\n"
       << "SlurmdLogFile=" << (dir_ / "slurmd.log").string() << "\n"
       << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
       << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
       << "SchedulerType=sched/builtin\nJobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/"
          "none\n"
       << "MpiDefault=none\nReturnToService=2\nMinJobAge=600\n"
       << "NodeName=" << host << " NodeAddr=127.0.0.1 CPUs=2 RealMemory=" << MemoryMb() * 9 / 10
       << " State=UNKNOWN\n"
       << "PartitionName=test Nodes=" << host << " Default=YES MaxTime=INFINITE State=UP\n";
  conf.close();
  setenv("SLURM_CONF", conf_.c_str(), 1);
  slurmctld_ =
      SpawnLogged({FindProgram("slurmctld"), "-D", "-i", "-f", conf_.string()}, dir_ / "slurmctld.out");
  slurmd_ = SpawnLogged({FindProgram("slurmd"), "-D", "-f", conf_.string()}, dir_ / "slurmd.out");
  const std::string sinfo = ShellCommand("sinfo", "--noheader --format=%T");
  std::string state;
  for (int i = 0; i < 240; ++i) {
    state = Output(sinfo);
    if (state.rfind("idle", 0) == 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  error_ = "the Slurm node is not idle after 60 s (sinfo: " + state + "; logs in " + dir_.string() + ")";
}

bool SlurmCluster::WaitForEmptyQueue(double timeout_s) const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  const std::string squeue = ShellCommand("squeue", "--noheader --format=%i");
  while (std::chrono::steady_clock::now() < end) {
    const std::string out = Output(squeue);
    if (out.find_first_not_of(" \n") == std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

SlurmCluster::~SlurmCluster() {
  Stop(slurmd_);
  Stop(slurmctld_);
  Stop(munged_);
  unsetenv("SLURM_CONF");
}

}  // namespace rovernav::testing
