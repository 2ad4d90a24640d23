// SPDX-License-Identifier: GPL-3.0-or-later
// A simulation you step yourself (hormodular.Simulation): targets in, state and frames out.
#include <algorithm>
#include <numbers>

#include "app/run_setup.hpp"
#include "hormodular/viz/render.hpp"
#include "python/core.hpp"

namespace hormodular::python {
namespace {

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
    const RobotWork work = simulation_->work().value();
    out["energy_j"] = work.energy;
    out["mass_kg"] = work.mass;
    out["turned_deg"] = work.yaw * 180.0 / std::numbers::pi;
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

}  // namespace

void bindSimulation(py::module_& m) {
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
}

}  // namespace hormodular::python
