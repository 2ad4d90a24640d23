// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "app/run_setup.hpp"
#include "bodies/body_database.hpp"
#include "bodies/body_evolution.hpp"
#include "bodies/body_gait.hpp"
#include "hormodular/error.hpp"
#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/files.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_simulation.hpp"
#include "hormodular/viz/plots.hpp"
#include "hormodular/viz/render.hpp"
#include "viz/video.hpp"

namespace hormodular::bodies {

namespace fs = std::filesystem;

namespace {

nlohmann::json bodyJson(const fs::path& folder, const BodyRecord& b) {
  nlohmann::json j = {{"id", b.id},
                      {"name", "B" + std::to_string(b.id)},
                      {"robot", bodyFile(folder, b.id).string()},
                      {"gaits", bodyGaitFolder(folder, b.id).string()},
                      {"batch", b.batch},
                      {"operation", b.operation},
                      {"modules", b.modules},
                      {"limbs", b.limbs},
                      {"depth", b.depth},
                      {"ok", b.ok},
                      {"evaluations", b.evaluations}};
  j["score"] = b.ok ? nlohmann::json(b.score) : nlohmann::json(nullptr);
  j["parent"] = b.parent ? nlohmann::json(*b.parent) : nlohmann::json(nullptr);
  j["other_parent"] = b.otherParent ? nlohmann::json(*b.otherParent) : nlohmann::json(nullptr);
  if (!b.ok) j["failure"] = b.failure;
  return j;
}

std::string fixed(double value, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

}  // namespace

nlohmann::json bodyReport(const fs::path& folder, int bestCount) {
  const fs::path runFile = folder / "run.json";
  if (!fs::is_regular_file(runFile) || !fs::is_regular_file(folder / kBodiesDatabase))
    throw Error({folder.string(), 0}, "not a body-evolution run folder (no run.json and bodies.sqlite)");
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(readTextFile(runFile));
  } catch (const nlohmann::json::exception& e) {
    throw Error({runFile.string(), 0}, std::string("not JSON: ") + e.what());
  }
  const BodyEvolutionConfig config = BodyEvolutionConfig::fromJson(run, runFile.string());
  BodyDatabase db(folder / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  const auto bodies = db.bodies();
  std::vector<const BodyRecord*> ranked;
  std::map<int, const BodyRecord*> byId;  // a run in progress may lack bodies of its batch
  for (const auto& b : bodies) byId[b.id] = &b;
  int failed = 0;
  double cpu = 0, build = 0;
  for (const auto& b : bodies) {
    cpu += b.seconds;
    build += b.buildSeconds;
    if (b.ok)
      ranked.push_back(&b);
    else
      ++failed;
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](auto* a, auto* b) { return a->score > b->score; });
  nlohmann::json report = {{"folder", folder.string()}, {"algorithm", config.algorithm},
                           {"bodies", bodies.size()},   {"bodies_planned", config.bodies},
                           {"failed", failed},          {"cpu_seconds", cpu},
                           {"build_seconds", build},    {"descriptors", config.descriptors}};
  report["fitness"] = fitnessSpec(config.fitness);
  report["unit"] = config.fitness.definition().unit();
  const auto batches = db.batches();
  report["elapsed_seconds"] = batches.empty() ? 0.0 : batches.back().elapsed;  // wall time, over resumes
  nlohmann::json best = nlohmann::json::array();
  for (size_t i = 0; i < ranked.size() && static_cast<int>(i) < bestCount; ++i)
    best.push_back(bodyJson(folder, *ranked[i]));
  report["best"] = best;
  nlohmann::json lineage = nlohmann::json::array();
  if (!ranked.empty())
    for (std::optional<int> id = ranked.front()->id; id;) {
      const auto found = byId.find(*id);
      if (found == byId.end()) break;
      const BodyRecord& b = *found->second;
      lineage.push_back(bodyJson(folder, b));
      id = b.parent;
    }
  report["lineage"] = lineage;
  nlohmann::json cells = nlohmann::json::array();
  double qd = 0;
  int good = 0;
  for (const auto& c : db.archive()) {
    const BodyRecord& b = *byId.at(c.body);
    cells.push_back({{"x", c.x}, {"y", c.y}, {"body", c.body}, {"score", b.score}});
    qd += std::max(0.0, b.score);
    if (b.score >= 2) ++good;
  }
  report["archive"] = {{"cells", cells}, {"coverage", cells.size()}, {"cells_at_least_2_cm_s", good}, {"qd_score", qd}};
  const auto axis = [&](size_t k) {
    const auto [low, high] = bodyDescriptors().get(config.descriptors.at(k))->range(config.limits);
    return nlohmann::json{{"name", config.descriptors[k]}, {"low", low}, {"high", high}};
  };
  report["axes"] = {axis(0), axis(1)};
  return report;
}

std::string bodyReportText(const nlohmann::json& r) {
  std::ostringstream out;
  const std::string unit = r.value("unit", "cm/s");
  out << "Body evolution in " << r["folder"].get<std::string>() << " (" << r["algorithm"].get<std::string>()
      << "): " << r["bodies"] << " of " << r["bodies_planned"] << " bodies evaluated, " << r["failed"] << " failed\n";
  const double cpu = r["cpu_seconds"].get<double>();
  if (cpu > 0)
    out << "CPU time " << fixed(cpu / 60, 1) << " min, of which building and discovering bodies "
        << fixed(100 * r["build_seconds"].get<double>() / cpu, 1) << " %\n";
  out << "\nBest bodies:\n";
  for (const auto& b : r["best"])
    out << "  " << std::left << std::setw(6) << b["name"].get<std::string>() << std::right << std::setw(8)
        << fixed(b["score"].get<double>()) << " " << unit << "  " << std::setw(3) << b["modules"] << " modules  "
        << std::setw(2) << b["limbs"] << " limbs  " << b["robot"].get<std::string>() << "  --gaits "
        << b["gaits"].get<std::string>() << "\n";
  const auto& archive = r["archive"];
  out << "\nMap (" << r["axes"][0]["name"].get<std::string>() << " x " << r["axes"][1]["name"].get<std::string>()
      << "): " << archive["coverage"] << " cells filled, " << archive["cells_at_least_2_cm_s"] << " at 2 " << unit
      << " or more, QD score " << fixed(archive["qd_score"].get<double>()) << "\n";
  std::map<std::pair<int, int>, double> cells;
  for (const auto& c : archive["cells"]) cells[{c["x"].get<int>(), c["y"].get<int>()}] = c["score"].get<double>();
  const int x0 = r["axes"][0]["low"], x1 = r["axes"][0]["high"], y0 = r["axes"][1]["low"], y1 = r["axes"][1]["high"];
  out << "  " << std::setw(8) << "";
  for (int x = x0; x <= x1; ++x) out << std::setw(6) << x;
  out << "   <- " << r["axes"][0]["name"].get<std::string>() << "\n";
  for (int y = y1; y >= y0; --y) {
    out << "  " << std::setw(8) << y;
    for (int x = x0; x <= x1; ++x) {
      const auto it = cells.find({x, y});
      out << std::setw(6) << (it == cells.end() ? std::string(".") : fixed(it->second, 1));
    }
    out << "\n";
  }
  out << "  (rows: " << r["axes"][1]["name"].get<std::string>() << ")\n";
  out << "\nLineage of the best body (newest first):\n";
  for (const auto& b : r["lineage"]) {
    out << "  " << std::left << std::setw(6) << b["name"].get<std::string>() << std::right << std::setw(8)
        << (b["score"].is_null() ? std::string("failed") : fixed(b["score"].get<double>())) << " " << unit << "  "
        << std::setw(3) << b["modules"] << " modules  " << b["operation"].get<std::string>();
    if (!b["other_parent"].is_null()) out << " with B" << b["other_parent"];
    out << "\n";
  }
  return out.str();
}

void writeBestBodiesPicture(const fs::path& folder, const nlohmann::json& report, const fs::path& output) {
  const BodyEvolutionConfig config =
      BodyEvolutionConfig::fromJson(nlohmann::json::parse(readTextFile(folder / "run.json")), "run.json");
  BodyDatabase db(folder / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  std::map<int, BodyRecord> bodies;
  for (auto& b : db.bodies()) bodies[b.id] = std::move(b);
  RenderOptions view;
  view.width = 320;
  view.height = 240;
  view.gl = app::glBackendFromEnvironment();
  std::vector<Image> frames;
  const GaitModelPtr model = gaitModels().get(config.gaitModel);
  for (const auto& best : report.at("best")) {
    const BodyRecord& body = bodies.at(best.at("id").get<int>());
    const RobotPtr robot = loadRobotFile(bodyFile(folder, body.id)).robot;
    const MujocoModelPtr physics = MujocoModel::build(robot, config.settings);
    MujocoSimulation simulation(physics);
    // Where its evaluation ended: the body as it walks, not as it lay down.
    const auto controller = keyedHormoneController(
        robot, keyedGaitOf(body.gait, config.gaitModel, "B" + std::to_string(body.id)), model, TransportSettings{});
    RunOptions options;
    options.duration = config.evaluationTime;
    runController(simulation, *controller, options);
    OffscreenRenderer renderer(*physics, view);
    frames.push_back(renderer.render(simulation));
  }
  if (!frames.empty()) writeStrip(frames, output.string());
}

namespace {

bool isBodyReportFile(const std::string& name) {
  return name == "report.txt" || name == "report.json" || name == "map.png" || name == "best-bodies.png";
}

}  // namespace

void runBodyReport(const BodyReportRequest& request, std::ostream& out) {
  const nlohmann::json report = bodyReport(request.folder);
  // The report folder is checked before anything is printed or drawn: new, empty, or an earlier report.
  std::optional<OutputFolder> folder;
  if (!request.out.empty()) folder.emplace(request.out, ".hormodular-body-report", isBodyReportFile);
  const std::string text = bodyReportText(report);
  out << (request.json ? report.dump(2) + "\n" : text);
  if (!folder) return;
  const fs::path& temporary = folder->temporaryPath();
  writeFileAtomically(temporary / "report.txt", text);
  writeFileAtomically(temporary / "report.json", report.dump(2) + "\n");
  try {
    std::vector<HeatCell> cells;
    for (const auto& c : report["archive"]["cells"])
      cells.push_back({c["x"].get<int>(), c["y"].get<int>(), c["score"].get<double>()});
    const auto& axes = report["axes"];
    plotHeatmap(cells, {axes[0]["low"].get<int>(), axes[0]["high"].get<int>()},
                {axes[1]["low"].get<int>(), axes[1]["high"].get<int>()},
                "Bodies: the best " + report["fitness"].get<std::string>() + " per cell",
                axes[0]["name"].get<std::string>(), axes[1]["name"].get<std::string>(),
                report["unit"].get<std::string>(), temporary / "map.png");
  } catch (const Error& e) {
    std::cerr << "note: no map.png: " << e.what() << "\n";
  }
  try {
    writeBestBodiesPicture(request.folder, report, temporary / "best-bodies.png");
  } catch (const Error& e) {
    std::cerr << "note: no best-bodies.png: " << e.what() << "\n";
  }
  folder->commit();
}

}  // namespace hormodular::bodies
