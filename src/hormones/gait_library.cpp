// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/gait_library.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <set>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {
constexpr const char* kIndexHeadline = "# hormodular gait folder for the ";
constexpr const char* kIndexHeadlineEnd = " protocol";

// The protocol an index's first line names; nullopt for an index without that line (tree).
std::optional<Protocol> protocolNamedByIndex(const std::string& text, const std::string& fileName) {
  const std::string first = text.substr(0, text.find('\n'));
  if (first.rfind(kIndexHeadline, 0) != 0) return std::nullopt;
  const std::string rest = first.substr(std::string(kIndexHeadline).size());
  const size_t end = rest.find(kIndexHeadlineEnd);
  if (end == std::string::npos) return std::nullopt;
  const std::string name = rest.substr(0, end);
  if (const auto protocol = findProtocol(name)) return protocol;
  throw Error({fileName, 1},
              "keyed for the " + name + " protocol, which this program does not know (" + protocolNamesText() + ")");
}
}  // namespace

std::string signatureText(std::uint64_t signature) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(signature));
  return text;
}

std::optional<std::uint64_t> parseSignature(const std::string& text) {
  if (text.size() != 16 || !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isxdigit(c); }))
    return std::nullopt;
  return std::stoull(text, nullptr, 16);
}

std::optional<GaitLibrary::Entry> GaitLibrary::find(Configuration configuration, GaitTable::Key key) const {
  const auto table = tables.find(configuration);
  if (table == tables.end()) return std::nullopt;
  const auto params = table->second.find(key);
  const auto frequency = frequencies.find(configuration);
  if (!params || !frequency) return std::nullopt;
  return Entry{*params, *frequency};
}

std::optional<int> configurationOfTableFile(const std::string& fileName) {
  if (fileName.size() >= 6 && fileName[0] == 'T' && fileName.ends_with(".txt")) {
    const std::string digits = fileName.substr(1, fileName.size() - 5);
    if (digits.size() <= 6 &&
        std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
      return std::stoi(digits);
  }
  for (int id : {protocol::kMultiDof11, protocol::kTripod, protocol::kQuad})
    if (fileName == seedTableFileName(id)) return id;
  return std::nullopt;
}

std::string seedTableFileName(int configurationId) {
  std::string name = protocol::configurationName(configurationId);
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name + "-gaittable.txt";
}

namespace {

// Whether something is at `path`; an Error naming it when the system cannot tell (a link loop, no
// permission), never std::filesystem's own exception.
bool existsAt(const std::filesystem::path& path) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (ec) throw Error({path.string(), 0}, "cannot look at it: " + ec.message());
  return exists;
}

// A gait folder holds regular files: a FIFO would block the reader, a device never end.
void requireRegularFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec) throw Error({path.string(), 0}, "cannot look at it: " + ec.message());
  switch (status.type()) {
    case std::filesystem::file_type::regular:
      return;
    case std::filesystem::file_type::directory:
      throw Error({path.string(), 0}, "is a folder, not a file");
    case std::filesystem::file_type::fifo:
      throw Error({path.string(), 0}, what + " must be a regular file, not a FIFO (reading it would block)");
    default:
      throw Error({path.string(), 0}, what + " must be a regular file, not a device or socket");
  }
}

}  // namespace

Protocol gaitFolderProtocol(const std::filesystem::path& folder) {
  const auto index = folder / kTreeIndexFile;
  if (!existsAt(index)) return Protocol::thesis();
  requireRegularFile(index, "a gait folder's index");
  return protocolNamedByIndex(readTextFile(index), index.string()).value_or(Protocol::tree());
}

