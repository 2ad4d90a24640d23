// SPDX-License-Identifier: GPL-3.0-or-later
// The binary as a hostile user meets it (issue 12): outputs never destroy data, numbers are never
// silently wrong, bad files get errors naming the place. One test per line of the issue.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_runner.hpp"
#include "hormodular/files.hpp"
#include "required_tools.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exitCode = -1;
  std::string out;  // stdout and stderr
};

Result runShell(const std::string& shellCommand) {
  Result r;
  FILE* pipe = ::popen((shellCommand + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

Result run(const std::string& args) {
  return runShell(std::string(HORMODULAR_BINARY) + " " + args);
}

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";
const std::string kKusanagi = kSource + "/robots/kusanagi-2.xml";
const std::string kGaits = kSource + "/gaits/thesis";

using hormodular::testing::readAll;
using hormodular::testing::writeAll;

// A fresh folder per test, removed afterwards.
class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hormodular-hostile-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  // Everything in the folder, hidden files too, but not the folder's lock.
  std::set<std::string> listing(const std::string& name = "") const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(name.empty() ? dir_ : dir_ / name))
      names.insert(e.path().filename().string());
    return names;
  }
  fs::path dir_;
};

const std::string kTinyEvolve = " --population 5 --generations 1 --eval-time 0.2 --seed 3 --workers 1 --no-video";

// ---- Data loss -------------------------------------------------------------------------------

TEST_F(Hostile, RenderIntoAnExistingFolderNeverDeletesItsFiles) {
  fs::create_directories(at("d"));
  writeAll(at("d/keep.txt"), "mine");
  for (const std::string& output : std::vector<std::string>{at("d"), at("d") + "/", dir_.string(), "."}) {
    const auto r = runShell("cd " + dir_.string() + " && " + HORMODULAR_BINARY + " render " + kTripod + " --gaits " +
                            kGaits + " --time 0.1 -o " + output);
    EXPECT_EQ(r.exitCode, 1) << output << r.out;
    EXPECT_NE(r.out.find("refusing to replace"), std::string::npos) << r.out;
  }
  EXPECT_EQ(readAll(at("d/keep.txt")), "mine");
  EXPECT_EQ(listing(), (std::set<std::string>{"d"}));  // no temporary folder left behind either
  EXPECT_EQ(listing("d"), (std::set<std::string>{"keep.txt"}));
}

TEST_F(Hostile, RenderReplacesOnlyItsOwnEarlierFrames) {
  const std::string base = "render " + kTripod + " --gaits " + kGaits + " --time 0.1 --size 32x32 -o ";
  auto r = run(base + at("frames") + "/");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_TRUE(fs::exists(at("frames/frame-00001.png")));
  r = run(base + at("frames"));  // an earlier render: replaced
  ASSERT_EQ(r.exitCode, 0) << r.out;
  writeAll(at("frames/notes.txt"), "mine");  // now it holds a file of the user's: refused
  r = run(base + at("frames"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_EQ(readAll(at("frames/notes.txt")), "mine");
}

TEST_F(Hostile, EvolveForceRemovesOnlyTheRunsOwnFiles) {
  ASSERT_EQ(run("evolve " + kKusanagi + " --out " + at("run") + kTinyEvolve).exitCode, 0);  // tree protocol
  writeAll(at("run/Todo.txt"), "mine");
  writeAll(at("run/T99.txt"), "my gait table");
  writeAll(at("run/frequencies.txt"), "my frequencies");  // a tree-protocol run writes none
  // A name read from an editable file is no reason to remove a file.
  writeAll(at("run/summary.json"),
           std::regex_replace(readAll(at("run/summary.json")), std::regex("\"gait_table\": \"[^\"]*\""),
                              "\"gait_table\": \"Todo.txt\""));
  const auto r = run("evolve " + kKusanagi + " --out " + at("run") + kTinyEvolve + " --force");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(at("run/Todo.txt")), "mine");
  EXPECT_EQ(readAll(at("run/T99.txt")), "my gait table");
  EXPECT_EQ(readAll(at("run/frequencies.txt")), "my frequencies");
  EXPECT_TRUE(fs::exists(at("run/checkpoint.bin")));
  // The new run wrote its gait tables beside the files it kept, and names what it wrote.
  EXPECT_NE(readAll(at("run/index.txt")).find("kusanagi-2.txt"), std::string::npos);
  EXPECT_TRUE(fs::exists(at("run/kusanagi-2.txt")));
  EXPECT_NE(readAll(at("run/summary.json")).find("\"gait_table\": \"kusanagi-2.txt\""), std::string::npos);
  EXPECT_NE(r.out.find("run folder " + at("run") +
                       ": log.csv, best.genotype, index.txt, kusanagi-2.txt, summary.json, checkpoint.bin"),
            std::string::npos)
      << r.out;
  const auto discovered = run("discover " + kKusanagi + " --gaits " + at("run"));
  EXPECT_EQ(discovered.exitCode, 0) << discovered.out;
}

// A forced restart over a finished cpg run starts clean: the run's own gait-model record goes with its
// tables (it was kept, and the new run then failed on it with the old run already gone). A record
// the old run did not write, for another model, is refused before anything is removed.
TEST_F(Hostile, EvolveForceOverACpgRunStartsCleanOrIsRefusedBeforeRemovingAnything) {
  const std::string cpg = " --gait-model cpg";
  ASSERT_EQ(run("evolve " + kTripod + " --out " + at("run") + kTinyEvolve + cpg).exitCode, 0);
  ASSERT_TRUE(fs::exists(at("run/gait-model.txt")));
  for (const std::string& model : {cpg, std::string(" --gait-model sinusoid"), cpg}) {
    const auto r = run("evolve " + kTripod + " --out " + at("run") + kTinyEvolve + model + " --force");
    ASSERT_EQ(r.exitCode, 0) << model << "\n" << r.out;
    EXPECT_TRUE(fs::exists(at("run/checkpoint.bin"))) << model;
    EXPECT_EQ(fs::exists(at("run/gait-model.txt")), model == cpg) << model;
    const auto walked = run("simulate " + kTripod + " --gaits " + at("run") + " --time 0.5");
    EXPECT_EQ(walked.exitCode, 0) << model << "\n" << walked.out;
  }
  // A record the run did not write (it names another model than run.json's): refused, nothing gone.
  writeAll(at("run/gait-model.txt"), "sinusoid\n");
  const auto before = listing("run");
  const std::string log = readAll(at("run/log.csv"));
  const auto r = run("evolve " + kTripod + " --out " + at("run") + kTinyEvolve + cpg + " --force");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("gait-model.txt: it says this folder holds sinusoid gait tables"), std::string::npos) << r.out;
  EXPECT_EQ(listing("run"), before);
  EXPECT_EQ(readAll(at("run/log.csv")), log);
}

TEST_F(Hostile, EvolveForceRefusesBeforeWorkWhenAFileItKeptWouldBeTakenForTheRunsGaits) {
  const std::string thesis = " --protocol thesis";
  ASSERT_EQ(run("evolve " + kTripod + " --out " + at("thesis") + kTinyEvolve + thesis).exitCode, 0);
  writeAll(at("thesis/T99.txt"), "my gait table");  // a thesis-protocol folder reads every T*.txt
  ASSERT_EQ(run("evolve " + kTripod + " --out " + at("tree") + kTinyEvolve).exitCode, 0);
  writeAll(at("tree/frequencies.txt"), "my frequencies");  // a thesis-protocol run would write over it
  struct Case {
    std::string folder, message;
  };
  for (const auto& c :
       std::vector<Case>{{"thesis", "T99.txt: a thesis-protocol run's folder would read this gait table as its own"},
                         {"tree", "frequencies.txt: this run would write its gait table or frequencies here"}}) {
    const auto before = listing(c.folder);
    const std::string log = readAll(at(c.folder + "/log.csv"));
    const auto r = run("evolve " + kTripod + " --out " + at(c.folder) + kTinyEvolve + thesis + " --force");
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find(c.message + " and no earlier run here wrote it"), std::string::npos) << r.out;
    EXPECT_EQ(listing(c.folder), before);
    EXPECT_EQ(readAll(at(c.folder + "/log.csv")), log);
  }
  EXPECT_EQ(readAll(at("tree/frequencies.txt")), "my frequencies");
}

TEST_F(Hostile, EvolveOutIntoAFolderThatHoldsNoRunIsRefused) {
  fs::create_directories(at("gaits"));
  writeAll(at("gaits/T1.txt"), "1 2 3 4\n");
  for (const std::string& extra : std::vector<std::string>{"", " --force"}) {
    const auto r = run("evolve " + kKusanagi + " --out " + at("gaits") + kTinyEvolve + extra);
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("is not empty and holds no evolution run"), std::string::npos) << r.out;
  }
  EXPECT_EQ(readAll(at("gaits/T1.txt")), "1 2 3 4\n");
  EXPECT_EQ(listing("gaits"), (std::set<std::string>{"T1.txt"}));  // the refused run's lock file is gone too
}

