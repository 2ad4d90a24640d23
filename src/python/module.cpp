// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core: the application layer (src/app) for Python; hormodular/__init__.py is its
// face. Arguments arrive typed and are checked by the option table's rules (the CLI's messages,
// Python's names); reports come back as Python objects. Long calls release the GIL and look for
// Ctrl-C themselves; Python code a run calls (a controller, a module program) takes the GIL back.
// Each part of the module is bound by the file of its concern (python/core.hpp lists them).
#include "hormodular/robot/timing.hpp"
#include "python/core.hpp"
#include "python/study_bindings.hpp"
#include "study/study_schema.hpp"

PYBIND11_MODULE(_core, m) {
  using namespace hormodular::python;
  m.doc() = "Hormodular's C++ core; use the hormodular package";
  // In this order: a class is bound before the functions and classes whose signatures name it.
  bindErrors(m);
  bindHormones(m);
  bindRobots(m);
  bindSettings(m);
  bindControllersAndPrograms(m);
  bindSimulation(m);
  bindRequests(m);
  bindBatchesAndEvolution(m);
  bindRegistries(m);
  m.attr("version") = HORMODULAR_VERSION;
  m.attr("default_comm_period") = hormodular::kDefaultCommunicationPeriod;  // s: robot/timing.hpp's, one place
  m.attr("study_schema_version") = hormodular::study::kSchemaVersion;  // hormodular.load_study reads up to this one
  const InterruptibleRunner runInterruptibly = [](std::atomic<bool>& stop, const std::function<void()>& work) {
    interruptible(stop, [&] {
      work();
      return true;
    });
  };
  bindStudy(m, runInterruptibly);
  bindBodies(m, runInterruptibly);
  bindRules(m, runInterruptibly);
}