std::vector<TreeIndexLine> parseTreeIndex(const std::string& text, const std::string& fileName) {
  // Its names reach JSON reports and file names: a byte that is not UTF-8 is refused here, at its line.
  checkUtf8(text, fileName, "an index.txt is UTF-8 text: robot and table names included");
  std::vector<TreeIndexLine> lines;
  std::set<std::uint64_t> seen;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string signature, frequency, table;
    fields >> signature >> frequency >> table;
    TreeIndexLine entry;
    entry.line = number;
    const auto parsed = parseSignature(signature);
    if (!parsed)
      throw Error({fileName, number}, "\"" + signature + "\" is not a configuration signature (16 hex digits)");
    entry.signature = *parsed;
    entry.frequency = readNumber(frequency, frequencyRule(), {fileName, number}, "frequency f");
    if (table.empty()) throw Error({fileName, number}, "no table file (signature frequency_hz table robot)");
    if (table.find('/') != std::string::npos || table == "." || table == "..")
      throw Error({fileName, number}, "the table \"" + table + "\" must be a file name in this folder");
    if (table == kTreeIndexFile)
      throw Error({fileName, number}, std::string("the table cannot be the index ") + kTreeIndexFile + " itself");
    for (const auto& earlier : lines)
      if (earlier.table == table)
        throw Error({fileName, number}, "the table " + table + " is also the table of line " +
                                            std::to_string(earlier.line) + ": every configuration has its own");
    entry.table = table;
    std::getline(fields, entry.robot);
    const char* const space = " \t\r\v\f";  // what >> skips, so that the name writes back as it reads
    const size_t nameStart = entry.robot.find_first_not_of(space);
    entry.robot = nameStart == std::string::npos
                      ? ""
                      : entry.robot.substr(nameStart, entry.robot.find_last_not_of(space) - nameStart + 1);
    if (!seen.insert(entry.signature).second)
      throw Error({fileName, number}, "signature " + signature + " is listed twice");
    lines.push_back(entry);
  }
  return lines;
}

std::string formatTreeIndex(const std::vector<TreeIndexLine>& lines, const Protocol& protocol) {
  std::ostringstream out;
  out << kIndexHeadline << protocol.name() << kIndexHeadlineEnd << ": one configuration per line\n"
      << "# signature       frequency_hz           table                          robot\n";
  auto padded = [](std::string text, size_t width) {  // never cut: a long table name stays whole
    if (text.size() < width) text.append(width - text.size(), ' ');
    return text;
  };
  for (const auto& l : lines) {
    std::string text = signatureText(l.signature) + "  " + padded(formatNumber(l.frequency), 22) + " " +
                       padded(l.table, 30) + " " + l.robot;
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << "\n";
  }
  return out.str();
}