TEST_F(Hostile, ARefusedEvolveLeavesTheFolderAsItFoundIt) {
  // The thesis protocol cannot key a 6-legged walker: refused before the folder is made.
  const std::string walker = kSource + "/robots/walker-6.xml";
  auto r = run("evolve " + walker + " --protocol thesis --out " + at("ev2") + kTinyEvolve);
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("the thesis protocol does not recognise this robot"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(at("ev2")));
  fs::create_directories(at("empty"));
  r = run("evolve " + walker + " --protocol thesis --out " + at("empty/run") + kTinyEvolve);
  EXPECT_EQ(r.exitCode, 1) << r.out;
  r = run("evolve " + walker + " --protocol thesis --out " + at("empty") + kTinyEvolve);
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_TRUE(listing("empty").empty());
  // The retry with a protocol that keys it is a new run, not "already holds an evolution run".
  r = run("evolve " + walker + " --protocol tree --out " + at("ev2") + kTinyEvolve);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_TRUE(fs::exists(at("ev2/checkpoint.bin")));
}

TEST_F(Hostile, ASecondProcessOnALockedRunFolderIsRefusedNamingTheHolder) {
  ASSERT_EQ(run("evolve " + kKusanagi + " --out " + at("run") + kTinyEvolve).exitCode, 0);
  const std::string log = readAll(at("run/log.csv"));
  {
    const hormodular::FolderLock held(at("run"));  // as a running evolve holds it
    const std::string pid = "PID " + std::to_string(::getpid());
    for (const std::string& command :
         std::vector<std::string>{"evolve --resume " + at("run"),
                                  "evolve " + kKusanagi + " --out " + at("run") + kTinyEvolve + " --force"}) {
      const auto r = run(command);
      EXPECT_EQ(r.exitCode, 1) << r.out;
      EXPECT_NE(r.out.find("in use by another hormodular process (" + pid + ")"), std::string::npos) << r.out;
    }
    EXPECT_EQ(readAll(at("run/log.csv")), log);
    EXPECT_TRUE(fs::exists(at("run/.hormodular.lock")));  // not the refused process' to remove
  }
  // The lock dies with its holder: now the run continues.
  const auto r = run("evolve --resume " + at("run"));
  EXPECT_EQ(r.exitCode, 0) << r.out;
}

TEST_F(Hostile, AnOutputThatIsAnInputIsRefused) {
  fs::copy_file(kKusanagi, at("robot.xml"));
  fs::create_symlink(at("robot.xml"), at("alias.xml"));
  const std::string before = readAll(at("robot.xml"));
  for (const std::string& output : std::vector<std::string>{at("robot.xml"), at("alias.xml")}) {
    const auto r = run("export-mjcf " + at("robot.xml") + " -o " + output);
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("is also an input of this command"), std::string::npos) << r.out;
  }
  const std::string genotype = kSource + "/gaits/kusanagi-2.genotype";
  fs::copy_file(genotype, at("g.genotype"));
  auto r = run("simulate " + at("robot.xml") + " --open-loop --params " + at("g.genotype") +
               " --time 0.1 --trajectory " + at("g.genotype"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("is also an input"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("robot.xml")), before);
  EXPECT_EQ(readAll(at("g.genotype")), readAll(genotype));
}

TEST_F(Hostile, OutputsThroughLinksFifosAndStandardOutput) {
  const std::string simulate = "simulate " + kKusanagi + " --open-loop --params " + kSource +
                               "/gaits/kusanagi-2.genotype --time 0.1 --trajectory ";
  writeAll(at("real.csv"), "old");
  fs::create_symlink("real.csv", at("link.csv"));
  ASSERT_EQ(run(simulate + at("link.csv")).exitCode, 0);
  EXPECT_TRUE(fs::is_symlink(at("link.csv")));  // the link stays, its target is replaced
  EXPECT_EQ(readAll(at("real.csv")).rfind("time_s,x_m", 0), 0u);

  for (const std::string& target : std::vector<std::string>{"-", "/dev/stdout", "/proc/self/fd/1"}) {
    const auto r = runShell(std::string(HORMODULAR_BINARY) + " " + simulate + target + " 2>/dev/null");
    EXPECT_EQ(r.exitCode, 0) << target << r.out;
    EXPECT_EQ(r.out.rfind("time_s,x_m", 0), 0u) << target << r.out;  // the CSV first: the report went to stderr
  }

  ASSERT_EQ(::mkfifo(at("fifo").c_str(), 0600), 0);
  const auto r = runShell("cat " + at("fifo") + " > " + at("from-fifo.csv") + " & " + HORMODULAR_BINARY + " " +
                          simulate + at("fifo") + " > /dev/null; wait");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(at("from-fifo.csv")).rfind("time_s,x_m", 0), 0u);
  EXPECT_EQ(fs::status(at("fifo")).type(), fs::file_type::fifo);

  fs::create_symlink("nowhere.csv", at("dangling.csv"));
  const auto dangling = run(simulate + at("dangling.csv"));
  EXPECT_EQ(dangling.exitCode, 1);
  EXPECT_NE(dangling.out.find("which does not exist; refusing to follow it"), std::string::npos) << dangling.out;
  EXPECT_FALSE(fs::exists(at("nowhere.csv")));
}

TEST_F(Hostile, ExportMjcfToStandardOutput) {
  const auto r = runShell(std::string(HORMODULAR_BINARY) + " export-mjcf " + kKusanagi + " -o - 2>/dev/null");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("<mujoco model="), std::string::npos);
}

// ---- Silently wrong results --------------------------------------------------------------------

