// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core: the application layer (src/app) for Python; hormodular/__init__.py is its
// face. Arguments arrive typed and are checked by the option table's rules (the CLI's messages,
// Python's names); reports come back as Python objects. Long calls release the GIL and look for
// Ctrl-C themselves; Python code a run calls (a controller, a module program) takes the GIL back.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <limits>
#include <mutex>
#include <numbers>

#include "app/discovery.hpp"
#include "app/render_run.hpp"
#include "app/robot_json.hpp"
#include "app/run_setup.hpp"
#include "app/simulation_run.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/simulation_pool.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "hormodular/viz/render.hpp"
#include "python/study_bindings.hpp"
#include "study/study_schema.hpp"

PYBIND11_MAKE_OPAQUE(std::vector<hormodular::Hormone>)
PYBIND11_MAKE_OPAQUE(hormodular::ModulePorts)

namespace py = pybind11;
using namespace pybind11::literals;

namespace hormodular::python {
namespace {

using app::OptionStyle;

// ---- Python values in, checked the way the CLI checks its flags.

py::object toPython(const nlohmann::ordered_json& j) {
  using T = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case T::boolean:
      return py::bool_(j.get<bool>());
    case T::number_integer:
      return py::int_(j.get<std::int64_t>());
    case T::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case T::number_float:
      return py::float_(j.get<double>());
    case T::string:
      return py::str(j.get<std::string>());
    case T::array: {
      py::list list;
      for (const auto& e : j) list.append(toPython(e));
      return list;
    }
    case T::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = toPython(value);
      return dict;
    }
    default:
      return py::none();
  }
}

// True and False, Python's or numpy's: never a number here, though both convert to one.
bool isBool(py::handle value) {
  static const py::handle numpyBool = py::object(py::module_::import("numpy").attr("bool_")).release();
  return py::isinstance<py::bool_>(value) || py::isinstance(value, numpyBool);
}
// An int, or any whole number that says so (numpy's integers, anything with __index__); an
// array of more than one number is none.
std::optional<py::int_> asWhole(py::handle value) {
  if (isBool(value) || !PyIndex_Check(value.ptr())) return std::nullopt;
  PyObject* index = PyNumber_Index(value.ptr());
  if (!index) {
    PyErr_Clear();
    return std::nullopt;
  }
  return py::reinterpret_steal<py::int_>(index);
}
bool isWhole(py::handle value) {
  return asWhole(value).has_value();
}
// A number: a whole one, a float, or anything with __float__ (numpy's floats); a whole number too
// large for a double is ±∞ (out of every range).
std::optional<double> asNumber(py::handle value) {
  if (const auto whole = asWhole(value)) {
    const double v = PyLong_AsDouble(whole->ptr());
    if (v == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      return PyObject_RichCompareBool(whole->ptr(), py::int_(0).ptr(), Py_LT) == 1
                 ? -std::numeric_limits<double>::infinity()
                 : std::numeric_limits<double>::infinity();
    }
    return v;
  }
  const PyNumberMethods* methods = Py_TYPE(value.ptr())->tp_as_number;
  if (isBool(value) || !methods || !methods->nb_float) return std::nullopt;
  if (py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() > 0)
    return std::nullopt;  // an array of one number is an array
  const double v = PyFloat_AsDouble(value.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    return std::nullopt;
  }
  return v;
}

nlohmann::json toJson(py::handle value, const std::string& where) {
  if (value.is_none()) return nullptr;
  if (isBool(value)) return value.cast<bool>();
  if (const auto whole = asWhole(value)) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(whole->ptr(), &overflow);
    if (overflow) return *asNumber(value);  // far out of any range: the key's rule says so
    return v;
  }
  if (const auto number = asNumber(value)) return *number;
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  throw py::type_error(where + ": expected a number, a string, True/False or None, not " +
                       py::repr(value).cast<std::string>());
}

std::string reprOf(py::handle value) {
  return py::repr(value).cast<std::string>();
}

// A number argument: int or float (not bool, not a string).
double number(const py::dict& o, const char* key) {
  const py::handle v = o[key];
  const auto value = asNumber(v);
  if (!value) throw py::type_error(std::string(key) + " must be a number, not " + reprOf(v));
  return *value;
}
std::optional<double> optionalNumber(const py::dict& o, const char* key) {
  if (!o.contains(key) || o[key].is_none()) return std::nullopt;
  return number(o, key);
}
bool flag(const py::dict& o, const char* key) {
  const py::handle v = o[key];
  if (!isBool(v)) throw py::type_error(std::string(key) + " must be True or False, not " + reprOf(v));
  return v.cast<bool>();
}
// A name or a path (str or os.PathLike); "" for None.
std::string text(const py::dict& o, const char* key) {
  if (!o.contains(key) || o[key].is_none()) return {};
  const py::object v = o[key];
  if (py::isinstance<py::str>(v)) {
    const std::string s = v.cast<std::string>();
    if (s.empty()) throw py::value_error(std::string(key) + ": the value is empty (give one, or leave it out)");
    return s;
  }
  if (py::hasattr(v, "__fspath__"))
    return text(py::dict(py::arg(key) = py::module_::import("os").attr("fspath")(v)), key);
  throw py::type_error(std::string(key) + " must be a string or a path, not " + reprOf(v));
}
std::uint64_t seedOf(const py::dict& o, const char* key) {
  const double value = number(o, key);
  app::options::seed().check(value, OptionStyle::Python);
  return static_cast<std::uint64_t>(value);
}

std::vector<std::string> notesText(const Diagnostics& notes) {
  std::vector<std::string> text;
  for (const auto& n : notes) text.push_back(n.format());
  return text;
}

