// SPDX-License-Identifier: GPL-3.0-or-later
// Your own controller, f(tick, sensors) -> targets every control period; your own module program,
// a Python object with communicate(ports, clock, sensors), joint_target(clock, sensors) and
// status(), made once per module. Both take the GIL back from the run that calls them.
#include <cmath>
#include <limits>

#include "hormodular/numbers.hpp"
#include "python/core.hpp"

namespace hormodular::python {

void checkTargets(std::span<const double> degrees, const std::string& who) {
  for (size_t i = 0; i < degrees.size(); ++i)
    if (!std::isfinite(degrees[i]))
      throw Error(who + ": module " + std::to_string(i) + "'s target is " + formatNumber(degrees[i]) +
                  ": targets are degrees (clamped to the servo's [-90, 90])");
}

namespace {

struct ControllerSensors {
  py::array_t<double> jointAngles, jointVelocities, gravity, angularRate;
};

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

}  // namespace

app::ControllerFactory controllerFactory(const py::object& function, int modules) {
  if (!PyCallable_Check(function.ptr()))
    throw py::type_error("controller must be a function f(tick, sensors) -> targets, not " + reprOf(function));
  const auto held = holdPython(function);
  return [held, modules] { return std::make_unique<PythonController>(held, modules); };
}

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

void bindControllersAndPrograms(py::module_& m) {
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
  m.def("roles", [] {
    std::vector<std::string> names;
    for (const ModuleRole r :
         {ModuleRole::Unknown, ModuleRole::Head, ModuleRole::Shoulder, ModuleRole::Limb, ModuleRole::Leg})
      names.push_back(roleName(r));
    return names;
  });
}

}  // namespace hormodular::python