TEST_F(Hostile, ResumeRefusesAFolderWhosePartsDoNotBelongTogether) {
  ASSERT_EQ(run("evolve " + kKusanagi + " --out " + at("a") + kTinyEvolve).exitCode, 0);
  ASSERT_EQ(run("evolve " + kTripod + " --out " + at("b") + kTinyEvolve).exitCode, 0);
  fs::copy(at("a"), at("mixed"), fs::copy_options::recursive);
  fs::copy_file(at("b/checkpoint.bin"), at("mixed/checkpoint.bin"), fs::copy_options::overwrite_existing);
  auto r = run("evolve --resume " + at("mixed"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("checkpoint.bin: belongs to another run: its robot"), std::string::npos) << r.out;

  fs::copy(at("a"), at("edited"), fs::copy_options::recursive);
  std::string runJson = readAll(at("edited/run.json"));
  runJson = std::regex_replace(runJson, std::regex("\"eval_time_s\": [0-9.]+"), "\"eval_time_s\": 0.4");
  writeAll(at("edited/run.json"), runJson);
  r = run("evolve --resume " + at("edited"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("its evaluation time"), std::string::npos) << r.out;

  fs::copy(at("a"), at("renamed"), fs::copy_options::recursive);
  runJson =
      std::regex_replace(readAll(at("renamed/run.json")), std::regex("\"robot\": \"[^\"]*\""), "\"robot\": \"Other\"");
  writeAll(at("renamed/run.json"), runJson);
  r = run("evolve --resume " + at("renamed"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("run.json: names another robot than robot.xml"), std::string::npos) << r.out;

  struct Edit {
    std::string from, to, message;
  };
  for (const auto& e : std::vector<Edit>{{"\"protocol\": \"tree\"", "\"protocol\": \"thesis\"", "its protocol"},
                                         {"\"seed\": 3", "\"seed\": 999", "its seed"}}) {
    fs::remove_all(at("edited"));
    fs::copy(at("a"), at("edited"), fs::copy_options::recursive);
    const std::string text = readAll(at("edited/run.json"));
    ASSERT_NE(text.find(e.from), std::string::npos) << text;
    writeAll(at("edited/run.json"), std::regex_replace(text, std::regex(e.from), e.to));
    r = run("evolve --resume " + at("edited"));
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("checkpoint.bin: belongs to another run: " + e.message), std::string::npos) << r.out;
  }
}

TEST_F(Hostile, EvaluationTimeInfinityWritesNothing) {
  const auto r = run("evolve " + kKusanagi + " --out " + at("run") + " --eval-time inf");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("--eval-time: inf is not a finite number"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(at("run")));
  fs::create_directories(at("edited"));
  ASSERT_EQ(run("evolve " + kKusanagi + " --out " + at("edited/run") + kTinyEvolve).exitCode, 0);
  writeAll(at("edited/run/run.json"), std::regex_replace(readAll(at("edited/run/run.json")),
                                                         std::regex("\"population\": [0-9]+"), "\"population\": -1"));
  const auto resumed = run("evolve --resume " + at("edited/run"));
  EXPECT_EQ(resumed.exitCode, 1);
  EXPECT_NE(resumed.out.find("run.json: \"population\": -1 is out of range"), std::string::npos) << resumed.out;
}

TEST_F(Hostile, AGenotypeFrequencyOfAGigahertzIsAnError) {
  writeAll(at("fast.genotype"), "60 0 0\n60 0 120\n1e9\n");
  const auto r = run("simulate " + kKusanagi + " --open-loop --params " + at("fast.genotype") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(
      r.out.find(at("fast.genotype") + ":3: frequency f: 1e+09 is out of range (expected a number in [0, 10] Hz)"),
      std::string::npos)
      << r.out;
}

TEST_F(Hostile, SecondJointOrientationRollOrRootIsAnErrorWithItsLine) {
  const std::string robot = readAll(kKusanagi);
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"<Joint>1</Joint>", "<Joint>1</Joint>\n<Joint>5</Joint>", "a second <Joint> in <Module>"},
      {"<Roll>0</Roll>", "<Roll>0</Roll><Roll>90</Roll>", "a second <Roll> in <Orientation>"},
      {"</Orientation>", "</Orientation>\n<Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>90</Yaw></Orientation>",
       "a second <Orientation> in <Module>"},
      {"</ModularRobot>", "</ModularRobot>\n<ModularRobot name=\"other\"/>", "a second root element <ModularRobot>"},
      {"</Connections>", "</Connections>\n<Connections><left connectedTo=\"1\" connector=\"back\"/></Connections>",
       "a second <Connections> in <Module>"},
  };
  for (const auto& c : cases) {
    const size_t at = robot.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    std::string text = robot;
    text.replace(at, c.from.size(), c.to);
    writeAll(this->at("robot.xml"), text);
    const auto r = run("inspect " + this->at("robot.xml"));
    EXPECT_EQ(r.exitCode, 1) << c.message;
    EXPECT_TRUE(std::regex_search(r.out, std::regex("robot\\.xml:[0-9]+: "))) << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
  }
}

TEST_F(Hostile, AnUnknownElementInAModuleIsAWarningWithItsLine) {
  const std::string robot = readAll(kKusanagi);
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"<Joint>1</Joint>", "<Joint>1</Joint>\n<Jiont>2</Jiont>", "ignoring unknown element <Jiont> in module 1"},
      {"<Roll>0</Roll>", "<Roll>0</Roll><Rol>90</Rol>",
       "ignoring unknown element <Rol> in the <Orientation> of module"},
  };
  for (const auto& c : cases) {
    std::string text = robot;
    text.replace(text.find(c.from), c.from.size(), c.to);
    writeAll(at("robot.xml"), text);
    const auto r = run("inspect " + at("robot.xml"));
    EXPECT_EQ(r.exitCode, 0) << r.out;  // the seed's files may carry tags we do not read
    EXPECT_TRUE(std::regex_search(r.out, std::regex("warning: .*robot\\.xml:[0-9]+: " + c.message.substr(0, 30))))
        << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
  }
  // The seed's own files stay as they were: notes for the elements it wrote and we do not read, no warning.
  const auto seed = run("inspect " + kSource + "/tests/data/seed-kusanagi-2.xml");
  EXPECT_EQ(seed.exitCode, 0) << seed.out;
  EXPECT_EQ(seed.out.find("warning"), std::string::npos) << seed.out;
  for (const auto& e : fs::directory_iterator(kSource + "/robots")) {
    const auto r = run("inspect " + e.path().string());
    EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  }
}

// ---- Crashes and unclear errors ----------------------------------------------------------------

TEST_F(Hostile, RenderRefusesBadOutputsBeforeFfmpegStarts) {
  const std::string base = "render " + kTripod + " --gaits " + kGaits + " --time 0.1 ";
  auto r = run(base + "-o /no/such/dir/c.mp4");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("/no/such/dir/c.mp4: cannot write: the folder /no/such/dir does not exist"), std::string::npos)
      << r.out;
  r = run(base + "--size 641x481 -o " + at("x.mp4"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("even width and height, e.g. 642x482"), std::string::npos) << r.out;
  // Frames cannot go to standard output: no folder named "-".
  r = runShell("cd " + dir_.string() + " && " + HORMODULAR_BINARY + " " + base + "-o -");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: -: a video or its frames cannot go to standard output"), std::string::npos) << r.out;
  for (const std::string strip : {"strip", "strip.bmp", "-"}) {
    r = runShell("cd " + dir_.string() + " && " + HORMODULAR_BINARY + " " + base + "--strip 3 -o " + strip);
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find(strip == "-" ? "a strip cannot go to standard output" : "end it in .png, .jpg or .jpeg"),
              std::string::npos)
        << r.out;
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(Hostile, ADeadEncoderIsAnErrorNamingTheOutput) {
  // An ffmpeg that dies at once, like one that hits a full disk.
  fs::create_directories(at("bin"));
  writeAll(at("bin/ffmpeg"), "#!/bin/sh\necho 'ffmpeg: No space left on device' >&2\nexit 1\n");
  fs::permissions(at("bin/ffmpeg"), fs::perms::owner_all);
  fs::create_directories(at("out"));
  const auto r = runShell("PATH=" + at("bin") + ":$PATH " + HORMODULAR_BINARY + " render " + kTripod + " --gaits " +
                          kGaits + " --time 0.5 -o " + at("out/c.mp4"));
  EXPECT_EQ(r.exitCode, 1) << r.out;  // not 141 (SIGPIPE)
  EXPECT_NE(r.out.find("error: " + at("out/c.mp4") + ": ffmpeg"), std::string::npos) << r.out;
  EXPECT_TRUE(listing("out").empty());  // no 0-byte temporary left behind
}

TEST_F(Hostile, MpiRanksAgreeOnABadArgumentAndExitCleanly) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  const auto r = runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n 2 " +
      std::string(HORMODULAR_BINARY) + " evolve " + kKusanagi + " --out " + at("run") + " --mpi --bounds A=5:1");
  EXPECT_NE(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("bounds: A min 5 is greater than max 1"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("backtrace"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Signal"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("rank 1"), std::string::npos) << r.out;  // rank 0 reports it, once
}

TEST_F(Hostile, MpiRanksAgreeOnAMissingRobotFileAndABadCommandLine) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  const std::string mpirun =
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x "
      "ASAN_OPTIONS -n 2 " +
      std::string(HORMODULAR_BINARY) + " evolve ";
  auto count = [](const std::string& text, const std::string& part) {
    size_t n = 0;
    for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
    return n;
  };
  auto r = runShell(mpirun + at("missing.xml") + " --out " + at("run") + " --mpi");
  EXPECT_NE(r.exitCode, 0) << r.out;
  EXPECT_EQ(count(r.out, "error: " + at("missing.xml") + ": cannot open"), 1u) << r.out;
  // One error, ours: no parser's "Runtime error" after it, no advice to read --help about a file.
  const std::vector<std::string> noise = {"rank 1",    "MPI_ABORT",     "ORTE_ERROR_LOG",
                                          "backtrace", "Runtime error", "--help"};
  for (const auto& n : noise) EXPECT_EQ(r.out.find(n), std::string::npos) << n << "\n" << r.out;
  EXPECT_FALSE(fs::exists(at("run")));
  fs::create_directories(at("full"));
  writeAll(at("full/mine.txt"), "mine");
  r = runShell(mpirun + kKusanagi + " --out " + at("full") + " --mpi");
  EXPECT_NE(r.exitCode, 0) << r.out;
  EXPECT_EQ(count(r.out, "error: "), 1u) << r.out;
  EXPECT_EQ(count(r.out, "is not empty and holds no evolution run"), 1u) << r.out;
  for (const auto& n : noise) EXPECT_EQ(r.out.find(n), std::string::npos) << n << "\n" << r.out;

  r = runShell(mpirun + kKusanagi + " --out " + at("run") + " --mpi --eval-time nan");
  EXPECT_NE(r.exitCode, 0) << r.out;
  EXPECT_EQ(count(r.out, "--eval-time: nan is not a finite number"), 1u) << r.out;
}

TEST_F(Hostile, FileErrorsNameTheFileAndNeverALibrarysText) {
  // A robot name that is not UTF-8.
  std::string robot = readAll(kKusanagi);
  robot.replace(robot.find("name=\"") + 6, 0, "\xff");
  writeAll(at("latin1.xml"), robot);
  auto r = run("inspect --json " + at("latin1.xml"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(std::regex_search(r.out, std::regex("latin1\\.xml:[0-9]+: byte 0xFF is not UTF-8"))) << r.out;

  writeAll(at("huge.json"), "{\n\"friction\": 1e999}");
  r = run("export-mjcf " + kKusanagi + " -o " + at("m.xml") + " --settings " + at("huge.json"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find(at("huge.json") + ":2: not valid JSON: number overflow: 1e999 is too large"), std::string::npos)
      << r.out;

  // Servo and board files: the same reader.
  for (const std::string& kind : {std::string("servo"), std::string("board")}) {
    const std::string original =
        readAll(kSource + (kind == "servo" ? "/hardware/servos/futaba-s3003.json" : "/hardware/boards/skymega.json"));
    const size_t mass = original.find("\"mass_g\": ");
    ASSERT_NE(mass, std::string::npos);
    std::string text = original;
    text.replace(mass + 10, text.find_first_of(",\n}", mass + 10) - mass - 10, "1e999");
    writeAll(at(kind + ".json"), text);
    r = run("module-cad --" + kind + " " + at(kind + ".json") + " -o " + at("cad"));
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(kind + "\\.json:[0-9]+: not valid JSON: number overflow: 1e999")))
        << r.out;
    EXPECT_EQ(r.out.find("json.exception"), std::string::npos) << r.out;
    writeAll(at(kind + ".json"), original.substr(0, original.size() / 2));
    r = run("module-cad --" + kind + " " + at(kind + ".json") + " -o " + at("cad"));
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(kind + "\\.json:[0-9]+: not valid JSON: "))) << r.out;
    EXPECT_EQ(r.out.find("json.exception"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("syntax error while parsing"), std::string::npos) << r.out;
  }

  for (const std::string& folder : std::vector<std::string>{dir_.string(), std::string("/proc/self")}) {
    r = run("inspect " + folder);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find(folder + ": is a folder, not a file"), std::string::npos) << r.out;
  }

  fs::create_directories(at("gaits/frequencies.txt"));
  fs::copy_file(kGaits + "/T1.txt", at("gaits/T1.txt"));
  r = run("simulate " + kTripod + " --gaits " + at("gaits") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find(at("gaits/frequencies.txt") + ": is a folder, not a file"), std::string::npos) << r.out;

  for (const std::string& garbage : std::vector<std::string>{"<ModularRobot><!-- never closed", "<ModularRobot a=>",
                                                             "\x01\x02<<>>", "<ModularRobot><![CDATA[ x"}) {
    writeAll(at("garbage.xml"), garbage);
    r = run("inspect " + at("garbage.xml"));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find(at("garbage.xml") + ":1: malformed XML: "), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("XML_"), std::string::npos) << r.out;
  }
  // tinyxml2's own detail is never appended; what it names is said in our words.
  std::string deep;
  for (int i = 0; i < 200; ++i) deep += "<a>";
  const std::vector<std::pair<std::string, std::string>> ourWords = {
      {"<ModularRobot name=\"x\">\n<Module>\n</ModularRobot>", "<Module> is not closed"},
      {deep, "elements are nested more than 100 deep"},
      {"<ModularRobot a=>", "cannot parse an attribute in <ModularRobot>"},
  };
  for (const auto& [garbage, words] : ourWords) {
    writeAll(at("garbage.xml"), garbage);
    r = run("inspect " + at("garbage.xml"));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find(words), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("XMLElement"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("Element nesting"), std::string::npos) << r.out;
  }
}

