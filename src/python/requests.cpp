// SPDX-License-Identifier: GPL-3.0-or-later
// simulate, discover and render: their arguments as the application layer's requests (src/app),
// carried out without the GIL, their reports as Python objects.
#include <filesystem>

#include "app/discovery.hpp"
#include "app/render_run.hpp"
#include "app/run_setup.hpp"
#include "app/simulation_run.hpp"
#include "python/core.hpp"

namespace hormodular::python {

TransportSettings transportOf(const py::dict& o) {
  TransportSettings t;
  t.loss = number(o, "loss");
  t.duplicate = number(o, "duplicate");
  t.latencyMs = number(o, "latency_ms");
  t.driftPpm = number(o, "drift_ppm");
  t.randomPhase = flag(o, "random_phase");
  return t;
}

namespace {

// o["gaits"] as a folder that exists; "" for None.
std::string gaitFolder(const py::dict& o) {
  const std::string path = text(o, "gaits");
  if (!path.empty() && !std::filesystem::is_directory(path)) throw Error({path, 0}, "gaits: no such gait folder");
  return path;
}

// waypoints=: a route file, or a list of (x, y) in metres; waypoint_radius= m.
void waypointsOf(const py::dict& o, app::RunRequest& r) {
  if (o.contains("waypoint_radius")) r.waypointRadius = number(o, "waypoint_radius");
  if (!o.contains("waypoints") || o["waypoints"].is_none()) return;
  const py::object w = o["waypoints"];
  if (py::isinstance<py::str>(w)) {
    r.waypoints = w.cast<std::string>();
    if (!std::filesystem::is_regular_file(r.waypoints)) throw Error({r.waypoints, 0}, "waypoints: no such file");
    return;
  }
  // Checked, as a file's route is, by prepareRun (app::checkRoute).
  r.route.emplace();
  std::size_t k = 0;
  for (const py::handle point : w) {
    const auto xy = point.cast<std::vector<double>>();
    if (xy.size() != 2)
      throw Error("waypoints[" + std::to_string(k) + "]: a waypoint is (x, y) in metres, got " +
                  std::to_string(xy.size()) + " numbers");
    r.route->push_back({xy[0], xy[1]});
    ++k;
  }
}

app::RunRequest runRequest(const RobotHandlePtr& robot, const py::dict& o) {
  app::RunRequest r;
  r.style = OptionStyle::Python;
  r.robotGiven = robot->robot;
  r.time = number(o, "time");
  r.commPeriod = number(o, "comm_period");
  r.controlPeriod = optionalNumber(o, "control_period");
  r.imuNoise = number(o, "imu_noise");
  r.seed = seedOf(o, "seed");
  r.frequency = optionalNumber(o, "frequency");
  r.protocol = text(o, "protocol");
  r.gaitModel = text(o, "gait_model");
  r.fitness = text(o, "fitness");
  waypointsOf(o, r);
  r.noDefaultGait = !flag(o, "default_gait");
  r.transport = transportOf(o);
  r.transport.threads = flag(o, "threads");
  r.scenario = text(o, "scenario");
  if (r.scenario.size() && !std::filesystem::is_regular_file(r.scenario))
    throw Error({r.scenario, 0}, "no such scenario file");
  if (o.contains("gaits") && !o["gaits"].is_none()) {
    const py::object g = o["gaits"];
    const bool many = py::isinstance<py::list>(g) || py::isinstance<py::tuple>(g);
    for (const auto& folder : many ? g.cast<py::list>() : py::list(py::make_tuple(g))) {
      r.gaits.push_back(gaitFolder(py::dict("gaits"_a = folder)));
    }
  }
  const std::string genotype = text(o, "genotype_file");
  if (!genotype.empty()) {
    if (!std::filesystem::is_regular_file(genotype)) throw Error({genotype, 0}, "no such genotype file");
    r.openLoop = true;
    r.params = genotype;
  }
  if (o.contains("genotype_text") && !o["genotype_text"].is_none()) {
    r.openLoop = true;
    r.paramsText = o["genotype_text"].cast<std::string>();
  }
  r.sim.given = settingsOf(o["settings"]);
  if (!o["program"].is_none() && r.transport.threads)
    throw Error("threads: a Python module program runs under the GIL, one module at a time; leave threads out");
  r.program = programFactory(o["program"]);
  r.firmware = firmwareProgram(o["program"]);
  r.emulateModules = o.contains("emulate_modules") && flag(o, "emulate_modules");
  if (!o["controller"].is_none()) r.controller = controllerFactory(o["controller"], robot->robot->moduleCount());
  return r;
}

py::tuple trajectoryArrays(const app::Trajectory& t) {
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

struct TraceRow {
  long step;
  int fromModule;
  std::string fromConnector;
  int toModule;
  std::string toConnector, type, payload;
};

py::dict simulate(const RobotHandlePtr& robot, const py::dict& options) {
  const app::RunRequest request = runRequest(robot, options);
  const std::optional<double> samplePeriod = optionalNumber(options, "sample_period");
  if (samplePeriod) app::options::samplePeriod().check(*samplePeriod, OptionStyle::Python);
  const bool trace = flag(options, "trace");
  Diagnostics notes;
  std::optional<app::PreparedRun> prepared;
  std::optional<app::SimulationOutcome> outcome;
  std::vector<TraceRow> rows;
  try {
    py::gil_scoped_release release;
    prepared.emplace(app::prepareRun(request, &notes));
    if (trace && !prepared->hormones) throw Error("trace: only the hormone controller sends hormones");
    if (trace)
      prepared->hormones->onDelivery([&rows](const DeliveredHormone& d) {
        rows.push_back({d.step, d.fromModule, std::string(name(d.fromConnector)), d.toModule,
                        std::string(name(d.toConnector)), typeName(d.hormone), payloadText(d.hormone)});
      });
    auto check = std::make_shared<InterruptCheck>();
    prepared->options.afterControlStep = [check](const ControlTick&) { (*check)(); };
    outcome.emplace(app::runSimulation(*prepared, samplePeriod));
  } catch (...) {
    // The notes the files gave (ignored tags, …) before the error still reach the user.
    if (!notes.empty()) {
      const py::object warn = py::module_::import("warnings").attr("warn");
      for (const auto& n : notesText(notes)) warn(n);
    }
    prepared.reset();
    throw;
  }
  py::dict out;
  out["report"] = toPython(app::simulationJson(*prepared, *outcome));
  out["notes"] = notesText(notes);
  out["trajectory"] = outcome->trajectory ? py::object(trajectoryArrays(*outcome->trajectory)) : py::none();
  if (trace) {
    py::list list;
    for (const auto& r : rows)
      list.append(py::make_tuple(r.step, r.fromModule, r.fromConnector, r.toModule, r.toConnector, r.type, r.payload));
    out["hormones"] = list;
  }
  prepared.reset();  // Python objects the run holds die here, with the GIL
  return out;
}

py::dict discover(const RobotHandlePtr& robot, const py::dict& o) {
  app::DiscoverRequest r;
  r.style = OptionStyle::Python;
  r.robotGiven = robot->robot;
  r.protocol = text(o, "protocol");
  r.gaits = gaitFolder(o);
  r.gaitModel = text(o, "gait_model");
  r.transport = transportOf(o);
  r.seed = seedOf(o, "seed");
  r.threads = flag(o, "threads");
  if (!o["program"].is_none() && r.threads)
    throw Error("threads: a Python module program runs under the GIL, one module at a time; leave threads out");
  r.program = programFactory(o["program"]);
  r.firmware = firmwareProgram(o["program"]);
  r.emulateModules = o.contains("emulate_modules") && flag(o, "emulate_modules");
  Diagnostics notes;
  std::optional<app::Discovery> d;
  {
    py::gil_scoped_release release;
    d.emplace(app::runDiscovery(r, &notes));
  }
  py::dict out;
  out["report"] = toPython(app::discoveryJson(*d));
  out["notes"] = notesText(notes);
  return out;
}

py::dict render(const RobotHandlePtr& robot, const py::dict& o) {
  app::RenderRequest r;
  r.run = runRequest(robot, o);
  r.output = text(o, "out");
  if (r.output.empty())
    throw py::type_error("render() needs out= (FILE.mp4, FILE.gif, a folder, or FILE.png with strip)");
  const auto size = o["size"].cast<py::tuple>();
  if (size.size() != 2) throw py::value_error("size: expected (width, height)");
  r.width = wholeNumber(size[0], "size[0]", 16, 8192);
  r.height = wholeNumber(size[1], "size[1]", 16, 8192);
  r.fps = number(o, "fps");
  r.strip = wholeNumber(o["strip"], "strip", 0, 64);
  r.shadows = flag(o, "shadows");
  r.cameraDistance = number(o, "camera_distance");
  Diagnostics notes;
  std::optional<app::RenderOutcome> outcome;
  {
    py::gil_scoped_release release;
    outcome.emplace(app::renderToFile(r, &notes));
  }
  py::dict out;
  out["frames"] = outcome->result.frames;
  out["backend"] = outcome->result.backend;
  out["note"] = outcome->note;
  out["notes"] = notesText(notes);
  return out;
}

}  // namespace

void bindRequests(py::module_& m) {
  m.def("simulate", &simulate);
  m.def("discover", &discover);
  m.def("render", &render);
}

}  // namespace hormodular::python
