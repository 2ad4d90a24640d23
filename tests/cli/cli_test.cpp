// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the real binary, as a user would.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "cli/cli_runner.hpp"
#include "required_tools.hpp"

namespace {

using Result = hormodular::testing::CliResult;
using hormodular::testing::runShell;
using hormodular::testing::TempDir;

Result run(const std::string& args) {
  return runShell(std::string(HORMODULAR_BINARY) + " " + args);
}

std::string readAll(const std::string& path) {
  std::string out;
  FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return out;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.append(buffer, n);
  std::fclose(f);
  return out;
}

const std::string kRobots = std::string(HORMODULAR_SOURCE_DIR) + "/robots/";

TEST(Cli, IdOfTheSeedExample) {
  const auto r = run("id \"(L,90), X, (R,270), X\"");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.out, "82644\n");
}

TEST(Cli, IdDecode) {
  const auto r = run("id --decode 82644");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.out, "(L,90), X, (R,270), X\n");
}

TEST(Cli, BadIdDescriptionIsAnError) {
  const auto r = run("id \"(L,45), X, X, X\"");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << r.out;
  EXPECT_NE(run("id --decode 83521").exitCode, 0);
}

TEST(Cli, InspectJsonOfTheTripod) {
  const auto r = run("inspect " + kRobots + "multidof-7-tripod.xml --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "MultiDof-7-tripod");
  ASSERT_EQ(j["modules"].size(), 7u);
  EXPECT_EQ(j["modules"][0]["local_id"], 31466);
  EXPECT_EQ(j["modules"][0]["orientation"], nlohmann::json::parse("[0, 0, 180]"));
  EXPECT_EQ(j["modules"][0]["connections"][0],
            nlohmann::json::parse(R"({"connector":"right","module":2,"remote_connector":"back","rotation":3})"));
}

TEST(Cli, InspectTableOfTheTripod) {
  const std::string file = kRobots + "multidof-7-tripod.xml";
  const auto r = run("inspect " + file);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  // Local IDs and connections as docs/spec.md §3.2 and §3.3 give them.
  EXPECT_EQ(r.out, "MultiDof-7-tripod (" + file +
                       "): 7 modules\n\n"
                       "module orientation   local ID  used  connections (local -> module:remote rotation)\n"
                       "0      0 0 180       31466     3     right -> 2:back r3, back -> 1:back r1, left -> "
                       "3:back r1\n"
                       "1      0 90 0        80628     2     front -> 4:back r3, back -> 0:back r1\n"
                       "2      -90 0 90      80339     2     front -> 5:back r3, back -> 0:right r1\n"
                       "3      90 0 -90      80917     2     front -> 6:back r3, back -> 0:left r1\n"
                       "4      0 0 0         80052     1     back -> 1:front r1\n"
                       "5      -90 0 0       80052     1     back -> 2:front r1\n"
                       "6      90 0 0        80052     1     back -> 3:front r1\n");
}

TEST(Cli, InspectTableOfEveryShippedRobotAgreesWithItsJson) {
  for (const char* robot : {"kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml"}) {
    const auto table = run("inspect " + kRobots + robot);
    ASSERT_EQ(table.exitCode, 0) << robot << table.out;
    const auto json = nlohmann::json::parse(run("inspect " + kRobots + robot + " --json").out);
    std::istringstream lines(table.out);
    std::string line;
    std::getline(lines, line);  // title
    std::getline(lines, line);  // blank
    std::getline(lines, line);  // header
    ASSERT_EQ(line.rfind("module orientation   local ID", 0), 0u) << robot << ": " << line;
    size_t rows = 0;
    while (std::getline(lines, line)) {
      ASSERT_LT(rows, json["modules"].size()) << robot << ": extra row " << line;
      const auto& m = json["modules"][rows];
      std::istringstream row(line);
      int index = -1, roll = 0, pitch = 0, yaw = 0, used = -1;
      long localId = -1;
      row >> index >> roll >> pitch >> yaw >> localId >> used;
      EXPECT_EQ(index, m["index"]) << robot << ": " << line;
      EXPECT_EQ(nlohmann::json::array({roll, pitch, yaw}), m["orientation"]) << robot << ": " << line;
      EXPECT_EQ(localId, m["local_id"]) << robot << ": " << line;
      EXPECT_EQ(used, m["used_connectors"]) << robot << ": " << line;
      EXPECT_EQ(static_cast<size_t>(used), m["connections"].size()) << robot << ": " << line;
      ++rows;
    }
    EXPECT_EQ(rows, json["modules"].size()) << robot;
  }
}

TEST(Cli, InspectOfABadFileNamesFileAndLine) {
  const std::string file = std::string(HORMODULAR_SOURCE_DIR) + "/tests/data/bad-loop.xml";
  const auto r = run("inspect " + file);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out.rfind("error: " + file + ":8: ", 0), 0u) << r.out;
}

TEST(Cli, HelpAndVersion) {
  EXPECT_EQ(run("--help").exitCode, 0);
  EXPECT_NE(run("--version").out.find("hormodular "), std::string::npos);
  EXPECT_NE(run("inspect --help").out.find("--json"), std::string::npos);
  EXPECT_NE(run("no-such-command").exitCode, 0);
}

}  // namespace

