// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/registry.hpp"

namespace hormodular {

std::string namesInWords(const std::vector<std::string>& names) {
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

void requireRegistrableName(const std::string& name, const std::string& what) {
  if (name.empty()) throw Error("registering a " + what + ": its name is empty");
  if (name.find_first_of(" \t\r\n:,=") != std::string::npos)
    throw Error("registering the " + what + " \"" + name + "\": a name is one word without blanks, ':', ',' or '='");
}

}  // namespace hormodular
