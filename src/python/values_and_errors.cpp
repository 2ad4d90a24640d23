// SPDX-License-Identifier: GPL-3.0-or-later
// Python values in, checked the way the CLI checks its flags (the option table's rules, Python's
// names), reports out as Python objects; and hormodular.Error.
#include <cmath>
#include <filesystem>
#include <limits>

#include "hormodular/numbers.hpp"
#include "python/core.hpp"

namespace hormodular::python {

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

bool isBool(py::handle value) {
  static const py::handle numpyBool = py::object(py::module_::import("numpy").attr("bool_")).release();
  return py::isinstance<py::bool_>(value) || py::isinstance(value, numpyBool);
}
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

int wholeNumber(py::handle value, const std::string& where, double low, double high) {
  if (!isWhole(value)) throw py::type_error(where + " must be a whole number (int), not " + reprOf(value));
  const double v = *asNumber(value);
  checkNumber(v, NumberRule::wholeBetween(low, high), {}, where);
  return static_cast<int>(v);
}

void bindErrors(py::module_& m) {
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
}

}  // namespace hormodular::python