// ---- Ctrl-C. Python runs its signal handlers only between bytecodes, never during a C++ call:
// a long call looks for a signal itself, every 50 ms of wall time, and unwinds with the
// KeyboardInterrupt (or whatever the handler raised).
class InterruptCheck {
 public:
  void operator()() {
    if (++calls_ % 32 != 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return;
    last_ = now;
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }

 private:
  long calls_ = 0;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Runs `work` on a thread of its own while this one looks for Ctrl-C; on one, sets `stop` (no new
// evaluation starts), waits for the work to end and raises the KeyboardInterrupt.
template <class Work>
auto interruptible(std::atomic<bool>& stop, Work work) {
  using Result = decltype(work());
  std::optional<Result> result;
  {
    py::gil_scoped_release release;
    auto done = std::async(std::launch::async, work);
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        stop = true;
        break;
      }
    }
    if (stop) {
      try {
        done.get();
      } catch (...) {  // the stopped work's own error: the interrupt is what the user asked for
      }
    } else {
      result.emplace(done.get());
    }
  }
  if (stop) throw py::error_already_set();
  return std::move(*result);
}

// A Python object a C++ value holds: released with the GIL held, wherever the holder dies.
std::shared_ptr<py::object> holdPython(py::object object) {
  return std::shared_ptr<py::object>(new py::object(std::move(object)), [](py::object* held) {
    py::gil_scoped_acquire acquire;
    delete held;
  });
}

// ---- Robots.

struct RobotHandle {
  RobotPtr robot;
  std::vector<std::string> notes;
  // Compiled models for evaluate(), by settings: compiling the tripod costs about 5 ms a call.
  std::mutex mutex;
  std::vector<std::shared_ptr<SimulationPool>> pools;

  std::shared_ptr<SimulationPool> pool(const SimulationSettings& settings) {
    const std::lock_guard lock(mutex);
    for (const auto& p : pools)
      if (p->model()->settings() == settings) return p;
    if (pools.size() >= 4) pools.erase(pools.begin());
    pools.push_back(std::make_shared<SimulationPool>(MujocoModel::build(robot, settings)));
    return pools.back();
  }
};
using RobotHandlePtr = std::shared_ptr<RobotHandle>;

RobotHandlePtr handleOf(LoadedRobot loaded) {
  auto handle = std::make_shared<RobotHandle>();
  handle->robot = std::move(loaded.robot);
  handle->notes = notesText(loaded.notes);
  return handle;
}

Connector connectorOf(py::handle value, const std::string& where) {
  if (py::isinstance<py::str>(value)) {
    const auto c = parseConnector(value.cast<std::string>());
    if (!c)
      throw py::value_error(where + ": \"" + value.cast<std::string>() +
                            "\" is not a connector (front, right, back or left)");
    return *c;
  }
  try {
    return value.cast<Connector>();
  } catch (const py::cast_error&) {
    throw py::type_error(where + ": expected a connector (\"front\" or Connector.FRONT), not " + reprOf(value));
  }
}

int wholeNumber(py::handle value, const std::string& where, double low, double high) {
  if (!isWhole(value)) throw py::type_error(where + " must be a whole number (int), not " + reprOf(value));
  const double v = *asNumber(value);
  checkNumber(v, NumberRule::wholeBetween(low, high), {}, where);
  return static_cast<int>(v);
}

// RobotBuilder.build(): modules (each an orientation (roll, pitch, yaw) or None) and connections
// (a, connector, b, connector, rotation), validated as a robot file is.
RobotHandlePtr buildRobot(const std::string& name, const py::list& modules, const py::list& connections) {
  RobotDraft draft;
  draft.name = name;
  draft.sourceFile = "RobotBuilder(" + reprOf(py::str(name)) + ")";
  if (modules.empty()) throw Error(draft.sourceFile + ": a robot has at least one module (add_module())");
  for (size_t i = 0; i < modules.size(); ++i) {
    RobotDraft::DraftModule m;
    m.index = static_cast<int>(i);
    if (!modules[i].is_none()) {
      const auto o = modules[i].cast<std::tuple<int, int, int>>();
      m.orientation = Orientation{std::get<0>(o), std::get<1>(o), std::get<2>(o)};
    }
    draft.modules.push_back(m);
  }
  for (const auto& item : connections) {
    const auto c = item.cast<py::tuple>();
    const int a = c[0].cast<int>(), b = c[2].cast<int>();
    const Connector ca = c[1].cast<Connector>(), cb = c[3].cast<Connector>();
    draft.modules.at(static_cast<size_t>(a)).connections.push_back({ca, b, cb, c[4].cast<int>(), 0});
    draft.modules.at(static_cast<size_t>(b)).connections.push_back({cb, a, ca, std::nullopt, 0});
  }
  const RobotPtr robot = RobotDescription::validate(draft);
  requireModulesApart(*robot, cad::defaultModule());
  return handleOf(LoadedRobot{robot, {}});
}

py::list moduleRows(const RobotDescription& robot) {
  py::list rows;
  for (const auto& m : robot.modules()) {
    py::list links;
    for (const auto& c : m.connections)
      if (c)
        links.append(py::make_tuple(std::string(name(c->local)), c->module, std::string(name(c->remote)), c->rotation));
    rows.append(py::make_tuple(m.index, m.localId.value(),
                               py::make_tuple(m.orientation.roll, m.orientation.pitch, m.orientation.yaw), links));
  }
  return rows;
}

std::uint64_t treeSignature(const RobotPtr& robot) {
  const ProtocolOutcome outcome = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
  if (!outcome.configuration) throw Error("the tree protocol found no configuration for " + robot->name());
  return *outcome.configuration;
}

// ---- Settings: Python's Settings as a dict of the settings file's keys, plus "physics".

SimulationSettings settingsOf(py::handle settings) {
  if (settings.is_none()) return SimulationSettings{};
  const auto dict = settings.cast<py::dict>();
  std::string physics = "default";
  std::optional<std::string> terrain;
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [key, value] : dict) {
    const auto name = key.cast<std::string>();
    if (value.is_none()) continue;
    if (name == "physics")
      physics = value.cast<std::string>();
    else if (name == "terrain")
      terrain = value.cast<std::string>();
    else
      object[name] = toJson(value, "settings." + name);
  }
  app::SettingsRequest request;
  request.physics = physics;
  SimulationSettings base = request.resolve();
  SimulationSettings resolved = settingsFromJson(object, base, "settings");
  if (terrain) resolved.terrain = parseTerrain(*terrain, "terrain");
  return resolved;
}

