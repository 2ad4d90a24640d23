// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular module-firmware`: a gait folder's tables in the module firmware's flash.
#include <gtest/gtest.h>

#include <fstream>

#include "cli/cli_runner.hpp"
#include "hormodular/files.hpp"
#include "required_tools.hpp"

namespace {

using hormodular::testing::readAll;
using hormodular::testing::runCli;
using hormodular::testing::runShell;
using hormodular::testing::TempDir;

const std::string kSource = HORMODULAR_SOURCE_DIR;

bool haveAvrGcc() {
  return runShell("command -v avr-gcc >/dev/null && command -v avr-size >/dev/null").exitCode == 0;
}

TEST(ModuleFirmware, WritesTheTablesAsC) {
  TempDir dir("hormodular-module-firmware-c");
  const auto c = dir.path() / "module_gaits.c";
  const auto r = runCli("module-firmware --gaits " + kSource + "/gaits/tree -o " + c.string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const std::string text = readAll(c);
  EXPECT_NE(text.find("5 configurations, 35 modules, 920 bytes of tables"), std::string::npos) << text;
  EXPECT_NE(text.find("{0xd1bee0075212a031ULL, 1.482005f, 28, 7}"), std::string::npos) << text;  // the tripod
  EXPECT_NE(text.find("{257398894596547ULL, 60.4140854f, -10.6184607f, 319.655121f, 0.0f}"), std::string::npos) << text;
  EXPECT_NE(text.find("hm_module_gait_model = HM_MODEL_SINUSOID"), std::string::npos);
}

TEST(ModuleFirmware, BuildsTheHexAndSaysWhatItTakes) {
  if (!haveAvrGcc()) SKIP_UNLESS_REQUIRED("avr-gcc is not installed (./run deps installs gcc-avr)");
  TempDir dir("hormodular-module-firmware-hex");
  std::ofstream(dir.path() / "notes.txt") << "a user's file\n";
  const auto hex = dir.path() / "module.hex", elf = dir.path() / "module.elf";
  const auto r =
      runCli("module-firmware --gaits " + kSource + "/gaits/tree -o " + hex.string() + " --elf " + elf.string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("of 262,144 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of which gait tables 920 (5 configurations, 35 modules)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of 8,192 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("avrdude -p m2560"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(hex).rfind(":", 0), 0u);  // Intel HEX
  EXPECT_EQ(readAll(elf).substr(1, 3), "ELF");
  EXPECT_EQ(readAll(dir.path() / "notes.txt"), "a user's file\n");
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 3u);  // nothing else left behind
}

// 2,800 modules' rows: more than the 64 KiB the firmware addresses its tables in.
TEST(ModuleFirmware, RefusesTablesTooLargeForTheFlashNamingSizeAndLimit) {
  TempDir dir("hormodular-module-firmware-large");
  const auto gaits = dir.path() / "gaits";
  std::filesystem::create_directory(gaits);
  std::ofstream(gaits / "index.txt") << "0123456789abcdef 1.0 big.txt big\n";
  std::ofstream table(gaits / "big.txt");
  for (int key = 1; key <= 2800; ++key) table << key << " 10 0 0\n";
  table.close();
  const auto out = dir.path() / "module_gaits.c";
  const auto r = runCli("module-firmware --gaits " + gaits.string() + " -o " + out.string());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(
      r.out.find(
          "its gait tables take 67216 bytes of flash (1 configurations, 2800 modules) and the rule 308; the module "
          "firmware holds at most 64512 bytes of tables and rule"),
      std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ModuleFirmware, RefusesWhatItCannotBuild) {
  TempDir dir("hormodular-module-firmware-bad");
  const std::string tree = " --gaits " + kSource + "/gaits/tree";
  const std::pair<std::string, std::string> cases[] = {
      {"module-firmware --gaits " + kSource + "/gaits/thesis -o " + (dir.path() / "a.c").string(),
       "the module firmware speaks the tree protocol; this folder is keyed for the thesis protocol"},
      {"module-firmware" + tree + " -o " + (dir.path() / "a.txt").string(),
       "give FILE.c (the gait tables as C) or FILE.hex"},
      {"module-firmware" + tree + " -o " + (dir.path() / "a.c").string() + " --elf " + (dir.path() / "a.elf").string(),
       "--elf: the ELF is built with the firmware (-o FILE.hex)"},
      // The ELF, committed after the firmware, would have replaced it.
      {"module-firmware" + tree + " -o " + (dir.path() / "a.hex").string() + " --elf " + dir.path().string() +
           "/./a.hex",
       "/./a.hex: --elf names the firmware file -o " + (dir.path() / "a.hex").string() + " itself"},
      {"module-firmware" + tree + " -o " + (dir.path() / "a.c").string() + " --gait-model cpg-feedback",
       "the module firmware runs sinusoid, cpg or rule:FILE"},
      {"module-firmware" + tree + " -o " + (dir.path() / "no/such/a.c").string(), "a.c"},
      {"module-firmware" + tree, "--output is missing: the command needs it"},
      {"module-firmware --gaits /no/such/folder -o " + (dir.path() / "a.c").string(), "--gaits"},
  };
  for (const auto& [command, expected] : cases) {
    const auto r = runCli(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << command << "\n" << r.out;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
