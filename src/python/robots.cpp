// SPDX-License-Identifier: GPL-3.0-or-later
// Robots: loaded from a file or XML text, built in code (RobotBuilder), generated (snake,
// random_tree, random_body), varied (mutate_body, crossover_bodies); their modules, XML, tree
// signature and MuJoCo model.
#include <algorithm>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/topology/body_variation.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "python/core.hpp"

namespace hormodular::python {

std::shared_ptr<SimulationPool> RobotHandle::pool(const SimulationSettings& settings) {
  const std::lock_guard lock(mutex);
  for (const auto& p : pools)
    if (p->model()->settings() == settings) return p;
  if (pools.size() >= 4) pools.erase(pools.begin());
  pools.push_back(std::make_shared<SimulationPool>(MujocoModel::build(robot, settings)));
  return pools.back();
}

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

namespace {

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

// limits=(min, max) and max_depth, checked as --modules and --max-depth are.
BodyLimits bodyLimitsOf(py::handle limits, py::handle maxDepth) {
  if (!(py::isinstance<py::tuple>(limits) || py::isinstance<py::list>(limits)) || py::len(limits) != 2)
    throw py::type_error("limits must be (min, max), two whole numbers of modules, not " + reprOf(limits));
  const auto pair = py::reinterpret_borrow<py::sequence>(limits);
  BodyLimits bodyLimits;
  bodyLimits.minModules = wholeNumber(pair[0], "limits[0]", 1, kMaxBodyModules);
  bodyLimits.maxModules = wholeNumber(pair[1], "limits[1]", 1, kMaxBodyModules);
  bodyLimits.maxDepth = wholeNumber(maxDepth, "max_depth", 1, kMaxBodyModules);
  bodyLimits.validate("limits");
  return bodyLimits;
}

std::uint64_t bodySeed(py::handle seed) {
  return seedOf(py::dict("seed"_a = seed), "seed");
}

// operators=None (every mutation), one name or a list of names.
std::vector<BodyOperator> bodyOperatorsOf(py::handle operators) {
  if (operators.is_none()) return {kBodyMutations.begin(), kBodyMutations.end()};
  if (!py::isinstance<py::iterable>(operators))
    throw py::type_error(
        "operators must be None or names of mutations (\"add\", \"remove\", \"turn\", \"move\"), not " +
        reprOf(operators));
  std::vector<BodyOperator> chosen;
  const py::list items = py::isinstance<py::str>(operators) ? py::list(py::make_tuple(operators))
                                                            : py::list(py::reinterpret_borrow<py::object>(operators));
  for (const auto& item : items) {
    if (!py::isinstance<py::str>(item))
      throw py::type_error("operators must be names of mutations (\"add\", \"remove\", \"turn\", \"move\"), not " +
                           reprOf(item) + " among them");
    chosen.push_back(parseBodyOperator(item.cast<std::string>(), "operators"));
  }
  if (chosen.empty()) throw Error("operators: the list is empty (expected some of add, remove, turn and move)");
  if (std::find(chosen.begin(), chosen.end(), BodyOperator::Crossover) != chosen.end())
    throw Error("operators: \"crossover\" takes two parents, it is not a mutation: use hormodular.crossover(a, b)");
  return chosen;
}

std::string limitsText(const BodyLimits& limits) {
  return "limits (" + std::to_string(limits.minModules) + ", " + std::to_string(limits.maxModules) +
         ") and max_depth " + std::to_string(limits.maxDepth);
}

py::tuple childOf(const std::optional<BodyChild>& child, const std::string& what, const BodyLimits& limits) {
  if (!child)
    throw Error(what + ": no valid child within " + limitsText(limits) +
                " (every draw broke a limit or made two modules overlap)");
  return py::make_tuple(handleOf({child->robot, {}}), std::string(name(child->operation)));
}

}  // namespace

void bindRobots(py::module_& m) {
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
  m.def("random_body", [](py::handle seed, py::handle limits, py::handle maxDepth, const std::string& name) {
    const BodyLimits bodyLimits = bodyLimitsOf(limits, maxDepth);
    const std::uint64_t s = bodySeed(seed);
    return handleOf(
        {randomBody(s, bodyLimits, cad::defaultModule(), name.empty() ? "random-body-" + std::to_string(s) : name),
         {}});
  });
  m.def("mutate_body", [](const RobotHandlePtr& r, py::handle seed, py::handle limits, py::handle maxDepth,
                          py::handle operators, const std::string& name) {
    const BodyLimits bodyLimits = bodyLimitsOf(limits, maxDepth);
    const auto chosen = bodyOperatorsOf(operators);
    const std::uint64_t s = bodySeed(seed);
    return childOf(mutateBody(*r->robot, s, bodyLimits, cad::defaultModule(), name, chosen),
                   "Robot.mutate of " + r->robot->name(), bodyLimits);
  });
  m.def("crossover_bodies", [](const RobotHandlePtr& a, const RobotHandlePtr& b, py::handle seed, py::handle limits,
                               py::handle maxDepth, const std::string& name) {
    const BodyLimits bodyLimits = bodyLimitsOf(limits, maxDepth);
    const std::uint64_t s = bodySeed(seed);
    for (const auto& [parent, argument] : {std::pair{a, "a"}, {b, "b"}})
      if (parent->robot->moduleCount() < 2)
        throw Error("crossover: " + std::string(argument) + " (" + parent->robot->name() +
                    ") has one module: it has no subtree to give or take");
    return childOf(crossoverBodies(*a->robot, *b->robot, s, bodyLimits, cad::defaultModule(), name),
                   "crossover of " + a->robot->name() + " and " + b->robot->name(), bodyLimits);
  });
  m.def("mjcf", [](const RobotHandlePtr& r, py::handle settings) {
    // With the buffers of a written model (export-mjcf's), compiled: one MuJoCo rejects is an error.
    const auto model = MujocoModel::build(r->robot, settingsOf(settings), writtenModelContactCapacity(*r->robot));
    if (!model->mjcf().parts.empty())
      throw Error("this robot's model comes in " + std::to_string(model->mjcf().parts.size() + 1) +
                  " files: write it with `hormodular export-mjcf`");
    return model->mjcf().main;
  });
}

}  // namespace hormodular::python
