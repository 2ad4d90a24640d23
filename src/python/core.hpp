// SPDX-License-Identifier: GPL-3.0-or-later
// What the files of hormodular._core share (src/python/*.cpp, one concern each; module.cpp binds
// them): Python values checked the way the CLI checks its flags, Ctrl-C in long calls, the robot
// handle, the settings, and the controllers and module programs written in Python.
#pragma once

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "app/run_request.hpp"
#include "hormodular/error.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/hormones/hormone.hpp"
#include "hormodular/sim/simulation_pool.hpp"
#include "hormodular/topology/robot_description.hpp"

// Every file that binds or casts these must see this: a port's hormones are a list Python changes in place.
PYBIND11_MAKE_OPAQUE(std::vector<hormodular::Hormone>)
PYBIND11_MAKE_OPAQUE(hormodular::ModulePorts)

namespace py = pybind11;

namespace hormodular::python {

using namespace pybind11::literals;
using app::OptionStyle;

// ---- values_and_errors.cpp: Python values in, checked the way the CLI checks its flags.

py::object toPython(const nlohmann::ordered_json& j);
// True and False, Python's or numpy's: never a number here, though both convert to one.
bool isBool(py::handle value);
// An int, or any whole number that says so (numpy's integers, anything with __index__); an
// array of more than one number is none.
std::optional<py::int_> asWhole(py::handle value);
bool isWhole(py::handle value);
// A whole number, a float, or anything with __float__; ±∞ for a whole number too large for a double.
std::optional<double> asNumber(py::handle value);
nlohmann::json toJson(py::handle value, const std::string& where);
std::string reprOf(py::handle value);
// The arguments of a call, by keyword: a number, True/False, a name or a path ("" for None), a seed.
double number(const py::dict& o, const char* key);
std::optional<double> optionalNumber(const py::dict& o, const char* key);
bool flag(const py::dict& o, const char* key);
std::string text(const py::dict& o, const char* key);
// loss, duplicate, latency_ms, drift_ppm, random_phase (checked by the request's own rules).
TransportSettings transportOf(const py::dict& o);
std::uint64_t seedOf(const py::dict& o, const char* key);
int wholeNumber(py::handle value, const std::string& where, double low, double high);
std::vector<std::string> notesText(const Diagnostics& notes);
// hormodular.Error: the library's Error (and a filesystem error) as Python sees it.
void bindErrors(py::module_& m);

// ---- interrupts.cpp: Ctrl-C. Python runs its signal handlers only between bytecodes, never
// during a C++ call: a long call looks for a signal itself, every 50 ms of wall time, and unwinds
// with the KeyboardInterrupt (or whatever the handler raised).
class InterruptCheck {
 public:
  void operator()();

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
std::shared_ptr<py::object> holdPython(py::object object);

// ---- robots.cpp

struct RobotHandle {
  RobotPtr robot;
  std::vector<std::string> notes;
  // Compiled models for evaluate(), by settings: compiling the tripod costs about 5 ms a call.
  std::mutex mutex;
  std::vector<std::shared_ptr<SimulationPool>> pools;

  std::shared_ptr<SimulationPool> pool(const SimulationSettings& settings);
};
using RobotHandlePtr = std::shared_ptr<RobotHandle>;

RobotHandlePtr handleOf(LoadedRobot loaded);
Connector connectorOf(py::handle value, const std::string& where);
void bindRobots(py::module_& m);

// ---- settings.cpp: Python's Settings as a dict of the settings file's keys, plus "physics".

SimulationSettings settingsOf(py::handle settings);
void bindSettings(py::module_& m);

// ---- controllers_and_programs.cpp: a controller f(tick, sensors) -> targets, and module programs.

// Targets beyond the servo's ±90° are clamped to it (as the gaits' are); NaN and ∞ are no angle.
void checkTargets(std::span<const double> degrees, const std::string& who);
// controller=f: a controller of the whole robot that calls f every control period.
app::ControllerFactory controllerFactory(const py::object& function, int modules);
// program="firmware" (the module firmware's C) or "cpp" (the protocol's own, the default).
bool firmwareProgram(const py::object& program);
// program=SomeClass: a module program made once per module; nullptr for a name or None.
ModuleProgramFactory programFactory(py::object programClass);
void bindControllersAndPrograms(py::module_& m);

// gait_model= of a genotype (evaluate, load_genotype): a registered model; a module rule
// ("rule:FILE") takes no genotype, and the error says where it runs.
GaitModelPtr genotypeGaitModel(const std::string& name);

// ---- The rest, each binding its own part of the module.
void bindHormones(py::module_& m);             // hormones.cpp
void bindRequests(py::module_& m);             // requests.cpp: simulate, discover, render
void bindSimulation(py::module_& m);           // simulation.cpp: Stepper
void bindBatchesAndEvolution(py::module_& m);  // batches_and_evolution.cpp
void bindRegistries(py::module_& m);           // registry_bindings.cpp: names, help, plugins

}  // namespace hormodular::python