namespace {

const std::string kSourceDir = HORMODULAR_SOURCE_DIR;

std::string tempFile(const std::string& name, const std::string& content) {
  const std::string path = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-" + name;
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(content.c_str(), f);
  std::fclose(f);
  return path;
}

TEST(CliSimulate, SameCommandTwiceGivesBitIdenticalNumbers) {
  const std::string cmd = "simulate " + kRobots + "multidof-7-tripod.xml --open-loop --params " + kSourceDir +
                          "/gaits/thesis/multidof-7-tripod.genotype --time 2 --json";
  const auto a = run(cmd), b = run(cmd);
  ASSERT_EQ(a.exitCode, 0) << a.out;
  const auto ja = nlohmann::json::parse(a.out.substr(a.out.find('{')));
  const auto jb = nlohmann::json::parse(b.out.substr(b.out.find('{')));
  for (const char* key : {"distance_m", "speed_cm_s", "sim_time_s", "steps", "dt_s"}) {
    ASSERT_TRUE(ja.contains(key)) << key;
    EXPECT_EQ(ja[key], jb[key]) << key;
  }
  EXPECT_EQ(ja["controller"], "open-loop");
  EXPECT_EQ(ja["steps"].get<long>(), std::lround(2.0 / ja["dt_s"].get<double>()));
  EXPECT_TRUE(ja.contains("wall_time_s"));
  EXPECT_TRUE(ja.contains("cpu_time_s"));
}

TEST(CliSimulate, TrajectoryHasTimeCentreAndEveryJoint) {
  const std::string csv = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-trajectory.csv";
  const auto r = run("simulate " + kRobots + "kusanagi-2.xml --open-loop --params " + kSourceDir +
                     "/gaits/kusanagi-2.genotype --time 1 --trajectory " + csv + " --sample-period 0.1");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  FILE* f = std::fopen(csv.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char line[512];
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  EXPECT_STREQ(line, "time_s,x_m,y_m,z_m,joint0_deg,joint1_deg\n");
  int rows = 0;
  while (std::fgets(line, sizeof line, f)) ++rows;
  std::fclose(f);
  EXPECT_EQ(rows, 11);  // t = 0, 0.1, …, 1.0
  std::remove(csv.c_str());
}

TEST(CliSimulate, BadInputIsAClearError) {
  const std::string robot = kRobots + "kusanagi-2.xml";
  const auto wrongRows = tempFile("rows.txt", "60 0 0\n1\n");
  auto r = run("simulate " + robot + " --open-loop --params " + wrongRows);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("1 module rows but the robot has 2 modules"), std::string::npos) << r.out;

  const auto negative = tempFile("neg.txt", "60 0 0\n-5 0 0\n1\n");
  r = run("simulate " + robot + " --open-loop --params " + negative);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find(negative + ":2: module 1: amplitude A: -5 is out of range"), std::string::npos) << r.out;

  const auto good = kSourceDir + "/gaits/kusanagi-2.genotype";
  r = run("simulate " + robot + " --open-loop --params " + good + " --time 0");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("--time: 0 is out of range"), std::string::npos) << r.out;

  r = run("simulate " + robot + " --open-loop --params " + good + " --dt 0.5");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("timestep 0.5 s is out of range"), std::string::npos) << r.out;

  const auto settings = tempFile("settings.json", "{\"frictoin\": 0.5}");
  r = run("simulate " + robot + " --open-loop --params " + good + " --settings " + settings);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("unknown setting \"frictoin\""), std::string::npos) << r.out;
}

TEST(CliSimulate, SettingsFileAndFlagsChangeThePhysics) {
  const std::string base = "simulate " + kRobots + "kusanagi-2.xml --open-loop --params " + kSourceDir +
                           "/gaits/kusanagi-2.genotype --time 2 --json";
  const auto simulate = [&](const std::string& extra) {
    const auto r = run(base + extra);
    EXPECT_EQ(r.exitCode, 0) << extra << ": " << r.out;
    return r.exitCode == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  };
  const auto lowFriction = tempFile("low-friction.json", "{\"friction\": 0.2}");
  const auto fineStep = tempFile("fine-step.json", "{\"timestep_s\": 0.001}");
  const auto defaults = simulate("");
  ASSERT_EQ(defaults["dt_s"], 0.005);
  // Friction alone, from the file or the flag: the same physics, and not the default's.
  const auto fileFriction = simulate(" --settings " + lowFriction);
  const auto flagFriction = simulate(" --friction 0.2");
  EXPECT_EQ(fileFriction["dt_s"], 0.005);
  EXPECT_EQ(fileFriction["distance_m"], flagFriction["distance_m"]);
  EXPECT_NE(fileFriction["distance_m"], defaults["distance_m"]);
  // A flag overrides the file.
  EXPECT_EQ(simulate(" --settings " + lowFriction + " --friction 1")["distance_m"], defaults["distance_m"]);
  // The timestep alone: more steps for the same time, and other physics.
  const auto fine = simulate(" --settings " + fineStep);
  EXPECT_EQ(fine["dt_s"], 0.001);
  EXPECT_EQ(fine["steps"], 2000);
  EXPECT_NE(fine["distance_m"], defaults["distance_m"]);
  const auto finer = simulate(" --settings " + fineStep + " --dt 0.0005");
  EXPECT_EQ(finer["dt_s"], 0.0005);
  EXPECT_EQ(finer["steps"], 4000);
}

TEST(CliExportMjcf, WritesAModelMujocoLoads) {
  const std::string out = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-model.xml";
  const auto r = run("export-mjcf " + kRobots + "multidof-11-2.xml -o " + out);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  char error[1000] = "";
  mjModel* model = mj_loadXML(out.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(model, nullptr) << error;
  EXPECT_EQ(model->nu, 11);             // one servo per module
  EXPECT_EQ(model->nbody, 1 + 2 * 11);  // the world and both halves of every module
  mj_deleteModel(model);
  std::remove(out.c_str());
}

}  // namespace