TEST_F(Hostile, SettingsWithANulByteOrAKeyGivenTwiceAreErrorsNamingTheFile) {
  const std::string base = "export-mjcf " + kKusanagi + " -o " + at("m.xml") + " --settings ";
  // Everything after the NUL would be ignored: here the friction that makes the file wrong.
  writeAll(at("nul.json"), std::string("{\"timestep_s\": 0.001}\n") + '\0' + "{\"friction\": -5}");
  auto r = run(base + at("nul.json"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: " + at("nul.json") + ":2: holds a NUL byte"), std::string::npos) << r.out;
  writeAll(at("twice.json"), "{\"friction\": -5,\n \"friction\": 0.8}");
  r = run(base + at("twice.json"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: " + at("twice.json") + ": the key \"friction\" is given twice"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(at("m.xml")));
}

TEST_F(Hostile, AByteOrderMarkIsAccepted) {
  const std::string bom = "\xEF\xBB\xBF";
  writeAll(at("g.genotype"), bom + readAll(kSource + "/gaits/kusanagi-2.genotype"));
  auto r = run("simulate " + kKusanagi + " --open-loop --params " + at("g.genotype") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  fs::create_directories(at("gaits"));
  for (const auto& e : fs::directory_iterator(kGaits))
    writeAll(at("gaits") + "/" + e.path().filename().string(), bom + readAll(e.path()));
  r = run("simulate " + kTripod + " --gaits " + at("gaits") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 0) << r.out;

  // A tree-protocol folder: index.txt and its tables.
  fs::create_directories(at("tree"));
  for (const auto& e : fs::directory_iterator(kSource + "/gaits/tree"))
    writeAll(at("tree") + "/" + e.path().filename().string(), bom + readAll(e.path()));
  r = run("simulate " + kTripod + " --gaits " + at("tree") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 0) << r.out;

  // A scenario file.
  writeAll(at("events.txt"), bom + readAll(kSource + "/scenarios/tripod-loses-tail.txt"));
  r = run("simulate " + kTripod + " --gaits " + at("tree") + " --scenario " + at("events.txt") + " --time 10.5");
  EXPECT_EQ(r.exitCode, 0) << r.out;

  // A settings file.
  writeAll(at("settings.json"), bom + "{\"friction\": 0.9}");
  r = run("export-mjcf " + kTripod + " -o " + at("m.xml") + " --settings " + at("settings.json"));
  EXPECT_EQ(r.exitCode, 0) << r.out;

  // A normalised vector (22 genes for the tripod), as Octave prints it.
  std::string vector = "v = [";
  for (int i = 0; i < 22; ++i) vector += (i ? ", " : " ") + std::string(i % 2 ? "0.25" : "-0.5");
  writeAll(at("v.txt"), bom + vector + " ];\n");
  r = run("genotype-to-table " + at("v.txt") + " " + kTripod + " --normalized -o " + at("table"));
  EXPECT_EQ(r.exitCode, 0) << r.out;
  // Only one mark is the file's: a second one is text, and an error naming the line.
  writeAll(at("v2.txt"), bom + bom + vector.substr(vector.find('[') + 1) + "\n");
  r = run("genotype-to-table " + at("v2.txt") + " " + kTripod + " --normalized -o " + at("table2"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find(at("v2.txt") + ":1: "), std::string::npos) << r.out;
}

// ---- Every numeric option of every subcommand -------------------------------------------------

// The subcommands `hormodular --help` lists.
std::set<std::string> subcommandsInHelp() {
  const auto help = run("--help").out;
  std::set<std::string> names;
  std::istringstream lines(help.substr(help.find("Subcommands:")));
  std::string line;
  const std::regex entry("^  ([a-z][a-z-]*)\\s");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_search(line, m, entry)) names.insert(m[1]);
  }
  return names;
}

// An option of a subcommand's --help: the type CLI11 shows for its value ("INT", "FLOAT", "TEXT",
// "TEXT:FILE"; empty for a flag), and whether it shows a number's range ("[a … number …]", which
// addNumberOption adds).
struct HelpOption {
  std::string type;
  bool showsRange = false;
  bool numeric() const { return showsRange || type == "INT" || type == "UINT" || type == "FLOAT"; }
};

std::map<std::string, HelpOption> optionsInHelp(const std::string& subcommand) {
  const auto help = run(subcommand + " --help").out;
  std::map<std::string, HelpOption> options;
  std::istringstream lines(help);
  std::string line, current, entry;
  const std::regex optionLine("^\\s+(?:-[a-zA-Z],\\s?)?(--[a-z][a-z-]*)(?: ([A-Z][A-Z0-9_]*)(?=[\\s=:]|$))?");
  auto finish = [&] {
    if (!current.empty())
      options[current].showsRange = std::regex_search(entry, std::regex("\\[a (whole |finite )?number"));
  };
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_search(line, m, optionLine)) {
      finish();
      current = m[1];
      options[current].type = m[2];
      entry.clear();
    }
    entry += line + " ";
  }
  finish();
  options.erase("--help");
  return options;
}

enum class Expect { Rejected, Accepted };

struct OptionCase {
  std::string option;
  std::map<std::string, Expect> values;  // -1 and 0; nan, inf, 1e300, 0x10 and "" are always rejected
};

constexpr Expect R = Expect::Rejected;
constexpr Expect A = Expect::Accepted;

std::vector<OptionCase> runOptions() {
  return {{"--time", {{"-1", R}, {"0", R}}},           {"--comm-period", {{"-1", R}, {"0", R}}},
          {"--control-period", {{"-1", R}, {"0", R}}}, {"--frequency", {{"-1", R}, {"0", A}}},
          {"--imu-noise", {{"-1", R}, {"0", A}}},      {"--seed", {{"-1", R}, {"0", A}, {"4294967296", R}}}};
}
// Finite values here are checked against their documented ranges by SimulationSettings::validate()
// (the test below), which names the setting.
std::vector<OptionCase> simulationOptions() {
  std::vector<OptionCase> list;
  for (const char* o : {"--dt", "--friction", "--torque-limit", "--speed-limit", "--position-gain", "--velocity-gain",
                        "--armature", "--contact-time-constant"})
    list.push_back({o, {{"-1", A}, {"0", A}, {"1e300", A}}});
  list.push_back({"--solver-iterations", {{"-1", R}, {"0", R}, {"1.5", R}, {"010", A}}});
  return list;
}

// The concurrent transport (simulate, discover and evolve).
std::vector<OptionCase> transportOptions() {
  return {{"--loss", {{"-1", R}, {"0", A}, {"1.5", R}}},
          {"--duplicate", {{"-1", R}, {"0", A}, {"1.5", R}}},
          {"--latency-ms", {{"-1", R}, {"0", A}}},
          {"--drift-ppm", {{"-1", R}, {"0", A}, {"200000", R}}}};
}

std::vector<OptionCase> join(std::vector<OptionCase> a, const std::vector<OptionCase>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Every subcommand, as a command that fails fast after its options are read (a robot file that
// does not exist, a folder it cannot write in), so an accepted value shows as an error about
// something else; with the numeric options it has.
struct Subcommand {
  std::string command;
  std::vector<OptionCase> options;
  std::string name() const { return command.substr(0, command.find(' ')); }
};

std::vector<Subcommand> everySubcommand() {
  const std::string missing = "/no/such/robot.xml";
  return {
      {"simulate " + missing, join(join(join(runOptions(), simulationOptions()), transportOptions()),
                                   {{"--sample-period", {{"-1", R}, {"0", R}}},
                                    {"--waypoint-radius", {{"-1", R}, {"0", R}, {"101", R}, {"0.3", A}}}})},
      {"discover " + missing, join(transportOptions(), {{"--seed", {{"-1", R}, {"0", A}}}})},
      {"render " + missing + " -o /tmp/x.mp4",
       join(join(runOptions(), simulationOptions()),
            {{"--fps", {{"-1", R}, {"0", R}, {"0.001", R}, {"0.01", A}, {"240", A}, {"241", R}}},
             {"--strip", {{"-1", R}, {"0", A}}},
             {"--camera-distance", {{"-1", R}, {"0", R}}}})},
      {"view " + missing, join(runOptions(), simulationOptions())},
      {"drive " + missing + " --port /no/such/port",
       join(join(runOptions(), simulationOptions()),
            {{"--step-ms", {{"-1", R}, {"0", R}}}, {"--boot-timeout-ms", {{"-1", R}, {"0", R}}}})},
      {"evolve " + missing + " --out /no/such/folder",
       join(join(simulationOptions(), transportOptions()), {{"--population", {{"-1", R}, {"0", R}}},
                                                            {"--generations", {{"-1", R}, {"0", R}}},
                                                            {"--eval-time", {{"-1", R}, {"0", R}}},
                                                            {"--seed", {{"-1", R}, {"0", A}}},
                                                            {"--workers", {{"-1", R}, {"0", R}}},
                                                            {"--terrain-seeds", {{"-1", R}, {"0", R}, {"1.5", R}}}})},
      {"study " + kSource + "/studies/thesis.json -o /no/such/folder", {{"--workers", {{"-1", R}, {"0", R}}}}},
      // --modules 3:2 stops every accepted number after the options are read, before anything is written.
      {"evolve-body --out /no/such/folder --modules 3:2",
       {{"--bodies", {{"-1", R}, {"0", R}}},
        {"--population", {{"-1", R}, {"0", R}}},
        {"--batch", {{"-1", R}, {"0", R}}},
        {"--crossover", {{"-1", R}, {"0", A}, {"1", A}, {"1.5", R}}},
        {"--max-depth", {{"-1", R}, {"0", R}, {"251", R}}},
        {"--seed", {{"-1", R}, {"0", A}, {"4294967296", R}}},
        {"--inner-budget", {{"-1", R}, {"0", R}}},
        {"--inner-population", {{"-1", R}, {"0", R}}},
        {"--eval-time", {{"-1", R}, {"0", R}}},
        {"--workers", {{"-1", R}, {"0", R}}}}},
      {"export-mjcf " + missing + " -o /tmp/x.xml", simulationOptions()},
      {"evolve-rule --out /no/such/folder",
       {{"--hidden", {{"-1", R}, {"0", A}, {"32", A}, {"33", R}, {"1.5", R}}},
        {"--population", {{"-1", R}, {"0", R}, {"4", R}, {"5", A}}},
        {"--generations", {{"-1", R}, {"0", R}}},
        {"--seed", {{"-1", R}, {"0", A}, {"4294967296", R}}},
        {"--eval-time", {{"-1", R}, {"0", R}}},
        {"--sigma", {{"-1", R}, {"0", R}, {"1", A}, {"1.5", R}}},
        {"--workers", {{"-1", R}, {"0", R}}}}},
      {"board --firmware /no/such/folder", {{"--boards", {{"-1", R}, {"0", R}}}, {"--seconds", {{"-1", R}, {"0", A}}}}},
      {"id", {{"--decode", {{"-1", R}, {"0", A}}}}},
      {"generate-robot -o /no/such/folder/robot.xml",
       {{"--tree", {{"-1", R}, {"0", R}, {"1.5", R}, {"3", A}, {"250", A}, {"251", R}, {"10001", R}}},
        {"--snake", {{"-1", R}, {"0", R}, {"3", A}, {"250", A}, {"251", R}}},
        {"--seed", {{"-1", R}, {"0", A}, {"1.5", R}, {"4294967296", R}}}}},
      {"module-cad --servo /no/such/servo.json -o /no/such/folder",
       {{"--infill", {{"-1", R}, {"0", R}, {"0.3", A}, {"1", A}, {"1.5", R}}}}},
      {"inspect " + missing, {}},
      {"genotype-to-table " + kSource + "/gaits/kusanagi-2.genotype " + kKusanagi + " -o /no/such/folder", {}},
      {"plot " + kSource + "/README.md -o /no/such/folder",
       {{"--waypoint-radius", {{"-1", R}, {"0", R}, {"101", R}, {"0.3", A}}}}},
      {"module-firmware --gaits " + kSource + "/gaits/tree -o /no/such/folder/module.c", {}},
  };
}

// The new name options too: given empty, an error naming the option, never the default.
TEST(HostileNames, TheGaitModelOptionsRefuseEmptyTwiceWrongCommandAndBadCompany) {
  const std::pair<std::string, std::string> cases[] = {
      {"simulate " + kTripod + " --gait-model ''", "--gait-model: the value is empty"},
      {"simulate " + kTripod + " --protocol ''", "--protocol: the value is empty"},
      {"evolve " + kTripod + " --out /no/such/folder --gait-model ''", "--gait-model: the value is empty"},
      {"discover " + kTripod + " --protocol ''", "--protocol: the value is empty"},
      {"genotype-to-table " + kSource + "/gaits/kusanagi-2.genotype " + kSource +
           "/robots/kusanagi-2.xml -o /no/such/folder --gait-model ''",
       "--gait-model: the value is empty"},
      {"evolve " + kTripod + " --out /no/such/folder --gait-model square",
       "--gait-model: \"square\" is not a gait model"},
      {"simulate " + kTripod + " --gait-model cpg --gait-model cpg", "--gait-model: given 2 times; give it once"},
      {"discover " + kTripod + " --no-default-gait", "this command does not take: --no-default-gait"},
      {"inspect " + kTripod + " --no-default-gait", "this command does not take: --no-default-gait"},
      {"simulate " + kTripod + " --open-loop --params " + kSource +
           "/gaits/thesis/multidof-7-tripod.genotype --gait-model cpg",
       "--gait-model and --no-default-gait apply to the hormone controller, not to --open-loop"},
      {"simulate " + kTripod + " --open-loop --params " + kSource +
           "/gaits/thesis/multidof-7-tripod.genotype --no-default-gait",
       "--gait-model and --no-default-gait apply to the hormone controller, not to --open-loop"},
      {"evolve " + kTripod + " --out /no/such/folder --bounds K=0:3", "the sinusoid gait model has no gene K"},
      {"evolve " + kTripod + " --out /no/such/folder --gait-model cpg --bounds K=0:inf",
       "bounds: \"inf\" is not a number"},
      {"evolve " + kTripod + " --out /no/such/folder --loss 0.1 --protocol thesis",
       "the thesis protocol does not run on the concurrent transport"},
      {"simulate " + kTripod + " --program ''", "--program: the value is empty"},
      {"simulate " + kTripod + " --program java", "--program: \"java\" is not a module program (cpp or firmware)"},
      {"simulate " + kTripod + " --program firmware --program cpp", "--program: given 2 times; give it once"},
      {"simulate " + kTripod + " --program firmware --gaits " + kSource + "/gaits/thesis",
       "--program firmware: the module firmware speaks the tree protocol, not the thesis protocol (give --gaits a "
       "tree-protocol gait folder, such as gaits/tree)"},
      {"simulate " + kTripod + " --program firmware --gaits " + kSource + "/gaits/tree --gait-model cpg-feedback",
       "--program firmware: the module firmware runs the sinusoid, cpg or rule:FILE gait model, not cpg-feedback"},
      {"simulate " + kTripod + " --open-loop --params " + kSource +
           "/gaits/thesis/multidof-7-tripod.genotype --program firmware",
       "a module program runs in the hormone controller, not with --open-loop"},
      {"discover " + kTripod + " --program firmware --protocol thesis", "the module firmware speaks the tree protocol"},
      {"inspect " + kTripod + " --program firmware", "this command does not take: --program firmware"},
      {"simulate " + kTripod + " --gaits " + kSource + "/gaits/tree --emulate-modules --comm-period 0.2 --time 1",
       "--emulate-modules: the module firmware communicates every 100 ms (every fifth servo frame), so --comm-period "
       "0.2 does not apply"},
  };
  for (const auto& [command, expected] : cases) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << command << "\n" << r.out;
  }
}

// The application layer's errors name options as the CLI spells them (Python's twin:
// tests/python/test_option_names.py, the same errors in Python's keywords).
TEST(HostileNames, ApplicationLayerErrorsNameTheFlags) {
  const std::string genotype = kSource + "/gaits/thesis/multidof-7-tripod.genotype";
  const std::string losesTail = kSource + "/scenarios/tripod-loses-tail.txt";
  const std::pair<std::string, std::string> cases[] = {
      {"simulate " + kTripod + " --frequency 1 --time 1",
       "--frequency applies to a genotype (--open-loop --params GENOTYPE)"},
      {"simulate " + kTripod + " --open-loop --time 1", "--open-loop needs --params GENOTYPE"},
      {"simulate " + kTripod + " --params " + genotype + " --time 1", "--params needs --open-loop"},
      {"simulate " + kTripod + " --gaits " + kSource + "/gaits/thesis --scenario " + losesTail + " --time 12",
       "--scenario: the thesis protocol does not follow a robot that changes (--protocol tree, or a tree gait "
       "folder)"},
      {"simulate " + kTripod + " --protocol thesis --gaits " + kSource + "/gaits/thesis --loss 0.1 --time 1",
       "the concurrent transport (--loss, --duplicate, --latency-ms, --drift-ppm, --random-phase, clock events): the "
       "thesis protocol does not run on it (--protocol tree)"},
      {"discover " + kTripod + " --emulate-modules --loss 0.1 --gaits " + kSource + "/gaits/tree",
       "--emulate-modules: the links are the modules' own UART wires, so --loss, --duplicate, --latency-ms and "
       "--random-phase do not apply (--drift-ppm sets each module's resonator error)"},
      {"render " + kTripod + " -o /no/such/folder/walk.mp4 --size 161x120 --time 1",
       "--size 161x120: an .mp4 (H.264) needs an even width and height, e.g. 162x120"},
      {"discover " + kTripod + " --protocol thesis --loss 0.1",
       "the concurrent transport (--loss, --duplicate, --latency-ms, --drift-ppm, --random-phase) needs the tree "
       "protocol"},
  };
  for (const auto& [command, expected] : cases) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << command << "\n" << r.out;
  }
}

TEST(HostileNumbers, TheTableHoldsEverySubcommand) {
  std::set<std::string> covered;
  for (const auto& sub : everySubcommand()) covered.insert(sub.name());
  EXPECT_EQ(covered, subcommandsInHelp()) << "the table must hold every subcommand";
}

// One test per subcommand: each spawns a few dozen short commands, so none comes near its timeout
// (one test for all of them took 61 s in the release build and ran into 300 s under ASan).
void PrintTo(const Subcommand& sub, std::ostream* out) {
  *out << sub.command;
}

class HostileNumbersOf : public ::testing::TestWithParam<Subcommand> {};

TEST_P(HostileNumbersOf, EveryNumericOptionIsCheckedAndNamedInItsError) {
  const Subcommand& sub = GetParam();
  std::vector<std::pair<std::string, std::string>> failures;
  std::set<std::string> tested, numeric;
  for (const auto& [option, shown] : optionsInHelp(sub.name())) {
    if (!shown.numeric()) continue;
    numeric.insert(option);
    EXPECT_TRUE(shown.showsRange) << sub.name() << " " << option << " (" << shown.type
                                  << ") is numeric but shows no range: register it with addNumberOption";
  }
  for (const auto& c : sub.options) {
    tested.insert(c.option);
    EXPECT_TRUE(c.values.count("-1") && c.values.count("0")) << c.option << ": say what -1 and 0 do";
    auto values = c.values;
    for (const char* always : {"nan", "inf", "1e300", "0x10", ""}) values.emplace(always, R);
    for (const auto& [value, expect] : values) {
      const auto r = run(sub.command + " " + c.option + " '" + value + "'");
      const std::string named = "error: " + c.option + ": ";
      const bool rejected = r.exitCode == 1 && r.out.rfind(named, 0) == 0;
      const bool ok = expect == R ? rejected : r.out.find(c.option + ":") == std::string::npos && r.exitCode != 105;
      if (!ok) failures.emplace_back(sub.command + " " + c.option + " '" + value + "'", r.out);
      if (expect == R && rejected) {
        EXPECT_NE(r.out.find(value), std::string::npos) << "the message shows the value: " << r.out;
      }
    }
  }
  EXPECT_EQ(tested, numeric) << sub.name() << ": the table must cover every numeric option";
  for (const auto& [command, out] : failures) ADD_FAILURE() << command << "\n" << out;
}

TEST_P(HostileNumbersOf, AnEmptyValueIsAnErrorNamingTheOption) {
  const Subcommand& sub = GetParam();
  for (const auto& [option, shown] : optionsInHelp(sub.name())) {
    if (shown.type.empty()) continue;  // a flag
    const auto r = run(sub.command + " " + option + " ''");
    EXPECT_EQ(r.exitCode, 1) << sub.name() << " " << option << " '': " << r.out;
    EXPECT_EQ(r.out.rfind("error: " + option + ": ", 0), 0u) << sub.name() << " " << option << " '': " << r.out;
  }
}

INSTANTIATE_TEST_SUITE_P(EverySubcommand, HostileNumbersOf, ::testing::ValuesIn(everySubcommand()),
                         [](const ::testing::TestParamInfo<Subcommand>& info) {
                           std::string name;
                           for (char c : info.param.name()) name += c == '-' ? '_' : c;
                           return name;
                         });

TEST(HostileNumbers, IntegersAreReadInPlainDecimal) {
  // "010" is ten, never octal eight (CLI11 alone reads integers in base 0).
  EXPECT_EQ(run("id --decode 010").out, run("id --decode 10").out);
  EXPECT_NE(run("id --decode 010").out, run("id --decode 8").out);
}

TEST(HostileNumbers, AnOptionThatNamesSomethingIsNeverSilentlyItsDefaultWhenEmpty) {
  const auto r = run("simulate " + kTripod + " --gaits " + kGaits + " --time 0.1 --protocol ''");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: --protocol: the value is empty"), std::string::npos) << r.out;
}

TEST(HostileNumbers, AnOptionGivenTwiceOrOfAnotherCommandIsAnErrorInOurWords) {
  for (const std::string& command : {std::string("render ") + kKusanagi + " --fps 10 --fps 20 -o /tmp/x.mp4",
                                     std::string("generate-robot --snake 3 --snake 4 -o /tmp/x.xml")}) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command;
    EXPECT_NE(r.out.find(": given 2 times; give it once"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("At Most"), std::string::npos) << r.out;
  }
  const auto r = run("simulate " + kKusanagi + " --fps 10");  // render's option
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out.rfind("error: this command does not take: --fps 10\n", 0), 0u) << r.out;
}