py::object settingsDict(const std::string& physics) {
  const auto preset = physicsPreset(physics);
  if (!preset) throw py::value_error("physics: \"" + physics + "\" is not a preset");
  return toPython(settingsObject(*preset));
}

// ---- Your own controller: f(tick, sensors) -> targets, every control period.

struct ControllerSensors {
  py::array_t<double> jointAngles, jointVelocities, gravity, angularRate;
};

// Targets beyond the servo's ±90° are clamped to it (as the gaits' are); NaN and ∞ are no angle.
void checkTargets(std::span<const double> degrees, const std::string& who) {
  for (size_t i = 0; i < degrees.size(); ++i)
    if (!std::isfinite(degrees[i]))
      throw Error(who + ": module " + std::to_string(i) + "'s target is " + formatNumber(degrees[i]) +
                  ": targets are degrees (clamped to the servo's [-90, 90])");
}

class PythonController final : public RobotController {
 public:
  PythonController(std::shared_ptr<py::object> function, int modules) : function_(std::move(function)) {
    py::gil_scoped_acquire acquire;  // made where the run is prepared, without the GIL
    const auto n = static_cast<py::ssize_t>(modules);
    sensors_ = std::shared_ptr<ControllerSensors>(
        new ControllerSensors{py::array_t<double>(n), py::array_t<double>(n), py::array_t<double>({n, py::ssize_t{3}}),
                              py::array_t<double>({n, py::ssize_t{3}})},
        [](ControllerSensors* s) {
          py::gil_scoped_acquire acquire;
          delete s;
        });
  }

  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override {
    py::gil_scoped_acquire acquire;
    double* angles = sensors_->jointAngles.mutable_data();
    double* speeds = sensors_->jointVelocities.mutable_data();
    double* gravity = sensors_->gravity.mutable_data();
    double* rate = sensors_->angularRate.mutable_data();
    for (size_t i = 0; i < degrees.size(); ++i) {
      angles[i] = i < sensors.jointAnglesDeg.size() ? sensors.jointAnglesDeg[i] : 0.0;
      const ModuleMotion motion = i < sensors.motion.size() ? sensors.motion[i] : ModuleMotion{};
      speeds[i] = motion.jointVelocityDegS;
      for (size_t d = 0; d < 3; ++d) {
        gravity[3 * i + d] = motion.gravity[d];
        rate[3 * i + d] = motion.angularRateDegS[d];
      }
    }
    // Handed out with its holder: a controller that keeps `sensors` keeps them alive (their last values).
    const py::object result = (*function_)(tick, py::cast(sensors_));
    const auto targets = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
    if (!targets || targets.ndim() != 1 || static_cast<size_t>(targets.size()) != degrees.size())
      throw py::value_error("controller: expected " + std::to_string(degrees.size()) +
                            " joint targets (degrees, one per module), got " + reprOf(result));
    std::copy(targets.data(), targets.data() + targets.size(), degrees.begin());
    checkTargets(degrees, "controller");
  }

 private:
  std::shared_ptr<py::object> function_;
  std::shared_ptr<ControllerSensors> sensors_;
};

// ---- Your own module program: a Python object with communicate(ports, clock, sensors),
// joint_target(clock, sensors) and status(), made once per module.

ModuleRole roleOf(const std::string& text) {
  for (const ModuleRole r :
       {ModuleRole::Unknown, ModuleRole::Head, ModuleRole::Shoulder, ModuleRole::Limb, ModuleRole::Leg})
    if (roleName(r) == text) return r;
  throw py::value_error("status(): \"" + text + "\" is not a role (unknown, head, shoulder, limb, leg)");
}

// A whole number in [0, max] that status() gives under `key`; none when it gives none.
std::optional<std::uint64_t> statusWhole(const py::dict& status, const char* key, std::uint64_t max) {
  if (!status.contains(key) || status[key].is_none()) return std::nullopt;
  const py::object value = status[key];
  const auto whole = asWhole(value);
  if (!whole)
    throw py::type_error(std::string("status(): \"") + key + "\" must be a whole number, not " + reprOf(value));
  if (PyObject_RichCompareBool(whole->ptr(), py::int_(0).ptr(), Py_LT) == 1 ||
      PyObject_RichCompareBool(whole->ptr(), py::int_(max).ptr(), Py_GT) == 1)
    throw Error(std::string("status(): \"") + key + "\" is " + reprOf(*whole) + ": expected a whole number in [0, " +
                std::to_string(max) + "]");
  return whole->cast<std::uint64_t>();
}

class PythonProgram final : public ModuleProgram {
 public:
  explicit PythonProgram(std::shared_ptr<py::object> self) : self_(std::move(self)) {}

  // Python gets a copy of the ports, copied back after the call: ports a program keeps past its
  // call stay valid objects (of a step gone by) and never point into the transport's buffers.
  void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) override {
    py::gil_scoped_acquire acquire;
    const auto copy = std::make_shared<ModulePorts>(ports);
    self_->attr("communicate")(copy, clock, sensors);
    ports = *copy;
    step_ = clock.step;
  }
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override {
    py::gil_scoped_acquire acquire;
    const py::object value = self_->attr("joint_target")(clock, sensors);
    const auto degrees = asNumber(value);
    if (!degrees) throw py::type_error("joint_target() must return degrees (a number), not " + reprOf(value));
    const double target = *degrees;
    checkTargets(std::span<const double>(&target, 1), "joint_target()");
    return target;
  }
  ModuleStatus status() const override {
    py::gil_scoped_acquire acquire;
    const py::object s = self_->attr("status")();
    ModuleStatus status;
    if (s.is_none()) return status;
    if (!py::isinstance<py::dict>(s))
      throw py::type_error("status() must return a dict (local_id, role, key, configuration, is_head) or None, not " +
                           reprOf(s));
    const auto d = s.cast<py::dict>();
    if (const auto id = statusWhole(d, "local_id", kLocalIdCount - 1))
      status.localId = LocalId::fromValue(static_cast<std::uint32_t>(*id));
    if (d.contains("role") && !d["role"].is_none()) status.role = roleOf(py::str(d["role"]).cast<std::string>());
    status.key = statusWhole(d, "key", std::numeric_limits<GaitTable::Key>::max());
    status.configuration = statusWhole(d, "configuration", std::numeric_limits<std::uint64_t>::max());
    if (d.contains("is_head")) {
      if (!isBool(d["is_head"]))
        throw py::type_error("status(): \"is_head\" must be True or False, not " + reprOf(d["is_head"]));
      status.isHead = d["is_head"].cast<bool>();
    }
    // The step the module has held its key (and configuration) from, as `discover` counts it:
    // simulate and discover report the same discovered_step.
    if (status.key != heldKey_ || status.configuration != heldConfiguration_) {
      heldKey_ = status.key;
      heldConfiguration_ = status.configuration;
      keyFrom_ = status.key ? std::optional<long>(step_) : std::nullopt;
    }
    status.discoveredStep = keyFrom_;
    return status;
  }

 private:
  std::shared_ptr<py::object> self_;
  long step_ = 0;  // of the last communicate()
  mutable std::optional<GaitTable::Key> heldKey_;
  mutable std::optional<std::uint64_t> heldConfiguration_;
  mutable std::optional<long> keyFrom_;
};

