// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/tables.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "hormodular/files.hpp"

namespace hormodular {
namespace {

std::string errorOf(const std::string& text, bool frequency = false) {
  try {
    if (frequency)
      parseFrequencyTable(text, "t.txt");
    else
      parseGaitTable(text, "t.txt", nullptr);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(GaitTable, ReadsTheThesisExample) {
  const auto table = parseGaitTable("# ID A O Phi\n83506\t60\t0\t0\n78896 60 0 120\n", "t.txt", nullptr);
  ASSERT_EQ(table.rows().size(), 2u);
  EXPECT_EQ(table.find(78896), (OscillatorParams{60, 0, 120}));
  EXPECT_FALSE(table.find(1).has_value());
}

TEST(GaitTable, RoundTripsThroughAFile) {
  GaitTable table;
  table.set(31466, {54.06, 34.88, 36.34});
  table.set(83522, {0.1 + 0.2, -1e-7, 359.999999});
  const auto dir = std::filesystem::temp_directory_path() / ("hormodular-table-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeGaitTable(table, gaitTablePath(dir, 1));
  EXPECT_EQ(gaitTablePath(dir, 1).filename(), "T1.txt");
  EXPECT_EQ(readGaitTable(gaitTablePath(dir, 1), nullptr), table);

  FrequencyTable freq;
  freq.set(0, 0.75);
  freq.set(2, 1.0 / 3.0);
  writeFrequencyTable(freq, frequencyTablePath(dir));
  EXPECT_EQ(readFrequencyTable(frequencyTablePath(dir)), freq);
  const std::string text = readTextFile(frequencyTablePath(dir));
  EXPECT_NE(text.find("# rows: 2"), std::string::npos);
  EXPECT_NE(text.find("# columns: 2"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(GaitTable, OctaveHeaderIsChecked) {
  const std::string octave = "# name: T\n# type: matrix\n# rows: 1\n# columns: 4\n 1 2 3 4\n";
  EXPECT_EQ(parseGaitTable(octave, "t.txt", nullptr).rows().size(), 1u);
  EXPECT_NE(errorOf("# rows: 2\n# columns: 4\n 1 2 3 4\n").find("t.txt:1: the header declares 2 rows"),
            std::string::npos);
  EXPECT_NE(errorOf("# columns: 3\n 1 2 3\n").find("t.txt:1: the header declares 3 columns"), std::string::npos);
}

// A header that names the columns is held to it: swapped names, or a column the model has not, are an
// error on the header's line, never a table read as another one.
TEST(GaitTable, AHeaderNamingTheColumnsIsHeldToIt) {
  const std::string rows = "# rows: 1\n 7 10 20 30\n";
  EXPECT_EQ(parseGaitTable("# Created by hormodular. Columns: ID A O Phi\n" + rows, "t.txt", nullptr).find(7),
            (OscillatorParams{10, 20, 30}));
  EXPECT_EQ(parseGaitTable("# Columns: id a o PHI\n" + rows, "t.txt", nullptr).rows().size(), 1u);
  EXPECT_NE(errorOf("# Created by hormodular. Columns: ID O A Phi\n" + rows)
                .find("t.txt:1: the header names the columns ID O A Phi; they are read as ID A O Phi"),
            std::string::npos);
  EXPECT_NE(errorOf("# Columns: ID A O Phi K\n" + rows).find("t.txt:1: the header names the columns ID A O Phi K"),
            std::string::npos);
  EXPECT_NE(errorOf("# Columns: f configurationID\n 0 1\n", true).find("t.txt:1: the header names the columns"),
            std::string::npos);
}

TEST(GaitTable, BadTablesNameFileAndLine) {
  EXPECT_NE(errorOf("1 2 3 4\n5 6 7\n").find("t.txt:2: expected 4 columns"), std::string::npos);
  EXPECT_NE(errorOf("1 2 3 4 5\n").find("t.txt:1: expected 4 columns"), std::string::npos);
  EXPECT_NE(errorOf("\n1 2 abc 4\n").find("t.txt:2: \"abc\" is not a number (column 3)"), std::string::npos);
  EXPECT_NE(errorOf("7 1 1 1\n# c\n7 2 2 2\n").find("t.txt:3: duplicate ID 7 (first at line 1)"), std::string::npos);
  EXPECT_NE(errorOf("7 -1 1 1\n").find("t.txt:1: ID 7: amplitude A: -1 is out of range"), std::string::npos);
  EXPECT_NE(errorOf("7.5 1 1 1\n").find("t.txt:1: ID 7.5 is not"), std::string::npos);
  EXPECT_NE(errorOf("99999 1 1 1\n").find("t.txt:1: ID 99999 is not"), std::string::npos);
  EXPECT_NE(errorOf("1 nan 1 1\n").find("not a number"), std::string::npos);
}

TEST(GaitTable, OutOfRangeRowLoadsWithAWarning) {
  Diagnostics notes;
  // Thesis table 7.2, module 1: |-31.77| + 72.14 > 90.
  const auto table = parseGaitTable("1 10 0 0\n80628 72.14 -31.77 206.12\n", "t.txt", &notes);
  EXPECT_EQ(table.rows().size(), 2u);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].severity, Diagnostic::Severity::Warning);
  EXPECT_EQ(notes[0].where.line, 2);
  EXPECT_NE(notes[0].message.find("clamped"), std::string::npos);
}

TEST(FrequencyTable, BadTables) {
  EXPECT_NE(errorOf("1 0.5 3\n", true).find("t.txt:1: expected 2 columns"), std::string::npos);
  EXPECT_NE(errorOf("1 0.5\n1 0.7\n", true).find("t.txt:2: duplicate configuration ID 1"), std::string::npos);
  EXPECT_NE(errorOf("1 -0.5\n", true).find("frequency f: -0.5 is out of range"), std::string::npos);
  EXPECT_NE(errorOf("one 0.5\n", true).find("\"one\" is not a number"), std::string::npos);
  EXPECT_EQ(parseFrequencyTable("0 0.8\n1 1.2\n", "f.txt").find(1), 1.2);
}

TEST(GaitTable, MissingFileIsAnError) {
  EXPECT_THROW(readGaitTable("/nonexistent/T1.txt", nullptr), Error);
}

}  // namespace
}  // namespace hormodular