TEST(HostileNumbers, AFlagGivenTwiceIsAnErrorAtEveryDepth) {
  // Flags as options: "--json --json" is a slip, said as for an option given twice, in a subcommand's
  // subcommand too (study report). --help given twice still helps.
  for (const auto& [command, flag] : std::vector<std::pair<std::string, std::string>>{
           {"simulate " + kTripod + " --gaits " + kGaits + " --time 0.1 --json --json", "--json"},
           {"simulate " + kTripod + " --gaits " + kGaits + " --time 0.1 --emulate-modules --emulate-modules",
            "--emulate-modules"},
           {"inspect " + kTripod + " --complete --complete", "--complete"},
           {"study report /no/such/study.db --json --json", "--json"}}) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find("error: " + flag + ": given 2 times; give it once"), std::string::npos) << command << "\n"
                                                                                                 << r.out;
  }
  EXPECT_EQ(run("inspect --help --help").exitCode, 0);
}

TEST(HostileNumbers, AnEmptyPathIsSaidToBeEmptyNotMissing) {
  for (const auto& [command, option] : std::vector<std::pair<std::string, std::string>>{
           {"module-firmware --gaits '' -o /no/such/module.hex", "--gaits"},
           {"simulate " + kTripod + " --gaits ''", "--gaits"},
           {"simulate '' --time 0.1", "robot"},
           {"plot '' -o /no/such/plots", "input"}}) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(option + ": the value is empty"), std::string::npos) << command << "\n" << r.out;
    EXPECT_EQ(r.out.find("does not exist"), std::string::npos) << command << "\n" << r.out;
  }
}

