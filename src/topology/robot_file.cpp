// SPDX-License-Identifier: GPL-3.0-or-later
// The XML reader for robot files (docs/spec.md §3.1). It only turns text into a RobotDraft, with line
// numbers; RobotDescription::validate() decides whether the robot makes sense.
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

namespace {

bool sameName(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

std::string trimmed(const char* text) {
  std::string s = text ? text : "";
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// What tinyxml2 found, in our words: its own text ("XMLElement name=Module", "Element nesting is too
// deep.") is never shown; the element it names is.
std::string describeXmlError(const tinyxml2::XMLDocument& doc) {
  const std::string detail = doc.ErrorStr();
  // tinyxml2 writes "Error=... ErrorID=... Line number=N: XMLElement name=<element>" for element errors.
  const std::string marker = "XMLElement name=";
  const size_t at = detail.find(marker);
  const std::string element = at == std::string::npos ? "" : trimmed(detail.substr(at + marker.size()).c_str());
  const std::string in = element.empty() ? "" : " in <" + element + ">";
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      return element.empty() ? "an element is not closed, or is closed by the wrong end tag"
                             : "<" + element + "> is not closed, or is closed by the wrong end tag";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT:
      return element.empty() ? "cannot parse an element" : "cannot parse the element <" + element + ">";
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE:
      return "cannot parse an attribute" + in + " (name=\"value\" expected)";
    case tinyxml2::XML_ERROR_PARSING_TEXT:
      return "text that is not XML (a stray '<' or '&'?)" + in;
    case tinyxml2::XML_ERROR_PARSING_CDATA:
      return "a CDATA section is not closed";
    case tinyxml2::XML_ERROR_PARSING_COMMENT:
      return "a comment is not closed";
    case tinyxml2::XML_ERROR_PARSING_DECLARATION:
      return "a malformed <?xml … ?> declaration";
    case tinyxml2::XML_ERROR_PARSING_UNKNOWN:
      return "a malformed <! … > section";
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT:
      return "the file holds no XML element (it is empty)";
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED:
      return "elements are nested more than " + std::to_string(TINYXML2_MAX_ELEMENT_DEPTH) +
             " deep (a robot file needs 5)";
    default:
      return "not well-formed XML" + in;
  }
}

// Attributes one element of a robot file may have. A robot file uses at most three (connectedTo,
// connector, orientation); tinyxml2 compares every attribute with the element's earlier ones, so
// an element with 10^5 of them would take half a minute to parse.
constexpr int kMaxAttributesPerElement = 64;

class Reader {
 public:
  Reader(std::string file, std::filesystem::path baseDir) : file_(std::move(file)), baseDir_(std::move(baseDir)) {}

  LoadedRobot read(const std::string& xml) {
    checkUtf8(xml, file_, "robot files are UTF-8 text");
    checkAttributeCounts(xml);
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
      throw Error({file_, doc.ErrorLineNum()}, "malformed XML: " + describeXmlError(doc));
    const tinyxml2::XMLElement* root = doc.RootElement();
    if (!root || !sameName(root->Name(), "ModularRobot"))
      throw Error({file_, root ? root->GetLineNum() : 1}, "the root element must be <ModularRobot>");
    if (const auto* second = root->NextSiblingElement())
      throw Error({file_, second->GetLineNum()}, "a second root element <" + std::string(second->Name()) +
                                                     "> after <ModularRobot> (line " +
                                                     std::to_string(root->GetLineNum()) + ")");

    RobotDraft draft;
    draft.sourceFile = file_;
    draft.line = root->GetLineNum();
    draft.name = root->Attribute("name") ? root->Attribute("name") : "";
    if (draft.name.empty()) note(root, "<ModularRobot> has no name attribute");

    for (const auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      for (const char* single : {"gaitTableFolder", "frequencyTable", "serialPort"})
        if (sameName(tag, single)) onlyChild(root, single);
      if (sameName(tag, "Module")) {
        draft.modules.push_back(readModule(e));
      } else if (sameName(tag, "gaitTableFolder")) {
        draft.gaitTableFolder = path(e);
      } else if (sameName(tag, "frequencyTable")) {
        draft.frequencyTable = path(e);
      } else if (sameName(tag, "serialPort")) {
        draft.serialPort = text(e);
      } else if (sameName(tag, "simulationFile")) {
        note(e,
             "ignoring <simulationFile> (the seed's OpenRAVE model): the MuJoCo model is generated from the modules");
      } else if (sameName(tag, "IDs")) {
        note(e, "ignoring <IDs>: local IDs are computed from the connections");
      } else {
        warn(e, "ignoring unknown element <" + tag + "> in <ModularRobot> (a misspelt tag?)");
      }
    }
    LoadedRobot loaded;
    loaded.robot = RobotDescription::validate(draft);
    loaded.notes = std::move(notes_);
    return loaded;
  }

 private:
  Error error(const tinyxml2::XMLElement* e, const std::string& message) const {
    return Error({file_, e->GetLineNum()}, message);
  }
  void note(const tinyxml2::XMLElement* e, const std::string& message) {
    notes_.push_back({Diagnostic::Severity::Note, {file_, e->GetLineNum()}, message});
  }
  void warn(const tinyxml2::XMLElement* e, const std::string& message) {
    notes_.push_back({Diagnostic::Severity::Warning, {file_, e->GetLineNum()}, message});
  }

  std::string text(const tinyxml2::XMLElement* e) const {
    std::string value = trimmed(e->GetText());
    if (value.empty()) throw error(e, "<" + std::string(e->Name()) + "> is empty");
    return value;
  }

  // Relative to the robot file's folder; when nothing is there, to the working directory, as the
  // seed resolved them (it ran from its build folder). The fallback is noted.
  std::filesystem::path path(const tinyxml2::XMLElement* e) {
    const std::filesystem::path p = text(e);
    if (p.is_absolute()) return p;
    const std::filesystem::path fromFile = (baseDir_ / p).lexically_normal();
    std::error_code ignored;
    if (std::filesystem::exists(fromFile, ignored)) return fromFile;
    const std::filesystem::path fromWorkingDirectory = (std::filesystem::current_path() / p).lexically_normal();
    if (!std::filesystem::exists(fromWorkingDirectory, ignored)) return fromFile;
    note(e, "<" + std::string(e->Name()) + "> \"" + p.string() + "\" resolved from the working directory (" +
                fromWorkingDirectory.string() + "): nothing at " + fromFile.string());
    return fromWorkingDirectory;
  }

  static const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* parent, std::string_view tag) {
    for (const auto* e = parent->FirstChildElement(); e; e = e->NextSiblingElement())
      if (sameName(e->Name(), tag)) return e;
    return nullptr;
  }

  // The one <tag> of `parent`; a second one is an error, never silently ignored.
  const tinyxml2::XMLElement* onlyChild(const tinyxml2::XMLElement* parent, std::string_view tag) const {
    const auto* first = child(parent, tag);
    if (!first) return nullptr;
    for (const auto* e = first->NextSiblingElement(); e; e = e->NextSiblingElement())
      if (sameName(e->Name(), tag))
        throw error(e, "a second <" + std::string(tag) + "> in <" + parent->Name() + "> (the first is at line " +
                           std::to_string(first->GetLineNum()) + ")");
    return first;
  }

  // One linear pass over the text before tinyxml2 sees it: an element with more attributes than a
  // robot file ever needs is refused at its line (tinyxml2's duplicate check is quadratic).
  void checkAttributeCounts(const std::string& xml) const {
    const size_t size = xml.size();
    int line = 1;
    size_t i = 0;
    auto skipPast = [&](std::string_view end) {
      size_t stop = xml.find(end, i);
      stop = stop == std::string::npos ? size : stop + end.size();
      line +=
          static_cast<int>(std::count(xml.begin() + static_cast<long>(i), xml.begin() + static_cast<long>(stop), '\n'));
      i = stop;
    };
    while (i < size) {
      if (xml[i] != '<') {
        line += xml[i] == '\n';
        ++i;
        continue;
      }
      const std::string_view rest = std::string_view(xml).substr(i);
      if (rest.starts_with("<!--")) {
        skipPast("-->");
      } else if (rest.starts_with("<![CDATA[")) {
        skipPast("]]>");
      } else if (rest.starts_with("<?")) {
        skipPast("?>");
      } else if (rest.starts_with("<!") || rest.starts_with("</")) {
        skipPast(">");
      } else {
        const int tagLine = line;
        size_t nameEnd = i + 1;
        while (nameEnd < size && !std::isspace(static_cast<unsigned char>(xml[nameEnd])) && xml[nameEnd] != '>' &&
               xml[nameEnd] != '/')
          ++nameEnd;
        const std::string name = xml.substr(i + 1, std::min<size_t>(nameEnd - i - 1, 40));
        int attributes = 0;
        char quote = 0;
        for (i = nameEnd; i < size; ++i) {
          const char c = xml[i];
          line += c == '\n';
          if (quote) {
            if (c == quote) quote = 0;
          } else if (c == '"' || c == '\'') {
            quote = c;
          } else if (c == '=') {
            ++attributes;
          } else if (c == '>') {
            ++i;
            break;
          }
        }
        if (attributes > kMaxAttributesPerElement)
          throw Error({file_, tagLine}, "<" + name + "> has " + std::to_string(attributes) +
                                            " attributes; a robot file's elements may have at most " +
                                            std::to_string(kMaxAttributesPerElement) + " (they use 3 at most)");
      }
    }
  }

  int integer(const tinyxml2::XMLElement* where, const std::string& value, const std::string& what) const {
    size_t used = 0;
    long long parsed = 0;
    try {
      parsed = std::stoll(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (value.empty() || used != value.size() || parsed < -1000000 || parsed > 1000000)
      throw error(where, what + " \"" + value + "\" is not a whole number");
    return static_cast<int>(parsed);
  }

  int rightAngle(const tinyxml2::XMLElement* parent, std::string_view tag) const {
    const auto* e = onlyChild(parent, tag);
    if (!e) throw error(parent, "<Orientation> has no <" + std::string(tag) + ">");
    const std::string value = text(e);
    const auto degrees = parseNumber(value);
    if (!degrees) throw error(e, "<" + std::string(tag) + "> \"" + value + "\" is not a number");
    const double quarter = *degrees / 90.0;
    if (quarter != std::round(quarter) || std::abs(quarter) > 1000)
      throw error(e, "<" + std::string(tag) + "> " + value + " is not a multiple of 90 degrees");
    return static_cast<int>(std::lround(quarter)) * 90;
  }

  RobotDraft::DraftModule readModule(const tinyxml2::XMLElement* m) {
    RobotDraft::DraftModule module;
    module.line = m->GetLineNum();
    const auto* joint = onlyChild(m, "Joint");
    if (!joint) throw error(m, "<Module> has no <Joint> index");
    module.index = integer(joint, text(joint), "<Joint>");

    if (const auto* orientation = onlyChild(m, "Orientation")) {
      module.orientation = Orientation{rightAngle(orientation, "Roll"), rightAngle(orientation, "Pitch"),
                                       rightAngle(orientation, "Yaw")};
      for (const auto* e = orientation->FirstChildElement(); e; e = e->NextSiblingElement())
        if (!sameName(e->Name(), "Roll") && !sameName(e->Name(), "Pitch") && !sameName(e->Name(), "Yaw"))
          warn(e, "ignoring unknown element <" + std::string(e->Name()) + "> in the <Orientation> of module " +
                      std::to_string(module.index) + " (a misspelt tag?)");
    }

    if (const auto* connections = onlyChild(m, "Connections"))
      for (const auto* c = connections->FirstChildElement(); c; c = c->NextSiblingElement())
        module.connections.push_back(readConnection(c));

    for (const auto* e = m->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (!sameName(tag, "Joint") && !sameName(tag, "Orientation") && !sameName(tag, "Connections"))
        warn(e,
             "ignoring unknown element <" + tag + "> in module " + std::to_string(module.index) + " (a misspelt tag?)");
    }
    return module;
  }

  RobotDraft::DraftConnection readConnection(const tinyxml2::XMLElement* c) const {
    RobotDraft::DraftConnection connection;
    connection.line = c->GetLineNum();
    const auto local = parseConnector(c->Name());
    if (!local) throw error(c, "<" + std::string(c->Name()) + "> is not a connector (use front, right, back or left)");
    connection.local = *local;
    const char* to = c->Attribute("connectedTo");
    if (!to) throw error(c, "<" + std::string(c->Name()) + "> has no connectedTo attribute");
    connection.module = integer(c, trimmed(to), "connectedTo");
    const char* remote = c->Attribute("connector");
    if (!remote) throw error(c, "<" + std::string(c->Name()) + "> has no connector attribute");
    const std::string remoteText = trimmed(remote);
    auto remoteConnector = parseConnector(remoteText);
    if (!remoteConnector && remoteText.size() == 1 && std::isdigit(static_cast<unsigned char>(remoteText[0])))
      remoteConnector = connectorFromCode(remoteText[0] - '0');  // the seed also wrote codes 0..3
    if (!remoteConnector)
      throw error(c, "connector=\"" + remoteText + "\" is not a connector (use front, right, back or left)");
    connection.remote = *remoteConnector;
    if (const char* rotation = c->Attribute("orientation"))
      connection.declaredRotation = integer(c, trimmed(rotation), "orientation");
    return connection;
  }

  std::string file_;
  std::filesystem::path baseDir_;
  Diagnostics notes_;
};

}  // namespace

LoadedRobot parseRobotXml(const std::string& xml, const std::string& fileName, const std::filesystem::path& baseDir) {
  return Reader(fileName, baseDir).read(xml);
}

LoadedRobot loadRobotFile(const std::filesystem::path& file) {
  return parseRobotXml(readTextFile(file), file.string(), file.parent_path());
}

}  // namespace hormodular
