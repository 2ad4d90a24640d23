// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular study report DIR: per cell the spread of the best speeds over the seeds, between the
// cells of each robot (and between a body cell and every cell of its gait model and terrain) a
// Mann–Whitney U test and the Vargha–Delaney A, and the plots.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hormodular/robot/fitness.hpp"

namespace hormodular::study {

struct RunSummary {
  unsigned seed = 0;
  std::string status;
  double bestCmS = 0;
  unsigned long evaluations = 0;
  unsigned long evaluationsTo90 = 0;  // evaluations when its best first reached 90 % of its final best
  unsigned generations = 0;
  double wallSeconds = 0, cpuSeconds = 0;
};

struct CurvePoint {  // the best so far at one generation, over the cell's finished runs
  unsigned generation = 0;
  double evaluations = 0;  // median
  double median = 0, q1 = 0, q3 = 0;
};

struct CellSummary {
  std::string name, robot, gaitModel, terrain;
  bool bodies = false;           // a body cell: its robot is the cell's name, its "generations" the runs' batches
  std::vector<RunSummary> runs;  // every run; the statistics are over those done
  std::size_t done = 0;
  double median = 0, q1 = 0, q3 = 0, min = 0, max = 0;  // best speeds, cm/s (NaN with none done)
  double medianEvaluationsTo90 = 0;
  std::vector<CurvePoint> curve;
};

struct Comparison {
  std::string a, b;  // cell names: of one robot, or a body cell and a cell of its gait model and terrain
  double u = 0, pValue = 1, a12 = 0.5;
  bool exact = false;
};

struct StudyReport {
  std::string name;
  std::string fitness = kDefaultFitnessName, unit = "cm/s";  // what the runs' bests are (evolve.fitness)
  std::size_t runs = 0, runsDone = 0;
  double wallSeconds = 0, cpuSeconds = 0;
  std::vector<CellSummary> cells;
  std::vector<Comparison> comparisons;
};

// Reads DIR/study.sqlite (read only: a study may be running) and computes the report.
StudyReport readStudyReport(const std::filesystem::path& studyFolder);
std::string reportText(const StudyReport& report);
nlohmann::ordered_json reportJson(const StudyReport& report);
// fitness-ROBOT.png (median and quartile band per cell, over evaluations) and speeds.png (box plot
// of the final best speeds) into `folder`; returns the files written.
std::vector<std::filesystem::path> writeReportPlots(const StudyReport& report, const std::filesystem::path& folder);

}  // namespace hormodular::study