// The options that name a registered thing or a file: --fitness (simulate, evolve) and --plugin
// (before the subcommand). A number, an empty value, one given twice or on another command is
// refused in our words, naming the option; nothing is written.
TEST(HostileNumbers, FitnessAndPluginOptionsRefuseNumbersEmptyTwiceAndTheWrongCommand) {
  const std::string simulate = "simulate " + kTripod + " --time 0.1";
  const std::string evolve = "evolve " + kTripod + " --out /tmp/hormodular-hostile-fitness";
  for (const std::string& command : {simulate, evolve})
    for (const std::string value : {"nan", "inf", "0", "-1", "1e300"}) {
      const auto r = run(command + " --fitness " + value);
      EXPECT_EQ(r.exitCode, 1) << command << " " << value << "\n" << r.out;
      EXPECT_EQ(
          r.out.rfind("error: --fitness: \"" + value +
                          "\" is not a fitness measure (known: cost-of-transport, direction, speed, target or turn)",
                      0),
          0u)
          << r.out;
      // The measures' numbers: the heading, the target's y, the turn's direction.
      for (const auto& [spec, number] : std::vector<std::pair<std::string, std::string>>{
               {"direction:", "the heading"}, {"target:1:", "the y"}, {"turn:", "the direction"}}) {
        if (value == "0" || value == "-1") {  // in range for each (turn: either way, clockwise)
          if (command != simulate) continue;  // a whole evolution run
          const auto valid = run(command + " --fitness " + spec + value);
          EXPECT_EQ(valid.exitCode, 0) << command << " " << spec << value << "\n" << valid.out;
          continue;
        }
        const auto numbered = run(command + " --fitness " + spec + value);
        EXPECT_EQ(numbered.exitCode, 1) << command << " " << spec << value << "\n" << numbered.out;
        EXPECT_EQ(numbered.out.rfind("error: --fitness: " + number + " " + value, 0), 0u) << numbered.out;
      }
    }
  for (const std::string value : {"nan", "inf", "0", "1e300"}) {
    const auto r = run("--plugin " + value + " " + simulate);
    EXPECT_EQ(r.exitCode, 1) << value << "\n" << r.out;
    EXPECT_EQ(r.out, "error: plugin " + value + ": does not exist\n");
  }
  const std::vector<std::pair<std::string, std::string>> refused{
      {"--plugin -1 " + simulate, "error: --plugin: needs a plugin file after it"},
      {"--plugin '' " + simulate, "error: --plugin: the value is empty"},
      {"--plugin", "error: --plugin: needs a plugin file after it"},
      {"--plugin /no/a.so --plugin /no/b.so " + simulate, "error: plugin /no/a.so: does not exist"},
      {simulate + " --plugin /no/a.so", "error: this command does not take: --plugin /no/a.so"},
      {simulate + " --fitness speed --fitness speed", "error: --fitness: given 2 times; give it once"},
      {evolve + " --fitness speed --fitness speed", "error: --fitness: given 2 times; give it once"},
      {"discover " + kTripod + " --fitness speed", "error: this command does not take: --fitness speed"},
      {simulate + " --fitness speed:1e300", "error: --fitness: \"speed:1e300\" is not of the form speed"},
  };
  for (const auto& [command, expected] : refused) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(expected, 0), 0u) << command << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists("/tmp/hormodular-hostile-fitness"));
}

