// `rodpull sweep`: a tiny sweep runs, survives a SIGKILL and resumes; bad sweep files are
// refused before anything runs; the Slurm script is valid shell naming each run once.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "rodpull_test/cli.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull {
namespace {
namespace fs = std::filesystem;
using test::run_cli;

// 2 seeds (two beds) x 2 pull speeds (sharing each bed): 2 preparations, 4 short withdrawals.
const char* kTinySweep = R"(# tiny sweep of the test suite
[sweep]
threads_per_run = 1

[set]
"container.diameter_m" = 0.01
"container.fill_height_m" = 0.012
"rod.depth_m" = 0.005
"rod.above_m" = 0.002
"preparation.relax_block_steps" = 2000
"preparation.final_steps" = 500
"withdrawal.travel_m" = 2e-6
"output.sample_every" = 20
"output.checkpoint_every" = 200

[axes]
"simulation.seed" = [11, 12]
withdrawal.speed_m_s = [0.005, 0.01]
)";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = test::scratch_path(name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::map<std::string, std::string>> read_summary(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string c; std::getline(ls, c, ',');) row[head.at(k++)] = c;
    rows.push_back(row);
  }
  return rows;
}

TEST(Sweep, TinySweepKilledMidwayResumesWithOneRowPerRun) {
  const fs::path root = fresh_dir("rodpull_test_sweep");
  write(root / "tiny.toml", kTinySweep);
  const fs::path out = root / "out";
  // Start the sweep, one run at a time, and SIGKILL it once the first run has finished.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = (root / "first.log").string();
    freopen(log.c_str(), "w", stderr);
    execl(RODPULL_BINARY, RODPULL_BINARY, "sweep", (root / "tiny.toml").c_str(), "--out", out.c_str(), "--jobs", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path first = out / "runs" / "run-000" / "result.json";
  bool killed = false;
  for (int k = 0; k < 3000 && !killed; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (fs::exists(first)) {
      kill(pid, SIGKILL);
      killed = true;
    }
    int st = 0;
    if (!killed && waitpid(pid, &st, WNOHANG) == pid)
      FAIL() << "the sweep ended before it could be killed: " << slurp(root / "first.log");
  }
  ASSERT_TRUE(killed) << "run-000 never finished";
  waitpid(pid, nullptr, 0);
  const std::string first_result = slurp(out / "runs" / "run-000" / "result.json");
  ASSERT_FALSE(first_result.empty());

  // Collect on the interrupted sweep: one row per run, finished or not.
  auto partial = run_cli("sweep --collect " + out.string());
  ASSERT_EQ(partial.rc, 0) << partial.output;
  const auto rows0 = read_summary(out / "summary.csv");
  ASSERT_EQ(rows0.size(), 4u);
  EXPECT_EQ(rows0[0].at("status"), "finished");
  EXPECT_NE(rows0[3].at("status"), "finished");

  // The same command continues: the finished run is kept as it was, the rest completes.
  auto again = run_cli("sweep " + (root / "tiny.toml").string() + " --out " + out.string() + " --jobs 2");
  ASSERT_EQ(again.rc, 0) << again.output;
  EXPECT_NE(again.output.find("1 already finished"), std::string::npos) << again.output;
  EXPECT_EQ(slurp(out / "runs" / "run-000" / "result.json"), first_result);

  const auto rows = read_summary(out / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"11", "0.005"}, {"11", "0.01"}, {"12", "0.005"}, {"12", "0.01"}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(rows[i].at("run"));
    EXPECT_EQ(rows[i].at("run"), "run-00" + std::to_string(i));
    EXPECT_EQ(rows[i].at("status"), "finished");
    EXPECT_EQ(rows[i].at("simulation.seed"), expected[i].first);
    EXPECT_EQ(rows[i].at("withdrawal.speed_m_s"), expected[i].second);
    // The result's own record of the pull speed agrees with the axis value.
    EXPECT_DOUBLE_EQ(std::stod(rows[i].at("pull_speed_m_s")), std::stod(expected[i].second));
    EXPECT_GT(std::stod(rows[i].at("n_grains")), 0.0);
  }
  // Runs of one seed shared one prepared bed: the same grains, the same packing fraction.
  EXPECT_EQ(rows[0].at("phi_core"), rows[1].at("phi_core"));
  EXPECT_EQ(rows[2].at("phi_core"), rows[3].at("phi_core"));
  EXPECT_NE(rows[0].at("phi_core"), rows[2].at("phi_core"));
  EXPECT_TRUE(fs::exists(out / "beds" / "bed-00" / "bed.h5"));
  EXPECT_TRUE(fs::exists(out / "beds" / "bed-01" / "bed.h5"));
  fs::remove_all(root);
}

