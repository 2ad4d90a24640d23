// SPDX-License-Identifier: GPL-3.0-or-later
// The binary's limits under hostile input (issue 23, classes 5, 7 and 8): every size the tools
// accept runs or is refused up front with the limit; errors are in our words with exit code 1;
// no input makes a command work for minutes before it refuses.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_runner.hpp"
#include "error_text.hpp"
#include "hormodular/cad/hardware.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/scenario_recording.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "hormodular/viz/render.hpp"

namespace {

namespace fs = std::filesystem;
using hormodular::testing::CliResult;
using hormodular::testing::quoted;
using hormodular::testing::runCli;
using hormodular::testing::runShell;
using hormodular::testing::TempDir;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";

using hormodular::testing::readAll;
using hormodular::testing::writeAll;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---- Class 5: large robots -------------------------------------------------------------------

// The longest snake generate-robot accepts is one MuJoCo 2.2.2 loads and runs (a longer one
// crashed its XML reader with SIGSEGV, or failed with "could not create mjData"); one module more
// is refused, naming the limit.
TEST(HostileLimits, TheLongestSnakeGenerateRobotAcceptsRuns) {
  TempDir dir;
  const int longest = hormodular::kMaxSimulatedModules;
  const std::string file = (dir.path() / "snake.xml").string();
  CliResult r = runCli("generate-robot --snake " + std::to_string(longest) + " -o " + quoted(file));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  std::string genotype;
  for (int i = 0; i < longest; ++i) genotype += "60 0 45\n";
  writeAll(dir.path() / "g.genotype", genotype + "1\n");
  r = runCli("simulate " + quoted(file) + " --open-loop --params " + quoted((dir.path() / "g.genotype").string()) +
             " --time 0.05");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  for (const std::string& option : std::vector<std::string>{"--snake", "--tree"}) {
    r = runCli("generate-robot " + option + " " + std::to_string(longest + 1) + " -o " + quoted(file + ".2"));
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_TRUE(r.out.starts_with("error: " + option)) << r.out;
    EXPECT_TRUE(contains(r.out, std::to_string(longest) + "] modules, MuJoCo 2.2.2's limit")) << r.out;
    EXPECT_FALSE(fs::exists(file + ".2"));
  }
}

// A robot file with more modules, written by hand (here by the library): refused by every command
// that builds its model, with the limit and the reason, before any model is built — never a crash
// (a long snake) or "could not create mjData" after a minute (a wide tree).
TEST(HostileLimits, ARobotFileBeyondTheLimitIsRefusedByEveryCommand) {
  TempDir dir;
  const int modules = hormodular::kMaxSimulatedModules + 1;
  std::string genotype;
  for (int i = 0; i < modules; ++i) genotype += "30 0 0\n";
  writeAll(dir.path() / "g.genotype", genotype + "1\n");
  const std::string params = " --open-loop --params " + quoted((dir.path() / "g.genotype").string());
  for (const auto& [name, robot] :
       {std::pair{std::string("snake.xml"), hormodular::snake(modules)},
        std::pair{std::string("tree.xml"), hormodular::randomTree(modules, 5, hormodular::cad::defaultModule())}}) {
    const std::string file = (dir.path() / name).string();
    writeAll(file, hormodular::robotXml(*robot, {dir.path(), "too many modules"}));
    for (const std::string& command : std::vector<std::string>{
             "export-mjcf " + quoted(file) + " -o " + quoted((dir.path() / "m").string()),
             "simulate " + quoted(file) + params + " --time 0.01",
             "render " + quoted(file) + params + " --time 0.01 -o " + quoted((dir.path() / "v.gif").string())}) {
      const CliResult r = runCli(command);
      EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
      EXPECT_TRUE(r.out.starts_with("error: " + file + ": " + std::to_string(modules) +
                                    " modules: MuJoCo 2.2.2 simulates at most " +
                                    std::to_string(hormodular::kMaxSimulatedModules) + " modules"))
          << command << "\n"
          << r.out;
    }
  }
}

// The guides give the limit the code has: every place they state it names kMaxSimulatedModules'
// value (a new limit fails here, naming the page to update).
TEST(HostileLimits, TheGuidesStateTheModuleLimitOfTheCode) {
  const std::string n = std::to_string(hormodular::kMaxSimulatedModules);
  for (const auto& [page, statement] : std::vector<std::pair<std::string, std::string>>{
           {"docs/cli.md", "modules (1.." + n + ";"},
           {"docs/cli.md", "`--snake N` (1.." + n + ")"},
           {"docs/cli.md", "**" + n + " modules is the limit"},
           {"docs/spec.md", "(1.." + n + " modules)"},
           {"docs/spec.md", "At most " + n + " modules (`kMaxSimulatedModules`"},
           {"docs/python.md", "(n from 1 to " + n + ","}}) {
    const std::string text = readAll(kSource + "/" + page);
    EXPECT_TRUE(contains(text, statement)) << page << " does not say \"" << statement << "\"";
  }
}

// ---- Class 7: errors in our words, exit code 1 ------------------------------------------------

TEST(HostileLimits, OptionParserErrorsExitOneWithOurPrefix) {
  for (const std::string& args : std::vector<std::string>{
           std::string("simulate"), std::string("--no-such-option"), std::string("no-such-command"),
           "simulate " + kTripod + " --time", "simulate " + kTripod + " --no-such-flag",
           "simulate " + kTripod + " --open-loop --params a --params b", std::string(""),
           "generate-robot --tree 3 --snake 3", "generate-robot --seed 3"}) {
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.out;
    EXPECT_TRUE(r.out.starts_with("error: ")) << args << "\n" << r.out;
  }
  // Help and version are no errors.
  EXPECT_EQ(runCli("--help").exitCode, 0);
  EXPECT_EQ(runCli("simulate --help").exitCode, 0);
  EXPECT_EQ(runCli("--version").exitCode, 0);
}

// A link loop or a device where a gait folder or its files should be: our "error: PATH: …", never
// the standard library's "filesystem error: …".
TEST(HostileLimits, LinkLoopsAndDevicesInGaitFoldersAreOurErrors) {
  TempDir dir;
  const fs::path loop = dir.path() / "loop";
  fs::create_symlink(loop, loop);
  fs::create_directories(dir.path() / "tree");
  for (const auto& e : fs::directory_iterator(kSource + "/gaits/tree"))
    fs::copy_file(e.path(), dir.path() / "tree" / e.path().filename());
  fs::remove(dir.path() / "tree/multidof-7-tripod.txt");
  fs::create_symlink(dir.path() / "tree/multidof-7-tripod.txt", dir.path() / "tree/multidof-7-tripod.txt");
  fs::create_directories(dir.path() / "thesis");
  fs::create_symlink("/dev/null", dir.path() / "thesis/T1.txt");
  fs::create_symlink("/dev/null", dir.path() / "thesis/frequencies.txt");
  // A FIFO would block the reader for ever: refused, never opened.
  fs::create_directories(dir.path() / "fifoindex");
  ASSERT_EQ(::mkfifo((dir.path() / "fifoindex/index.txt").c_str(), 0600), 0);
  fs::create_directories(dir.path() / "fifofrequencies");
  fs::copy_file(kSource + "/gaits/thesis/T1.txt", dir.path() / "fifofrequencies/T1.txt");
  ASSERT_EQ(::mkfifo((dir.path() / "fifofrequencies/frequencies.txt").c_str(), 0600), 0);
  fs::create_directories(dir.path() / "fifotable");  // a table the index names
  fs::copy_file(kSource + "/gaits/tree/index.txt", dir.path() / "fifotable/index.txt");
  for (const char* table : {"multidof-9-quad.txt", "multidof-11-2.txt"})
    fs::copy_file(kSource + "/gaits/tree/" + table, dir.path() / "fifotable" / table);
  ASSERT_EQ(::mkfifo((dir.path() / "fifotable/multidof-7-tripod.txt").c_str(), 0600), 0);
  fs::create_directories(dir.path() / "indexloop");
  fs::create_symlink(dir.path() / "indexloop/index.txt", dir.path() / "indexloop/index.txt");
  for (const fs::path& gaits : {loop, dir.path() / "tree", dir.path() / "thesis", dir.path() / "indexloop",
                                dir.path() / "fifoindex", dir.path() / "fifofrequencies", dir.path() / "fifotable"}) {
    const CliResult r = runCli("simulate " + kTripod + " --gaits " + quoted(gaits.string()) + " --time 0.05");
    EXPECT_EQ(r.exitCode, 1) << gaits << "\n" << r.out;
    EXPECT_TRUE(contains("\n" + r.out, "\nerror: " + gaits.string()) || r.out.starts_with("error: --gaits: "))
        << gaits << "\n"
        << r.out;
    EXPECT_FALSE(contains(r.out, "filesystem error")) << r.out;
  }
}

// A robot name that is not UTF-8 in a tree gait folder's index.txt is refused where it is, before
// the run, never a JSON library's exception after it.
TEST(HostileLimits, ANonUtf8NameInATreeIndexIsRefusedAtItsLine) {
  TempDir dir;
  const fs::path tree = dir.path() / "tree";
  fs::create_directories(tree);
  for (const auto& e : fs::directory_iterator(kSource + "/gaits/tree"))
    fs::copy_file(e.path(), tree / e.path().filename());
  std::string index = readAll(tree / "index.txt");
  const std::string name = "MultiDof-7-tripod\n";
  index.replace(index.find(name), name.size(), "MultiDof-7-tr\xff\xfepod\n");
  writeAll(tree / "index.txt", index);
  const CliResult r = runCli("simulate " + kTripod + " --gaits " + quoted(tree.string()) + " --time 0.05 --json");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_TRUE(r.out.starts_with("error: " + (tree / "index.txt").string() + ":3: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "UTF-8")) << r.out;
  EXPECT_FALSE(contains(r.out, "json.exception")) << r.out;
}

// An --fps the encoder refuses is refused before the run, with the range.
TEST(HostileLimits, RenderRefusesAFrameRateTheEncoderCannotTakeBeforeTheRun) {
  TempDir dir;
  for (const std::string& output : std::vector<std::string>{"v.mp4", "v.gif", "frames"})
    for (const std::string& fps : std::vector<std::string>{"0.0000001", "0.001"}) {
      const std::string target = (dir.path() / output).string();
      const CliResult r =
          runCli("render " + kTripod + " --time 0.1 --size 32x32 --fps " + fps + " -o " + quoted(target));
      EXPECT_EQ(r.exitCode, 1) << r.out;
      EXPECT_TRUE(r.out.starts_with("error: --fps")) << r.out;
      EXPECT_TRUE(contains(r.out, hormodular::formatNumber(hormodular::kMinVideoFps))) << r.out;
      EXPECT_FALSE(contains(r.out, "ffmpeg")) << r.out;
      EXPECT_FALSE(fs::exists(target));
    }
  // The lowest rate it accepts is one the encoder takes.
  const std::string lowest = hormodular::formatNumber(hormodular::kMinVideoFps);
  for (const std::string& output : std::vector<std::string>{"low.mp4", "low.gif", "lowframes"}) {
    const CliResult r = runCli("render " + kTripod + " --time 0.5 --size 32x32 --fps " + lowest + " -o " +
                               quoted((dir.path() / output).string()));
    EXPECT_EQ(r.exitCode, 0) << output << "\n" << r.out;
  }
}

// ---- Class 8: bounded work --------------------------------------------------------------------

// A servo file's horn may have 1..kMaxHornArms arms; more is refused before any OpenSCAD source is
// written (each arm is a hull: 10^5 of them kept OpenSCAD busy for minutes).
TEST(HostileLimits, AServoFileWithAbsurdlyManyHornArmsIsRefused) {
  TempDir dir;
  const std::string servo = readAll(kSource + "/hardware/servos/futaba-s3003.json");
  for (const std::string& arms :
       std::vector<std::string>{std::to_string(hormodular::cad::kMaxHornArms + 1), std::string("100000"),
                                std::string("10000000000000"), std::string("0")}) {
    std::string text = servo;
    const std::string six = "\"arms\": 6";
    text.replace(text.find(six), six.size(), "\"arms\": " + arms);
    const fs::path file = dir.path() / "servo.json";
    writeAll(file, text);
    // Without openscad on the PATH: a binary that accepted the count would only write the sources.
    const CliResult r = runShell("PATH=/nonexistent " + quoted(HORMODULAR_BINARY) + " module-cad --servo " +
                                 quoted(file.string()) + " --horn 6 -o " + quoted((dir.path() / "out").string()));
    EXPECT_EQ(r.exitCode, 1) << arms << "\n" << r.out;
    EXPECT_TRUE(contains(r.out, "horns.6.arms")) << r.out;
    EXPECT_TRUE(contains(r.out, "[1, " + std::to_string(hormodular::cad::kMaxHornArms) + "]")) << r.out;
    EXPECT_FALSE(fs::exists(dir.path() / "out" / "upper.scad")) << arms;
  }
}

// One element with 10^5 attributes is refused at its line at once (tinyxml2 alone took 30 s: it
// checks every attribute against the element's earlier ones).
TEST(HostileLimits, AnElementWithHugelyManyAttributesIsRefusedAtItsLine) {
  TempDir dir;
  std::string robot = readAll(kTripod);
  std::string attributes;
  for (int i = 0; i < 100000; ++i) attributes += " a" + std::to_string(i) + "=\"1\"";
  const size_t module = robot.find("<Module");
  ASSERT_NE(module, std::string::npos);
  robot.insert(module + 7, attributes);
  const int line = 1 + static_cast<int>(std::count(robot.begin(), robot.begin() + static_cast<long>(module), '\n'));
  const std::string file = (dir.path() / "many.xml").string();
  writeAll(file, robot);
  const CliResult r = runCli("inspect " + quoted(file));
  EXPECT_EQ(r.exitCode, 1) << r.out.substr(0, 500);
  EXPECT_TRUE(r.out.starts_with("error: " + file + ":" + std::to_string(line) + ": <Module> has 100000 attributes"))
      << r.out.substr(0, 500);
}

// `view --scenario` recorded the whole run before its window opened (30 KB a simulated second, no
// bound). The recording now runs beside the playback, a bounded lead ahead of the frame shown,
// gives the frames an unwatched run samples, and a --time whose frames would not fit is refused.
TEST(HostileLimits, AScenarioRecordingStaysABoundedLeadAheadOfItsPlayback) {
  using namespace hormodular;
  const RobotPtr robot = loadRobotFile(kTripod).robot;
  auto gaits = std::make_shared<GaitLibrary>();
  Diagnostics notes;
  *gaits = readGaitLibrary(kSource + "/gaits/tree", {}, &notes);
  mergeGaitLibrary(*gaits, readGaitLibrary(kSource + "/gaits/reconfiguration", {}, &notes), "reconfiguration");
  const Scenario scenario = parseScenario("1 detach 0 back\n", "test scenario", *robot);
  const auto model = MujocoModel::build(robot, SimulationSettings{}, initialContactCapacity(*robot), std::nullopt,
                                        scenarioBolts(scenario, *robot));
  RunOptions options;
  options.duration = 2;

  HormoneController watched(robot, ModuleProgramSetup{Protocol::tree(), gaits});
  ScenarioRecorder recorder(model, watched, scenario, options, gaits.get(), nullptr, 0.3);
  const auto lead = static_cast<size_t>(std::ceil(0.3 / recorder.period()));
  EXPECT_EQ(recorder.waitFor(100000), lead);  // nothing watched yet: it waits there
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(recorder.recorded(), lead);
  EXPECT_FALSE(recorder.complete());
  recorder.watching(lead);
  EXPECT_EQ(recorder.waitFor(100000), 2 * lead);
  recorder.watching(100000);
  const size_t frames = recorder.waitFor(100000);
  EXPECT_TRUE(recorder.complete());

  // The same run, unwatched and sampled as often: the same frames, bit for bit.
  HormoneController alone(robot, ModuleProgramSetup{Protocol::tree(), gaits});
  MujocoSimulation simulation(model);
  std::vector<std::vector<double>> poses;
  RunOptions sampled = options;
  sampled.samplePeriod = recorder.period();
  sampled.sample = [&](double, const RobotBackend&) {
    poses.emplace_back(simulation.data()->qpos, simulation.data()->qpos + model->model()->nq);
  };
  runScenario(simulation, alone, scenario, sampled, gaits.get());
  ASSERT_EQ(frames, poses.size());
  EXPECT_GT(frames, 2 * lead);
  for (size_t i = 0; i < frames; i += frames / 7) EXPECT_EQ(recorder.frame(i).qpos, poses[i]) << i;
  EXPECT_EQ(recorder.frame(frames - 1).qpos, poses.back());

  // A --time whose frames would not fit is refused before any run, naming the longest that does.
  const std::string refused = hormodular::testing::errorOf([&] {
    HormoneController c(robot, ModuleProgramSetup{Protocol::tree(), gaits});
    ScenarioRecorder tooLong(
        model, c, scenario,
        [&] {
          RunOptions o = options;
          o.duration = 1e6;
          return o;
        }(),
        gaits.get(), nullptr);
  });
  EXPECT_TRUE(refused.starts_with("--time 1e+06 s: a recorded scenario of this robot keeps")) << refused;
  EXPECT_TRUE(contains(refused, "at most ")) << refused;
  checkRecordingSize(*model, 60, options.controlPeriodFor(model->settings().timestep));  // the default --time fits
}

}  // namespace