// program="firmware" (the module firmware's C) or "cpp" (the protocol's own, the default).
bool firmwareProgram(const py::object& program) {
  if (!py::isinstance<py::str>(program)) return false;
  const auto name = program.cast<std::string>();
  if (name != "firmware" && name != "cpp")
    throw py::value_error("program: \"" + name +
                          "\" is not a module program (\"cpp\", \"firmware\" or a ModuleProgram class)");
  return name == "firmware";
}

ModuleProgramFactory programFactory(py::object programClass) {
  if (programClass.is_none() || py::isinstance<py::str>(programClass)) return nullptr;
  if (!PyCallable_Check(programClass.ptr()))
    throw py::type_error("program must be a ModuleProgram class (called once per module), not " + reprOf(programClass));
  const auto held = holdPython(std::move(programClass));
  return [held](const ModuleProgramSetup&) {
    py::gil_scoped_acquire acquire;
    return std::make_unique<PythonProgram>(holdPython((*held)()));
  };
}

// ---- Requests.

// o["gaits"] as a folder that exists; "" for None.
std::string gaitFolder(const py::dict& o) {
  const std::string path = text(o, "gaits");
  if (!path.empty() && !std::filesystem::is_directory(path)) throw Error({path, 0}, "gaits: no such gait folder");
  return path;
}

// loss, duplicate, latency_ms, drift_ppm, random_phase (checked by the request's own rules).
TransportSettings transportOf(const py::dict& o) {
  TransportSettings t;
  t.loss = number(o, "loss");
  t.duplicate = number(o, "duplicate");
  t.latencyMs = number(o, "latency_ms");
  t.driftPpm = number(o, "drift_ppm");
  t.randomPhase = flag(o, "random_phase");
  return t;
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
  if (!o["controller"].is_none()) {
    const py::object f = o["controller"];
    if (!PyCallable_Check(f.ptr()))
      throw py::type_error("controller must be a function f(tick, sensors) -> targets, not " + reprOf(f));
    const auto held = holdPython(f);
    const int modules = robot->robot->moduleCount();
    r.controller = [held, modules] { return std::make_unique<PythonController>(held, modules); };
  }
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

// ---- A simulation you step yourself.

class Stepper {
 public:
  Stepper(RobotHandlePtr robot, py::handle settings)
      : robot_(std::move(robot)), model_(MujocoModel::build(robot_->robot, settingsOf(settings))) {
    simulation_ = std::make_unique<MujocoSimulation>(model_);
    targets_.assign(static_cast<size_t>(simulation_->jointCount()), 0.0);
  }

  int modules() const { return simulation_->jointCount(); }
  double dt() const { return model_->settings().timestep; }
  double time() const { return simulation_->time(); }
  long steps() const { return simulation_->stepCount(); }
  py::array_t<double> targets() const {
    return py::array_t<double>(static_cast<py::ssize_t>(targets_.size()), targets_.data());
  }

  void setTargets(const py::array_t<double, py::array::c_style | py::array::forcecast>& degrees) {
    if (degrees.ndim() != 1 || static_cast<size_t>(degrees.size()) != targets_.size())
      throw py::value_error("set_targets: expected " + std::to_string(targets_.size()) +
                            " joint targets (degrees, one per module), got an array of shape " + shapeText(degrees));
    const std::span<const double> values(degrees.data(), targets_.size());
    checkTargets(values, "set_targets");
    std::copy(values.begin(), values.end(), targets_.begin());
    simulation_->setJointTargets(targets_);
  }

  void step(py::handle count) {
    const long n = wholeNumber(count, "n", 1, 1e9);
    if (n < 256) {
      simulation_->step(n);
      return;
    }
    InterruptCheck check;
    py::gil_scoped_release release;
    for (long done = 0; done < n; done += 32) {
      simulation_->step(std::min<long>(32, n - done));
      check();
    }
  }

  void reset() {
    simulation_->reset();
    std::fill(targets_.begin(), targets_.end(), 0.0);
    simulation_->setJointTargets(targets_);
  }

  py::dict state() const {
    const auto n = static_cast<py::ssize_t>(targets_.size());
    py::array_t<double> angles(n), speeds(n), torques(n), poses({n, py::ssize_t{7}}), gravity({n, py::ssize_t{3}}),
        rate({n, py::ssize_t{3}});
    simulation_->readJointAngles(std::span<double>(angles.mutable_data(), targets_.size()));
    const auto radPerS = simulation_->jointSpeeds();
    const auto tau = simulation_->jointTorques();
    std::vector<ModuleMotion> motion(targets_.size());
    simulation_->readMotion(motion);
    const auto modulePoses = simulation_->modulePoses();
    double* s = speeds.mutable_data();
    double* t = torques.mutable_data();
    double* p = poses.mutable_data();
    double* g = gravity.mutable_data();
    double* r = rate.mutable_data();
    for (size_t i = 0; i < targets_.size(); ++i) {
      s[i] = radPerS[i] * 180.0 / std::numbers::pi;
      t[i] = tau[i];
      for (size_t d = 0; d < 3; ++d) {
        p[7 * i + d] = modulePoses[i].position[d];
        g[3 * i + d] = motion[i].gravity[d];
        r[3 * i + d] = motion[i].angularRateDegS[d];
      }
      for (size_t d = 0; d < 4; ++d) p[7 * i + 3 + d] = modulePoses[i].quaternion[d];
    }
    const auto centre = simulation_->centre();
    py::dict out;
    out["time"] = simulation_->time();
    out["joint_angles"] = angles;
    out["joint_velocities"] = speeds;
    out["joint_torques"] = torques;
    out["module_poses"] = poses;
    out["gravity"] = gravity;
    out["angular_rate"] = rate;
    out["centre"] = py::make_tuple(centre[0], centre[1], centre[2]);
    out["distance"] = simulation_->distanceTravelled().value_or(0.0);
    return out;
  }

  py::array_t<std::uint8_t> render(py::handle width, py::handle height) {
    const int w = wholeNumber(width, "width", 16, 8192), h = wholeNumber(height, "height", 16, 8192);
    if (!renderer_ || w != rendered_.first || h != rendered_.second) {
      RenderOptions options;
      options.width = w;
      options.height = h;
      options.gl = app::glBackendFromEnvironment();
      renderer_.reset();
      renderer_ = std::make_unique<OffscreenRenderer>(*model_, options);
      rendered_ = {w, h};
    }
    const Image image = renderer_->render(*simulation_);
    py::array_t<std::uint8_t> out({py::ssize_t{image.height}, py::ssize_t{image.width}, py::ssize_t{3}});
    std::copy(image.rgb.begin(), image.rgb.end(), out.mutable_data());
    return out;
  }

 private:
  static std::string shapeText(const py::array& a) {
    std::string text = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) text += (d ? ", " : "") + std::to_string(a.shape(d));
    return text + (a.ndim() == 1 ? ",)" : ")");
  }

  RobotHandlePtr robot_;
  MujocoModelPtr model_;
  std::unique_ptr<MujocoSimulation> simulation_;
  std::vector<double> targets_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::pair<int, int> rendered_{0, 0};
};

