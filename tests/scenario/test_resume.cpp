// Resume: a withdrawal killed with SIGKILL and resumed from its last periodic checkpoint ends
// with the same timeseries, final state and results, byte for byte, as the same withdrawal
// run without interruption.
#include <gtest/gtest.h>
#include <algorithm>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/core.h>

#include "rodpull/io/state_h5.hpp"
#include "rodpull_test/cli.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

// The small bed of test_experiment, a withdrawal of 18000 steps (about 35 neighbour
// rebuilds, each re-sorting the particles) with a checkpoint every 2000, the container shaken
// vertically throughout (Gamma 2 at 1 kHz: the resumed run must put the walls where they were
// and give them the velocity they had; a container at rest is the same path with A = 0).
const std::vector<std::string> kArgs = {
    "container.diameter_m=0.012", "container.fill_height_m=0.02",       "rod.depth_m=0.008",
    "rod.above_m=0.004",          "preparation.relax_block_steps=5000", "preparation.final_steps=5000",
    "withdrawal.travel_m=1.8e-5", "output.checkpoint_every=2000",       "output.dump_every=5000",
    "output.sample_every=100",    "vibration.frequency_hz=1000",        "vibration.gamma=2"};

std::string set_args() {
  std::string out;
  for (const auto& a : kArgs) out += " --set " + a;
  return out;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Starts `rodpull pull` as a child process (fork/exec), so that the test can kill it.
pid_t spawn_pull(const fs::path& bed, const fs::path& out) {
  std::vector<std::string> args = {RODPULL_BINARY, "pull", "--bed", bed.string(), "--out", out.string()};
  for (const auto& a : kArgs) {
    args.push_back("--set");
    args.push_back(a);
  }
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, STDOUT_FILENO);
    ::dup2(devnull, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

TEST(Resume, KilledWithdrawalResumesToTheSameBytes) {
  const fs::path base = fs::temp_directory_path() / fmt::format("rodpull_resume_{}", ::getpid());
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path bed_dir = base / "bed", whole = base / "whole", killed = base / "killed";
  ASSERT_EQ(run_cli("prepare --out " + bed_dir.string() + set_args()).rc, 0);
  const fs::path bed = bed_dir / "bed.h5";
  const auto uninterrupted = run_cli("pull --bed " + bed.string() + " --out " + whole.string() + set_args());
  ASSERT_EQ(uninterrupted.rc, 0) << uninterrupted.output;

  // Kill once a checkpoint exists and the timeseries has rows beyond it, which the resume must
  // cut off and compute again. The run may write its next checkpoint, or finish, before the
  // kill lands (a checkpoint interval of this small bed takes ~0.1 s): then try again.
  const fs::path ckpt = killed / "checkpoints" / "latest.h5";
  const fs::path partial = killed / "timeseries.csv.partial";
  std::uint64_t ckpt_step = 0;
  bool mid_run = false;
  for (int attempt = 0; attempt < 10 && !mid_run; ++attempt) {
    fs::remove_all(killed);
    const pid_t pid = spawn_pull(bed, killed);
    ASSERT_GT(pid, 0);
    bool ready = false;
    for (int k = 0; k < 60000 && !ready; ++k) {  // at most about 60 s
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (!fs::exists(ckpt)) continue;
      const io::SavedState st = io::read_state(ckpt.string());
      std::error_code ec;
      const auto len = fs::file_size(partial, ec);
      ready = !ec && len > st.withdrawal->timeseries_bytes;  // at least one row beyond it
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    if (!ready || !WIFSIGNALED(status) || fs::exists(killed / "timeseries.csv")) continue;
    // Where the killed run stood: its last checkpoint before the end, rows after it on disk.
    const io::SavedState st = io::read_state(ckpt.string());
    ckpt_step = st.withdrawal->done;
    mid_run = ckpt_step > 0 && ckpt_step < 18000 && fs::file_size(partial) > st.withdrawal->timeseries_bytes;
  }
  ASSERT_TRUE(mid_run) << "ten runs ended before they could be killed between two checkpoints";

  const auto resumed = run_cli("resume " + killed.string());
  ASSERT_EQ(resumed.rc, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(fmt::format("withdrawal step {} of 18000", ckpt_step)), std::string::npos)
      << resumed.output;
  std::vector<std::string> files = {
      "timeseries.csv",        "final.h5", "result.json", "fields.vtk", "dumps/withdrawal.dump",
      "dumps/withdrawal.xdmf", "bed.h5"};
  // The per-frame files (XDMF + HDF5, contact network): the same set, the same bytes; the
  // frames after the checkpoint were removed and written again.
  std::size_t frame_files = 0;
  for (const char* sub : {"dumps/frames", "dumps/contacts"}) {
    std::vector<std::string> in_whole, in_killed;
    for (const auto& e : fs::directory_iterator(whole / sub)) in_whole.push_back(e.path().filename().string());
    for (const auto& e : fs::directory_iterator(killed / sub)) in_killed.push_back(e.path().filename().string());
    std::sort(in_whole.begin(), in_whole.end());
    std::sort(in_killed.begin(), in_killed.end());
    EXPECT_EQ(in_whole, in_killed) << sub;
    for (const auto& name : in_whole) files.push_back(std::string(sub) + "/" + name);
    frame_files += in_whole.size();
  }
  EXPECT_EQ(frame_files, 3u * 5u);  // the bed, steps 5000, 10000, 15000, the last: .h5, .xdmf, contacts
  for (const auto& f : files) {
    const std::string a = read_bytes(whole / f), b = read_bytes(killed / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between the uninterrupted and the resumed run";
  }
  // The final states hold the same particles in the same order with the same bits.
  const io::SavedState a = io::read_state((whole / "final.h5").string());
  const io::SavedState b = io::read_state((killed / "final.h5").string());
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_EQ(0, std::memcmp(a.particles.x.data(), b.particles.x.data(), a.particles.size() * sizeof(Vec3)));
  EXPECT_EQ(0, std::memcmp(a.particles.v.data(), b.particles.v.data(), a.particles.size() * sizeof(Vec3)));
  EXPECT_EQ(a.rebuilds, b.rebuilds);

  // A complete run has nothing to resume: exit 1, nothing changed.
  const std::string before = read_bytes(killed / "run.json");
  const auto again = run_cli("resume " + killed.string());
  EXPECT_EQ(again.rc, 1) << again.output;
  EXPECT_NE(again.output.find("nothing to resume"), std::string::npos) << again.output;
  EXPECT_EQ(read_bytes(killed / "run.json"), before);
  fs::remove_all(base);
}

// One writer per run directory (issue 27, item 2): while another process holds the run's lock
// (a run still going, or a first resume), `resume` is refused at once with exit 1 and the
// holder's pid, and touches nothing; once the holder is gone the lock is free again.
TEST(Resume, ASecondWriterIsRefusedWithTheHoldersPid) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("rodpull_locked_run-{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.toml") << "# not read while the lock is held\n";
  std::ofstream(dir / "run.json") << "{}\n";
  const std::string lock = (dir / ".rodpull.lock").string();
  const pid_t holder = ::fork();
  if (holder == 0) {  // the other writer: holds the lock, as a running rodpull does
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    ::flock(fd, LOCK_EX);
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::write(fd, pid.data(), pid.size()) < 0) ::_exit(2);
    ::pause();
    ::_exit(0);
  }
  for (int k = 0; k < 200; ++k) {  // until the holder has written its pid
    std::ifstream in(lock);
    std::string text;
    if (std::getline(in, text) && text == std::to_string(holder)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto o = test::run_cli("resume " + dir.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find(fmt::format("another rodpull (pid {})", holder)), std::string::npos) << o.output;
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  // The holder gone, its lock is gone with it: the next resume gets past the lock (and is
  // refused for what the directory holds).
  const auto again = test::run_cli("resume " + dir.string());
  EXPECT_EQ(again.rc, 1);
  EXPECT_EQ(again.output.find("another rodpull"), std::string::npos) << again.output;
  fs::remove_all(dir);
}

// SIGTERM during a preparation (issue 27, items 3 and 8): it ended the process with the
// default action (exit 143) and, while a phase was stuck, not at all; now the preparation ends
// at its next chunk of steps with exit 2, and a second SIGTERM ends the process at once.
TEST(Resume, SigtermEndsAPreparationWithExitTwo) {
  for (int signals : {1, 2}) {
    const fs::path out = fs::temp_directory_path() / fmt::format("rodpull_sigterm_prep-{}-{}", ::getpid(), signals);
    fs::remove_all(out);
    const pid_t pid = fork();
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, STDOUT_FILENO);
      ::dup2(devnull, STDERR_FILENO);
      // The default bed: a sedimentation of several seconds, long enough to be interrupted.
      ::execl(RODPULL_BINARY, RODPULL_BINARY, "prepare", "--out", out.c_str(), "--threads", "1", nullptr);
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < signals; ++k) ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal, not an exit";
    EXPECT_EQ(WEXITSTATUS(status), 2) << signals << " signal(s)";
    EXPECT_LT(waited, 10.0) << signals << " signal(s)";
    EXPECT_FALSE(fs::exists(out / "bed.h5"));
    fs::remove_all(out);
  }
}

TEST(Resume, RejectsADirectoryThatIsNoRun) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("rodpull_resume_none_{}", ::getpid());
  fs::create_directories(dir);
  const auto o = run_cli("resume " + dir.string());
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.output.find("not a run directory"), std::string::npos) << o.output;
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rodpull