// CLI11's own phrases never reach the user: a missing argument or value, a path that is not there or
// of the wrong kind, a word not in a list, no subcommand. Each is said in our words, naming what
// is wrong, with exit code 1.
TEST(HostileNumbers, ParseErrorsAreInOurWordsNeverCli11s) {
  const std::vector<std::string> cli11Phrases = {"File does not exist",   "Directory does not exist",
                                                 "Path does not exist",   "is actually a",
                                                 "required TEXT missing", " is required",
                                                 "A subcommand",          " not in {",
                                                 "Expected exactly",      "Could not convert",
                                                 "required but received", "FAILED"};
  for (const auto& [command, ours] : std::vector<std::pair<std::string, std::string>>{
           {"inspect", "<robot> is missing: the command needs it"},
           {"export-mjcf " + kTripod, "--output is missing: the command needs it"},
           {"simulate " + kTripod + " --gaits", "--gaits: needs a value after it"},
           {"simulate " + kTripod + " --gaits /no/such/gaits", "--gaits: /no/such/gaits does not exist"},
           {"simulate " + kTripod + " --gaits " + kTripod, "--gaits: " + kTripod + " is a file, not a folder"},
           {"simulate /no/such/robot.xml", "/no/such/robot.xml: cannot open: No such file or directory"},
           {"simulate " + kGaits, kGaits + ": is a folder, not a file"},
           {"evolve --resume /no/such/run", "--resume: /no/such/run does not exist"},
           {"plot /no/such/run -o /no/such/plots", "input: /no/such/run does not exist"},
           {"plot " + kGaits + " -o /no/such/plots --format jpg", "--format: jpg is not one of png, svg"},
           {"simulate " + kTripod + " --physics fast", "--physics: fast is not one of"},
           {"generate-robot", "generate-robot needs --tree N or --snake N"},
           {"", "no subcommand given"}}) {
    const auto r = run(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(ours), std::string::npos) << command << "\n" << r.out;
    for (const auto& phrase : cli11Phrases)
      EXPECT_EQ(r.out.find(phrase), std::string::npos) << command << "\n" << r.out;
  }
}

TEST(HostileNumbers, SimulationSettingsOutOfRangeNameTheSetting) {
  const std::string base =
      "simulate " + kKusanagi + " --open-loop --params " + kSource + "/gaits/kusanagi-2.genotype --time 0.1 ";
  const std::map<std::string, std::string> settingOf = {{"--dt", "timestep"},
                                                        {"--torque-limit", "torque limit"},
                                                        {"--speed-limit", "speed limit"},
                                                        {"--position-gain", "servo position gain"},
                                                        {"--velocity-gain", "servo velocity gain"},
                                                        {"--contact-time-constant", "contact time constant"},
                                                        {"--friction", "friction"},
                                                        {"--armature", "armature"}};
  for (const auto& [option, setting] : settingOf) {
    for (const std::string& value : std::vector<std::string>{"-1", "1e300"}) {
      const auto r = run(base + option + " " + value);
      EXPECT_EQ(r.exitCode, 1) << option;
      EXPECT_EQ(r.out.rfind("error: " + setting + " ", 0), 0u) << option << ": " << r.out;
      EXPECT_NE(r.out.find("is out of range"), std::string::npos) << option << ": " << r.out;
    }
  }
}

// ---- Round 3: gait folders are written only where the program may write ------------------------

// A copy of the shipped tree gait folder, and the tripod's line of its index.
class HostileGaitFolder : public Hostile {
 protected:
  void SetUp() override {
    Hostile::SetUp();
    fs::copy(kSource + "/gaits/tree", at("gaits"));
  }
  // index.txt with the tripod's table renamed to `table`.
  void indexTripodTableAs(const std::string& table) {
    std::string index = readAll(at("gaits/index.txt"));
    const size_t at = index.find("multidof-7-tripod.txt");
    index.replace(at, std::string("multidof-7-tripod.txt").size(), table);
    writeAll(this->at("gaits/index.txt"), index);
  }
};

TEST_F(HostileGaitFolder, ATableThisProgramWroteIsReplaced) {
  const auto r =
      run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(at("gaits/multidof-7-tripod.txt")), readAll(kSource + "/gaits/tree/multidof-7-tripod.txt"));
}