namespace {

GaitLibrary readTreeLibrary(const std::filesystem::path& folder, Diagnostics* notes, const GaitModel& model) {
  GaitLibrary library;
  library.protocol = gaitFolderProtocol(folder);
  const auto indexFile = folder / kTreeIndexFile;
  requireRegularFile(indexFile, "a gait folder's index");
  for (const auto& entry : parseTreeIndex(readTextFile(indexFile), indexFile.string())) {
    const auto file = folder / entry.table;
    if (!existsAt(file))
      throw Error({indexFile.string(), entry.line},
                  "the table " + entry.table + " does not exist in " + folder.string());
    requireRegularFile(file, "a gait table");
    library.tables[entry.signature] = readGaitTable(file, notes, KeySpace::Tree, model);
    library.tableSources[entry.signature] = file;
    library.frequencies.set(entry.signature, entry.frequency);
    library.robotNames[entry.signature] = entry.robot;
  }
  if (library.tables.empty()) throw Error({indexFile.string(), 0}, "the index lists no configuration");
  library.frequencySource = indexFile;
  return library;
}

GaitLibrary readThesisLibrary(const std::filesystem::path& folder,
                              const std::vector<std::filesystem::path>& frequencyTables, Diagnostics* notes,
                              const GaitModel& model) {
  GaitLibrary library;
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(folder, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec))
    files.push_back(it->path());
  if (ec) throw Error({folder.string(), 0}, "cannot list the gait table folder: " + ec.message());
  std::sort(files.begin(),
            files.end());  // directory order is not defined; reading order decides which file is named
  for (const auto& file : files) {
    const auto id = configurationOfTableFile(file.filename().string());
    if (!id) continue;
    if (!std::filesystem::is_regular_file(file, ec)) {
      if (ec && ec != std::errc::no_such_file_or_directory)
        throw Error({file.string(), 0}, "cannot look at this gait table: " + ec.message());
      continue;
    }
    const auto configuration = static_cast<GaitLibrary::Configuration>(*id);
    if (const auto other = library.tableSources.find(configuration); other != library.tableSources.end())
      throw Error({file.string(), 0}, "a second gait table for configuration " + std::to_string(*id) + " (" +
                                          protocol::configurationName(*id) + "; the first is " +
                                          other->second.filename().string() + "): keep one");
    library.tableSources[configuration] = file;
    library.tables[configuration] = readGaitTable(file, notes, KeySpace::Thesis, model);
  }
  if (library.tables.empty())
    throw Error({folder.string(), 0}, "no gait tables here (expected T<configurationID>.txt, e.g. T1.txt, the seed's " +
                                          seedTableFileName(protocol::kTripod) + ", or a tree-protocol " +
                                          kTreeIndexFile + ")");
  const std::vector<std::filesystem::path> candidates =
      frequencyTables.empty() ? std::vector{frequencyTablePath(folder)} : frequencyTables;
  // The first that exists is read: a folder there is an error that names it, not a reason to look
  // on.
  const auto found = std::find_if(candidates.begin(), candidates.end(), [](const auto& p) {
    std::error_code ec;
    return std::filesystem::exists(p, ec);
  });
  if (found == candidates.end()) {
    std::string tried;
    for (const auto& p : candidates) tried += (tried.empty() ? "" : ", ") + p.string();
    throw Error({folder.string(), 0}, "no frequency table (looked for " + tried + ")");
  }
  requireRegularFile(*found, "a frequency table");
  library.frequencies = readFrequencyTable(*found);
  library.frequencySource = *found;
  if (found != candidates.begin() && notes) {
    Diagnostic note;
    note.where = SourceLocation{folder.string(), 0};
    note.message = "no " + candidates.front().filename().string() + " here: the frequencies come from " +
                   found->string() + " (the robot file's <frequencyTable>)";
    notes->push_back(std::move(note));
  }
  return library;
}

// "MultiDof-11-2" -> "multidof-11-2"; other characters become '-'.
std::string fileStem(const std::string& robotName) {
  std::string stem;
  for (unsigned char c : robotName) stem += std::isalnum(c) ? static_cast<char>(std::tolower(c)) : '-';
  return stem.empty() ? "robot" : stem;
}

}  // namespace

GaitLibrary readGaitLibrary(const std::filesystem::path& folder,
                            const std::vector<std::filesystem::path>& frequencyTables, Diagnostics* notes) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw Error({folder.string(), 0}, ec && ec != std::errc::no_such_file_or_directory
                                          ? "cannot open the gait table folder: " + ec.message()
                                          : "the gait table folder does not exist");
  const auto& models = gaitModels();
  const GaitModelPtr model = models.get(gaitFolderModel(folder, models));
  GaitLibrary library = gaitFolderProtocol(folder).usesIndex()
                            ? readTreeLibrary(folder, notes, *model)
                            : readThesisLibrary(folder, frequencyTables, notes, *model);
  library.gaitModel = model->name();
  if (existsAt(folder / kGaitModelFile)) library.gaitModelSource = folder / kGaitModelFile;
  return library;
}