namespace {

TEST(CliHormones, TripodDiscoversItselfAndWalks) {
  const auto r = run("simulate " + kRobots + "multidof-7-tripod.xml --time 3 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["controller"], "hormones");
  EXPECT_EQ(j["configuration_id"], 1);
  EXPECT_EQ(j["discovery_steps"], 4);
  EXPECT_DOUBLE_EQ(j["discovery_time_s"].get<double>(), 0.5);
  ASSERT_EQ(j["modules"].size(), 7u);
  EXPECT_EQ(j["modules"][0]["role"], "head");
  EXPECT_EQ(j["modules"][0]["local_id"], 31466);
  EXPECT_EQ(j["modules"][4]["key"], 83523);
  EXPECT_EQ(j["modules"][4]["discovered_step"], 5);
  for (const char* key : {"index", "local_id", "role", "key", "discovered_step"})
    EXPECT_TRUE(j["modules"][6].contains(key)) << key;
  // It walks: the evolved gait covers more than 10 cm in the 2.5 s after discovery (a robot that
  // holds still moves less than 2 mm, tests/sim/simulation_test.cpp).
  EXPECT_GT(j["distance_m"].get<double>(), 0.10);
  EXPECT_NEAR(j["speed_cm_s"].get<double>(), 100 * j["distance_m"].get<double>() / 3.0, 1e-9);
}

TEST(CliHormones, TableAndTrace) {
  const std::string trace = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-trace.csv";
  const auto r = run("simulate " + kRobots + "multidof-11-2.xml --time 1 --trace-hormones " + trace);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("discovery    6 communication steps (600 ms)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shoulder"), std::string::npos);
  FILE* f = std::fopen(trace.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char line[256];
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  EXPECT_STREQ(line, "step,from_module,from_connector,to_module,to_connector,type,payload\n");
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  EXPECT_STREQ(line, "0,0,right,2,back,ping,0 0 180\n");
  std::string all;
  while (std::fgets(line, sizeof line, f)) all += line;
  std::fclose(f);
  EXPECT_NE(all.find(",head,config=0 discriminator=2"), std::string::npos);
  std::remove(trace.c_str());
}

TEST(CliHormones, UnrecognisedConfigurationIsReportedNotACrash) {
  const auto r = run("simulate " + kRobots + "kusanagi-2.xml --time 1 --protocol thesis");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("configuration not recognised: no module heard Leg hormones on all of its connectors"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("head      "), std::string::npos) << r.out;  // no head in the role column: both are legs
  const auto j =
      nlohmann::json::parse(run("simulate " + kRobots + "kusanagi-2.xml --time 1 --json --protocol thesis").out);
  EXPECT_EQ(j["configuration_recognised"], false);
  EXPECT_TRUE(j["head_module"].is_null());
  EXPECT_EQ(j["modules"][0]["role"], "leg");
  EXPECT_EQ(j["modules"][1]["role"], "leg");
  EXPECT_LT(j["distance_m"].get<double>(), 1e-3);
}

// The cpg gait model from the command line: it reports phase locking (a run that did not capture
// its sampling period reported none: a regression), and its bad inputs name the file and line.
TEST(CliHormones, TheCpgReportsPhaseLockingAndItsBadInputsNameTheirPlace) {
  const std::string tripod = kSourceDir + "/robots/multidof-7-tripod.xml";
  const std::string tree = " --gaits " + kSourceDir + "/gaits/tree";
  const auto cpg = run("simulate " + tripod + tree +
                       " --gait-model cpg --random-phase --drift-ppm 10000 --loss 0.1 --time 10 --json");
  ASSERT_EQ(cpg.exitCode, 0) << cpg.out;
  const auto j = nlohmann::json::parse(cpg.out);
  EXPECT_EQ(j["gait_model"], "cpg");
  ASSERT_TRUE(j.contains("phase_locking")) << cpg.out;
  EXPECT_LE(j["phase_locking"]["locked_at_s"].get<double>(), 3.0);
  EXPECT_LE(j["phase_locking"]["max_error_deg"].get<double>(), 10.0);
  EXPECT_LE(j["max_payload_bytes"].get<int>(), 16);
  for (const auto& m : j["modules"]) EXPECT_EQ(m["gait"], "table");
  const auto sine = nlohmann::json::parse(run("simulate " + tripod + tree + " --time 2 --json").out);
  EXPECT_FALSE(sine.contains("phase_locking"));
  EXPECT_EQ(sine["gait_model"], "sinusoid");

  TempDir dir("hormodular-cli-cpg");
  const auto folder = dir.path() / "gaits";
  std::filesystem::create_directories(folder);
  std::filesystem::copy_file(kSourceDir + "/gaits/tree/multidof-7-tripod.txt", folder / "multidof-7-tripod.txt");
  std::string index;  // the tripod's line only
  std::istringstream indexLines(hormodular::testing::readAll(kSourceDir + "/gaits/tree/index.txt"));
  for (std::string line; std::getline(indexLines, line);)
    if (line.rfind('#', 0) == 0 || line.find("multidof-7-tripod.txt") != std::string::npos) index += line + "\n";
  hormodular::testing::writeAll(folder / "index.txt", index);
  const std::string mine = " --gaits " + folder.string() + " --time 1";
  hormodular::testing::writeAll(folder / "gait-model.txt", "# the model\nsquare\n");
  auto r = run("simulate " + tripod + mine);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find((folder / "gait-model.txt").string() + ":2: \"square\" is not a gait model"), std::string::npos)
      << r.out;
  hormodular::testing::writeAll(folder / "gait-model.txt", "cpg\n");  // but the tables have no K column
  r = run("simulate " + tripod + mine);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("multidof-7-tripod.txt:1: the header names the columns ID A O Phi; they are read as ID A O "
                       "Phi K (ID A O Phi K: gait model cpg)"),
            std::string::npos)
      << r.out;
  std::filesystem::remove(folder / "gait-model.txt");  // a sinusoid folder again, with a cpg table in it
  std::string table = hormodular::testing::readAll(folder / "multidof-7-tripod.txt");
  table.replace(table.find("# columns: 4"), 12, "# columns: 5");
  table.replace(table.find("Columns: ID A O Phi"), 19, "Columns: ID A O Phi K");
  std::string withK;
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) withK += line + (line.rfind('#', 0) == 0 ? "" : " 8") + "\n";
  hormodular::testing::writeAll(folder / "multidof-7-tripod.txt", withK);
  r = run("simulate " + tripod + mine);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("the header names the columns ID A O Phi K; they are read as ID A O Phi (ID A O Phi: gait "
                       "model sinusoid)"),
            std::string::npos)
      << r.out;
  hormodular::testing::writeAll(folder / "gait-model.txt",
                                "cpg\n");  // now it is a cpg folder: it runs as one, never as a sinusoid
  EXPECT_EQ(run("simulate " + tripod + mine).exitCode, 0);
  r = run("simulate " + tripod + mine + " --gait-model sinusoid");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("--gait-model sinusoid cannot run them"), std::string::npos) << r.out;
  r = run("simulate " + tripod + tree + " --gait-model square --time 1");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("--gait-model: \"square\" is not a gait model (known: cpg, cpg-feedback or sinusoid)"),
            std::string::npos)
      << r.out;
}