struct BadSweep {
  const char* name;
  const char* text;
  const char* message;  ///< must appear in the error
};

class BadSweepFile : public ::testing::TestWithParam<BadSweep> {};

TEST_P(BadSweepFile, RefusedBeforeAnythingRuns) {
  const BadSweep& b = GetParam();
  const fs::path root = fresh_dir(std::string("rodpull_test_badsweep_") + b.name);
  write(root / "s.toml", b.text);
  const fs::path out = root / "out";
  const auto o = run_cli("sweep " + (root / "s.toml").string() + " --out " + out.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find(b.message), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written";
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadSweepFile,
    ::testing::Values(
        BadSweep{"unknown_axis_key", "[axes]\n\"preparation.mu_prepp\" = [0.1, 0.2]\n",
                 "did you mean 'preparation.mu_prep'"},
        BadSweep{"unknown_set_key", "[set]\n\"rod.depht_m\" = 0.01\n[axes]\n\"simulation.seed\" = [1, 2]\n",
                 "did you mean 'rod.depth_m'"},
        BadSweep{"empty_axis", "[axes]\n\"simulation.seed\" = []\n", "axis 'simulation.seed' is empty"},
        BadSweep{"no_axes", "[set]\n\"simulation.seed\" = 3\n", "[axes] is missing or empty"},
        BadSweep{"axis_not_a_list", "[axes]\n\"simulation.seed\" = 3\n", "must be a list of values"},
        BadSweep{"set_and_axis", "[set]\n\"simulation.seed\" = 3\n[axes]\n\"simulation.seed\" = [1, 2]\n",
                 "conflicting values"},
        BadSweep{"axis_twice", "[axes]\n\"simulation.seed\" = [1, 2]\n[axes.simulation]\nseed = [3]\n",
                 "conflicting values"},
        BadSweep{"repeated_value", "[axes]\n\"simulation.seed\" = [1, 1]\n", "lists the value 1 twice"},
        BadSweep{"value_out_of_range", "[axes]\n\"grains.polydispersity\" = [0.1, 0.5]\n", "grains.polydispersity"},
        BadSweep{"impossible_combination", "[axes]\n\"container.diameter_m\" = [0.02, 0.004]\n", "run-001"},
        BadSweep{"unknown_table", "[axis]\n\"simulation.seed\" = [1, 2]\n", "unknown table 'axis'"},
        BadSweep{"unknown_sweep_key", "[sweep]\njobs = 2\n[axes]\n\"simulation.seed\" = [1, 2]\n",
                 "unknown key 'sweep.jobs'"},
        BadSweep{"missing_base", "[sweep]\nbase = \"nope.toml\"\n[axes]\n\"simulation.seed\" = [1, 2]\n",
                 "cannot read the base scenario"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Sweep, SlurmScriptIsValidShellAndNamesEachRunOnce) {
  const fs::path root = fresh_dir("rodpull_test_slurm");
  write(root / "tiny.toml", kTinySweep);
  const fs::path out = root / "out";
  const auto o = run_cli("sweep " + (root / "tiny.toml").string() + " --out " + out.string() + " --emit slurm");
  ASSERT_EQ(o.rc, 0) << o.output;
  const fs::path script = out / "sweep.slurm";
  ASSERT_TRUE(fs::exists(script));
  EXPECT_EQ(std::system(("bash -n " + script.string()).c_str()), 0);
  const std::string text = slurp(script);
  EXPECT_NE(text.find("#SBATCH --array=0-3"), std::string::npos);
  for (int i = 0; i < 4; ++i) {
    const std::string name = "run=run-00" + std::to_string(i) + ";";
    const auto at = text.find(name);
    ASSERT_NE(at, std::string::npos) << name;
    EXPECT_EQ(text.find(name, at + 1), std::string::npos) << name << " appears twice";
    EXPECT_TRUE(fs::exists(out / "scenarios" / ("run-00" + std::to_string(i) + ".toml")));
  }
  EXPECT_FALSE(fs::exists(out / "runs" / "run-000" / "run.json")) << "emit must not run anything";
  // The array task of run-002 runs exactly its scenario with its shared bed (a fake rodpull
  // records the commands the script would start).
  const fs::path fake = root / "fake_rodpull";
  write(fake, "#!/bin/sh\necho \"$@\" >> " + (root / "calls.txt").string() +
                  "\nfor a; do case $prev in --out) mkdir -p \"$a\"; touch \"$a/bed.h5\" \"$a/run.json\";; esac; "
                  "prev=$a; done\n");
  fs::permissions(fake, fs::perms::owner_all);
  ASSERT_EQ(std::system(("cd " + root.string() + " && SLURM_ARRAY_TASK_ID=2 RODPULL=" + fake.string() + " bash " +
                         script.string())
                            .c_str()),
            0);
  const std::string calls = slurp(root / "calls.txt");
  EXPECT_NE(calls.find("prepare scenarios/bed-01.toml --out beds/bed-01"), std::string::npos) << calls;
  EXPECT_NE(calls.find("pull scenarios/run-002.toml --bed beds/bed-01/bed.h5 --out runs/run-002"), std::string::npos)
      << calls;
  // Requeued (or the array submitted again) before the run finished: the task resumes it.
  ASSERT_FALSE(fs::exists(out / "runs" / "run-002" / "result.json"));
  ASSERT_EQ(std::system(("cd " + root.string() + " && SLURM_ARRAY_TASK_ID=2 RODPULL=" + fake.string() + " bash " +
                         script.string())
                            .c_str()),
            0);
  const std::string again = slurp(root / "calls.txt").substr(calls.size());
  EXPECT_EQ(again, "resume runs/run-002 --threads 1\n") << again;
  // The time limit's signal: the run gets SIGTERM (to checkpoint), the task requeues itself.
  EXPECT_NE(text.find("#SBATCH --time=1-00:00:00"), std::string::npos);
  EXPECT_NE(text.find("#SBATCH --signal=B:TERM@300"), std::string::npos);
  EXPECT_NE(text.find("#SBATCH --requeue"), std::string::npos);
  const fs::path slow = root / "slow_rodpull", bin = root / "bin";
  fs::create_directories(bin);
  write(slow, "#!/bin/bash\necho started >> " + (root / "slow.txt").string() + "\ntrap 'echo term >> " +
                  (root / "slow.txt").string() + "; exit 2' TERM\nsleep 60 & wait\n");
  write(bin / "scontrol", "#!/bin/sh\necho \"$@\" >> " + (root / "scontrol.txt").string() + "\n");
  fs::permissions(slow, fs::perms::owner_all);
  fs::permissions(bin / "scontrol", fs::perms::owner_all);
  const std::string task = "cd " + root.string() + " && PATH=" + bin.string() + ":$PATH SLURM_JOB_ID=77 " +
                           "SLURM_ARRAY_JOB_ID=76 SLURM_ARRAY_TASK_ID=0 RODPULL=" + slow.string() + " exec bash " +
                           script.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", task.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int k = 0; k < 1000 && slurp(root / "slow.txt").empty(); ++k) ::usleep(10000);
  ASSERT_FALSE(slurp(root / "slow.txt").empty()) << "the task did not start its run";
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << status;
  EXPECT_EQ(slurp(root / "slow.txt"), "started\nterm\n");
  EXPECT_EQ(slurp(root / "scontrol.txt"), "requeue 76_0\n");
  EXPECT_NE(
      run_cli("sweep " + (root / "tiny.toml").string() + " --out " + (root / "o2").string() + " --emit slurm --time 3h")
          .rc,
      0);
  fs::remove_all(root);
}

}  // namespace
}  // namespace rodpull