// ---- Batches and evolution.

std::vector<Genotype> genotypeRows(const py::array_t<double, py::array::c_style | py::array::forcecast>& genotypes,
                                   int modules) {
  if (genotypes.ndim() != 2) throw py::value_error("genotypes: expected an N × D array (one genotype per row)");
  const auto rows = static_cast<size_t>(genotypes.shape(0)), columns = static_cast<size_t>(genotypes.shape(1));
  const auto g = genotypes.unchecked<2>();
  std::vector<Genotype> batch;
  for (size_t r = 0; r < rows; ++r) {
    std::vector<double> genes(columns);
    for (size_t c = 0; c < columns; ++c) genes[c] = g(static_cast<py::ssize_t>(r), static_cast<py::ssize_t>(c));
    batch.push_back(genotypeFromGenes(genes, modules, "genotypes row " + std::to_string(r)));
  }
  return batch;
}

py::array_t<double> evaluate(const RobotHandlePtr& robot,
                             const py::array_t<double, py::array::c_style | py::array::forcecast>& genotypes,
                             double evaluationTime, py::handle workersValue, py::handle settings) {
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  const int workers = wholeNumber(workersValue, "workers", 1, 1024);
  const std::vector<Genotype> batch = genotypeRows(genotypes, robot->robot->moduleCount());
  const auto pool = robot->pool(settingsOf(settings));
  std::atomic<bool> stop{false};
  const std::vector<double> speeds = interruptible(
      stop, [&] { return evaluateGenotypes(*pool, batch, evaluationTime, static_cast<unsigned>(workers), &stop); });
  py::array_t<double> out(static_cast<py::ssize_t>(speeds.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t i = 0; i < speeds.size(); ++i) o(static_cast<py::ssize_t>(i)) = 100.0 * speeds[i];  // cm/s
  return out;
}

py::dict generationDict(const GenerationRecord& r) {
  return py::dict("generation"_a = r.generation, "evaluations"_a = r.evaluations, "best_cm_s"_a = r.best,
                  "median_cm_s"_a = r.median, "mean_cm_s"_a = r.mean, "worst_cm_s"_a = r.worst,
                  "elapsed_s"_a = r.elapsed);
}

py::dict evolve(const std::string& robotFile, const py::dict& o, const std::function<void(py::dict)>& progress) {
  EvolutionConfig c;
  c.algorithm = text(o, "algorithm");
  const double population = number(o, "population"), generations = number(o, "generations"),
               evaluationTime = number(o, "eval_time");
  checkNumber(population, populationRule(), {}, "population");
  checkNumber(generations, generationsRule(), {}, "generations");
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  const int workers = wholeNumber(o["workers"], "workers", 1, 1024);
  c.population = static_cast<unsigned>(population);
  c.generations = static_cast<unsigned>(generations);
  c.evaluationTime = evaluationTime;
  c.seed = static_cast<unsigned>(seedOf(o, "seed"));
  c.settings = settingsOf(o["settings"]);
  for (const auto& spec : o["terrains"].cast<std::vector<std::string>>())
    c.evaluation.terrains.push_back(parseTerrain(spec, "terrain"));
  if (!o["terrain_seeds"].is_none()) {
    const int seeds = wholeNumber(o["terrain_seeds"], "terrain_seeds", 1, 100);
    c.evaluation.terrains = drawTerrainSeeds(c.evaluation.terrains, static_cast<unsigned>(seeds), "terrain_seeds");
  }
  c.evaluation.aggregateMin = parseAggregate(text(o, "aggregate"), c.evaluation.terrains.size(), "aggregate");
  if (const std::string bounds = text(o, "bounds"); !bounds.empty()) c.bounds = GenotypeBounds::parse(bounds, c.bounds);
  c.protocol = app::chooseProtocol(text(o, "protocol"), std::nullopt, OptionStyle::Python);
  const std::string gaitModel = text(o, "gait_model");
  gaitModels().get(gaitModel, "gait_model");
  c.evaluation.gaitModel = gaitModel;
  c.evaluation.transport.loss = number(o, "loss");
  c.evaluation.transport.latencyMs = number(o, "latency_ms");
  c.evaluation.transport.driftPpm = number(o, "drift_ppm");
  c.evaluation.transport.randomPhase = flag(o, "random_phase");
  app::options::loss().check(c.evaluation.transport.loss, OptionStyle::Python);
  app::options::latencyMs().check(c.evaluation.transport.latencyMs, OptionStyle::Python);
  app::options::driftPpm().check(c.evaluation.transport.driftPpm, OptionStyle::Python);
  validateEvolutionConfig(c);
  const bool force = flag(o, "force");
  const std::string out = text(o, "out");
  std::atomic<bool> stop{false};
  ThreadEvaluator evaluator{static_cast<unsigned>(workers), nullptr};
  evaluator.stop = std::shared_ptr<std::atomic<bool>>(&stop, [](std::atomic<bool>*) {});
  std::optional<EvolutionRun> run;
  interruptible(stop, [&] {  // generation 0 is evaluated here
    run.emplace(EvolutionRun::create(out, robotFile, c, force, pagmo::bfe(evaluator)));
    return true;
  });
  auto report = [&](const GenerationRecord& r) {
    if (!progress) return;
    py::gil_scoped_acquire acquire;
    progress(generationDict(r));
  };
  report(run->log().back());  // generation 0
  interruptible(stop, [&] {
    run->run(report);
    return true;
  });
  py::dict result;
  result["folder"] = run->folder().string();
  result["best_speed_cm_s"] = 100.0 * run->bestSpeed();
  result["generations"] = run->generation();
  result["evaluations"] = run->log().back().evaluations;
  result["best_genotype"] = formatGenotype(run->best());
  result["files"] = run->outputs();  // what the folder holds, as `hormodular evolve` lists it
  py::list log;
  for (const auto& r : run->log()) log.append(generationDict(r));
  result["log"] = log;
  return result;
}

std::pair<py::array_t<double>, py::array_t<double>> defaultBounds(const RobotHandlePtr& robot) {
  const GenotypeBounds b;
  const auto n = static_cast<size_t>(robot->robot->moduleCount());
  py::array_t<double> lower(static_cast<py::ssize_t>(3 * n + 1)), upper(static_cast<py::ssize_t>(3 * n + 1));
  double* lo = lower.mutable_data();
  double* hi = upper.mutable_data();
  for (size_t i = 0; i < n; ++i) {
    const std::array<std::pair<double, double>, 3> genes{
        {{b.amplitudeMin, b.amplitudeMax}, {b.offsetMin, b.offsetMax}, {b.phaseMin, b.phaseMax}}};
    for (size_t g = 0; g < 3; ++g) {
      lo[3 * i + g] = genes[g].first;
      hi[3 * i + g] = genes[g].second;
    }
  }
  lo[3 * n] = b.frequencyMin;
  hi[3 * n] = b.frequencyMax;
  return {lower, upper};
}

void saveGenotype(const std::string& path, const py::array_t<double, py::array::c_style | py::array::forcecast>& genes,
                  bool force) {
  if (genes.ndim() != 1)
    throw py::value_error("genotype: expected one row of 3 × modules + 1 genes (A O Phi per module, then f)");
  const auto size = static_cast<size_t>(genes.size());
  if (size < 4 || (size - 1) % 3 != 0)
    throw Error("genotype: expected 3 × modules + 1 genes (A O Phi per module, then f), got " + std::to_string(size));
  const Genotype genotype = genotypeFromGenes(std::vector<double>(genes.data(), genes.data() + size),
                                              static_cast<int>((size - 1) / 3), "genotype");
  if (!force && std::filesystem::exists(std::filesystem::symlink_status(path)))
    throw Error({path, 0}, "exists: give force=True to replace it");
  OutputFile(path).write(formatGenotype(genotype));
}

// ---- Hormones and ports, for module programs written in Python.

py::tuple orientationTuple(const Orientation& o) {
  return py::make_tuple(o.roll, o.pitch, o.yaw);
}
Orientation orientationOf(const std::tuple<int, int, int>& t) {
  return Orientation{std::get<0>(t), std::get<1>(t), std::get<2>(t)};
}

std::string hormoneRepr(const Hormone& h) {
  const std::string payload = payloadText(h);
  return "Hormone(" + typeName(h) + " from " + std::string(name(h.source)) + (payload.empty() ? "" : ": " + payload) +
         ")";
}

void bindHormones(py::module_& m) {
  py::enum_<Connector>(m, "Connector",
                       "A module's four connectors (docs/spec.md §2); wherever one is taken, \"front\" works too")
      .value("FRONT", Connector::Front)
      .value("RIGHT", Connector::Right)
      .value("BACK", Connector::Back)
      .value("LEFT", Connector::Left);
  py::class_<PingHormone>(m, "PingHormone", "Sent through every connector each step: the sender's IMU orientation")
      .def(py::init([](std::tuple<int, int, int> o) { return PingHormone{orientationOf(o)}; }),
           "sender_orientation"_a = std::tuple<int, int, int>{0, 0, 0})
      .def_property_readonly("sender_orientation",
                             [](const PingHormone& h) { return orientationTuple(h.senderOrientation); });
  py::class_<LegHormone>(m, "LegHormone", "Sent by legs and relayed towards the head (thesis protocol)")
      .def(py::init<>());
  py::class_<HeadHormone>(m, "HeadHormone", "Sent by the head towards the legs: configuration and limb (thesis)")
      .def(py::init([](int c, int d) {
             return HeadHormone{c, d};
           }),
           "configuration_id"_a = 0, "discriminator"_a = 0)
      .def_readonly("configuration_id", &HeadHormone::configurationId)
      .def_readonly("discriminator", &HeadHormone::discriminator);
  py::class_<SubtreeHormone>(m, "SubtreeHormone", "Tree protocol: the hash and height of the sender's side")
      .def(py::init([](std::uint64_t hash, std::uint16_t height) {
             return SubtreeHormone{hash, height};
           }),
           "hash"_a = 0, "height"_a = 0)
      .def_readonly("hash", &SubtreeHormone::hash)
      .def_readonly("height", &SubtreeHormone::height);
  py::class_<TreeHeadHormone>(m, "TreeHeadHormone", "Tree protocol: signature, sender's key, default-gait phase")
      .def(py::init([](std::uint64_t s, std::uint64_t k, std::uint16_t p) {
             return TreeHeadHormone{s, k, p};
           }),
           "signature"_a = 0, "sender_key"_a = 0, "default_phase"_a = 0)
      .def_readonly("signature", &TreeHeadHormone::signature)
      .def_readonly("sender_key", &TreeHeadHormone::senderKey)
      .def_readonly("default_phase", &TreeHeadHormone::defaultPhase);
  py::class_<PhaseHormone>(m, "PhaseHormone", "Coupled oscillators: the sender's phase in 1/65536 turns")
      .def(py::init([](std::uint16_t p) { return PhaseHormone{p}; }), "phase"_a = 0)
      .def_readonly("phase", &PhaseHormone::phase);
  py::class_<CustomHormone>(m, "CustomHormone",
                            "A message of your program's own: a type (0..255) and up to 16 bytes, as on the bus")
      .def(py::init([](int type, const py::bytes& data) {
             const std::string bytes = data;
             if (type < 0 || type > 255)
               throw py::value_error("CustomHormone: type must be 0..255, got " + std::to_string(type));
             if (bytes.size() > kMaxPayloadBytes)
               throw py::value_error("CustomHormone: a hormone carries at most 16 bytes, got " +
                                     std::to_string(bytes.size()));
             CustomHormone h;
             h.type = static_cast<std::uint8_t>(type);
             h.size = static_cast<std::uint8_t>(bytes.size());
             std::copy(bytes.begin(), bytes.end(), h.bytes.begin());
             return h;
           }),
           "type"_a, "data"_a = py::bytes())
      .def_readonly("type", &CustomHormone::type)
      .def_property_readonly("data", [](const CustomHormone& h) {
        return py::bytes(reinterpret_cast<const char*>(h.bytes.data()), h.size);
      });
  py::class_<Hormone>(m, "Hormone", "A message between bolted connectors: where it left its sender, and what it says")
      .def(py::init([](py::handle source, HormonePayload payload) {
             return Hormone{connectorOf(source, "Hormone source"), std::move(payload), 0.0};
           }),
           "source"_a, "payload"_a)
      .def_readonly("source", &Hormone::source)
      .def_property_readonly("payload", [](const Hormone& h) { return h.payload; })
      .def_readonly("arrived_at", &Hormone::arrivedAt, "The receiver's clock when it arrived, s")
      .def_property_readonly("type", [](const Hormone& h) { return typeName(h); })
      .def(py::self == py::self)
      .def("__repr__", &hormoneRepr);
  // A port's hormones are handed out as copies (h = port.input[0], for h in port.input): a
  // reference into the list would change or dangle once the list is cleared or grows, and a
  // program may keep h. py::prepend(): these come before bind_vector's by-reference ones.
  auto hormoneList = py::bind_vector<std::vector<Hormone>>(m, "HormoneList");
  hormoneList.doc() = "A port's hormones: a list you read, clear() and append() to (reading gives copies)";
  hormoneList
      .def(
          "__getitem__",
          [](const std::vector<Hormone>& list, std::ptrdiff_t i) {
            const auto size = static_cast<std::ptrdiff_t>(list.size());
            if (i < 0) i += size;
            if (i < 0 || i >= size) throw py::index_error("HormoneList index out of range");
            return list[static_cast<size_t>(i)];
          },
          py::prepend())
      .def(
          "__iter__",
          [](const std::vector<Hormone>& list) {  // over a snapshot: the loop may clear or append
            py::list copies;
            for (const Hormone& h : list) copies.append(py::cast(h));
            return py::iter(copies);
          },
          py::prepend());
  py::class_<Port>(m, "Port", "One connector: hormones received since the last step, and hormones to send")
      .def_property_readonly(
          "input", [](Port& p) -> std::vector<Hormone>& { return p.input; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "output", [](Port& p) -> std::vector<Hormone>& { return p.output; },
          py::return_value_policy::reference_internal)
      .def(
          "send",
          [](Port& p, HormonePayload payload, py::handle source) {
            p.output.push_back(Hormone{connectorOf(source, "send"), std::move(payload), 0.0});
          },
          "payload"_a, "source"_a);
  py::class_<ModulePorts, std::shared_ptr<ModulePorts>>(
      m, "Ports", "A module's four ports, by connector (\"front\" or Connector.FRONT), in communicate()")
      .def(
          "__getitem__", [](ModulePorts& p, py::handle c) -> Port& { return p[code(connectorOf(c, "ports[…]"))]; },
          py::return_value_policy::reference_internal)
      .def("__len__", [](const ModulePorts&) { return kConnectorCount; });
  py::class_<ModuleClock>(m, "ModuleClock", "A module's clock: its communication step, time (s) and control period (s)")
      .def_readonly("step", &ModuleClock::step)
      .def_readonly("time", &ModuleClock::time)
      .def_readonly("dt", &ModuleClock::dt)
      .def_readonly("start_phase", &ModuleClock::startPhase);
  py::class_<ModuleSensors>(m, "ModuleSensors", "What a module's own sensors read (degrees, deg/s, its own frame)")
      .def_readonly("joint_angle", &ModuleSensors::jointAngleDeg)
      .def_readonly("joint_velocity", &ModuleSensors::jointVelocityDegS)
      .def_property_readonly("orientation", [](const ModuleSensors& s) { return orientationTuple(s.orientation); })
      .def_readonly("orientation_trusted", &ModuleSensors::orientationTrusted)
      .def_readonly("imu_live", &ModuleSensors::imuLive)
      .def_readonly("gravity", &ModuleSensors::gravity)
      .def_readonly("angular_rate", &ModuleSensors::angularRateDegS);
  m.def("read_ping_links", [](const ModulePorts& ports, std::tuple<int, int, int> own) {
    py::list out;
    for (const auto& link : readPingLinks(ports, orientationOf(own)))
      out.append(
          link ? py::object(py::make_tuple(link->remote, link->rotation, orientationTuple(link->remoteOrientation)))
               : py::none());
    return out;
  });
  m.def("local_id_of_ports", [](const ModulePorts& ports, std::tuple<int, int, int> own) {
    return localIdOf(readPingLinks(ports, orientationOf(own))).value();
  });
}

}  // namespace
}  // namespace hormodular::python

