// SPDX-License-Identifier: GPL-3.0-or-later
// Writing robot files from the command line: `inspect --complete` and `generate-robot`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "cli/cli_runner.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = HORMODULAR_SOURCE_DIR;

std::string read(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
}

int count(const std::string& text, const std::string& what) {
  int found = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++found;
  return found;
}

// The shipped robot as a user would write it: module 0's orientation only, and the orientation
// attribute only on the side of the lower-numbered module.
std::string stripped(const std::string& xml) {
  static const std::regex orientation(R"(\s*<Orientation>[\s\S]*?</Orientation>)");
  const size_t firstModuleEnd = xml.find("</Module>");
  std::string rest = std::regex_replace(xml.substr(firstModuleEnd), orientation, "");
  // Every connection listed on a module other than 0 to a lower-numbered module loses its rotation.
  static const std::regex connection(R"re(<Joint>(\d+)</Joint>|connectedTo="(\d+)"([^>]*?) orientation="\d")re");
  std::string out;
  int module = 0;
  auto last = rest.cbegin();
  for (std::sregex_iterator it(rest.begin(), rest.end(), connection), end; it != end; ++it) {
    out.append(last, (*it)[0].first);
    if ((*it)[1].matched) {
      module = std::stoi((*it)[1].str());
      out += it->str();
    } else if (std::stoi((*it)[2].str()) < module) {
      out += "connectedTo=\"" + (*it)[2].str() + "\"" + (*it)[3].str();
    } else {
      out += it->str();
    }
    last = (*it)[0].second;
  }
  out.append(last, rest.cend());
  return xml.substr(0, firstModuleEnd) + out;
}

class CompleteShippedRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(CompleteShippedRobot, GivesBackTheShippedOrientationsAndLocalIds) {
  TempDir dir("hormodular-robot-files");
  const fs::path shippedFile = kSource / "robots" / GetParam();
  const std::string userFile = stripped(read(shippedFile));
  ASSERT_EQ(count(userFile, "<Orientation>"), 1) << userFile;
  const fs::path input = dir.path() / "robots" / GetParam();
  fs::create_directories(input.parent_path());
  write(input, userFile);
  const fs::path output = dir.path() / "completed" / GetParam();
  fs::create_directories(output.parent_path());

  const auto r = runCli("inspect " + quoted(input.string()) + " --complete -o " + quoted(output.string()));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + output.string()), std::string::npos) << r.out;

  const auto shipped = loadRobotFile(shippedFile).robot;
  const std::string completed = read(output);
  EXPECT_EQ(count(completed, "<Orientation><Roll>"), shipped->moduleCount());
  int connections = 0;
  for (const auto& m : shipped->modules()) connections += m.usedConnectors();
  EXPECT_EQ(count(completed, "\" orientation=\""), connections);
  // The modules are written exactly as the shipped file writes them.
  EXPECT_EQ(completed.substr(completed.find("<Module>")), read(shippedFile).substr(read(shippedFile).find("<Module>")));

  const auto loaded = loadRobotFile(output);
  EXPECT_TRUE(loaded.notes.empty());
  for (const auto& m : shipped->modules()) {
    EXPECT_EQ(loaded.robot->module(m.index).orientation, m.orientation) << m.index;
    EXPECT_EQ(loaded.robot->module(m.index).localId, m.localId) << m.index;
  }
  // Paths are rewritten for the new folder: the completed file finds the same place.
  EXPECT_EQ(loaded.robot->gaitTableFolder().has_value(), shipped->gaitTableFolder().has_value());
  if (shipped->gaitTableFolder()) {
    EXPECT_EQ(fs::weakly_canonical(*loaded.robot->gaitTableFolder()),
              fs::weakly_canonical(dir.path() / "gaits/evolved"));
  }
}

INSTANTIATE_TEST_SUITE_P(All, CompleteShippedRobot,
                         ::testing::Values("kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml",
                                           "multidof-11-2.xml"),
                         [](const auto& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST(CliInspectComplete, PrintsToStdoutWithoutMinusO) {
  const auto r = runCli("inspect " + quoted((kSource / "robots/kusanagi-2.xml").string()) + " --complete");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(r.out.rfind("<?xml", 0), 0u) << r.out;
  EXPECT_EQ(count(r.out, "<Orientation>"), 2);
}

TEST(CliInspectComplete, RefusesToOverwriteItsInput) {
  TempDir dir("hormodular-robot-files");
  const fs::path input = dir.path() / "robot.xml";
  const std::string original = stripped(read(kSource / "robots/multidof-7-tripod.xml"));
  write(input, original);
  fs::create_symlink(input, dir.path() / "link.xml");
  for (const std::string& output :
       {input.string(), (dir.path() / "." / "robot.xml").string(), (dir.path() / "link.xml").string()}) {
    const auto r = runCli("inspect " + quoted(input.string()) + " --complete -o " + quoted(output));
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("error: " + output + ": -o names the robot file being completed"), std::string::npos) << r.out;
  }
  EXPECT_EQ(read(input), original);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()),
            2);  // no temporary left
}

TEST(CliInspectComplete, ABadFileWritesNothing) {
  TempDir dir("hormodular-robot-files");
  const fs::path bad = kSource / "tests/data/bad-orientation-undetermined.xml";
  const fs::path output = dir.path() / "out.xml";
  const auto r = runCli("inspect " + quoted(bad.string()) + " --complete -o " + quoted(output.string()));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("error: " + bad.string() + ":19: module 2 has no <Orientation>"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(output));
  EXPECT_NE(runCli("inspect " + quoted(bad.string()) + " -o " + quoted(output.string())).exitCode, 0);
}

TEST(CliGenerateRobot, RandomTreesAreTheSameForASeedAndLoad) {
  TempDir dir("hormodular-robot-files");
  const fs::path a = dir.path() / "a.xml", b = dir.path() / "b.xml";
  ASSERT_EQ(runCli("generate-robot --tree 30 --seed 4 -o " + quoted(a.string())).exitCode, 0);
  ASSERT_EQ(runCli("generate-robot --tree 30 --seed 4 -o " + quoted(b.string())).exitCode, 0);
  EXPECT_EQ(read(a), read(b));
  EXPECT_NE(runCli("generate-robot --tree 30 --seed 5").out, read(a));
  const auto robot = loadRobotFile(a).robot;
  EXPECT_EQ(robot->moduleCount(), 30);
  EXPECT_EQ(robot->name(), "random-tree-30-4");
  const auto snake = runCli("generate-robot --snake 5");
  EXPECT_EQ(snake.exitCode, 0);
  EXPECT_EQ(count(snake.out, "<front connectedTo="), 4);
}

TEST(CliGenerateRobot, BadFlagsAreErrors) {
  EXPECT_NE(runCli("generate-robot").exitCode, 0);
  EXPECT_NE(runCli("generate-robot --tree 3 --snake 3").exitCode, 0);
  EXPECT_NE(runCli("generate-robot --tree 0").exitCode, 0);
  EXPECT_NE(runCli("generate-robot --snake 4 --seed 2").exitCode, 0);
}

}  // namespace
}  // namespace hormodular::testing
