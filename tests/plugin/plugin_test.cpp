// SPDX-License-Identifier: GPL-3.0-or-later
// Kinds defined only in a test plugin (tests/plugin/test_kinds.cpp) reach every face of the CLI:
// simulate's --help and run, evolve and its resume after kill -9, the gait folder an evolve run
// writes: a gait model, a terrain kind and a fitness measure. Bad plugins are refused at start-up
// in our words.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

using hormodular::testing::quoted;
using hormodular::testing::readAll;
using hormodular::testing::runCli;
using hormodular::testing::runShell;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kPlugin = HORMODULAR_TEST_PLUGIN;
const std::string kClashing = HORMODULAR_CLASHING_PLUGIN;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";

std::string withPlugin(const std::string& args) {
  return "--plugin " + quoted(kPlugin) + " " + args;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hormodular-plugin-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

int lines(const std::filesystem::path& file) {
  const std::string text = readAll(file);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(Plugin, ItsGaitModelIsInSimulatesHelpAndRuns) {
  auto r = runCli(withPlugin("simulate --help"));
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("square-wave (a sinusoid squared off by its sharpness S (a test plugin's); S: a number in"),
            std::string::npos)
      << r.out;
  r = runCli("simulate " + kTripod + " --gaits " + kSource + "/gaits/tree --gait-model square-wave --time 1");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("\"square-wave\" is not a gait model (known: cpg, cpg-feedback or sinusoid)"), std::string::npos)
      << r.out;
  r = runCli(withPlugin("simulate " + kTripod + " --gaits " + kSource +
                        "/gaits/tree --gait-model square-wave --time 2 --json"));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("\"gait_model\": \"square-wave\""), std::string::npos) << r.out;
  // The environment names plugins too.
  r = runShell("HORMODULAR_PLUGINS=" + quoted(kPlugin) + " " + quoted(HORMODULAR_BINARY) + " simulate " + kTripod +
               " --gaits " + kSource + "/gaits/tree --gait-model square-wave --time 1");
  EXPECT_EQ(r.exitCode, 0) << r.out;
}

TEST(Plugin, ItsTerrainAndFitnessAreInTheHelpAndTheReport) {
  auto r = runCli(withPlugin("simulate --help"));
  EXPECT_NE(r.out.find("ridges:HEIGHT_M[:PERIOD_M]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("heading:DEG (speed along the heading DEG (a test plugin's); cm/s)"), std::string::npos)
      << r.out;
  const std::string run = "simulate " + kTripod + " --gaits " + kSource + "/gaits/tree --time 3 --json";
  r = runCli(run + " --terrain ridges:0.01:0.4");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("unknown terrain \"ridges\" (kinds: flat, heightmap, rough, slope or steps)"), std::string::npos)
      << r.out;
  auto json = [&](const std::string& args) {
    const auto result = runCli(withPlugin(run + " " + args));
    EXPECT_EQ(result.exitCode, 0) << args << "\n" << result.out;
    return nlohmann::json::parse(result.out.substr(result.out.find('{')));
  };
  const auto east = json("--terrain ridges:0.01:0.4 --fitness heading:0");
  EXPECT_EQ(east["terrain"], "ridges:0.01:0.4");
  EXPECT_EQ(east["fitness"]["name"], "heading");  // the default heading is left out
  EXPECT_EQ(east["fitness"]["unit"], "cm/s");
  const auto west = json("--terrain ridges:0.01:0.4 --fitness heading:180");
  EXPECT_NEAR(west["fitness"]["score"].get<double>(), -east["fitness"]["score"].get<double>(), 1e-9);
  EXPECT_EQ(west["speed_cm_s"], east["speed_cm_s"]);  // the same run, scored two ways
  // A ridged ground is not the flat floor: the same gait walks differently on it.
  const auto flat = json("--fitness speed");
  EXPECT_NE(flat["speed_cm_s"], east["speed_cm_s"]);
  EXPECT_EQ(flat["fitness"]["score"], flat["speed_cm_s"]);             // speed is the report's speed, exactly
  EXPECT_EQ(json("--terrain ridges:0.01")["terrain"], "ridges:0.01");  // the default period left out
}

TEST(Plugin, BadFitnessAndTerrainSpecsAreRefusedNamingTheOption) {
  const std::string run = "simulate " + kTripod + " --time 1 ";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--fitness walk",
       "--fitness: \"walk\" is not a fitness measure (known: cost-of-transport, direction, heading, speed, target or "
       "turn)"},
      {"--fitness ''", "--fitness: the value is empty"},
      {"--fitness heading:nan", "--fitness: the heading nan is not a finite number"},
      {"--fitness heading:1e300", "--fitness: the heading 1e300 is out of range"},
      {"--fitness heading:1:2", "--fitness: \"heading:1:2\" is not of the form heading:DEG"},
      {"--fitness speed:1", "--fitness: \"speed:1\" is not of the form speed"},
      {"--fitness heading --fitness speed", "--fitness: given 2 times; give it once"},
      {"--terrain ridges:-1", "--terrain: the ridge height -1 is out of range"},
      {"--terrain ridges:inf", "--terrain: the ridge height inf is not a finite number"},
      {"--terrain ridges:0.01:0", "--terrain: the ridge period 0 is out of range"},
      {"--terrain ridges", "--terrain: \"ridges\" is not of the form ridges:HEIGHT_M[:PERIOD_M]"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = runCli(withPlugin(run + args));
    EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << args << "\n" << r.out;
  }
  const auto r = runCli("evolve " + kTripod + " --out /tmp/never --fitness heading:90");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("--fitness: \"heading\" is not a fitness measure (known: cost-of-transport, direction, "
                       "speed, target or turn)"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists("/tmp/never"));
}

TEST(Plugin, EvolveRunsItsKindsAndResumesBitForBitAfterKillMinus9) {
  const auto reference = scratch("reference"), killed = scratch("killed");
  const std::vector<std::string> args{
      "--plugin",     kPlugin,       "evolve",          kTripod,     "--out",         "",
      "--gait-model", "square-wave", "--population",    "8",         "--generations", "5",
      "--eval-time",  "1",           "--seed",          "3",         "--workers",     "1",
      "--no-video",   "--terrain",   "ridges:0.01:0.4", "--fitness", "heading:90"};
  auto with = [&](const std::filesystem::path& out) {
    auto a = args;
    a[5] = out.string();
    return a;
  };
  std::string line;
  for (const auto& a : with(reference)) line += quoted(a) + " ";
  const auto first = runCli(line);
  ASSERT_EQ(first.exitCode, 0) << first.out;
  EXPECT_NE(readAll(reference / "gait-model.txt").find("square-wave"), std::string::npos);
  EXPECT_NE(readAll(reference / "multidof-7-tripod.txt").find("ID A O Phi S"), std::string::npos)
      << readAll(reference / "multidof-7-tripod.txt");
  const std::string runJson = readAll(reference / "run.json");
  EXPECT_NE(runJson.find("heading:90"), std::string::npos) << runJson;
  EXPECT_NE(runJson.find("ridges:0.01:0.4"), std::string::npos) << runJson;

  ASSERT_TRUE(hormodular::testing::killWhen(HORMODULAR_BINARY, with(killed), [&] {
    return lines(killed / "log.csv") >= 3;
  })) << "the run finished before it could be killed";
  // The resumed run needs the plugin again; without it, it says which model is missing.
  auto r = runCli("evolve --resume " + killed.string());
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("is not a"), std::string::npos) << r.out;
  r = runCli(withPlugin("evolve --resume " + killed.string()));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(killed / "best.genotype"), readAll(reference / "best.genotype"));
  EXPECT_EQ(readAll(killed / "multidof-7-tripod.txt"), readAll(reference / "multidof-7-tripod.txt"));

  // The run's gait folder walks with the plugin, and without it names the record that needs it.
  r = runCli(withPlugin("simulate " + kTripod + " --gaits " + reference.string() + " --time 2"));
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("square-wave"), std::string::npos) << r.out;
  r = runCli("simulate " + kTripod + " --gaits " + reference.string() + " --time 2");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find((reference / "gait-model.txt").string()), std::string::npos) << r.out;
  std::filesystem::remove_all(reference);
  std::filesystem::remove_all(killed);
}

