// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core: what the Python package (hormodular/__init__.py) calls. Options arrive as the
// CLI's flags and go through the CLI's own option table, so every option has the CLI's rules and
// error messages; reports come back as the CLI's JSON, so the numbers are the CLI's bit for bit.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>

#include "cli/discovery.hpp"
#include "cli/number_option.hpp"
#include "cli/robot_json.hpp"
#include "cli/run_setup.hpp"
#include "cli/simulation_run.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/sim/simulation_pool.hpp"

namespace py = pybind11;

namespace hormodular::python {
namespace {

std::vector<std::string> notesText(const Diagnostics& notes) {
  std::vector<std::string> text;
  for (const auto& n : notes) text.push_back(n.format());
  return text;
}

// Parses `flags` (in order) with the options `addOptions` registers, as the CLI would.
template <class AddOptions>
void parseFlags(const std::string& what, std::vector<std::string> flags, AddOptions addOptions) {
  CLI::App app{what};
  addOptions(&app);
  cli::refuseEmptyValues(app);
  std::reverse(flags.begin(), flags.end());
  try {
    app.parse(flags);
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
}

struct Simulated {
  std::string report;
  std::vector<std::string> notes;
  std::optional<py::tuple> trajectory;  // time (N), centre (N × 3), joint angles (N × modules)
};

py::tuple trajectoryArrays(const cli::Trajectory& t) {
  const auto n = static_cast<py::ssize_t>(t.time.size());
  const auto joints = static_cast<py::ssize_t>(t.jointAngles.empty() ? 0 : t.jointAngles.front().size());
  py::array_t<double> time(n), centre({n, py::ssize_t{3}}), angles({n, joints});
  auto tm = time.mutable_unchecked<1>();
  auto c = centre.mutable_unchecked<2>();
  auto a = angles.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    tm(i) = t.time[k];
    for (py::ssize_t d = 0; d < 3; ++d) c(i, d) = t.centre[k][static_cast<size_t>(d)];
    for (py::ssize_t j = 0; j < joints; ++j) a(i, j) = t.jointAngles[k][static_cast<size_t>(j)];
  }
  return py::make_tuple(time, centre, angles);
}

Simulated simulate(const std::vector<std::string>& flags, const std::string& genotypeText,
                   std::optional<double> samplePeriod) {
  cli::RunCli args;
  parseFlags("simulate", flags, [&](CLI::App* app) {
    args.addTo(app);
    args.addSimulateOptionsTo(app);
  });
  if (samplePeriod) checkNumber(*samplePeriod, NumberRule::positive(3600, " s"), {}, "sample_period");
  if (!genotypeText.empty()) {
    args.openLoop = true;
    args.paramsText = genotypeText;
  }
  Diagnostics notes;
  Simulated out;
  std::optional<cli::SimulationOutcome> outcome;
  cli::PreparedRun prepared;
  {
    py::gil_scoped_release release;
    prepared = cli::prepareRun(args, &notes);
    outcome = cli::runSimulation(prepared, samplePeriod);
  }
  out.report = cli::simulationJson(prepared, *outcome).dump();
  out.notes = notesText(notes);
  if (outcome->trajectory) out.trajectory = trajectoryArrays(*outcome->trajectory);
  return out;
}

std::pair<std::string, std::vector<std::string>> discover(const std::string& robot, const std::string& protocol,
                                                          const std::string& gaits) {
  cli::DiscoverArgs args;
  args.robot = robot;
  args.protocol = protocol;
  args.gaits = gaits;
  Diagnostics notes;
  const cli::Discovery d = cli::runDiscovery(args, &notes);
  return {cli::discoveryJson(d).dump(), notesText(notes)};
}

std::pair<std::string, std::vector<std::string>> robotJson(const std::string& path) {
  const LoadedRobot loaded = loadRobotFile(path);
  return {cli::robotJson(*loaded.robot).dump(), notesText(loaded.notes)};
}

SimulationSettings settingsFrom(const std::vector<std::string>& flags) {
  cli::SimulationCli sim;
  parseFlags("settings", flags, [&](CLI::App* app) { sim.addTo(app); });
  return sim.resolve();
}

std::string mjcf(const std::string& path, const std::vector<std::string>& settingsFlags) {
  const LoadedRobot loaded = loadRobotFile(path);
  const auto model = MujocoModel::build(loaded.robot, settingsFrom(settingsFlags));  // MuJoCo accepts it
  if (!model->mjcf().parts.empty())
    throw Error({path, 0}, "this robot's model comes in " + std::to_string(model->mjcf().parts.size() + 1) +
                               " files: write it with `hormodular export-mjcf`");
  return model->mjcf().main;
}

py::array_t<double> evaluate(const std::string& path,
                             py::array_t<double, py::array::c_style | py::array::forcecast> genotypes,
                             double evaluationTime, double workers, const std::vector<std::string>& settingsFlags) {
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  checkNumber(workers, NumberRule::wholeBetween(1, 1024), {}, "workers");
  if (genotypes.ndim() != 2) throw Error("genotypes: expected an N × D array (one genotype per row)");
  const LoadedRobot loaded = loadRobotFile(path);
  const int modules = loaded.robot->moduleCount();
  const auto rows = static_cast<size_t>(genotypes.shape(0)), columns = static_cast<size_t>(genotypes.shape(1));
  const auto g = genotypes.unchecked<2>();
  std::vector<Genotype> batch;
  for (size_t r = 0; r < rows; ++r) {
    std::vector<double> genes(columns);
    for (size_t c = 0; c < columns; ++c) genes[c] = g(static_cast<py::ssize_t>(r), static_cast<py::ssize_t>(c));
    batch.push_back(genotypeFromGenes(genes, modules, "genotypes row " + std::to_string(r)));
  }
  SimulationPool pool(MujocoModel::build(loaded.robot, settingsFrom(settingsFlags)));
  // The batch runs on a thread of its own while this one looks for Ctrl-C every 50 ms: Python runs
  // its signal handlers only between bytecodes, never during a C++ call, so a long batch would
  // otherwise run to its end first. No evaluation starts after the interrupt.
  std::vector<double> speeds;
  std::atomic<bool> stop{false};
  {
    py::gil_scoped_release release;
    auto done = std::async(std::launch::async, [&] {
      return evaluateGenotypes(pool, batch, evaluationTime, static_cast<unsigned>(workers), &stop);
    });
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        stop = true;
        break;
      }
    }
    if (stop)
      done.wait();
    else
      speeds = done.get();
  }
  if (stop) throw py::error_already_set();  // the KeyboardInterrupt (or the handler's own error)
  py::array_t<double> out(static_cast<py::ssize_t>(speeds.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t i = 0; i < speeds.size(); ++i) o(static_cast<py::ssize_t>(i)) = 100.0 * speeds[i];  // cm/s
  return out;
}

py::dict generationDict(const GenerationRecord& r) {
  py::dict d;
  d["generation"] = r.generation;
  d["evaluations"] = r.evaluations;
  d["best_cm_s"] = r.best;
  d["mean_cm_s"] = r.mean;
  d["worst_cm_s"] = r.worst;
  d["elapsed_s"] = r.elapsed;
  return d;
}

py::dict evolve(const std::string& robot, const std::string& out, const std::string& algorithm, double population,
                double generations, double evaluationTime, double seed, double workers, const std::string& protocol,
                const std::string& bounds, bool force, const std::vector<std::string>& settingsFlags,
                const std::function<void(py::dict)>& progress, const std::string& gaitModel, double loss,
                double latencyMs, double driftPpm, bool randomPhase) {
  EvolutionConfig c;
  c.algorithm = algorithm;
  checkNumber(population, populationRule(), {}, "population");
  checkNumber(generations, generationsRule(), {}, "generations");
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  checkNumber(seed, seedRule(), {}, "seed");
  checkNumber(workers, NumberRule::wholeBetween(1, 1024), {}, "workers");
  c.population = static_cast<unsigned>(population);
  c.generations = static_cast<unsigned>(generations);
  c.evaluationTime = evaluationTime;
  c.seed = static_cast<unsigned>(seed);
  c.settings = settingsFrom(settingsFlags);
  if (!bounds.empty()) c.bounds = GenotypeBounds::parse(bounds, c.bounds);
  c.protocol = cli::chooseProtocol(protocol, std::nullopt);
  if (!GaitModels().contains(gaitModel))
    throw Error("gait_model: \"" + gaitModel + "\" is not a gait model (" + GaitModels().namesText() + ")");
  c.evaluation.gaitModel = gaitModel;
  checkNumber(loss, NumberRule::between(0, 1), {}, "loss");
  checkNumber(latencyMs, NumberRule::between(0, 10000, " ms"), {}, "latency_ms");
  checkNumber(driftPpm, NumberRule::between(0, kMaxClockPpm, " ppm"), {}, "drift_ppm");
  c.evaluation.transport.loss = loss;
  c.evaluation.transport.latencyMs = latencyMs;
  c.evaluation.transport.driftPpm = driftPpm;
  c.evaluation.transport.randomPhase = randomPhase;
  validateEvolutionConfig(c);
  std::optional<EvolutionRun> run;
  {
    py::gil_scoped_release release;
    run.emplace(
        EvolutionRun::create(out, robot, c, force, pagmo::bfe(ThreadEvaluator{static_cast<unsigned>(workers)})));
  }
  auto report = [&](const GenerationRecord& r) {
    if (!progress) return;
    py::gil_scoped_acquire acquire;
    progress(generationDict(r));
  };
  report(run->log().back());  // generation 0
  {
    py::gil_scoped_release release;
    run->run(report);
  }
  py::dict result;
  result["folder"] = run->folder().string();
  result["best_speed_cm_s"] = 100.0 * run->bestSpeed();
  result["generations"] = run->generation();
  result["evaluations"] = run->log().back().evaluations;
  result["best_genotype"] = formatGenotype(run->best());
  py::list log;
  for (const auto& r : run->log()) log.append(generationDict(r));
  result["log"] = log;
  return result;
}

}  // namespace
}  // namespace hormodular::python

