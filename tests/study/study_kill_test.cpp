// SPDX-License-Identifier: GPL-3.0-or-later
// A study killed (kill -9) at every step where a kill can leave a file or the database half made,
// resumed; and two studies on one folder at once, from two processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "study/study_schema.hpp"
#include "study/study_testing.hpp"

namespace hormodular::study {
namespace {

namespace fs = std::filesystem;
using hormodular::testing::readAll;
using hormodular::testing::runShell;
using hormodular::testing::TempDir;
using hormodular::testing::writeAll;

const std::string kRobots = std::string(HORMODULAR_SOURCE_DIR) + "/robots/";
const std::string kEvolveBinary = (fs::path(HORMODULAR_BINARY).parent_path() / "hormodular-evolve").string();

fs::path writeStudy(const TempDir& dir, const nlohmann::json& study) {
  const fs::path file = dir.path() / "study.json";
  writeAll(file, study.dump(2));
  return file;
}

// The killed process' exit: SIGKILL, seen through the shell as 128 + 9 or as a signal.
bool killed(const hormodular::testing::CliResult& r) {
  return r.exitCode == -1 || r.exitCode == 128 + SIGKILL;
}

// The steps (util/kill_point.hpp) are every atomic file write (its new content beside the file, then
// in place) and every database transaction (about to commit, committed). The study: one cell of
// the cpg gait model (its run folders hold every kind of file a run writes, gait-model.txt among
// them), two seeds, generation 0 and 1 each.
TEST(StudyKill, AKillMinus9AtEveryStepResumesToTheUninterruptedStudyTableByTableAndFileByFile) {
  TempDir dir("hormodular-study-kill");
  const fs::path file = writeStudy(dir, {{"name", "killed"},
                                         {"robots", {kRobots + "multidof-7-tripod.xml"}},
                                         {"gait_models", {"cpg"}},
                                         {"seeds", {3, 4}},
                                         {"evolve", {{"population", 5}, {"generations", 1}, {"eval_time", 0.3}}}});
  const std::string study = kEvolveBinary + " study " + file.string() + " --workers 1 -o ";
  const fs::path reference = dir.path() / "reference";
  const auto uninterrupted = runShell(study + reference.string());
  ASSERT_EQ(uninterrupted.exitCode, 0) << uninterrupted.out;
  const auto expected = hormodular::testing::studyFilesOf(reference);
  ASSERT_NE(expected.at("study.sqlite").find("status=\"done\""), std::string::npos);

  int step = 1;
  for (;; ++step) {
    const fs::path folder = dir.path() / ("killed-at-" + std::to_string(step));
    const auto first = runShell("HORMODULAR_TEST_KILL_AT=" + std::to_string(step) + " exec " + study + folder.string());
    if (!killed(first)) {
      // Past the last step: the study ran to its end.
      ASSERT_EQ(first.exitCode, 0) << "step " << step << ": " << first.out;
      EXPECT_EQ(hormodular::testing::studyFilesOf(folder), expected);
      break;
    }
    const auto resumed = runShell(study + folder.string() + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << "killed at step " << step << ", --resume: " << resumed.out;
    const auto files = hormodular::testing::studyFilesOf(folder);
    EXPECT_EQ(files.at("study.sqlite"), expected.at("study.sqlite")) << "killed at step " << step;
    EXPECT_EQ(files, expected) << "killed at step " << step;
    if (::testing::Test::HasFailure()) break;
    fs::remove_all(folder);
  }
  // Two steps each: the database made and study.json to start; per run its three files, the seven
  // files of generation 0 (gait-model.txt among them, written once), the six of generation 1, a
  // transaction per generation and the one that finishes the run.
  EXPECT_GE(step - 1, 2 * 2 + 2 * 2 * ((3 + 7 + 6) + (2 + 1))) << "the kill points are not all reached";
}

TEST(StudyKill, ASecondStudyProcessOnTheSameFolderIsRefusedNamingTheFirstAndChangesNothing) {
  TempDir dir("hormodular-study-lock");
  const fs::path file = writeStudy(dir, {{"name", "locked"},
                                         {"robots", {kRobots + "multidof-7-tripod.xml"}},
                                         {"seeds", {3}},
                                         {"evolve", {{"population", 6}, {"generations", 1000}, {"eval_time", 1}}}});
  const fs::path folder = dir.path() / "out";
  const pid_t first = ::fork();
  if (first == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execl(kEvolveBinary.c_str(), kEvolveBinary.c_str(), "study", file.c_str(), "-o", folder.c_str(), "--workers", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The lock is taken before the database is made: once it is there, the first study holds the folder.
  for (int i = 0; i < 6000 && !fs::exists(folder / kDatabaseFile); ++i) ::usleep(10000);
  ASSERT_TRUE(fs::exists(folder / kDatabaseFile));
  std::set<std::string> before;
  for (const auto& entry : fs::directory_iterator(folder))  // but SQLite's journal, which comes and goes
    if (!entry.path().filename().string().starts_with("study.sqlite-")) before.insert(entry.path().filename().string());
  for (const std::string flags : {"", " --resume"}) {
    const auto second = runShell(kEvolveBinary + " study " + file.string() + " -o " + folder.string() + flags);
    EXPECT_EQ(second.exitCode, 1) << flags << second.out;
    const std::string refusal = "\nerror: " + folder.string() + ": in use by another hormodular process (PID " +
                                std::to_string(first) + "); wait for it to finish or stop it\n";
    EXPECT_TRUE(("\n" + second.out).ends_with(refusal)) << flags << second.out;
  }
  int status = 0;
  EXPECT_EQ(::waitpid(first, &status, WNOHANG), 0) << "the first study ended before the second was refused";
  // The second removed nothing and left the first's lock as it was.
  for (const auto& name : before) EXPECT_TRUE(fs::exists(folder / name)) << name;
  EXPECT_EQ(readAll(folder / ".hormodular.lock"), std::to_string(first) + "\n");
  ::kill(first, SIGKILL);
  ::waitpid(first, nullptr, 0);
}

}  // namespace
}  // namespace hormodular::study
