// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core's studies and genotype files: run_study (hormodular.study) and load_genotype;
// body evolution.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <functional>

namespace hormodular::python {

// Runs `work` on a thread of its own while the caller's thread looks for Ctrl-C: on one it sets
// `stop`, waits for the work to end and raises the KeyboardInterrupt (module.cpp's interruptible(),
// which the long calls there share).
using InterruptibleRunner = std::function<void(std::atomic<bool>& stop, const std::function<void()>& work)>;

void bindStudy(pybind11::module_& m, InterruptibleRunner runInterruptibly);
// run_body_evolution (hormodular.evolve_body) and body_report (src/python/bodies_bindings.cpp).
void bindBodies(pybind11::module_& m, InterruptibleRunner runInterruptibly);
// run_rule_evolution (hormodular.evolve_rule) and rule files (src/python/rules_bindings.cpp).
void bindRules(pybind11::module_& m, InterruptibleRunner runInterruptibly);

}  // namespace hormodular::python
