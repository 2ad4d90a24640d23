// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/study_report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "hormodular/viz/plots.hpp"
#include "study/statistics.hpp"
#include "study/study_database.hpp"

namespace hormodular::study {

namespace fs = std::filesystem;

namespace {

std::vector<double> bestSpeeds(const CellSummary& cell) {
  std::vector<double> out;
  for (const auto& r : cell.runs)
    if (r.status == "done") out.push_back(r.bestCmS);
  return out;
}

std::string fixed(double value, int digits) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string pText(double p) {
  std::ostringstream out;
  if (p < 1e-4)
    out << std::scientific << std::setprecision(1) << p;
  else
    out << std::fixed << std::setprecision(4) << p;
  return out.str();
}

// "speed (cm/s)", "turn (°/s)"
std::string scoreLabel(const StudyReport& report) {
  return report.fitness + (report.unit.empty() ? "" : " (" + report.unit + ")");
}

nlohmann::ordered_json number(double value) {
  return std::isnan(value) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(value);
}

// What the runs' bests are, from the study's fingerprint: a fitness (speed when it names none), or
// the hypervolume of the objectives' front.
void readScoreKind(const std::string& fingerprint, StudyReport& report) {
  const auto evolve = nlohmann::json::parse(fingerprint).value("evolve", nlohmann::json::object());
  if (evolve.contains("objectives")) {  // each run's score is its front's hypervolume
    report.fitness = "hypervolume of " + evolve["objectives"].get<std::string>();
    report.unit = "";
    return;
  }
  if (!evolve.contains("fitness")) return;
  report.fitness = evolve["fitness"].get<std::string>();
  const auto measure = fitnessMeasures().find(splitSpec(report.fitness).front());
  report.unit = measure ? measure->unit() : "";  // a plugin's measure, not loaded
}

}  // namespace

StudyReport readStudyReport(const fs::path& studyFolder) {
  const fs::path file = studyFolder / kDatabaseFile;
  if (!fs::exists(file)) throw Error({studyFolder.string(), 0}, "holds no study (no study.sqlite)");
  StudyDatabase study = StudyDatabase::open(file, false);
  Database& db = study.database();
  StudyReport report;
  report.name = study.name();
  readScoreKind(study.fingerprint(), report);
  std::map<std::int64_t, std::size_t> cellIndex;
  {
    Statement s = db.prepare("SELECT id, name, robot, gait_model, terrain, robot_file FROM cells ORDER BY id");
    while (s.step()) {
      cellIndex[s.integer(0)] = report.cells.size();
      CellSummary cell;
      cell.name = s.text(1);
      cell.robot = s.text(2);
      cell.gaitModel = s.text(3);
      cell.terrain = s.text(4);
      cell.bodies = s.text(5).empty();  // a body cell names no robot file: its bodies are evolved
      report.cells.push_back(cell);
    }
  }
  // Every run's generations, in order: its best-so-far curve.
  std::map<std::int64_t, std::vector<std::pair<unsigned long, double>>> curves;  // run → (evaluations, best so far)
  {
    Statement s = db.prepare("SELECT run_id, evaluations, best_cm_s FROM generations ORDER BY run_id, generation");
    while (s.step()) {
      auto& curve = curves[s.integer(0)];
      const double best = curve.empty() ? s.real(2) : std::max(curve.back().second, s.real(2));
      curve.emplace_back(static_cast<unsigned long>(s.integer(1)), best);
    }
  }
  std::map<std::size_t, std::vector<std::int64_t>> doneRuns;  // cell → its finished runs
  {
    Statement s = db.prepare(
        "SELECT id, cell_id, seed, status, best_cm_s, evaluations, generations_done, wall_s, cpu_s FROM runs ORDER BY "
        "id");
    while (s.step()) {
      RunSummary r;
      r.seed = static_cast<unsigned>(s.integer(2));
      r.status = s.text(3);
      r.bestCmS = s.real(4);
      r.evaluations = static_cast<unsigned long>(s.integer(5));
      r.generations = static_cast<unsigned>(s.integer(6));
      r.wallSeconds = s.real(7);
      r.cpuSeconds = s.real(8);
      const auto& curve = curves[s.integer(0)];
      for (const auto& [evaluations, best] : curve)
        if (best >= 0.9 * curve.back().second) {
          r.evaluationsTo90 = evaluations;
          break;
        }
      const std::size_t cell = cellIndex.at(s.integer(1));
      if (r.status == "done") doneRuns[cell].push_back(s.integer(0));
      ++report.runs;
      report.runsDone += r.status == "done";
      report.wallSeconds += r.wallSeconds;
      report.cpuSeconds += r.cpuSeconds;
      report.cells[cell].runs.push_back(r);
    }
  }
  for (std::size_t c = 0; c < report.cells.size(); ++c) {
    CellSummary& cell = report.cells[c];
    const auto speeds = bestSpeeds(cell);
    cell.done = speeds.size();
    cell.median = quantile(speeds, 0.5);
    cell.q1 = quantile(speeds, 0.25);
    cell.q3 = quantile(speeds, 0.75);
    cell.min = quantile(speeds, 0);
    cell.max = quantile(speeds, 1);
    std::vector<double> to90;
    for (const auto& r : cell.runs)
      if (r.status == "done") to90.push_back(static_cast<double>(r.evaluationsTo90));
    cell.medianEvaluationsTo90 = quantile(to90, 0.5);
    std::size_t length = 0;
    for (const auto run : doneRuns[c]) length = std::max(length, curves[run].size());
    for (std::size_t g = 0; g < length; ++g) {
      std::vector<double> bests, evaluations;
      for (const auto run : doneRuns[c])
        if (g < curves[run].size()) {
          bests.push_back(curves[run][g].second);
          evaluations.push_back(static_cast<double>(curves[run][g].first));
        }
      cell.curve.push_back({static_cast<unsigned>(g), quantile(evaluations, 0.5), quantile(bests, 0.5),
                            quantile(bests, 0.25), quantile(bests, 0.75)});
    }
  }
  for (std::size_t i = 0; i < report.cells.size(); ++i)
    for (std::size_t j = i + 1; j < report.cells.size(); ++j) {
      const CellSummary &a = report.cells[i], &b = report.cells[j];
      const bool sameRobot = a.robot == b.robot;
      const bool bodiesAgainst = (a.bodies || b.bodies) && a.gaitModel == b.gaitModel && a.terrain == b.terrain;
      if (!(sameRobot || bodiesAgainst) || a.done == 0 || b.done == 0) continue;
      const MannWhitney test = mannWhitney(bestSpeeds(a), bestSpeeds(b));
      report.comparisons.push_back({a.name, b.name, test.u, test.pValue, test.a12, test.exact});
    }
  return report;
}

std::string reportText(const StudyReport& report) {
  std::ostringstream out;
  out << "study " << report.name << ": " << report.runsDone << " of " << report.runs << " runs done in "
      << fixed(report.wallSeconds, 0) << " s of wall time (" << fixed(report.cpuSeconds, 0) << " CPU-s)\n"
      << "best " << (report.fitness == kDefaultFitnessName ? "speed" : report.fitness) << " over the seeds"
      << (report.unit.empty() ? "" : ", " + report.unit)
      << " (median [quartiles] min-max); evaluations to 90 % of a run's best\n";
  std::size_t width = 4;
  for (const auto& c : report.cells) width = std::max(width, c.name.size());
  out << std::left << std::setw(static_cast<int>(width)) << "cell" << std::right << std::setw(6) << "runs"
      << std::setw(9) << "median" << std::setw(17) << "quartiles" << std::setw(16) << "min-max" << std::setw(10)
      << "evals90"
      << "\n";
  for (const auto& c : report.cells)
    out << std::left << std::setw(static_cast<int>(width)) << c.name << std::right << std::setw(6)
        << (std::to_string(c.done) + (c.done == c.runs.size() ? "" : "/" + std::to_string(c.runs.size())))
        << std::setw(9) << fixed(c.median, 2) << std::setw(17) << ("[" + fixed(c.q1, 2) + ", " + fixed(c.q3, 2) + "]")
        << std::setw(16) << (fixed(c.min, 2) + "-" + fixed(c.max, 2)) << std::setw(10)
        << fixed(c.medianEvaluationsTo90, 0) << "\n";
  if (!report.comparisons.empty()) {
    bool bodies = false;
    for (const auto& c : report.cells) bodies = bodies || c.bodies;
    out << "\ntwo-sided Mann-Whitney U between the cells of each robot"
        << (bodies ? ", and between a body cell and each cell of its gait model and terrain" : "")
        << "; A12 = P(a faster than b)\n";
    for (const auto& c : report.comparisons)
      out << c.a << " vs " << c.b << ": U = " << fixed(c.u, 1) << ", p = " << pText(c.pValue)
          << (c.exact ? " (exact)" : " (normal approximation)") << ", A12 = " << fixed(c.a12, 2) << "\n";
  }
  return out.str();
}

nlohmann::ordered_json reportJson(const StudyReport& report) {
  nlohmann::ordered_json j;
  j["study"] = report.name;
  if (report.fitness != kDefaultFitnessName) j["fitness"] = report.fitness;  // a speed study's JSON as before
  j["runs"] = report.runs;
  j["runs_done"] = report.runsDone;
  j["wall_s"] = report.wallSeconds;
  j["cpu_s"] = report.cpuSeconds;
  j["cells"] = nlohmann::ordered_json::array();
  for (const auto& c : report.cells) {
    nlohmann::ordered_json cell;
    cell["name"] = c.name;
    cell["robot"] = c.robot;
    cell["gait_model"] = c.gaitModel;
    cell["terrain"] = c.terrain;
    cell["bodies"] = c.bodies;
    cell["runs"] = nlohmann::ordered_json::array();
    for (const auto& r : c.runs)
      cell["runs"].push_back({{"seed", r.seed},
                              {"status", r.status},
                              {"best_cm_s", number(r.bestCmS)},
                              {"evaluations", r.evaluations},
                              {"evaluations_to_90", r.evaluationsTo90},
                              {"generations", r.generations},
                              {"wall_s", r.wallSeconds},
                              {"cpu_s", r.cpuSeconds}});
    cell["runs_done"] = c.done;
    cell["median_cm_s"] = number(c.median);
    cell["q1_cm_s"] = number(c.q1);
    cell["q3_cm_s"] = number(c.q3);
    cell["min_cm_s"] = number(c.min);
    cell["max_cm_s"] = number(c.max);
    cell["median_evaluations_to_90"] = number(c.medianEvaluationsTo90);
    j["cells"].push_back(cell);
  }
  j["comparisons"] = nlohmann::ordered_json::array();
  for (const auto& c : report.comparisons)
    j["comparisons"].push_back(
        {{"a", c.a}, {"b", c.b}, {"u", c.u}, {"p_value", c.pValue}, {"exact", c.exact}, {"a12", c.a12}});
  return j;
}

std::vector<fs::path> writeReportPlots(const StudyReport& report, const fs::path& folder) {
  std::vector<fs::path> written;
  std::vector<std::string> robots;
  for (const auto& c : report.cells)
    if (std::find(robots.begin(), robots.end(), c.robot) == robots.end()) robots.push_back(c.robot);
  for (const auto& robot : robots) {
    std::vector<BandCurve> curves;
    for (const auto& c : report.cells) {
      if (c.robot != robot || c.curve.empty()) continue;
      BandCurve curve{c.gaitModel + " / " + c.terrain, {}, {}, {}, {}};
      for (const auto& p : c.curve) {
        curve.x.push_back(p.evaluations);
        curve.middle.push_back(p.median);
        curve.low.push_back(p.q1);
        curve.high.push_back(p.q3);
      }
      curves.push_back(curve);
    }
    if (curves.empty()) continue;
    written.push_back(plotBands(curves, report.name + ": " + robot + ", best so far (median, quartiles)", "evaluations",
                                scoreLabel(report), folder / ("fitness-" + robot + ".png")));
  }
  std::vector<BoxSample> boxes;
  for (const auto& c : report.cells) {
    const auto speeds = bestSpeeds(c);
    if (!speeds.empty()) boxes.push_back({c.name, speeds, c.min, c.q1, c.median, c.q3, c.max});
  }
  if (!boxes.empty())
    written.push_back(plotBoxes(boxes, report.name + ": best " + report.fitness + " per run", scoreLabel(report),
                                folder / "speeds.png"));
  return written;
}

}  // namespace hormodular::study