std::string gaitFolderModel(const std::filesystem::path& folder, const GaitModelRegistry& models) {
  const auto record = folder / kGaitModelFile;
  if (!existsAt(record)) return kDefaultGaitModelName;
  requireRegularFile(record, "a gait folder's gait-model record");
  std::istringstream in(readTextFile(record));
  std::string line, name;
  int lineNumber = 0, nameLine = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    std::istringstream words(line);
    std::string word;
    if (!(words >> word) || word[0] == '#') continue;
    std::string more;
    if (!name.empty() || (words >> more && more[0] != '#'))
      throw Error({record.string(), lineNumber},
                  "expected one line naming the gait model (" + models.namesText() + ")");
    name = word;
    nameLine = lineNumber;
  }
  if (name.empty())
    throw Error({record.string(), 0}, "names no gait model (expected one line: " + models.namesText() + ")");
  if (!models.contains(name))
    throw Error({record.string(), nameLine},
                "\"" + name + "\" is not a gait model (known: " + models.namesText() + ")");
  return name;
}

void checkGaitModelRuns(const GaitLibrary& gaits, const GaitModel& model, const std::string& who) {
  if (gaits.gaitModel == model.name() || gaits.gaitModel == kDefaultGaitModelName) return;
  const std::string where =
      gaits.gaitModelSource.empty() ? std::string("the gait folder") : gaits.gaitModelSource.string();
  throw Error({where, 0}, "the gait tables are for the " + gaits.gaitModel + " gait model (it has columns " +
                              gaitTableColumnsText(*gaitModels().get(gaits.gaitModel)) + "); " + who +
                              " cannot run them: leave --gait-model out, or give --gait-model " + gaits.gaitModel);
}

void claimGaitFolderModel(const std::filesystem::path& folder, const GaitModel& model, bool folderHasTables) {
  const std::string recorded = gaitFolderModel(folder);
  if (recorded == model.name()) return;
  const auto record = folder / kGaitModelFile;
  if (existsAt(record) || folderHasTables)
    throw Error({existsAt(record) ? record.string() : folder.string(), 0},
                "this gait folder holds " + recorded + " gait tables; " + model.name() +
                    " tables go into a folder of their own (another --out or --gaits folder)");
  checkGaitFileReplaceable(record, GaitFile::GaitModelRecord);
  std::filesystem::create_directories(folder);
  writeFileAtomically(record, "# hormodular gait folder: the gait model its tables are for\n" + model.name() + "\n");
}

void mergeGaitLibrary(GaitLibrary& into, const GaitLibrary& more, const std::string& source) {
  if (into.protocol != more.protocol)
    throw Error({source, 0}, "this gait folder is keyed for the " + protocolName(more.protocol) +
                                 " protocol, the one before it for the " + protocolName(into.protocol) + " protocol");
  if (into.gaitModel != more.gaitModel)
    throw Error({source, 0}, "this gait folder holds " + more.gaitModel + " gait tables, the one before it " +
                                 into.gaitModel + " tables: one run drives one gait model");
  for (const auto& [configuration, table] : more.tables) {
    if (into.tables.count(configuration))
      throw Error({source, 0},
                  "configuration " +
                      (more.protocol.usesIndex() ? signatureText(configuration) : std::to_string(configuration)) +
                      " is also in an earlier gait folder: give it once");
    into.tables.emplace(configuration, table);
    if (const auto f = more.frequencies.find(configuration)) into.frequencies.set(configuration, *f);
    if (const auto file = more.tableSources.find(configuration); file != more.tableSources.end())
      into.tableSources.emplace(configuration, file->second);
    if (const auto name = more.robotNames.find(configuration); name != more.robotNames.end())
      into.robotNames.emplace(configuration, name->second);
  }
}

std::vector<std::string> treeTableNames(std::uint64_t signature, const std::string& robotName) {
  // One file per configuration, named after the robot; the signature tells two shapes of one name
  // apart.
  return {fileStem(robotName) + ".txt", fileStem(robotName) + "-" + signatureText(signature).substr(0, 8) + ".txt"};
}

std::optional<std::filesystem::path> indexedTreeTable(const std::filesystem::path& folder, std::uint64_t signature) {
  const auto indexFile = folder / kTreeIndexFile;
  if (!existsAt(indexFile)) return std::nullopt;
  for (const auto& l : parseTreeIndex(readTextFile(indexFile), indexFile.string()))
    if (l.signature == signature) return folder / l.table;
  return std::nullopt;
}