// A tree-protocol robot with no table runs the default gait (or holds still with
// --no-default-gait) and says what would give it a gait of its own.
TEST(CliHormones, UnknownTreeConfigurationNamesItsSignatureAndHowToEvolveIt) {
  TempDir dir("hormodular-cli-unknown");
  const std::string snake = (dir.path() / "snake-3.xml").string();
  ASSERT_EQ(run("generate-robot --snake 3 -o " + snake).exitCode, 0);
  const std::string simulate = "simulate " + snake + " --time 4 --gaits " + kSourceDir + "/gaits/tree";
  const auto r = run(simulate);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("configuration d1197fafabd998bb (snake-3, 3 modules) has no gait table"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("the modules ran the default gait"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Evolve a gait with `hormodular evolve " + snake + " --protocol tree --out DIR`"),
            std::string::npos)
      << r.out;
  for (bool defaultGait : {true, false}) {
    const auto j = nlohmann::json::parse(run(simulate + " --json" + (defaultGait ? "" : " --no-default-gait")).out);
    EXPECT_EQ(j["configuration"], "d1197fafabd998bb");
    EXPECT_EQ(j["configuration_has_gait"], false);
    for (const auto& m : j["modules"]) EXPECT_EQ(m["gait"], defaultGait ? "default" : "none");
    if (defaultGait)
      EXPECT_GT(j["distance_m"].get<double>(), 1e-3);
    else
      EXPECT_LT(j["distance_m"].get<double>(), 1e-3);
  }
  const auto held = run(simulate + " --no-default-gait");
  EXPECT_NE(held.out.find("has no gait table (" + kSourceDir + "/gaits/tree): the modules held still."),
            std::string::npos)
      << held.out;
}

// The module firmware's C, built for the host, in every module: the C++ program's keys, steps and walk.
TEST(CliHormones, TheModuleFirmwareWalksTheTripodAsTheCppProgramDoes) {
  const std::string tripod = kSourceDir + "/robots/multidof-7-tripod.xml --gaits " + kSourceDir + "/gaits/tree";
  const auto discover = [&](const std::string& program) {
    const auto r = run("discover " + tripod + " --json --program " + program);
    EXPECT_EQ(r.exitCode, 0) << r.out;
    return nlohmann::json::parse(r.out);
  };
  const auto cpp = discover("cpp"), firmware = discover("firmware");
  EXPECT_EQ(cpp["configuration"], firmware["configuration"]);
  EXPECT_EQ(cpp["discovery_steps"], firmware["discovery_steps"]);
  ASSERT_EQ(cpp["modules"].size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(cpp["modules"][i]["key"], firmware["modules"][i]["key"]) << i;
    EXPECT_EQ(cpp["modules"][i]["discovered_step"], firmware["modules"][i]["discovered_step"]) << i;
  }
  for (const std::string model : {"sinusoid", "cpg"}) {
    const std::string simulate = "simulate " + tripod + " --time 8 --json --gait-model " + model + " --program ";
    const auto a = nlohmann::json::parse(run(simulate + "cpp").out);
    const auto b = nlohmann::json::parse(run(simulate + "firmware").out);
    EXPECT_EQ(a["program"], "cpp");
    EXPECT_EQ(b["program"], "firmware");
    EXPECT_EQ(b["firmware_frames"], nlohmann::json::parse(R"({"dropped": 0, "overflow": 0, "ignored": 0})"));
    const double speed = a["speed_cm_s"].get<double>();
    EXPECT_GT(speed, 5.0) << model;
    EXPECT_NEAR(b["speed_cm_s"].get<double>(), speed, 0.05 * speed) << model;
  }
}

// The thesis protocol on a robot it was not made for: refused before the run, named in discover.
TEST(CliHormones, ThesisProtocolWithSeveralHeadsIsRefused) {
  const auto r = run("simulate " + kRobots + "walker-6.xml --time 1 --gaits " + kSourceDir + "/gaits/thesis");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("walker-6.xml: the thesis protocol does not recognise this robot (modules 0, 1 and 2 all act "
                       "as the head"),
            std::string::npos)
      << r.out;
  const auto d = run("discover " + kRobots + "walker-6.xml --protocol thesis");
  EXPECT_EQ(d.exitCode, 0) << d.out;
  EXPECT_NE(d.out.find("the modules do not agree: modules 0, 1 and 2 all act as the head"), std::string::npos) << d.out;
  const auto j = nlohmann::json::parse(run("discover " + kRobots + "walker-6.xml --protocol thesis --json").out);
  EXPECT_EQ(j["heads"], nlohmann::json::array({0, 1, 2}));
}