TEST(Plugin, BadPluginsAreRefusedAtStartUpNamingTheFile) {
  const auto dir = scratch("bad");
  std::filesystem::create_directories(dir);
  hormodular::testing::writeAll(dir / "text.so", "not a library\n");
  const std::string simulate = " simulate " + kTripod + " --time 0.1";
  struct Case {
    std::string args, expected, clash = {};
  };
  const std::vector<Case> cases{
      {"--plugin /no/such/plugin.so" + simulate, "error: plugin /no/such/plugin.so: does not exist"},
      {"--plugin " + dir.string() + simulate, "plugin " + dir.string() + ": is not a file"},
      {"--plugin " + (dir / "text.so").string() + simulate, ": cannot be loaded ("},
      {"--plugin" + std::string(" --time 1"), "--plugin: needs a plugin file after it"},
      {"--plugin=" + simulate, "--plugin: the value is empty"},
      {"--plugin /no/such/plugin.so evolve " + kTripod + " --out " + (dir / "run").string(),
       "plugin /no/such/plugin.so: does not exist"},
      // A plugin registering a name the program has, or whose example fails: refused with the name.
      {"--plugin " + quoted(kClashing) + simulate,
       "registering the gait model \"cpg\": a gait model of that name is registered already"},
      {"--plugin " + quoted(kPlugin) + simulate,
       "registering the terrain kind \"ridges\": its example \"ridges:tall\" does not parse", "terrain-example"},
      {"--plugin " + quoted(kPlugin) + simulate,
       "registering the fitness measure \"speed\": a fitness measure of that name is registered already",
       "fitness-name"},
      {"--plugin " + quoted(kPlugin) + simulate, "registering a fitness measure: its name is empty", "empty-name"},
      // After the subcommand it is not an option of that command.
      {"simulate " + kTripod + " --plugin " + quoted(kPlugin), "this command does not take: --plugin"},
  };
  for (const auto& c : cases) {
    const auto r = runShell((c.clash.empty() ? "" : "HORMODULAR_TEST_CLASH=" + c.clash + " ") +
                            quoted(HORMODULAR_BINARY) + " " + c.args);
    EXPECT_EQ(r.exitCode, 1) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));
  const auto r = runShell("HORMODULAR_PLUGINS=/no/such.so " + quoted(HORMODULAR_BINARY) + simulate);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("HORMODULAR_PLUGINS: plugin /no/such.so: does not exist"), std::string::npos) << r.out;
  // The same plugin twice (by two paths) is loaded once.
  std::filesystem::create_symlink(kPlugin, dir / "again.so");
  const auto twice = runCli(withPlugin("--plugin " + (dir / "again.so").string() + simulate));
  EXPECT_EQ(twice.exitCode, 0) << twice.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