TEST_F(HostileGaitFolder, AnIndexNamingAUsersFileNeverGetsItReplaced) {
  writeAll(at("gaits/notes.txt"), "my notes\n");
  indexTripodTableAs("notes.txt");
  const std::string index = readAll(at("gaits/index.txt"));
  const auto r =
      run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("notes.txt: is not a gait table"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("replaces only the gait files it wrote"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("gaits/notes.txt")), "my notes\n");
  EXPECT_EQ(readAll(at("gaits/index.txt")), index);
}

TEST_F(HostileGaitFolder, AnIndexNamingItselfOrOneTableTwiceIsAnErrorWithItsLine) {
  indexTripodTableAs("index.txt");
  std::string index = readAll(at("gaits/index.txt"));
  auto r =
      run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("index.txt:3: the table cannot be the index index.txt itself"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("gaits/index.txt")), index);
  // The tripod's line names the quad's table: writing one would change the other.
  fs::copy_file(kSource + "/gaits/tree/index.txt", at("gaits/index.txt"), fs::copy_options::overwrite_existing);
  indexTripodTableAs("multidof-9-quad.txt");
  index = readAll(at("gaits/index.txt"));
  r = run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("index.txt:4: the table multidof-9-quad.txt is also the table of line 3"), std::string::npos)
      << r.out;
  EXPECT_EQ(readAll(at("gaits/multidof-9-quad.txt")), readAll(kSource + "/gaits/tree/multidof-9-quad.txt"));
  // simulate reads the same rule.
  r = run("simulate " + kTripod + " --gaits " + at("gaits") + " --time 0.1");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("is also the table of line 3"), std::string::npos) << r.out;
}

TEST_F(HostileGaitFolder, ALinkIsNeverFollowedOutOfTheFolder) {
  writeAll(at("outside.txt"), "a file outside the gait folder\n");
  fs::remove(at("gaits/multidof-7-tripod.txt"));
  fs::create_symlink(at("outside.txt"), at("gaits/multidof-7-tripod.txt"));
  auto r =
      run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("multidof-7-tripod.txt: is a link"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("outside.txt")), "a file outside the gait folder\n");
  EXPECT_TRUE(fs::is_symlink(at("gaits/multidof-7-tripod.txt")));
  // Even a link to a real gait table elsewhere: the folder's own files only.
  fs::remove(at("gaits/multidof-7-tripod.txt"));
  fs::copy_file(kSource + "/gaits/tree/multidof-7-tripod.txt", at("table-elsewhere.txt"));
  fs::create_symlink(at("table-elsewhere.txt"), at("gaits/multidof-7-tripod.txt"));
  r = run("genotype-to-table " + kSource + "/gaits/tree/multidof-9-quad.genotype " + kSource +
          "/robots/multidof-9-quad.xml -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 0) << r.out;  // another configuration's table is not touched
  r = run("genotype-to-table " + kSource + "/gaits/tree/multidof-7-tripod.genotype " + kTripod + " -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  // The index itself as a link.
  fs::rename(at("gaits/index.txt"), at("index-elsewhere.txt"));
  fs::create_symlink(at("index-elsewhere.txt"), at("gaits/index.txt"));
  const std::string index = readAll(at("index-elsewhere.txt"));
  r = run("genotype-to-table " + kSource + "/gaits/tree/multidof-9-quad.genotype " + kSource +
          "/robots/multidof-9-quad.xml -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("index.txt: is a link"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("index-elsewhere.txt")), index);
}

TEST_F(Hostile, AThesisGaitFolderReplacesOnlyItsOwnTablesAndNeverThroughALink) {
  fs::copy(kSource + "/gaits/thesis", at("gaits"));
  const std::string genotype = kSource + "/gaits/thesis/multidof-7-tripod.genotype";
  writeAll(at("outside.txt"), "outside\n");
  fs::remove(at("gaits/T1.txt"));
  fs::create_symlink(at("outside.txt"), at("gaits/T1.txt"));
  auto r = run("genotype-to-table " + genotype + " " + kTripod + " --protocol thesis -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("T1.txt: is a link"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(at("outside.txt")), "outside\n");
  fs::remove(at("gaits/T1.txt"));
  writeAll(at("gaits/frequencies.txt"), "not a frequency table\n");
  r = run("genotype-to-table " + genotype + " " + kTripod + " --protocol thesis -o " + at("gaits"));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("frequencies.txt: is not a frequency table"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(at("gaits/T1.txt")));
}

TEST(HostileDiscovery, HeavyLossNeverReportsWrongKeysAsFound) {
  // Tripod, 60 % loss, seed 4: the modules end with another signature than the lossless run's.
  auto r = run("discover " + kTripod + " --loss 0.6 --seed 4");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(r.out.find("holds its final key"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not settled"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the lossless run does not give"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("discovery    "), std::string::npos) << "no step count is claimed: " << r.out;
  r = run("discover " + kTripod + " --loss 0.6 --seed 4 --json");
  EXPECT_NE(r.out.find("\"settled\": false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"disagreeing\": ["), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"discovery_steps\": null"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"discovery_steps\": -"), std::string::npos) << r.out;
  // At 30 % loss the same robot settles, with the lossless signature.
  r = run("discover " + kTripod + " --loss 0.3 --seed 4 --json");
  EXPECT_EQ(r.out.find("\"settled\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"configuration\": \"d1bee0075212a031\""), std::string::npos) << r.out;
}

}  // namespace

namespace {

// --terrain on every command that simulates: a bad spec is refused naming the flag before any
// work starts (no output written); drive refuses any terrain; evolve takes several.
TEST_F(Hostile, TerrainsAreRefusedBeforeAnyWorkAndDriveRefusesThem) {
  const std::string csv = at("map.csv");
  writeAll(csv, "0,0.5\n0,nan\n");
  const std::pair<std::string, std::string> bad[] = {
      {"slope:95", "--terrain: the slope 95 is out of range"},
      {"rough:-1:0.2", "--terrain: the amplitude -1 is out of range"},
      {"rough:0.02:0", "--terrain: the wavelength 0 is out of range"},
      {"lava", "--terrain: unknown terrain \"lava\""},
      {"heightmap:" + csv + ":1:1:0.1", "map.csv:2: cell 2: the height nan is not a finite number"},
      {"heightmap:" + csv + ":1:1:inf", "--terrain: the heightmap's highest height inf"},
      {"flat,friction=1e300", "--terrain: the ground's friction 1e300 is out of range"},
  };
  const std::string commands[] = {
      "simulate " + kTripod + " --time 1 --json",
      "render " + kTripod + " --time 1 -o " + at("out.mp4"),
      "export-mjcf " + kTripod + " -o " + at("out.xml"),
      "evolve " + kTripod + " --out " + at("run") + kTinyEvolve,
  };
  for (const auto& command : commands)
    for (const auto& [spec, problem] : bad) {
      const Result r = run(command + " --terrain '" + spec + "'");
      EXPECT_NE(r.exitCode, 0) << command << " " << spec;
      EXPECT_NE(r.out.find(problem), std::string::npos) << command << " " << spec << ": " << r.out;
    }
  EXPECT_EQ(listing(), (std::set<std::string>{"map.csv"}));  // nothing written

  Result r = run("simulate " + kTripod + " --time 1 --terrain flat --terrain slope:5");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--terrain: given 2 times"), std::string::npos) << r.out;
  r = run("drive " + kTripod + " --port " + at("no-such-port") + " --terrain slope:5");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--terrain: the real robot walks on the real floor"), std::string::npos) << r.out;
  r = run("evolve " + kTripod + " --out " + at("seeds") + kTinyEvolve + " --terrain flat --terrain-seeds 2");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--terrain-seeds: draws grounds of a rough terrain"), std::string::npos) << r.out;
  r = run("evolve " + kTripod + " --out " + at("min") + kTinyEvolve + " --aggregate min");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--aggregate: one terrain has one speed"), std::string::npos) << r.out;
  r = run("evolve " + kTripod + " --out " + at("set") + kTinyEvolve + " --terrain flat --terrain slope:5");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  r = run("evolve --resume " + at("set") + " --terrain flat");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--terrain: the run in"), std::string::npos) << r.out;
  // A heightmap edited after the run started: the checkpoint's ground is not the file's any more.
  writeAll(csv, "0,0.5\n0.5,1\n");
  r = run("evolve " + kTripod + " --out " + at("map") + kTinyEvolve + " --terrain heightmap:" + csv + ":4:4:0.02");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  writeAll(csv, "0,0.5\n0.5,0.9\n");
  r = run("evolve --resume " + at("map") + " --no-video");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("its ground (run.json terrains and aggregate, or a heightmap file they name) differs"),
            std::string::npos)
      << r.out;
}

}  // namespace