// Past the trust limit a module says it cannot trust its IMU, and the run says discovery did not
// complete and why.
TEST(CliHormones, ModulesThatCannotTrustTheirImuSaySo) {
  const std::string simulate = "simulate " + kRobots + "multidof-7-tripod.xml --time 1 --imu-noise 60";
  const auto r = run(simulate);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("cannot trust its IMU: its reading is more than 30 degrees from any quarter turn"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("discovery did not complete in this run: modules "), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(run(simulate + " --json").out);
  EXPECT_TRUE(j["discovery_steps"].is_null());
  EXPECT_NE(j["message"].get<std::string>().find("cannot trust their IMU"), std::string::npos) << j.dump();
  // Within 30 degrees nothing changes.
  const auto calm = nlohmann::json::parse(run("simulate " + kRobots + "multidof-7-tripod.xml --time 1 --json").out);
  const auto noisy =
      nlohmann::json::parse(run("simulate " + kRobots + "multidof-7-tripod.xml --time 1 --json --imu-noise 30").out);
  EXPECT_EQ(noisy["discovery_steps"], calm["discovery_steps"]);
  EXPECT_EQ(noisy["distance_m"], calm["distance_m"]);
  EXPECT_TRUE(noisy.find("message") == noisy.end()) << noisy.dump();
  // Where no module reads an IMU, the option is refused rather than ignored.
  const auto openLoop = run("simulate " + kRobots + "multidof-7-tripod.xml --time 1 --open-loop --params " +
                            kSourceDir + "/gaits/evolved/multidof-7-tripod.genotype --imu-noise 10");
  EXPECT_EQ(openLoop.exitCode, 1);
  EXPECT_NE(openLoop.out.find("error: --imu-noise applies to the hormone controller"), std::string::npos)
      << openLoop.out;
  const auto drive = run("drive " + kRobots + "multidof-7-tripod.xml --port /dev/null --imu-noise 10");
  EXPECT_EQ(drive.exitCode, 1);
  EXPECT_NE(drive.out.find("error: --imu-noise: the real robot's modules have no IMU"), std::string::npos) << drive.out;
}

TEST(CliHormones, GaitFolderProblemsAreClearErrors) {
  const std::string empty = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-empty";
  std::filesystem::create_directories(empty);
  auto r = run("simulate " + kRobots + "multidof-7-tripod.xml --time 1 --gaits " + empty);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("no gait tables here"), std::string::npos) << r.out;
  // A folder with only the tripod's table cannot drive the quad.
  const std::string tripodOnly = empty + "/tripod";
  std::filesystem::create_directories(tripodOnly);
  std::filesystem::copy_file(kSourceDir + "/gaits/thesis/T1.txt", tripodOnly + "/T1.txt");
  std::filesystem::copy_file(kSourceDir + "/gaits/thesis/frequencies.txt", tripodOnly + "/frequencies.txt");
  r = run("simulate " + kRobots + "multidof-9-quad.xml --time 1 --gaits " + tripodOnly);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("no gait table for configuration 2 (MultiDof-9-quad): expected T2.txt"), std::string::npos)
      << r.out;
  std::filesystem::remove_all(empty);
}

TEST(CliGenotypeToTable, WritesTablesTheControllerRuns) {
  const std::string dir = "/tmp/hormodular-cli-" + std::to_string(::getpid()) + "-keyed";
  auto r = run("genotype-to-table " + kSourceDir + "/gaits/thesis/multidof-9-quad.genotype " + kRobots +
               "multidof-9-quad.xml -o " + dir + " --protocol thesis");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  // Every module's row of the genotype sits under the key the protocol gives that module.
  const auto shipped =
      run("simulate " + kRobots + "multidof-9-quad.xml --time 1 --gaits " + kSourceDir + "/gaits/thesis --json");
  ASSERT_EQ(shipped.exitCode, 0) << shipped.out;
  const auto keyed = nlohmann::json::parse(shipped.out.substr(shipped.out.find('{')));  // after T1.txt's warning
  std::istringstream genotype(readAll(kSourceDir + "/gaits/thesis/multidof-9-quad.genotype"));
  std::string table = readAll(dir + "/T2.txt"), line;
  std::getline(genotype, line);  // comment
  for (const auto& module : keyed["modules"]) {
    ASSERT_TRUE(std::getline(genotype, line));
    const std::string row = " " + std::to_string(module["key"].get<long>()) + " " + line + "\n";
    EXPECT_NE(table.find(row), std::string::npos) << "module " << module["index"] << ": no row" << row << "in\n"
                                                  << table;
  }
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5 + 9) << table;  // the Octave header and one row per module
  EXPECT_NE(readAll(dir + "/frequencies.txt").find("\n 2 1\n"), std::string::npos) << readAll(dir + "/frequencies.txt");
  // The hormone controller runs the written tables as it runs the shipped ones, bit for bit.
  r = run("simulate " + kRobots + "multidof-9-quad.xml --time 1 --gaits " + dir + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto written = nlohmann::json::parse(r.out);
  EXPECT_EQ(written["configuration_id"], 2);
  EXPECT_EQ(written["distance_m"], keyed["distance_m"]);
  std::filesystem::remove_all(dir);
}

}  // namespace

#include <signal.h>
#include <unistd.h>

