// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

namespace hormodular::testing {

// "multidof-7-tripod.xml" -> "multidof_7_tripod": a GoogleTest parameter name.
inline std::string testName(std::string name) {
  name = name.substr(0, name.find('.'));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

}  // namespace hormodular::testing
