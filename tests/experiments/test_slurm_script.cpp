// The Slurm job scripts (experiments/slurm_script.h), in process; bash runs
// what they write, Slurm is not needed.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/slurm_script.h"
#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

extern char** environ;

namespace relnav::experiments {
namespace {

namespace fs = std::filesystem;

struct Ran {
  int code = -1;
  std::string out;
};

// Runs `argv` (found on the PATH) with `env` added to this process's
// environment; its stdout.
Ran run(const std::vector<std::string>& argv, const std::vector<std::string>& env = {}) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  std::vector<char*> args, envp;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  Ran r;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) r.out.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  if (rc != 0) return r;
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::vector<std::string> kHostile = {
    "",  "plain", "two words", "it's", "'", "''", "\"double\"", "$(touch pwned)", "`touch pwned`", "$HOME",
    "a;b|c&d", "new\nline", "back\\slash", "*", "tab\there", "--flag", "!!", "${x:-y}", "' ; touch pwned ; '"};

class SlurmScript : public TempDirTest {
 protected:
  // A sweep of `n` runs (setting a, model sg, seeds 1..n) into dir_/out.
  SweepSpec spec(int n, int workers = 1, int nodes = 1) {
    SweepSpec s;
    s.name = "tiny";
    s.out = dir_ / "out dir's";
    s.threads_per_run = 3;
    s.workers_per_run = workers;
    s.slurm.nodes = nodes;
    for (int k = 1; k <= n; ++k) {
      SweepRun r;
      r.setting = "a";
      r.model = "sg";
      r.seed = static_cast<uint64_t>(k);
      r.id = "a/sg/seed" + std::to_string(k);
      r.dir = s.out / "a" / "sg" / ("seed" + std::to_string(k));
      r.config = {{"model", "sg"}, {"seed", k}};
      s.runs.push_back(r);
    }
    return s;
  }
  void finish(const SweepRun& r) {
    fs::create_directories(r.dir);
    write_file_atomic(r.dir / "run.json", r.config.dump(2) + "\n");
    write_file_atomic(r.dir / "eval.json", "{}");
  }
  // An executable that prints each of its arguments on a line of its own.
  fs::path fake_relnav() {
    const fs::path exe = dir_ / "fake relnav's";
    write_file_atomic(exe, "#!/bin/bash\nfor a in \"$@\"; do printf '[%s]\\n' \"$a\"; done\n");
    fs::permissions(exe, fs::perms::owner_all);
    return exe;
  }
};

TEST_F(SlurmScript, ShellQuotedRoundTripsThroughBash) {
  for (const std::string& s : kHostile) {
    const Ran r = run({"bash", "-c", "cd " + shell_quoted(dir_.string()) + " && printf %s " + shell_quoted(s)});
    EXPECT_EQ(r.code, 0) << s;
    EXPECT_EQ(r.out, s) << shell_quoted(s);
  }
  // Several in one command line stay apart.
  std::string line = "printf '<%s>'";
  std::string want;
  for (const std::string& s : kHostile) {
    line += " " + shell_quoted(s);
    want += "<" + s + ">";
  }
  EXPECT_EQ(run({"bash", "-c", "cd " + shell_quoted(dir_.string()) + " && " + line}).out, want);
  EXPECT_FALSE(fs::exists(dir_ / "pwned"));
  EXPECT_EQ(shell_quoted("it's"), "'it'\\''s'");
}

TEST_F(SlurmScript, JobCoversTheUnfinishedRunsAndPassesBashN) {
  SweepSpec s = spec(3);
  s.slurm.partition = "p1,p2";
  s.slurm.account = "acc";
  s.slurm.mem = "8G";
  s.slurm.time = "01:30:00";
  finish(s.runs[1]);
  const fs::path sweep_file = dir_ / "grid.json";
  const SlurmJob job = write_slurm_job(s, sweep_file, fake_relnav());
  EXPECT_EQ(job.runs, 2);
  EXPECT_EQ(job.script.parent_path(), fs::absolute(s.out / "slurm"));
  EXPECT_EQ(job.script.extension(), ".sbatch");
  EXPECT_EQ(job.runs_file.extension(), ".runs");
  EXPECT_EQ(job.script.stem(), job.runs_file.stem());
  EXPECT_EQ(job.script.filename().string().rfind("tiny-", 0), 0u) << job.script;
  EXPECT_EQ(read_file(job.runs_file), "a/sg/seed1\na/sg/seed3\n");
  EXPECT_NE(fs::status(job.script).permissions() & fs::perms::owner_exec, fs::perms::none);
  const std::string text = read_file(job.script);
  EXPECT_EQ(text.rfind("#!/bin/bash\n", 0), 0u);
  for (const std::string line :
       {"#SBATCH --job-name=\"relnav-tiny\"\n", "#SBATCH --array=0-1\n", "#SBATCH --nodes=1\n#SBATCH --ntasks=1\n",
        "#SBATCH --cpus-per-task=3\n", "#SBATCH --time=01:30:00\n", "#SBATCH --signal=B:TERM@120\n",
        "#SBATCH --partition=p1,p2\n", "#SBATCH --account=acc\n", "#SBATCH --mem=8G\n", "set -euo pipefail\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << text;
  EXPECT_EQ(text.find("--srun"), std::string::npos) << text;
  const Ran syntax = run({"bash", "-n", job.script.string()});
  EXPECT_EQ(syntax.code, 0) << text;

  // What an array task runs: `relnav sweep FILE --out OUT --only ID`, every
  // path intact through the quoting.
  const Ran task = run({"bash", job.script.string()}, {"SLURM_ARRAY_TASK_ID=1"});
  ASSERT_EQ(task.code, 0) << text;
  EXPECT_EQ(task.out, "[sweep]\n[" + fs::absolute(sweep_file).string() + "]\n[--out]\n[" +
                          fs::absolute(s.out).string() + "]\n[--only]\n[a/sg/seed3]\n");
}

// One value of an #SBATCH line as sbatch reads it: split at unquoted
// whitespace, '\\' escaping the next character, '"' or '\'' quoting, and an
// unquoted '#' starting a comment (Slurm's sbatch/opt.c, _get_argument).
std::string sbatch_argument(const std::string& line) {
  std::string arg;
  bool escaped = false;
  char quote = 0;
  for (char c : line) {
    if (escaped) {
      escaped = false;
    } else if (c == '\\') {
      escaped = true;
      continue;
    } else if (quote) {
      if (c == quote) {
        quote = 0;
        continue;
      }
    } else if (c == '"' || c == '\'') {
      quote = c;
      continue;
    } else if (c == '#' || c == ' ' || c == '\n') {
      break;
    }
    arg += c;
  }
  return arg;
}

TEST_F(SlurmScript, SbatchQuotedValuesReadBackWhole) {
  for (const std::string& v : kHostile) {
    if (v.find_first_of("\n\t") != std::string::npos) continue;  // refused before any script is written
    EXPECT_EQ(sbatch_argument("--output=" + sbatch_quoted(v) + " # a comment"), "--output=" + v) << sbatch_quoted(v);
  }
  EXPECT_EQ(sbatch_argument("--output=" + sbatch_quoted("a #b")), "--output=a #b");
}

// Out folders with every character a shell or sbatch treats specially: the
// script passes bash -n, its task gets the path intact, its --output names
// the same folder (each '%' doubled, which sbatch reads back as one), and
// nothing injected runs.
TEST_F(SlurmScript, HostilePathsReachTheScriptQuotedAndControlCharactersAreRefused) {
  for (const std::string name : {"out $(touch pwned) `touch pwned` ; touch pwned #x", "it's \"q\" \\ 100% $HOME *"}) {
    SweepSpec s = spec(1);
    s.out = dir_ / name;
    for (SweepRun& r : s.runs) r.dir = s.out / "a" / "sg" / ("seed" + std::to_string(r.seed));
    const SlurmJob job = write_slurm_job(s, dir_ / "grid.json", fake_relnav());
    ASSERT_EQ(job.runs, 1) << name;
    const std::string text = read_file(job.script);
    EXPECT_EQ(run({"bash", "-n", job.script.string()}).code, 0) << text;
    const Ran task = run({"bash", job.script.string()}, {"SLURM_ARRAY_TASK_ID=0"});
    ASSERT_EQ(task.code, 0) << text;
    EXPECT_NE(task.out.find("[--out]\n[" + fs::absolute(s.out).string() + "]\n"), std::string::npos) << task.out;
    const size_t at = text.find("#SBATCH --output=");
    ASSERT_NE(at, std::string::npos) << text;
    std::string output = sbatch_argument(text.substr(at + 8, text.find('\n', at) - at - 8));
    for (size_t p = 0; (p = output.find("%%", p)) != std::string::npos; ++p) output.erase(p, 1);
    EXPECT_EQ(output, "--output=" + (fs::absolute(s.out) / "slurm" / job.script.stem()).string() + "-%a.log") << text;
    EXPECT_FALSE(fs::exists(dir_ / "pwned")) << text;
    EXPECT_FALSE(fs::exists(fs::current_path() / "pwned"));
  }
  SweepSpec s = spec(1);
  s.out = dir_ / "runs\ntouch PWNED\n#";
  EXPECT_THROW(write_slurm_job(s, dir_ / "grid.json", fake_relnav()), std::invalid_argument);
  s = spec(1);
  EXPECT_THROW(write_slurm_job(s, dir_ / "grid\n.json", fake_relnav()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "runs\ntouch PWNED\n#"));
  EXPECT_FALSE(fs::exists(s.out / "slurm"));
}

TEST_F(SlurmScript, DdPpoJobIsNodesTimesTasksWithAnSrunStep) {
  SweepSpec s = spec(1, 4, 2);
  s.slurm.cpus_per_task = 5;
  s.slurm.stop_before_limit_s = 300;
  const SlurmJob job = write_slurm_job(s, dir_ / "grid.json", fake_relnav());
  ASSERT_EQ(job.runs, 1);
  const std::string text = read_file(job.script);
  for (const std::string line : {"#SBATCH --array=0-0\n", "#SBATCH --nodes=2\n#SBATCH --ntasks-per-node=2\n",
                                 "#SBATCH --cpus-per-task=5\n", "#SBATCH --signal=TERM@300\n", " --srun\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << text;
  EXPECT_EQ(text.find("--partition"), std::string::npos) << text;
  EXPECT_EQ(run({"bash", "-n", job.script.string()}).code, 0) << text;
  // No stop signal asked for: no --signal line.
  s.slurm.stop_before_limit_s = 0;
  fs::remove_all(s.out / "slurm");
  const SlurmJob quiet = write_slurm_job(s, dir_ / "grid.json", fake_relnav());
  EXPECT_EQ(read_file(quiet.script).find("--signal"), std::string::npos);
}

TEST_F(SlurmScript, NothingIsWrittenWhenEveryRunIsFinished) {
  const SweepSpec s = spec(2);
  for (const SweepRun& r : s.runs) finish(r);
  const SlurmJob job = write_slurm_job(s, dir_ / "grid.json", fake_relnav());
  EXPECT_EQ(job.runs, 0);
  EXPECT_TRUE(job.script.empty());
  EXPECT_TRUE(job.runs_file.empty());
  EXPECT_FALSE(fs::exists(s.out / "slurm"));
}

TEST_F(SlurmScript, SrunTrainCommandStartsEachWorkerWithTorchrunsVariables) {
  SweepSpec s = spec(1, 4, 2);  // threads_per_run 3, cpus_per_task 0: 3 CPUs a worker
  const SrunLaunch launch{"/opt/slurm/bin/srun", "node 1's", 29512};
  const std::vector<std::string> argv = srun_train_command(s, launch, {"relnav", "train", "--out", "x y"});
  const std::vector<std::string> want = {
      "/opt/slurm/bin/srun", "--kill-on-bad-exit=1", "--nodes=2", "--ntasks=4", "--ntasks-per-node=2",
      "--cpus-per-task=3", "bash", "-c",
      "export RANK=\"$SLURM_PROCID\" LOCAL_RANK=\"$SLURM_LOCALID\" WORLD_SIZE=4 LOCAL_WORLD_SIZE=2 "
      "MASTER_ADDR='node 1'\\''s' MASTER_PORT=29512; exec \"$@\"",
      "relnav-worker", "relnav", "train", "--out", "x y"};
  EXPECT_EQ(argv, want);
  s.slurm.cpus_per_task = 6;
  EXPECT_EQ(srun_train_command(s, launch, {})[5], "--cpus-per-task=6");

  // What each task runs, as srun would run it: the variables from its Slurm task.
  const std::vector<std::string> worker(argv.begin() + 6, argv.begin() + 10);
  std::vector<std::string> probe = worker;
  probe.insert(probe.end(), {"bash", "-c", "printf '%s|' \"$RANK\" \"$LOCAL_RANK\" \"$WORLD_SIZE\" "
                                           "\"$LOCAL_WORLD_SIZE\" \"$MASTER_ADDR\" \"$MASTER_PORT\" \"$0\""});
  const Ran r = run(probe, {"SLURM_PROCID=3", "SLURM_LOCALID=1"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "3|1|4|2|node 1's|29512|bash|");
}

}  // namespace
}  // namespace relnav::experiments