namespace {

// log.csv without the elapsed-time column, which is the only thing allowed to differ.
std::string logWithoutTimes(const std::string& folder) {
  std::string out, line;
  std::istringstream in(readAll(folder + "/log.csv"));
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

int countLines(const std::string& path) {
  const std::string text = readAll(path);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

const std::string kEvolveArgs = " --population 8 --generations 8 --eval-time 3 --seed 9 --workers 1 --no-video";

TEST(CliEvolve, ResumesBitIdenticallyAfterKillMinus9) {
  const std::string base = "/tmp/hormodular-cli-" + std::to_string(::getpid());
  const std::string reference = base + "-ref", killed = base + "-killed";
  std::filesystem::remove_all(reference);
  std::filesystem::remove_all(killed);
  const std::string robot = kRobots + "multidof-11-2.xml";
  const auto first = run("evolve " + robot + " --out " + reference + kEvolveArgs);
  ASSERT_EQ(first.exitCode, 0) << first.out;
  // --no-video: no video, and the list of what the folder holds does not claim one.
  EXPECT_NE(first.out.find("run folder " + reference +
                           ": log.csv, best.genotype, index.txt, multidof-11-2.txt, summary.json, checkpoint.bin"),
            std::string::npos)
      << first.out;
  EXPECT_EQ(first.out.find("best.mp4"), std::string::npos) << first.out;
  EXPECT_FALSE(std::filesystem::exists(reference + "/best.mp4"));

  // Killed after the checkpoint of generation 1.
  ASSERT_TRUE(hormodular::testing::killWhen(HORMODULAR_BINARY,
                                            {"evolve", robot, "--out", killed, "--population", "8", "--generations",
                                             "8", "--eval-time", "3", "--seed", "9", "--workers", "1", "--no-video"},
                                            [&] { return countLines(killed + "/log.csv") >= 3; }))
      << "the run finished before it could be killed";
  EXPECT_LT(countLines(killed + "/log.csv"), 10);

  const auto resumed = run("evolve --resume " + killed + " --workers 2");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming"), std::string::npos);
  EXPECT_EQ(readAll(killed + "/best.genotype"), readAll(reference + "/best.genotype"));
  EXPECT_EQ(logWithoutTimes(killed), logWithoutTimes(reference));
  // The run's gait folder (tree protocol): the table and the index it wrote, bit for bit.
  for (const char* file : {"/index.txt", "/multidof-11-2.txt"}) {
    ASSERT_TRUE(std::filesystem::is_regular_file(reference + file)) << file;
    EXPECT_FALSE(readAll(reference + file).empty()) << file;
    EXPECT_EQ(readAll(killed + file), readAll(reference + file)) << file;
  }
  // A resumed run is the run in its folder: a flag that would change it is an error, not ignored.
  const std::string log = readAll(killed + "/log.csv");
  for (const std::string flag : {"--generations 20", "--population 12", "--eval-time 5", "--seed 3", "--dt 0.002",
                                 "--protocol thesis", "--force", "--bounds A=0:10", "--algorithm sade"}) {
    const auto refused = run("evolve --resume " + killed + " " + flag);
    EXPECT_EQ(refused.exitCode, 1) << flag << ": " << refused.out;
    const std::string option = flag.substr(0, flag.find(' '));
    EXPECT_EQ(refused.out.rfind("error: " + option + ": the run in " + killed + " keeps what it was started with", 0),
              0u)
        << flag << ": " << refused.out;
  }
  EXPECT_EQ(readAll(killed + "/log.csv"), log);
  std::filesystem::remove_all(reference);
  std::filesystem::remove_all(killed);
}

TEST(CliEvolve, MpiWithThreeRanksGivesTheSameResult) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  const std::string base = "/tmp/hormodular-cli-mpi-" + std::to_string(::getpid());
  std::filesystem::remove_all(base + "-threads");
  std::filesystem::remove_all(base + "-mpi");
  const std::string robot = kRobots + "multidof-7-tripod.xml";
  const std::string args = " --population 8 --generations 2 --eval-time 2 --seed 4 --no-video";
  ASSERT_EQ(run("evolve " + robot + " --out " + base + "-threads" + args + " --workers 2").exitCode, 0);
  // LeakSanitizer (in the sanitizer build) objects to Open MPI's own allocations.
  const auto r = runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS "
      "-n 3 " +
      std::string(HORMODULAR_BINARY) + " evolve " + robot + " --out " + base + "-mpi" + args + " --mpi");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(base + "-mpi/best.genotype"), readAll(base + "-threads/best.genotype"));
  EXPECT_EQ(logWithoutTimes(base + "-mpi"), logWithoutTimes(base + "-threads"));
  std::filesystem::remove_all(base + "-threads");
  std::filesystem::remove_all(base + "-mpi");
}