PYBIND11_MODULE(_core, m) {
  using namespace hormodular::python;
  m.doc() = "Hormodular's C++ core; use the hormodular package";
  static py::exception<hormodular::Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hormodular::Error& e) {
      error(e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // a link loop, no permission: the path and why
      error(((e.path1().empty() ? "" : e.path1().string() + ": ") + e.code().message()).c_str());
    }
  });
  m.def("robot_json", &robotJson, py::arg("path"));
  m.def("mjcf", &mjcf, py::arg("path"), py::arg("settings_flags"));
  py::class_<Simulated>(m, "Simulated")
      .def_readonly("report", &Simulated::report)
      .def_readonly("notes", &Simulated::notes)
      .def_readonly("trajectory", &Simulated::trajectory);
  m.def("simulate", &simulate, py::arg("flags"), py::arg("genotype_text"), py::arg("sample_period"));
  m.def("discover", &discover, py::arg("robot"), py::arg("protocol"), py::arg("gaits"));
  m.def("evaluate", &evaluate, py::arg("robot"), py::arg("genotypes"), py::arg("eval_time"), py::arg("workers"),
        py::arg("settings_flags"));
  m.def("evolve", &evolve, py::arg("robot"), py::arg("out"), py::arg("algorithm"), py::arg("population"),
        py::arg("generations"), py::arg("eval_time"), py::arg("seed"), py::arg("workers"), py::arg("protocol"),
        py::arg("bounds"), py::arg("force"), py::arg("settings_flags"), py::arg("progress"), py::arg("gait_model"),
        py::arg("loss"), py::arg("latency_ms"), py::arg("drift_ppm"), py::arg("random_phase"));
  m.attr("version") = HORMODULAR_VERSION;
}
