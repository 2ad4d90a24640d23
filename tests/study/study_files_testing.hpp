// SPDX-License-Identifier: GPL-3.0-or-later
// A study file written for a test, and the error reading it gives ("" when none).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_runner.hpp"
#include "hormodular/error.hpp"
#include "study/study_definition.hpp"

namespace hormodular::study {

inline std::filesystem::path writeStudy(const testing::TempDir& dir, const nlohmann::json& study,
                                        const std::string& name = "study.json") {
  const std::filesystem::path file = dir.path() / name;
  testing::writeAll(file, study.dump(2));
  return file;
}

inline std::string errorOf(const std::filesystem::path& file) {
  try {
    readStudyFile(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace hormodular::study
