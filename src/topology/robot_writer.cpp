// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/robot_writer.hpp"

#include <sstream>

namespace hormodular {

namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

// "--" may not appear inside an XML comment.
std::string commentText(std::string text) {
  for (size_t at = text.find("--"); at != std::string::npos; at = text.find("--", at)) text.replace(at, 2, "- -");
  return text;
}

std::filesystem::path relativeTo(const std::filesystem::path& path, const std::filesystem::path& folder) {
  const std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder).lexically_normal();
  const std::filesystem::path target = std::filesystem::absolute(path).lexically_normal();
  auto b = base.begin();
  auto t = target.begin();
  int shared = 0;
  for (; b != base.end() && t != target.end() && *b == *t; ++b, ++t) ++shared;
  if (shared <= 1) return target;  // only the root in common
  const std::filesystem::path relative = target.lexically_relative(base);
  return relative.empty() ? target : relative;
}

}  // namespace

std::string robotXml(const RobotDescription& robot, const RobotXmlOptions& options) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  if (!options.comment.empty()) out << "<!-- " << commentText(options.comment) << " -->\n";
  out << "<ModularRobot";
  if (!robot.name().empty()) out << " name=\"" << escaped(robot.name()) << "\"";
  out << ">\n";
  if (robot.gaitTableFolder())
    out << "  <gaitTableFolder>" << escaped(relativeTo(*robot.gaitTableFolder(), options.folder).string())
        << "</gaitTableFolder>\n";
  if (robot.frequencyTable())
    out << "  <frequencyTable>" << escaped(relativeTo(*robot.frequencyTable(), options.folder).string())
        << "</frequencyTable>\n";
  if (robot.serialPort()) out << "  <serialPort>" << escaped(*robot.serialPort()) << "</serialPort>\n";
  for (const auto& m : robot.modules()) {
    out << "  <Module>\n    <Joint>" << m.index << "</Joint>\n";
    out << "    <Orientation><Roll>" << m.orientation.roll << "</Roll><Pitch>" << m.orientation.pitch << "</Pitch><Yaw>"
        << m.orientation.yaw << "</Yaw></Orientation>\n";
    if (m.usedConnectors() > 0) {
      out << "    <Connections>\n";
      for (const auto& c : m.connections)
        if (c)
          out << "      <" << name(c->local) << " connectedTo=\"" << c->module << "\" connector=\"" << name(c->remote)
              << "\" orientation=\"" << c->rotation << "\"/>\n";
      out << "    </Connections>\n";
    }
    out << "  </Module>\n";
  }
  out << "</ModularRobot>\n";
  return out.str();
}

RobotDraft draftOf(const RobotDescription& robot) {
  RobotDraft draft;
  draft.name = robot.name();
  draft.sourceFile = robot.sourceFile();
  draft.gaitTableFolder = robot.gaitTableFolder();
  draft.frequencyTable = robot.frequencyTable();
  draft.serialPort = robot.serialPort();
  for (const auto& m : robot.modules()) {
    RobotDraft::DraftModule module;
    module.index = m.index;
    module.orientation = m.orientation;
    module.line = m.line;
    for (const auto& c : m.connections)
      if (c) module.connections.push_back({c->local, c->module, c->remote, c->rotation, c->line});
    draft.modules.push_back(std::move(module));
  }
  return draft;
}

}  // namespace hormodular
