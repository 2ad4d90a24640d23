// SPDX-License-Identifier: GPL-3.0-or-later
// Without gnuplot on PATH a plot the user did not ask for by name (evolve's fitness.png, a study
// report's plots) is left out with a note that says so and why, the rest is written and listed
// without it; `plot`, whose whole job it is, is an error. Run with a PATH that holds no gnuplot, on
// any machine.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/cli_runner.hpp"

namespace hormodular {
namespace {

namespace fs = std::filesystem;
using testing::runShell;
using testing::TempDir;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kNoGnuplot = "gnuplot is not installed (apt-get install gnuplot-nox)";

// `hormodular ARGS` with PATH holding only an empty folder.
testing::CliResult runWithoutTools(const TempDir& dir, const std::string& args) {
  const fs::path empty = dir.path() / "empty-path";
  fs::create_directories(empty);
  return runShell("env PATH=" + empty.string() + " " + testing::quoted(HORMODULAR_BINARY) + " " + args);
}

TEST(WithoutGnuplot, EvolveSaysItDrewNoFitnessPlot) {
  TempDir dir("hormodular-no-gnuplot-evolve");
  const fs::path out = dir.path() / "run";
  const auto r =
      runWithoutTools(dir, "evolve " + kSource + "/robots/multidof-7-tripod.xml --out " + out.string() +
                               " --population 5 --generations 1 --eval-time 1 --seed 3 --workers 1 --no-video");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("note: no fitness.png: " + kNoGnuplot + "\n"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "fitness.png"));
  EXPECT_TRUE(fs::exists(out / "checkpoint.bin"));
  EXPECT_EQ(r.out.find("fitness.png,"), std::string::npos) << r.out;  // not listed as written
  EXPECT_EQ(r.out.find(", fitness.png"), std::string::npos) << r.out;
}

TEST(WithoutGnuplot, AStudyReportSaysItDrewNoPlots) {
  TempDir dir("hormodular-no-gnuplot-report");
  const fs::path out = dir.path() / "report";
  const auto r = runWithoutTools(dir, "study report " + kSource + "/studies/thesis-results -o " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("note: no plots: " + kNoGnuplot + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report folder " + out.string() + ": report.txt, report.json\n"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "report.txt"));
  EXPECT_FALSE(fs::exists(out / "speeds.png"));
}

TEST(WithoutGnuplot, PlotIsAnErrorThatNamesIt) {
  TempDir dir("hormodular-no-gnuplot-plot");
  const fs::path csv = dir.path() / "run.csv";
  ASSERT_EQ(
      testing::runCli("simulate " + kSource + "/robots/multidof-7-tripod.xml --time 1 --trajectory " + csv.string())
          .exitCode,
      0);
  const auto r = runWithoutTools(dir, "plot " + csv.string() + " -o " + (dir.path() / "plots").string());
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("error: " + kNoGnuplot), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hormodular