TEST(CliEvolve, BadInputIsAClearError) {
  const std::string robot = kRobots + "multidof-7-tripod.xml";
  const std::string out = "/tmp/hormodular-cli-bad-" + std::to_string(::getpid());
  auto r = run("evolve " + robot + " --out " + out + " --bounds A=60:10");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("bounds: A min 60 is greater than max 10"), std::string::npos) << r.out;
  r = run("evolve " + robot + " --out " + out + " --algorithm nelder-mead");
  EXPECT_NE(r.out.find("is not an evolution algorithm (known: "), std::string::npos) << r.out;
  r = run("evolve " + robot + " --out " + out + " --population 3");
  EXPECT_NE(r.out.find("too small for de"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = run("evolve --resume /tmp");
  EXPECT_NE(r.out.find("not an evolution run folder"), std::string::npos) << r.out;
}

TEST(CliGenotypeToTable, NormalisedGenotypes) {
  const std::string dir = "/tmp/hormodular-cli-norm-" + std::to_string(::getpid());
  const auto genotype = tempFile("norm.txt", "-1 0 1\n1 -1 0\n0.5 0.5 -0.5\n1 1 1\n1 0 0\n1 0 0\n1 0 0\n1\n");
  const auto r = run("genotype-to-table " + genotype + " " + kRobots + "multidof-7-tripod.xml -o " + dir +
                     " --normalized --bounds A=0:80,O=-45:45 --protocol thesis");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const std::string table = readAll(dir + "/T1.txt");
  EXPECT_NE(table.find(" 31466 0 0 360\n"), std::string::npos) << table;     // module 0: A=-1→0, O=0→0, PHI=1→360
  EXPECT_NE(table.find(" 80628 80 -45 180\n"), std::string::npos) << table;  // module 1
  EXPECT_NE(readAll(dir + "/frequencies.txt").find(" 1 1.5\n"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace

namespace {

std::string probe(const std::string& file, const std::string& entries) {
  return runShell("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=" + entries +
                  " -of csv=p=0 " + file)
      .out;
}

// The darkest and brightest luma of an image (ffprobe's signalstats); nullopt when ffprobe fails or
// prints anything but one "min,max" line.
std::optional<std::pair<int, int>> lumaRange(const std::string& image) {
  const auto r = runShell("ffprobe -v error -f lavfi -i 'movie=" + image +
                          ",signalstats' -show_entries "
                          "frame_tags=lavfi.signalstats.YMIN,lavfi.signalstats.YMAX -of csv=p=0");
  int a = 0, b = 0, consumed = 0;
  if (r.exitCode != 0 || std::sscanf(r.out.c_str(), "%d,%d\n%n", &a, &b, &consumed) != 2 ||
      static_cast<size_t>(consumed) != r.out.size())
    return std::nullopt;
  return std::pair{std::min(a, b), std::max(a, b)};
}

TEST(CliRender, VideoHasTheExpectedFramesAndThemAreNotBlank) {
  const std::string base = "/tmp/hormodular-cli-render-" + std::to_string(::getpid());
  auto r = run("render " + kRobots + "multidof-7-tripod.xml --time 2 --fps 10 --size 160x120 -o " + base + ".mp4");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(probe(base + ".mp4", "nb_read_frames,width,height"),
            "160,120,21\n");  // t = 0, 0.1, …, 2.0
  // The same as PNG frames: count them and check one is not blank (its pixel values vary).
  r = run("render " + kRobots + "multidof-7-tripod.xml --time 1 --fps 5 --size 160x120 -o " + base + "-frames");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  int frames = 0;
  for (const auto& e : std::filesystem::directory_iterator(base + "-frames")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 6);
  const auto range = lumaRange(base + "-frames/frame-00003.png");
  ASSERT_TRUE(range.has_value()) << "ffprobe measured no luma range of frame 3";
  EXPECT_GT(range->second - range->first, 50) << range->first << ".." << range->second;
  r = run("render " + kRobots + "kusanagi-2.xml --time 1 --fps 10 --size 64x48 -o " + base +
          ".gif --open-loop --params " + kSourceDir + "/gaits/kusanagi-2.genotype");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(probe(base + ".gif", "nb_read_frames"), "11\n");
  std::filesystem::remove(base + ".mp4");
  std::filesystem::remove(base + ".gif");
  std::filesystem::remove_all(base + "-frames");
}

TEST(CliRender, StripHasNFramesSideBySide) {
  const std::string file = "/tmp/hormodular-cli-strip-" + std::to_string(::getpid()) + ".png";
  const auto r = run("render " + kRobots + "multidof-9-quad.xml --time 3 --strip 4 --size 120x90 -o " + file);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(probe(file, "width,height"), "480,90\n");
  EXPECT_GT(std::filesystem::file_size(file), 1000u);
  std::filesystem::remove(file);
  EXPECT_NE(run("render " + kRobots + "multidof-9-quad.xml --time 0.2 --strip 4 -o " + file)
                .out.find("at least one gait period"),
            std::string::npos);
  EXPECT_NE(run("render " + kRobots + "multidof-9-quad.xml --time 1 -o x.avi").out.find("must end in .mp4 or .gif"),
            std::string::npos);
  EXPECT_NE(
      run("render " + kRobots + "multidof-9-quad.xml --time 1 --size big -o x.mp4").out.find("--size must look like"),
      std::string::npos);
}

TEST(CliRender, MissingRendererIsAClearError) {
  const auto r = runShell("HORMODULAR_GL=none " + std::string(HORMODULAR_BINARY) + " render " + kRobots +
                          "kusanagi-2.xml --time 1 -o /tmp/never.mp4 --open-loop --params " + kSourceDir +
                          "/gaits/kusanagi-2.genotype");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("error: no offscreen OpenGL"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists("/tmp/never.mp4"));
}

TEST(CliRender, OsmesaFallbackRenders) {
  const std::string file = "/tmp/hormodular-cli-osmesa-" + std::to_string(::getpid()) + ".gif";
  // LeakSanitizer (in the sanitizer build) objects to Mesa's own allocations.
  const auto r = runShell("HORMODULAR_GL=osmesa ASAN_OPTIONS=detect_leaks=0 " + std::string(HORMODULAR_BINARY) +
                          " render " + kRobots + "kusanagi-2.xml --time 0.5 --fps 10 --size 64x48 -o " + file +
                          " --open-loop --params " + kSourceDir + "/gaits/kusanagi-2.genotype");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("OSMesa"), std::string::npos) << r.out;
  EXPECT_EQ(probe(file, "nb_read_frames"), "6\n");
  std::filesystem::remove(file);
}

TEST(CliView, WithoutADisplayItSaysSoAndSuggestsRender) {
  const auto r = runShell("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(HORMODULAR_BINARY) + " view " + kRobots +
                          "multidof-7-tripod.xml");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("no display"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hormodular render"), std::string::npos) << r.out;
}

TEST(CliPlot, TrajectoryAndFitnessPlots) {
  if (!hormodular::testing::onPath("gnuplot"))
    SKIP_UNLESS_REQUIRED("gnuplot is not installed (./run deps installs gnuplot-nox): no plots to check");
  const std::string base = "/tmp/hormodular-cli-plot-" + std::to_string(::getpid());
  ASSERT_EQ(run("simulate " + kRobots + "multidof-7-tripod.xml --time 3 --trajectory " + base + ".csv").exitCode, 0);
  auto r = run("plot " + base + ".csv -o " + base);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  r = run("plot " + base + ".csv -o " + base + " --format svg");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  r = run("plot " + kSourceDir + "/tests/data/evolution-run -o " + base);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  for (const char* f : {"/path.png", "/joints.png", "/path.svg", "/joints.svg", "/fitness.png"}) {
    ASSERT_TRUE(std::filesystem::exists(base + f)) << f;
    EXPECT_GT(std::filesystem::file_size(base + f), 2000u) << f;
  }
  EXPECT_EQ(probe(base + "/path.png", "width,height"), "900,700\n");
  EXPECT_NE(readAll(base + "/path.svg").find("<svg"), std::string::npos);
  r = run("plot " + kSourceDir + "/tests/data/bad-loop.xml -o " + base);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("not a trajectory CSV"), std::string::npos) << r.out;
  std::filesystem::remove_all(base);
  std::filesystem::remove(base + ".csv");
}

// Under AddressSanitizer, LeakSanitizer's own tracer crashes at the exit of this run ("Tracer caught
// signal 11 ... LeakSanitizer has encountered a fatal error", no leak report, exit 134) when ctest
// starts it from build-asan/tests; from any other folder the same run exits 0 with leak checking.
// The leak check is off for this one run (the same run without the video, and every other
// command, keep it).
#ifdef __SANITIZE_ADDRESS__
const std::string kVideoRunEnvironment = "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ";
#else
const std::string kVideoRunEnvironment;
#endif

TEST(CliEvolve, WritesFitnessPlotAndBestVideo) {
  if (!hormodular::testing::onPath("gnuplot"))
    SKIP_UNLESS_REQUIRED("gnuplot is not installed (./run deps installs gnuplot-nox): no fitness.png to check");
  const std::string dir = "/tmp/hormodular-cli-evpics-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const auto r =
      runShell(kVideoRunEnvironment + HORMODULAR_BINARY + " evolve " + kRobots + "multidof-7-tripod.xml --out " + dir +
               " --population 5 --generations 1 --eval-time 1 --seed 3 --workers 1");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_GT(std::filesystem::file_size(dir + "/fitness.png"), 2000u);
  EXPECT_EQ(probe(dir + "/best.mp4", "nb_read_frames"), "31\n");
  EXPECT_NE(r.out.find("checkpoint.bin, fitness.png, best.mp4\n"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

}  // namespace

namespace {

// `hormodular board` in the background, `hormodular drive` against the pty it prints.
TEST(CliBoard, DriveAnEmulatedBoard) {
  // `board` finds the firmware beside the binary; either part missing is a skip, not a failure.
  const auto firmware = std::filesystem::path(HORMODULAR_BINARY).parent_path() / "firmware" / "hormodular-master.elf";
  if (runShell(std::string(HORMODULAR_BINARY) + " board --help").out.find("--boards") == std::string::npos)
    SKIP_UNLESS_REQUIRED("this build has no emulated board (simavr missing; ./run deps installs it)");
  if (!std::filesystem::exists(firmware))
    SKIP_UNLESS_REQUIRED("no firmware at " << firmware << " (avr-gcc missing; ./run deps installs it)");
  const std::string out = "/tmp/hormodular-cli-board-" + std::to_string(::getpid());
  const pid_t child = ::fork();
  if (child == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    ::execl(HORMODULAR_BINARY, HORMODULAR_BINARY, "board", "--seconds", "30", nullptr);
    ::_exit(127);
  }
  std::string pty;
  for (int i = 0; i < 400 && pty.empty(); ++i) {
    ::usleep(10000);
    const std::string text = readAll(out);
    if (text.find('\n') != std::string::npos) pty = text.substr(0, text.find('\n'));
  }
  ASSERT_FALSE(pty.empty()) << "the board printed no pty";
  auto r = run("drive --port " + pty + " --led");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("LED toggled on " + pty + ": now on"), std::string::npos) << r.out;
  r = run("drive " + kRobots + "multidof-7-tripod.xml --port " + pty + " --time 1");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("sent         500 frames, 4500 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("distance     not measured"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("83524"), std::string::npos) << r.out;  // the hormone controller found the legs' keys
  ::kill(child, SIGINT);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_NE(readAll(out).find("servo pulse widths when stopped"), std::string::npos);
  std::remove(out.c_str());
  // Nothing on the other end: a clear error, no hang.
  r = run("drive " + kRobots + "multidof-7-tripod.xml --port /dev/null --time 1");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("/dev/null: not a serial port"), std::string::npos) << r.out;
}

}  // namespace

namespace {

// --module: what the robot is built of, on every command that simulates.
TEST(CliModule, UnknownModulesListTheChoices) {
  for (const char* command : {"simulate", "evolve", "render", "export-mjcf"}) {
    const auto r =
        run(std::string(command) + " " + kRobots + "kusanagi-2.xml --module sg90 -o /tmp/x.mp4 --out /tmp/x");
    EXPECT_NE(r.exitCode, 0) << command;
    EXPECT_NE(r.out.find("--module: unknown module \"sg90\" (choose one of: thesis, futaba-s3003, "
                         "towerpro-sg90)"),
              std::string::npos)
        << command << ": " << r.out;
  }
}

// The module's boxes reach the model; the flag comes after a settings file's key.
TEST(CliModule, TheFlagOverridesTheSettingsFile) {
  const std::string settings = tempFile("module-settings.json", R"({"module": "towerpro-sg90", "friction": 0.9})");
  const std::string small = "size=\"0.019 0.012375 0.019\"", standard = "size=\"0.0275 0.02065 0.0275\"";
  auto r = run("export-mjcf " + kRobots + "kusanagi-2.xml --settings " + settings + " -o -");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find(small), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("friction=\"0.9 "), std::string::npos) << r.out;
  r = run("export-mjcf " + kRobots + "kusanagi-2.xml --settings " + settings + " --module thesis -o -");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find(standard), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(small), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("friction=\"0.9 "), std::string::npos) << r.out;
}

TEST(CliModule, MeshesWithoutOpenscadSayHowToGetIt) {
  const auto empty = std::filesystem::temp_directory_path() / ("hormodular-no-openscad-" + std::to_string(::getpid()));
  std::filesystem::create_directories(empty);
  const auto r = runShell("env PATH=" + empty.string() + " " + std::string(HORMODULAR_BINARY) + " render " + kRobots +
                          "kusanagi-2.xml --meshes -o " + (empty / "x.mp4").string());
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: openscad is not installed (apt-get install openscad"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(empty / "x.mp4"));
  const auto file = run("render " + kRobots + "kusanagi-2.xml --mesh-folder " + kRobots + "kusanagi-2.xml -o " +
                        (empty / "x.mp4").string());
  EXPECT_EQ(file.exitCode, 1) << file.out;
  EXPECT_NE(file.out.find("kusanagi-2.xml: --mesh-folder: not a folder"), std::string::npos) << file.out;
  std::filesystem::remove_all(empty);
}

TEST(CliModule, TheSmallModulesGaitsEvolveAndWalk) {
  const std::string dir = "/tmp/hormodular-cli-sg90-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const auto evolved = run("evolve " + kRobots + "kusanagi-2.xml --module towerpro-sg90 --out " + dir +
                           " --population 8 --generations 3 --eval-time 5 --seed 1 --workers 1 --no-video");
  ASSERT_EQ(evolved.exitCode, 0) << evolved.out;
  const auto summary = nlohmann::json::parse(readAll(dir + "/summary.json"));
  EXPECT_GE(summary["best_speed_cm_s"].get<double>(), summary["generation0_best_cm_s"].get<double>());
  EXPECT_GT(summary["best_speed_cm_s"].get<double>(), 0.5);
  EXPECT_NE(readAll(dir + "/settings.json").find("\"module\": \"towerpro-sg90\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/kusanagi-2.txt"));

  // The evolved gait walks the small module; the same gait on the heavier default module differs.
  auto distance = [&](const std::string& module) {
    const auto r =
        run("simulate " + kRobots + "kusanagi-2.xml --gaits " + dir + " --time 10 --json --module " + module);
    EXPECT_EQ(r.exitCode, 0) << r.out;
    return r.exitCode == 0 ? nlohmann::json::parse(r.out)["distance_m"].get<double>() : -1.0;
  };
  const double small = distance("towerpro-sg90");
  EXPECT_GT(small, 0.02);
  EXPECT_NE(small, distance("thesis"));
  std::filesystem::remove_all(dir);
}

}  // namespace
