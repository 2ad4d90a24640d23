// SPDX-License-Identifier: GPL-3.0-or-later
// `evolve-body report`: what a body-evolution run found (docs/bodies.md).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

namespace hormodular::bodies {

struct BodyReportRequest {
  std::string folder;
  bool json = false;
  std::string out;  // also report.txt, report.json, map.png and best-bodies.png there
};

// The report of the run in `folder` as JSON: the run, the best bodies, the archive, the best's lineage.
nlohmann::json bodyReport(const std::filesystem::path& folder, int bestCount = 6);
std::string bodyReportText(const nlohmann::json& report);
// The six best bodies of the report, each where its evaluation ended, side by side (a PNG, 320x240 each).
void writeBestBodiesPicture(const std::filesystem::path& folder, const nlohmann::json& report,
                            const std::filesystem::path& output);
void runBodyReport(const BodyReportRequest& request, std::ostream& out);

}  // namespace hormodular::bodies