std::filesystem::path treeTablePath(const std::filesystem::path& folder, std::uint64_t signature,
                                    const std::string& robotName) {
  if (const auto indexed = indexedTreeTable(folder, signature)) return *indexed;
  const auto indexFile = folder / kTreeIndexFile;
  std::vector<TreeIndexLine> lines;
  if (existsAt(indexFile)) lines = parseTreeIndex(readTextFile(indexFile), indexFile.string());
  const auto names = treeTableNames(signature, robotName);
  const bool taken =
      std::any_of(lines.begin(), lines.end(), [&](const TreeIndexLine& l) { return l.table == names[0]; });
  if (taken || existsAt(folder / names[0])) return folder / names[1];
  return folder / names[0];
}

void checkGaitFileReplaceable(const std::filesystem::path& file, GaitFile kind) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(file, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found) return;
  const std::string refusal =
      ": hormodular replaces only the gait files it wrote; move it away or write into "
      "another folder";
  if (status.type() == std::filesystem::file_type::symlink)
    throw Error({file.string(), 0},
                "is a link, which could lead out of the gait folder; hormodular never writes "
                "through a link there: remove it or write into another folder");
  if (status.type() != std::filesystem::file_type::regular)
    throw Error({file.string(), 0}, "is not a regular file" + refusal);
  try {
    Diagnostics ignored;
    const auto folderModel = [&] { return gaitModels().get(gaitFolderModel(file.parent_path())); };
    switch (kind) {
      case GaitFile::Table:
        readGaitTable(file, &ignored, KeySpace::Thesis, *folderModel());
        break;
      case GaitFile::TreeTable:
        readGaitTable(file, &ignored, KeySpace::Tree, *folderModel());
        break;
      case GaitFile::GaitModelRecord:
        gaitFolderModel(file.parent_path());
        break;
      case GaitFile::FrequencyTable:
        readFrequencyTable(file);
        break;
      case GaitFile::TreeIndex:
        parseTreeIndex(readTextFile(file), file.string());
        break;
    }
  } catch (const Error& e) {
    const char* what = kind == GaitFile::FrequencyTable    ? "a frequency table"
                       : kind == GaitFile::TreeIndex       ? "a tree gait index"
                       : kind == GaitFile::GaitModelRecord ? "a gait-model record"
                                                           : "a gait table";
    throw Error({file.string(), 0}, std::string("is not ") + what + " (" + e.what() + ")" + refusal);
  }
}

void writeTreeGait(const std::filesystem::path& folder, std::uint64_t signature, const std::string& robotName,
                   const GaitTable& table, double frequencyHz, const GaitModel& model, const Protocol& protocol) {
  const auto indexFile = folder / kTreeIndexFile;
  checkGaitFileReplaceable(indexFile, GaitFile::TreeIndex);
  claimGaitFolderModel(folder, model, existsAt(indexFile));
  std::filesystem::create_directories(folder);
  const auto tableFile = treeTablePath(folder, signature, robotName);
  checkGaitFileReplaceable(tableFile, GaitFile::TreeTable);
  std::vector<TreeIndexLine> lines;
  if (existsAt(indexFile)) lines = parseTreeIndex(readTextFile(indexFile), indexFile.string());
  auto existing =
      std::find_if(lines.begin(), lines.end(), [&](const TreeIndexLine& l) { return l.signature == signature; });
  if (existing == lines.end()) {
    lines.push_back({signature, 0, tableFile.filename().string(), "", 0});
    existing = std::prev(lines.end());
  }
  existing->frequency = frequencyHz;
  existing->robot = robotName;
  writeGaitTable(table, tableFile, model);
  writeFileAtomically(indexFile, formatTreeIndex(lines, protocol));
}

}  // namespace hormodular
