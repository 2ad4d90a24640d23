// SPDX-License-Identifier: GPL-3.0-or-later
// The shared mechanisms behind every output and every number (files.hpp).
#include "hormodular/files.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hormodular/numbers.hpp"
#include "hormodular/robot/runner.hpp"
#include "required_tools.hpp"
#include "util/json_input.hpp"

namespace hormodular {
namespace {

namespace fs = std::filesystem;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hormodular-files-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string readAll(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t entries(const fs::path& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), {}));
}

TEST_F(Files, AnOutputAppearsOnlyWhenCommittedAndLeavesNothingBehindOtherwise) {
  {
    OutputFile out(dir_ / "a.txt");
    std::ofstream(out.temporaryPath()) << "half";
    EXPECT_FALSE(fs::exists(dir_ / "a.txt"));
    EXPECT_EQ(out.temporaryPath().extension(), ".txt");
  }  // never committed: the temporary file is gone, nothing else was touched
  EXPECT_EQ(entries(dir_), 0u);
  writeFileAtomically(dir_ / "a.txt", "whole");
  EXPECT_EQ(readAll(dir_ / "a.txt"), "whole");
  EXPECT_EQ(entries(dir_), 1u);
}

TEST_F(Files, ReplacingAFileKeepsItsPermissionsAndALinkStaysALink) {
  writeFileAtomically(dir_ / "target.txt", "old");
  fs::permissions(dir_ / "target.txt", fs::perms::owner_read | fs::perms::owner_write);
  fs::create_symlink("target.txt", dir_ / "link.txt");
  writeFileAtomically(dir_ / "link.txt", "new");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.txt"));
  EXPECT_EQ(readAll(dir_ / "target.txt"), "new");
  EXPECT_EQ(fs::status(dir_ / "target.txt").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

TEST_F(Files, FoldersDanglingLinksAndMissingFoldersAreRefused) {
  fs::create_directories(dir_ / "sub");
  EXPECT_THROW(OutputFile(dir_ / "sub"), Error);
  fs::create_symlink("missing", dir_ / "dangling");
  EXPECT_THROW(OutputFile(dir_ / "dangling"), Error);
  EXPECT_THROW(OutputFile(dir_ / "no/such/file.txt"), Error);
  EXPECT_THROW(OutputFile("-"), Error);  // unless the command allows standard output
  EXPECT_NO_THROW(OutputFile("-", true));
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

TEST_F(Files, AnOutputFolderReplacesOnlyAnEarlierOutputOfItsKind) {
  auto ours = [](const std::string& name) { return name.starts_with("frame-"); };
  {
    OutputFolder out(dir_ / "frames", ".marker", +ours);
    std::ofstream(out.temporaryPath() / "frame-1") << "1";
    out.commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "frames/frame-1"));
  {
    OutputFolder again(dir_ / "frames/", ".marker", +ours);  // the earlier output: may be replaced
    std::ofstream(again.temporaryPath() / "frame-2") << "2";
    again.commit();
  }
  EXPECT_FALSE(fs::exists(dir_ / "frames/frame-1"));
  std::ofstream(dir_ / "frames/mine.txt") << "mine";
  EXPECT_THROW(OutputFolder(dir_ / "frames", ".marker", +ours), Error);
  EXPECT_THROW(OutputFolder(".", ".marker", +ours), Error);
  EXPECT_EQ(readAll(dir_ / "frames/mine.txt"), "mine");
}

TEST_F(Files, AFolderLockRefusesASecondHolderNamingThePid) {
  {
    const FolderLock first(dir_);
    try {
      const FolderLock second(dir_);
      FAIL() << "a second lock was granted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("PID " + std::to_string(::getpid())), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(FolderLock{dir_});  // released with its holder
}

TEST_F(Files, AFolderLockRemovesOnlyALockFileItMade) {
  {
    FolderLock made(dir_);
    made.removeIfCreated();  // a refused run: the folder as it was, empty
  }
  EXPECT_EQ(entries(dir_), 0u);
  { const FolderLock earlier(dir_); }  // a finished run leaves its lock file
  ASSERT_TRUE(fs::exists(dir_ / FolderLock::kFileName));
  {
    FolderLock found(dir_);
    found.removeIfCreated();
  }
  EXPECT_TRUE(fs::exists(dir_ / FolderLock::kFileName));
}

TEST_F(Files, ARegularFileUnderDevIsReplacedNeverAppendedTo) {
  const fs::path shm = "/dev/shm";
  if (!fs::is_directory(shm) || ::access(shm.c_str(), W_OK) != 0)
    SKIP_UNLESS_REQUIRED("no writable /dev/shm on this machine: no regular file under /dev to write");
  const fs::path file = shm / ("hormodular-files-" + std::to_string(::getpid()) + ".csv");
  std::ofstream(file) << "old content\n";
  struct stat before {};
  ASSERT_EQ(::stat(file.c_str(), &before), 0);
  {
    OutputFile out(file);
    EXPECT_FALSE(out.isStream());
    out.write("new\n");
  }
  EXPECT_EQ(readAll(file), "new\n");
  struct stat after {};
  ASSERT_EQ(::stat(file.c_str(), &after), 0);
  EXPECT_NE(after.st_ino, before.st_ino);  // renamed into place, not written in place

  fs::create_symlink(file, dir_ / "link.csv");  // through a link: the target
  writeFileAtomically(dir_ / "link.csv", "newer\n");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.csv"));
  EXPECT_EQ(readAll(file), "newer\n");

  // /proc/self/fd/N naming a regular file: that file, replaced.
  const int fd = ::open(file.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  writeFileAtomically("/proc/self/fd/" + std::to_string(fd), "newest\n");
  ::close(fd);
  EXPECT_EQ(readAll(file), "newest\n");
  EXPECT_TRUE(fs::exists(file));
  fs::remove(file);

  // Streams stay streams.
  EXPECT_TRUE(OutputFile("/dev/null").isStream());
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_TRUE(OutputFile(dir_ / "fifo").isStream());
}

TEST_F(Files, ReadingAFolderOrAMissingFileNamesIt) {
  try {
    readTextFile(dir_);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, dir_.string());
    EXPECT_EQ(e.message(), "is a folder, not a file");
  }
  EXPECT_THROW(readTextFile(dir_ / "missing"), Error);
}

TEST_F(Files, TextFilesLoseTheirByteOrderMarkOnceAndANulByteIsAnError) {
  const std::string bom = "\xEF\xBB\xBF";
  std::ofstream(dir_ / "bom.txt", std::ios::binary) << bom << bom << "60\n";
  EXPECT_EQ(readTextFile(dir_ / "bom.txt"), bom + "60\n");  // a second mark is text: the parser names it
  EXPECT_EQ(readFileBytes(dir_ / "bom.txt"), bom + bom + "60\n");
  std::ofstream(dir_ / "nul.json", std::ios::binary) << std::string("{\"a\": 1,\n\"b\": 2}") + '\0' + "{\"c\": 3}";
  try {
    readTextFile(dir_ / "nul.json");
    FAIL() << "a NUL byte was read as text";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), ((dir_ / "nul.json").string() + ":2: holds a NUL byte: not a text file").c_str());
  }
  EXPECT_EQ(readFileBytes(dir_ / "nul.json").size(), 25u);  // bytes (a mesh, a checkpoint) are read whole
}

TEST(JsonFiles, ErrorsNameTheFileAndLineInOurWords) {
  auto problem = [](const std::string& text) {
    try {
      parseJson(text, "f.json");
    } catch (const Error& e) {
      EXPECT_EQ(e.where().file, "f.json");
      EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(problem("{\n\"a\": 1,\n\"b\": 1e999}"),
            "f.json:3: not valid JSON: number overflow: 1e999 is too large for a double");
  EXPECT_EQ(problem("{\"a\": {\"b\": 1, \"b\": 2}}"),
            "f.json: the key \"b\" is given twice in one object (which one is meant?)");
  EXPECT_EQ(problem("{\"a\": 1,\n\"a\": 1}"),
            "f.json: the key \"a\" is given twice in one object (which one is meant?)");
  EXPECT_EQ(problem(std::string("{\"a\": 1}\n") + '\0' + "junk"), "f.json:2: holds a NUL byte: not JSON text");
  EXPECT_EQ(problem("{\n\"a\": 1,\n}"),
            "f.json:3: not valid JSON: at column 1: unexpected '}'; expected string literal");
  EXPECT_EQ(problem(" \n"), "f.json: is empty: expected JSON text");
  // The same key in two objects, and a key that is a prefix of another, are fine.
  EXPECT_EQ(parseJson("[{\"a\": 1}, {\"a\": 2, \"ab\": {\"a\": 3}}]", "f.json")[1]["ab"]["a"], 3);
}

TEST(NumberReader, FiniteInRangeAndWhole) {
  const NumberRule seconds = NumberRule::positive(3600, " s");
  EXPECT_EQ(readNumber("0.5", seconds, {}, "--x"), 0.5);
  for (const char* bad : {"nan", "inf", "-inf", "1e300", "1e999", "0", "-1", "", "1.5x", " 1", "0x"})
    EXPECT_FALSE(numberProblem(bad, seconds).empty()) << bad;
  // Decimal notation only: what strtod would also take is not a number here.
  for (const char* notDecimal : {"0x10", "0X1p4", "1e", "e5", ".", "+", "1..2", "1e+", "1 ", "1,5", "١"}) {
    EXPECT_EQ(numberProblem(notDecimal, seconds),
              "\"" + std::string(notDecimal) + "\" is not a number (expected a number in (0, 3600] s)");
    EXPECT_FALSE(parseNumber(notDecimal)) << notDecimal;
  }
  for (const char* decimal : {"16", "+16", "16.", ".5", "1.6e1", "1600E-2", "0016"})
    EXPECT_TRUE(numberProblem(decimal, seconds).empty()) << decimal;
  EXPECT_EQ(parseNumber("1600E-2"), 16.0);
  EXPECT_EQ(parseNumber("-.5"), -0.5);
  EXPECT_EQ(numberProblem("-Infinity", seconds), "-Infinity is not a finite number (expected a number in (0, 3600] s)");
  EXPECT_EQ(numberProblem("1e999", seconds), "1e999 is not a finite number (expected a number in (0, 3600] s)");
  EXPECT_EQ(numberProblem("0", seconds), "0 is out of range (expected a number in (0, 3600] s)");
  EXPECT_EQ(numberProblem("nan", seconds), "nan is not a finite number (expected a number in (0, 3600] s)");
  const NumberRule count = NumberRule::wholeBetween(1, 100);
  EXPECT_EQ(numberProblem("2.5", count), "2.5 is not a whole number (expected a whole number in [1, 100])");
  EXPECT_TRUE(numberProblem("7", count).empty());
  try {
    readNumber("900", count, {"f.txt", 3}, "rows");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "f.txt:3: rows: 900 is out of range (expected a whole number in [1, 100])");
  }
  EXPECT_THROW(checkNumber(std::nan(""), NumberRule::anyFinite(), {}, "x"), Error);
}

class StillRobot final : public RobotBackend {
 public:
  int jointCount() const override { return 1; }
  void setJointTargets(std::span<const double>) override {}
  void advance(double seconds) override { time_ += seconds; }
  double time() const override { return time_; }
  std::vector<double> jointAngles() const override { return {0}; }
  std::vector<ModulePose> modulePoses() const override { return {}; }
  std::optional<double> distanceTravelled() const override { return 0; }

 private:
  double time_ = 0;
};

TEST(Runner, StepCountsThatOverflowAreErrorsNotZeroSteps) {
  StillRobot robot;
  OpenLoopController controller(Genotype{{{0, 0, 0}}, 1});
  for (double duration : {1e20, 1e300}) {
    RunOptions options;
    options.duration = duration;
    EXPECT_THROW(runController(robot, controller, options), Error) << duration;
  }
  RunOptions nanComm;
  nanComm.duration = 1;
  nanComm.communicationPeriod = std::nan("");
  EXPECT_THROW(runController(robot, controller, nanComm), Error);
  RunOptions badSample;
  badSample.duration = 1;
  badSample.samplePeriod = std::nan("");
  badSample.sample = [](double, const RobotBackend&) {};
  EXPECT_THROW(runController(robot, controller, badSample), Error);
}

}  // namespace
}  // namespace hormodular