PYBIND11_MODULE(_core, m) {
  using namespace hormodular;
  using namespace hormodular::python;
  m.doc() = "Hormodular's C++ core; use the hormodular package";
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  error.doc() = "A bad file, option or value: the CLI's message, naming the file and line where there is one";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // a link loop, no permission: the path and why
      error(((e.path1().empty() ? "" : e.path1().string() + ": ") + e.code().message()).c_str());
    }
  });
  bindHormones(m);

  py::class_<RobotHandle, RobotHandlePtr>(m, "RobotHandle")
      .def_property_readonly("name", [](const RobotHandle& r) { return r.robot->name(); })
      .def_property_readonly("source_file", [](const RobotHandle& r) { return r.robot->sourceFile(); })
      .def_property_readonly("module_count", [](const RobotHandle& r) { return r.robot->moduleCount(); })
      .def_readonly("notes", &RobotHandle::notes)
      .def("modules", [](const RobotHandle& r) { return moduleRows(*r.robot); })
      .def(
          "xml",
          [](const RobotHandle& r, const std::string& folder) {
            return robotXml(*r.robot, {folder, ""});
          },
          "folder"_a = "")
      .def("signature", [](const RobotHandle& r) { return treeSignature(r.robot); });
  m.def("load_robot", [](const std::string& path) {
    LoadedRobot loaded = loadRobotFile(path);
    requireModulesApart(*loaded.robot, cad::defaultModule());
    return handleOf(std::move(loaded));
  });
  m.def("parse_robot", [](const std::string& xml, const std::string& name, const std::string& base) {
    LoadedRobot loaded = parseRobotXml(xml, name, base);
    requireModulesApart(*loaded.robot, cad::defaultModule());
    return handleOf(std::move(loaded));
  });
  m.def("build_robot", &buildRobot);
  m.def("snake", [](py::handle n) { return handleOf({snake(wholeNumber(n, "n", 1, kMaxSimulatedModules)), {}}); });
  m.def("random_tree", [](py::handle n, py::handle seed) {
    const int modules = wholeNumber(n, "n", 1, kMaxSimulatedModules);  // as generate-robot: MuJoCo 2.2.2's limit
    return handleOf({randomTree(modules, seedOf(py::dict("seed"_a = seed), "seed"), cad::defaultModule()), {}});
  });
  m.def("default_settings", &settingsDict, "physics"_a = "default");
  m.def("check_settings", [](py::handle settings) { settingsOf(settings); });
  m.def("mjcf", [](const RobotHandlePtr& r, py::handle settings) {
    // With the buffers of a written model (export-mjcf's), compiled: one MuJoCo rejects is an error.
    const auto model = MujocoModel::build(r->robot, settingsOf(settings), writtenModelContactCapacity(*r->robot));
    if (!model->mjcf().parts.empty())
      throw Error("this robot's model comes in " + std::to_string(model->mjcf().parts.size() + 1) +
                  " files: write it with `hormodular export-mjcf`");
    return model->mjcf().main;
  });

  py::class_<ControlTick>(m, "Tick", "The control loop's clock: step, time (s), dt (s, the control period)")
      .def_readonly("step", &ControlTick::step)
      .def_readonly("time", &ControlTick::time)
      .def_readonly("dt", &ControlTick::dt)
      .def("__repr__", [](const ControlTick& t) {
        return "Tick(step=" + std::to_string(t.step) + ", time=" + formatNumber(t.time) + ")";
      });
  py::class_<ControllerSensors, std::shared_ptr<ControllerSensors>>(
      m, "Sensors",
      "The whole robot's sensors, by module index: the same object every call, its arrays refreshed in place "
      "before each (copy one to keep it); kept past the run, it holds the last values")
      .def_readonly("joint_angles", &ControllerSensors::jointAngles, "degrees, (modules,)")
      .def_readonly("joint_velocities", &ControllerSensors::jointVelocities, "degrees per second, (modules,)")
      .def_readonly("gravity", &ControllerSensors::gravity, "gravity's direction in each module's frame, (modules, 3)")
      .def_readonly("angular_rate", &ControllerSensors::angularRate, "degrees per second, (modules, 3)");

  py::class_<Stepper>(m, "Stepper")
      .def(py::init<RobotHandlePtr, py::handle>())
      .def_property_readonly("modules", &Stepper::modules)
      .def_property_readonly("dt", &Stepper::dt)
      .def_property_readonly("time", &Stepper::time)
      .def_property_readonly("steps", &Stepper::steps)
      .def_property_readonly("targets", &Stepper::targets)
      .def("set_targets", &Stepper::setTargets)
      .def("step", &Stepper::step)
      .def("reset", &Stepper::reset)
      .def("state", &Stepper::state)
      .def("render", &Stepper::render);

  m.def("simulate", &simulate);
  m.def("discover", &discover);
  m.def("render", &render);
  m.def("evaluate", &evaluate);
  m.def("evolve", &evolve);
  m.def("default_bounds", &defaultBounds);
  m.def("save_genotype", &saveGenotype);
  m.def("roles", [] {
    std::vector<std::string> names;
    for (const ModuleRole r :
         {ModuleRole::Unknown, ModuleRole::Head, ModuleRole::Shoulder, ModuleRole::Limb, ModuleRole::Leg})
      names.push_back(roleName(r));
    return names;
  });
  m.attr("version") = HORMODULAR_VERSION;
  m.attr("study_schema_version") = study::kSchemaVersion;  // hormodular.load_study reads up to this one
  bindStudy(m, [](std::atomic<bool>& stop, const std::function<void()>& work) {
    interruptible(stop, [&] {
      work();
      return true;
    });
  });
}
