// SPDX-License-Identifier: GPL-3.0-or-later
// The registries (hormodular/registry.hpp) and plugins for Python: what a name can choose, with
// the help the CLI prints, and hormodular.load_plugin().
#include <pybind11/stl.h>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/hormones/protocols.hpp"
#include "hormodular/plugins.hpp"
#include "hormodular/robot/fitness.hpp"
#include "hormodular/sim/terrain.hpp"
#include "python/core.hpp"

namespace hormodular::python {

namespace {

// name → help, for every entry of a registry.
template <class Entry>
py::dict helpByName(const Registry<Entry>& registry) {
  py::dict out;
  for (const auto& entry : registry.entries()) out[py::str(entry->name())] = entry->help();
  return out;
}

}  // namespace

GaitModelPtr genotypeGaitModel(const std::string& name) {
  if (name.rfind("rule:", 0) == 0)
    throw Error("gait_model: \"" + name +
                "\" is a module rule, which every module runs on its own place: it takes no genotype (run it with "
                "simulate(robot, gait_model=\"" +
                name + "\"))");
  return gaitModels().get(name, "gait_model");
}

void bindRegistries(py::module_& m) {
  m.def("gait_models", [] { return helpByName(gaitModels()); });
  m.def("terrain_kinds", [] {
    py::dict out;
    for (const auto& kind : terrainKinds().entries())
      out[py::str(kind->name())] = py::make_tuple(kind->form(), kind->help());
    return out;
  });
  m.def("fitness_measures", [] {
    py::dict out;
    for (const auto& measure : fitnessMeasures().entries())
      out[py::str(measure->name())] =
          py::make_tuple(measure->form(), measure->help(), measure->unit(), measure->lowerIsBetter());
    return out;
  });
  m.def("protocols", [] {
    py::dict out;
    for (const auto& name : protocolNames()) out[py::str(name)] = findProtocol(name)->definition().help();
    return out;
  });
  m.def("load_plugin", [](const std::string& path) { loadPlugin(path); });
  m.def("load_plugins_from_environment", [] { loadPluginsFromEnvironment(); });
  m.def("loaded_plugins", [] {
    std::vector<std::string> paths;
    for (const auto& p : loadedPlugins()) paths.push_back(p.string());
    return paths;
  });
}

}  // namespace hormodular::python
