// SPDX-License-Identifier: GPL-3.0-or-later
// Writes a robot description as a robot file (docs/spec.md §3.1) with everything filled in: every module's
// <Orientation> and the orientation attribute on both sides of every connection, in the style of
// the seed's files and robots/*.xml, so that the seed's tools and ours read it alike.
#pragma once

#include <filesystem>
#include <string>

#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

struct RobotXmlOptions {
  // The folder the file will live in: the gait folder and frequency table are written relative to
  // it (absolute when the two share nothing but the filesystem root). Empty: the working directory.
  std::filesystem::path folder;
  std::string comment;  // written as an XML comment under the declaration when not empty
};

std::string robotXml(const RobotDescription& robot, const RobotXmlOptions& options = {});

// A draft that validates back to the same robot: every orientation given, every rotation written
// on both sides, the lines and paths of the description kept.
RobotDraft draftOf(const RobotDescription& robot);

}  // namespace hormodular
