// SPDX-License-Identifier: GPL-3.0-or-later
// Kinds defined only in a test plugin (tests/plugin/test_kinds.cpp) reach every face of the CLI:
// simulate's --help and run, evolve and its resume after kill -9, the gait folder an evolve run
// writes; bad plugins are refused at start-up in our words.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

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

TEST(Plugin, EvolveRunsItsGaitModelAndResumesBitForBitAfterKillMinus9) {
  const auto reference = scratch("reference"), killed = scratch("killed");
  const std::vector<std::string> args{"--plugin",     kPlugin,       "evolve",       kTripod, "--out",         "",
                                      "--gait-model", "square-wave", "--population", "8",     "--generations", "5",
                                      "--eval-time",  "1",           "--seed",       "3",     "--workers",     "1",
                                      "--no-video"};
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

  ASSERT_TRUE(hormodular::testing::killWhen(HORMODULAR_BINARY, with(killed), [&] {
    return lines(killed / "log.csv") >= 3;
  })) << "the run finished before it could be killed";
  // The resumed run needs the plugin again; without it, it says which model is missing.
  auto r = runCli("evolve --resume " + killed.string());
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("\"square-wave\" is not a gait model"), std::string::npos) << r.out;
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
    std::string args, expected;
  };
  const std::vector<Case> cases{
      {"--plugin /no/such/plugin.so" + simulate, "error: plugin /no/such/plugin.so: does not exist"},
      {"--plugin " + dir.string() + simulate, "plugin " + dir.string() + ": is not a file"},
      {"--plugin " + (dir / "text.so").string() + simulate, ": cannot be loaded ("},
      {"--plugin" + std::string(" --time 1"), "--plugin: needs a plugin file after it"},
      {"--plugin=" + simulate, "--plugin: the value is empty"},
      {"--plugin /no/such/plugin.so evolve " + kTripod + " --out " + (dir / "run").string(),
       "plugin /no/such/plugin.so: does not exist"},
      // A plugin registering a name the program has: refused with the name.
      {"--plugin " + quoted(kClashing) + simulate,
       "registering the gait model \"cpg\": a gait model of that name is registered already"},
      // After the subcommand it is not an option of that command.
      {"simulate " + kTripod + " --plugin " + quoted(kPlugin), "this command does not take: --plugin"},
  };
  for (const auto& c : cases) {
    const auto r = runCli(c.args);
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
