#include "rodpull/sweep/runner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"

namespace rodpull::sweep {
namespace fs = std::filesystem;

std::string run_dir(const std::string& dir, const std::string& run) { return (fs::path(dir) / "runs" / run).string(); }
std::string bed_dir(const std::string& dir, const std::string& bed) { return (fs::path(dir) / "beds" / bed).string(); }
std::string scenario_file(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / "scenarios" / (name + ".toml")).string();
}
// result.json is written only when the withdrawal is complete; run.json (written at the start
// of a run and again at its end) marks a directory rodpull itself made.
bool run_finished(const std::string& dir, const std::string& run) {
  const fs::path d = run_dir(dir, run);
  return fs::exists(d / "result.json") && fs::exists(d / "run.json");
}
bool bed_finished(const std::string& dir, const std::string& bed) {
  const fs::path d = bed_dir(dir, bed);
  return fs::exists(d / "bed.h5") && fs::exists(d / "run.json");
}

namespace {

std::atomic<int> g_signal{0};
void on_sweep_signal(int sig) { g_signal = sig; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An incomplete directory is kept under a new name, never deleted, and the work starts again.
void set_aside(const fs::path& d) {
  if (!fs::exists(d)) return;
  std::string stamp = io::utc_now();
  for (char& c : stamp)
    if (c == ':') c = '-';
  fs::path to = d;
  to += ".interrupted-" + stamp;
  for (int k = 1; fs::exists(to); ++k) {
    to = d;
    to += fmt::format(".interrupted-{}-{}", stamp, k);
  }
  fs::rename(d, to);
  fmt::print(stderr, "sweep: {} was incomplete; kept as {}\n", d.string(), to.filename().string());
}

struct Task {
  std::string name;
  std::vector<std::string> argv;
  std::string log;
  int depends_on = -1;  ///< index of the bed task, -1 none
  pid_t pid = 0;
  enum class State { waiting, running, done, failed } state = State::waiting;
};

pid_t spawn(const Task& t) {
  std::vector<char*> argv;
  for (const std::string& a : t.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw RunError(fmt::format("sweep: cannot start {}: {}", t.argv[0], std::strerror(errno)));
  if (pid == 0) {
    // A run must not outlive a killed sweep: a resumed sweep would find it still writing.
    // SIGTERM makes it write a checkpoint and stop.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    const int log = open(t.log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    const int null = open("/dev/null", O_RDONLY);
    if (log < 0 || null < 0) _exit(127);
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    dup2(null, STDIN_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

}  // namespace

void write_scenarios(const Plan& plan, const std::string& dir) {
  fs::create_directories(fs::path(dir) / "scenarios");
  auto put = [&](const std::string& name, const std::string& toml) {
    const std::string path = scenario_file(dir, name);
    if (fs::exists(path) && slurp(path) == toml) return;
    io::write_file_atomic(path, toml);
  };
  for (const PlannedRun& r : plan.runs) put(r.name, r.scenario_toml);
  for (const SharedBed& b : plan.beds) put(b.name, b.scenario_toml);
}

namespace {

/// One sweep at a time per directory: an exclusive lock on DIR/.sweep.lock, held until the
/// returned descriptor is closed (waiting for an earlier sweep's runs to stop first).
int lock_sweep_dir(const RunnerOptions& o) {
  // The runs inherit the descriptor, so the lock also lasts while runs of a killed sweep are
  // still stopping.
  const std::string lock_path = (fs::path(o.dir) / ".sweep.lock").string();
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0) throw RunError(fmt::format("{}: cannot open: {}", lock_path, std::strerror(errno)));
  if (flock(lock, LOCK_EX | LOCK_NB) != 0) {
    fmt::print(stderr, "sweep: waiting for the processes of an earlier sweep of {} to end\n", o.dir);
    if (flock(lock, LOCK_EX) != 0) throw RunError(fmt::format("{}: cannot lock: {}", lock_path, std::strerror(errno)));
  }
  return lock;
}

/// The tasks still to do: the shared beds that a run still needs, then each run not finished
/// (resumed where it was interrupted, else started anew, after its bed).
std::vector<Task> plan_tasks(const Plan& plan, const RunnerOptions& o, const std::string& exe, RunnerResult& result) {
  const std::string threads = std::to_string(o.threads);
  fs::create_directories(fs::path(o.dir) / "runs");
  fs::create_directories(fs::path(o.dir) / "beds");
  fs::create_directories(fs::path(o.dir) / "logs");
  auto log_of = [&](const std::string& name) { return (fs::path(o.dir) / "logs" / (name + ".log")).string(); };

  std::vector<Task> tasks;
  std::map<std::string, int> bed_task;
  for (const SharedBed& b : plan.beds) {
    if (bed_finished(o.dir, b.name)) continue;
    bool needed = false;
    for (const std::string& r : b.runs) needed = needed || !run_finished(o.dir, r);
    if (!needed) continue;
    set_aside(bed_dir(o.dir, b.name));
    bed_task[b.name] = static_cast<int>(tasks.size());
    tasks.push_back(
        {b.name,
         {exe, "prepare", scenario_file(o.dir, b.name), "--out", bed_dir(o.dir, b.name), "--threads", threads},
         log_of(b.name)});
  }
  for (const PlannedRun& r : plan.runs) {
    if (run_finished(o.dir, r.name)) {
      ++result.finished;
      ++result.skipped;
      continue;
    }
    Task t{r.name, {}, log_of(r.name)};
    const fs::path d = run_dir(o.dir, r.name);
    // A run killed after it started (run.json says how) continues from its last checkpoint,
    // giving the same results as an uninterrupted run; anything else starts again.
    if (fs::exists(d / "run.json") && fs::exists(d / "scenario.toml")) {
      t.argv = {exe, "resume", d.string(), "--threads", threads};
      fmt::print(stderr, "sweep: {} was interrupted; it will be resumed\n", r.name);
      tasks.push_back(std::move(t));
      continue;
    }
    set_aside(d);
    if (r.bed.empty()) {
      t.argv = {exe, "run", scenario_file(o.dir, r.name), "--out", run_dir(o.dir, r.name), "--threads", threads};
    } else {
      t.argv = {exe,
                "pull",
                scenario_file(o.dir, r.name),
                "--bed",
                (fs::path(bed_dir(o.dir, r.bed)) / "bed.h5").string(),
                "--out",
                run_dir(o.dir, r.name),
                "--threads",
                threads};
      auto it = bed_task.find(r.bed);
      if (it != bed_task.end()) t.depends_on = it->second;
    }
    tasks.push_back(std::move(t));
  }
  return tasks;
}

/// Runs the tasks, o.jobs at a time, each after the task it depends on; a signal stops them all.
void execute_tasks(std::vector<Task>& tasks, const RunnerOptions& o, RunnerResult& result) {
  g_signal = 0;
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_sweep_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  auto restore = [&] {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  };

  int running = 0;
  std::size_t settled = 0;
  while (settled < tasks.size()) {
    if (g_signal != 0) {
      for (Task& t : tasks)
        if (t.state == Task::State::running) kill(t.pid, SIGTERM);
      for (Task& t : tasks)
        if (t.state == Task::State::running) waitpid(t.pid, nullptr, 0);
      restore();
      throw RunError(
          fmt::format("sweep interrupted by signal {}; finished runs are kept. Run the same command "
                      "again to continue",
                      static_cast<int>(g_signal)));
    }
    for (Task& t : tasks) {
      if (running >= o.jobs) break;
      if (t.state != Task::State::waiting) continue;
      if (t.depends_on >= 0) {
        const Task& dep = tasks[static_cast<std::size_t>(t.depends_on)];
        if (dep.state == Task::State::failed) {
          t.state = Task::State::failed;
          ++settled;
          ++result.failed;
          fmt::print(stderr, "sweep: {} not run: its bed {} failed\n", t.name, dep.name);
          continue;
        }
        if (dep.state != Task::State::done) continue;
      }
      t.pid = spawn(t);
      t.state = Task::State::running;
      ++running;
      fmt::print(stderr, "sweep: started {} ({} running, {}/{} settled) log {}\n", t.name, running, settled,
                 tasks.size(), t.log);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    for (Task& t : tasks) {
      if (t.pid != pid || t.state != Task::State::running) continue;
      --running;
      ++settled;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      t.state = ok ? Task::State::done : Task::State::failed;
      const bool is_bed = t.name.rfind("bed-", 0) == 0;
      if (ok && !is_bed) ++result.finished;
      if (!ok) {
        if (!is_bed) ++result.failed;
        fmt::print(stderr, "sweep: {} failed ({}); see {}\n", t.name,
                   WIFEXITED(status) ? fmt::format("exit code {}", WEXITSTATUS(status))
                                     : fmt::format("signal {}", WTERMSIG(status)),
                   t.log);
      } else {
        fmt::print(stderr, "sweep: finished {}\n", t.name);
      }
    }
  }
  restore();
}

}  // namespace

RunnerResult run_plan(const Plan& plan, const RunnerOptions& o) {
  const std::string exe = o.rodpull.empty() ? self_exe() : o.rodpull;
  struct Unlock {
    int fd;
    ~Unlock() { close(fd); }
  } unlock{lock_sweep_dir(o)};
  write_scenarios(plan, o.dir);
  RunnerResult result;
  std::vector<Task> tasks = plan_tasks(plan, o, exe, result);
  fmt::print(stderr, "sweep: {} runs, {} already finished, {} tasks to do, {} at once, {} thread(s) each\n",
             plan.runs.size(), result.skipped, tasks.size(), o.jobs, o.threads);

  execute_tasks(tasks, o, result);
  return result;
}

std::string slurm_script(const Plan& plan, const std::string& dir_in, int threads, const std::string& rodpull,
                         const SlurmLimits& limits) {
  const std::string dir = fs::absolute(dir_in).lexically_normal().string();
  std::string s;
  s += "#!/bin/bash\n";
  s += fmt::format("# rodpull sweep of {} as a Slurm job array: one task per run directory.\n", plan.sweep_file);
  s += "# Submit: sbatch sweep.slurm   Collect: rodpull sweep --collect " + dir + "\n";
  s += "# Tasks that share a prepared bed prepare it once, under flock(1); a finished run is skipped.\n";
  s += fmt::format(
      "# {} s before the time limit Slurm sends SIGTERM: the run writes a checkpoint and stops, and the\n"
      "# task requeues itself; the requeued task (or the array submitted again) resumes the run.\n",
      limits.signal_before_s);
  s += "#SBATCH --job-name=rodpull-sweep\n";
  s += fmt::format("#SBATCH --array=0-{}\n", plan.runs.size() - 1);
  s += fmt::format("#SBATCH --cpus-per-task={}\n", threads);
  s += fmt::format("#SBATCH --time={}\n", limits.time);
  s += fmt::format("#SBATCH --signal=B:TERM@{}\n", limits.signal_before_s);
  s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
  s += fmt::format("#SBATCH --output={}/logs/slurm-%A_%a.out\n", dir);
  s += "set -euo pipefail\n";
  s += fmt::format("RODPULL=\"${{RODPULL:-{}}}\"\n", rodpull);
  s += fmt::format("cd '{}'\n", dir);
  s += fmt::format("export OMP_NUM_THREADS={}\n", threads);
  s += "mkdir -p runs beds logs\n";
  s += "aside() { if [ -e \"$1\" ]; then mv \"$1\" \"$1.interrupted-$(date -u +%Y-%m-%dT%H-%M-%SZ)\"; fi; }\n";
  // The signal reaches this shell (B:); rodpull runs as its child so that the shell can pass
  // the signal on, wait for the checkpoint and requeue the task.
  s += "child=\n";
  s += "on_term() {\n";
  s += "  if [ -n \"$child\" ]; then kill -TERM \"$child\" 2>/dev/null || true; wait \"$child\" || true; fi\n";
  s += "  if [ -n \"${SLURM_JOB_ID:-}\" ] && command -v scontrol >/dev/null 2>&1; then\n";
  s += "    scontrol requeue \"${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" || true\n";
  s += "  fi\n";
  s += "  exit 143\n";
  s += "}\n";
  s += "trap on_term TERM\n";
  s += "run_child() { \"$@\" & child=$!; local rc=0; wait \"$child\" || rc=$?; child=; return \"$rc\"; }\n";
  s += "case \"${SLURM_ARRAY_TASK_ID:?run this script with sbatch}\" in\n";
  for (std::size_t i = 0; i < plan.runs.size(); ++i)
    s += fmt::format("  {}) run={}; bed={} ;;\n", i, plan.runs[i].name,
                     plan.runs[i].bed.empty() ? "''" : plan.runs[i].bed);
  s += "  *) echo \"no run for task $SLURM_ARRAY_TASK_ID\" >&2; exit 1 ;;\n";
  s += "esac\n";
  s += "if [ -f \"runs/$run/result.json\" ] && [ -f \"runs/$run/run.json\" ]; then exit 0; fi\n";
  s += "# Begun before (it has its run.json): continue it.\n";
  s += "if [ -f \"runs/$run/run.json\" ]; then\n";
  s += fmt::format("  run_child \"$RODPULL\" resume \"runs/$run\" --threads {}\n", threads);
  s += "  exit 0\n";
  s += "fi\n";
  s += "aside \"runs/$run\"\n";
  s += "if [ -z \"$bed\" ]; then\n";
  s += fmt::format("  run_child \"$RODPULL\" run \"scenarios/$run.toml\" --out \"runs/$run\" --threads {}\n", threads);
  s += "  exit 0\n";
  s += "fi\n";
  // The lock in this shell, not a subshell: a signal during the preparation reaches its rodpull
  // too (an interrupted preparation keeps nothing; the requeued task prepares the bed again).
  s += "exec 9>\"beds/$bed.lock\"\n";
  s += "flock 9\n";
  s += "if ! { [ -f \"beds/$bed/bed.h5\" ] && [ -f \"beds/$bed/run.json\" ]; }; then\n";
  s += "  aside \"beds/$bed\"\n";
  s += fmt::format("  run_child \"$RODPULL\" prepare \"scenarios/$bed.toml\" --out \"beds/$bed\" --threads {}\n",
                   threads);
  s += "fi\n";
  s += "flock -u 9\n";
  s += fmt::format(
      "run_child \"$RODPULL\" pull \"scenarios/$run.toml\" --bed \"beds/$bed/bed.h5\" --out \"runs/$run\" "
      "--threads {}\n",
      threads);
  return s;
}

}  // namespace rodpull::sweep
