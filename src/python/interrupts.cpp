// SPDX-License-Identifier: GPL-3.0-or-later
// Ctrl-C in long calls, and Python objects held by C++ values (python/core.hpp says why).
#include "python/core.hpp"

namespace hormodular::python {

void InterruptCheck::operator()() {
  if (++calls_ % 32 != 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(50)) return;
  last_ = now;
  py::gil_scoped_acquire acquire;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

std::shared_ptr<py::object> holdPython(py::object object) {
  return std::shared_ptr<py::object>(new py::object(std::move(object)), [](py::object* held) {
    py::gil_scoped_acquire acquire;
    delete held;
  });
}

}  // namespace hormodular::python
