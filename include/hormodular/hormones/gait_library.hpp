// SPDX-License-Identifier: GPL-3.0-or-later
// The gait tables every module carries: one table per configuration plus the frequencies, read
// from a gait folder. A folder is keyed for one protocol:
//   thesis: T<configurationID>.txt (or the seed's multidof-7-tripod-gaittable.txt, …) and a
//           frequency table (docs/spec.md §4);
//   tree:   index.txt (signature, frequency, table file, robot name per line) and the tables it names.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/gait/tables.hpp"
#include "hormodular/hormones/protocols.hpp"

namespace hormodular {

struct GaitLibrary {
  using Configuration = FrequencyTable::Configuration;  // thesis: configuration ID; tree: signature

  Protocol protocol = Protocol::thesis();  // whose keys the tables hold
  std::map<Configuration, GaitTable> tables;
  FrequencyTable frequencies;
  std::map<Configuration, std::filesystem::path> tableSources;  // the file each table came from
  std::map<Configuration, std::string> robotNames;              // tree: the index's robot names
  std::filesystem::path frequencySource;                        // thesis: the frequency table read
  std::string gaitModel = kDefaultGaitModelName;                // what the tables are for (gait-model.txt)
  std::filesystem::path gaitModelSource;                        // the record it came from, if any

  // The parameters and frequency for a key of a configuration, if both are there.
  struct Entry {
    OscillatorParams params;
    double frequency = 0;
  };
  std::optional<Entry> find(Configuration configuration, GaitTable::Key key) const;
};

// Which configuration a thesis gait table file belongs to: T<configurationID>.txt, or the seed's
// names for the thesis robots (multidof-7-tripod-gaittable.txt, …; docs/spec.md §4).
std::optional<int> configurationOfTableFile(const std::string& fileName);
std::string seedTableFileName(int configurationId);  // "multidof-7-tripod-gaittable.txt"

inline constexpr const char* kTreeIndexFile = "index.txt";
// A gait folder's record of the gait model its tables are for: one line with the model's name
// ('#' comments allowed). A folder without it holds sinusoid tables.
inline constexpr const char* kGaitModelFile = "gait-model.txt";
// The model a folder records (sinusoid without a record). Throws Error naming file:line for a
// record that names no model of `models`.
std::string gaitFolderModel(const std::filesystem::path& folder, const GaitModelRegistry& models = gaitModels());
// Throws Error when `model` cannot run the library's tables: tables of another model than the
// sinusoid (whose A O Φ every model reads). `who` names the choice ("--gait-model sinusoid").
void checkGaitModelRuns(const GaitLibrary& gaits, const GaitModel& model, const std::string& who);
// The protocol a gait folder is keyed for, without reading its tables: a folder with an index.txt
// is keyed for the protocol its first line names ("# hormodular gait folder for the NAME
// protocol", tree when it names none), any other for the thesis. Throws Error for an index naming
// a protocol this program does not know.
Protocol gaitFolderProtocol(const std::filesystem::path& folder);

// One line of a tree gait folder's index.txt: "signature frequency_hz table robot".
struct TreeIndexLine {
  std::uint64_t signature = 0;
  double frequency = 0;  // Hz
  std::string table;     // a file name in the folder
  std::string robot;
  int line = 0;
};
// Throws Error naming file:line for a line that is not one, a signature listed twice, a frequency
// out of range, a table outside the folder, the index itself as a table, or one table named twice.
std::vector<TreeIndexLine> parseTreeIndex(const std::string& text, const std::string& fileName);
std::string formatTreeIndex(const std::vector<TreeIndexLine>& lines, const Protocol& protocol = Protocol::tree());

// Reads a gait folder. For a thesis folder the frequency table is the first of `frequencyTables`
// that exists (folder/frequencies.txt when the list is empty). Throws Error when the folder has no
// table, two files hold the same configuration, or no frequency table is found.
GaitLibrary readGaitLibrary(const std::filesystem::path& folder,
                            const std::vector<std::filesystem::path>& frequencyTables, Diagnostics* notes);

// Adds the configurations of `more` (read from `source`) to `into` (several --gaits folders).
// Throws Error when the protocols differ or both hold a configuration.
void mergeGaitLibrary(GaitLibrary& into, const GaitLibrary& more, const std::string& source);

// What a gait folder writer may replace: nothing there yet, or a file of that kind (it reads as a
// gait table, a frequency table or a tree index). Throws Error naming the file for a link (it
// could lead out of the folder), a folder, a device, or any other file (a user's notes).
enum class GaitFile { Table, TreeTable, FrequencyTable, TreeIndex, GaitModelRecord };
void checkGaitFileReplaceable(const std::filesystem::path& file, GaitFile kind);

// Adds (or replaces) one configuration in a tree gait folder: its table and its index line. The
// folder is created if needed; other configurations stay. Replaces only files that pass
// checkGaitFileReplaceable(). A folder recording another gait model than `model` is refused; a new
// folder for a model other than the sinusoid gets its gait-model.txt.
void writeTreeGait(const std::filesystem::path& folder, std::uint64_t signature, const std::string& robotName,
                   const GaitTable& table, double frequencyHz, const GaitModel& model = *defaultGaitModel(),
                   const Protocol& protocol = Protocol::tree());
// Before a writer adds `model`'s tables to `folder`: refuses a folder that records another model
// (or holds sinusoid tables, for another model), and writes the record for a new one.
void claimGaitFolderModel(const std::filesystem::path& folder, const GaitModel& model, bool folderHasTables);

// The file writeTreeGait() writes a configuration's table to: the one the index names, else
// <robot>.txt, else <robot>-<signature prefix>.txt when that name is taken.
std::filesystem::path treeTablePath(const std::filesystem::path& folder, std::uint64_t signature,
                                    const std::string& robotName);
// The two names treeTablePath() gives a new configuration's table: <robot>.txt, <robot>-<prefix>.txt.
std::vector<std::string> treeTableNames(std::uint64_t signature, const std::string& robotName);
// The table the folder's index.txt names for this signature, if it has an index that lists it.
std::optional<std::filesystem::path> indexedTreeTable(const std::filesystem::path& folder, std::uint64_t signature);

// 16 hex digits, as signatures are printed everywhere.
std::string signatureText(std::uint64_t signature);
std::optional<std::uint64_t> parseSignature(const std::string& text);

}  // namespace hormodular
