// SPDX-License-Identifier: GPL-3.0-or-later
// A study killed (kill -9) at every step where a kill can leave a file or the database half made,
// resumed; and two studies on one folder at once, from two processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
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
class StudyKill : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = writeStudy(dir_, {{"name", "killed"},
                              {"robots", {kRobots + "multidof-7-tripod.xml"}},
                              {"gait_models", {"cpg"}},
                              {"seeds", {3, 4}},
                              {"evolve", {{"population", 5}, {"generations", 1}, {"eval_time", 0.3}}}});
    const auto uninterrupted = runShell(study() + (dir_.path() / "reference").string());
    ASSERT_EQ(uninterrupted.exitCode, 0) << uninterrupted.out;
    expected_ = hormodular::testing::studyFilesOf(dir_.path() / "reference");
    ASSERT_NE(expected_.at("study.sqlite").find("status=\"done\""), std::string::npos);
  }

  std::string study() const { return kEvolveBinary + " study " + file_.string() + " --workers 1 -o "; }

  // Kills the study at each step from `first` to `last`, resumes it and compares it with the
  // uninterrupted study; the first step the study ran past (it finished), or last + 1.
  int killAtSteps(int first, int last) {
    for (int step = first; step <= last; ++step) {
      const fs::path folder = dir_.path() / ("killed-at-" + std::to_string(step));
      const auto killedRun =
          runShell("HORMODULAR_TEST_KILL_AT=" + std::to_string(step) + " exec " + study() + folder.string());
      if (!killed(killedRun)) {
        EXPECT_EQ(killedRun.exitCode, 0) << "step " << step << ": " << killedRun.out;
        EXPECT_EQ(hormodular::testing::studyFilesOf(folder), expected_);
        return step;
      }
      const auto resumed = runShell(study() + folder.string() + " --resume");
      EXPECT_EQ(resumed.exitCode, 0) << "killed at step " << step << ", --resume: " << resumed.out;
      const auto files = hormodular::testing::studyFilesOf(folder);
      EXPECT_EQ(files.at("study.sqlite"), expected_.at("study.sqlite")) << "killed at step " << step;
      EXPECT_EQ(files, expected_) << "killed at step " << step;
      if (HasFailure()) return step;
      fs::remove_all(folder);
    }
    return last + 1;
  }

  TempDir dir_{"hormodular-study-kill"};
  fs::path file_;
  std::map<std::string, std::string> expected_;
};

// Two steps each: the database made and study.json to start; per run its three files, the seven
// files of generation 0 (gait-model.txt among them, written once), the six of generation 1, a
// transaction per generation and the one that finishes the run. In four tests, to keep each short.
constexpr int kSteps = 2 * 2 + 2 * 2 * ((3 + 7 + 6) + (2 + 1));

TEST_F(StudyKill, AKillMinus9AtEachOfTheFirstStepsResumesToTheUninterruptedStudyTableByTableAndFileByFile) {
  EXPECT_EQ(killAtSteps(1, 20), 21) << "the study ended before its 20th step";
}

TEST_F(StudyKill, AKillMinus9AtEachOfSteps21To40ResumesToTheUninterruptedStudyTableByTableAndFileByFile) {
  EXPECT_EQ(killAtSteps(21, 40), 41) << "the study ended before its 40th step";
}

TEST_F(StudyKill, AKillMinus9AtEachOfSteps41To60ResumesToTheUninterruptedStudyTableByTableAndFileByFile) {
  EXPECT_EQ(killAtSteps(41, 60), 61) << "the study ended before its 60th step";
}

TEST_F(StudyKill, AKillMinus9AtEachOfTheLastStepsResumesToTheUninterruptedStudyTableByTableAndFileByFile) {
  EXPECT_GE(killAtSteps(61, 1000) - 1, kSteps) << "the kill points are not all reached";
}

TEST(StudyLock, ASecondStudyProcessOnTheSameFolderIsRefusedNamingTheFirstAndChangesNothing) {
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
  // But what comes and goes while the first study runs: SQLite's journal, and the temporary file an
  // atomic write renames into place (".study.json.part-PID-N.json").
  for (const auto& entry : fs::directory_iterator(folder))
    if (const std::string name = entry.path().filename().string();
        !name.starts_with("study.sqlite-") && name.find(".part-") == std::string::npos)
      before.insert(name);
  for (const std::string flags : {"", " --resume"}) {
    const auto second = runShell(kEvolveBinary + " study " + file.string() + " -o " + folder.string() + flags);
    EXPECT_EQ(second.exitCode, 1) << flags << second.out;
    EXPECT_EQ(second.out, "error: " + folder.string() + ": in use by another hormodular process (PID " +
                              std::to_string(first) + "); wait for it to finish or stop it\n")
        << flags;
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
