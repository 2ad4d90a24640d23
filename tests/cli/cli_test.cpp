// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the real binary, as a user would.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Result {
  int exitCode = -1;
  std::string out;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string command = std::string(HORMODULAR_BINARY) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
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

TEST(Cli, InspectTableOfEveryShippedRobot) {
  for (const char* robot : {"kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml"}) {
    const auto r = run("inspect " + kRobots + robot);
    EXPECT_EQ(r.exitCode, 0) << robot << r.out;
    EXPECT_NE(r.out.find("local ID"), std::string::npos);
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
