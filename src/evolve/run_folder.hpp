// SPDX-License-Identifier: GPL-3.0-or-later
// An evolution run's folder (docs/spec.md §7): what it holds, run.json both ways, the binary
// checkpoint, and the checks that keep a new run from writing over files it did not make and a
// resumed one from mixing two runs.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <pagmo/algorithm.hpp>
#include <pagmo/population.hpp>
#include <string>
#include <vector>

#include "hormodular/evolve/evolution.hpp"
#include "hormodular/hormones/keyed_gait.hpp"

namespace hormodular {

inline constexpr const char* kRunFile = "run.json";
inline constexpr const char* kCheckpointFile = "checkpoint.bin";

nlohmann::json configToJson(const EvolutionConfig& config, const RobotDescription& robot);
// run.json and settings.json of `folder`, checked; an Error naming the file and key otherwise.
EvolutionConfig readRunConfig(const std::filesystem::path& folder);
// What identifies a robot for "made for another robot": its modules' orientations and local IDs.
std::string robotFingerprint(const RobotDescription& robot);

// Every file the run in `folder` wrote there, and only those: what --force may remove.
std::vector<std::filesystem::path> runOutputs(const std::filesystem::path& folder);
// Throws Error, before anything is written or removed, when a gait file a new run keyed like
// `keyed` will write into `folder` (once `removed` are gone) is a file no earlier run wrote, or when
// a file left there would be read as one of the run's gaits.
void checkGaitFilesFree(const KeyedGait& keyed, const std::filesystem::path& folder,
                        const std::vector<std::filesystem::path>& removed);
// Removes the temporary files (.NAME.part-PID-N…, OutputFile's) a killed process left beside the
// files `names` of `folder`. Only for a folder this process has locked: nobody else writes there.
void removeStaleTemporaries(const std::filesystem::path& folder, const std::vector<std::string>& names);
// The names of every file a run keyed like `keyed` writes into its folder.
std::vector<std::string> runFileNames(const KeyedGait& keyed);
// What a run killed before its first checkpoint left in `folder` (run.json, robot.xml, a log, gait
// tables, half-written temporaries of them): removed, so that the run can start again there. Any
// other file is an Error naming it, before anything is removed. Only for a folder this process has
// locked.
void removeUnfinishedRunStart(const std::filesystem::path& folder, const KeyedGait& keyed);
// Folders create_directories() is about to make for `folder`, the innermost first.
std::vector<std::filesystem::path> missingFolders(const std::filesystem::path& folder);

// The checkpoint: the generation, the wall time so far, the log, the algorithm and the population,
// written atomically with a checksum after every generation.
struct Checkpoint {
  unsigned generation = 0;
  double elapsed = 0;
  std::vector<GenerationRecord> log;
  pagmo::algorithm algorithm;
  pagmo::population population;
};
void writeCheckpoint(const std::filesystem::path& folder, const Checkpoint& checkpoint);
// A checkpoint file's frame (evolve's and evolve-rule's): a text line "MAGIC SIZE CHECKSUM" (FNV-1a
// of the payload), then the payload; written atomically.
void writeFramedFile(const std::filesystem::path& file, const std::string& magic, const std::string& payload);
// The payload of a framed file and, in *magic, which of `magics` it has; an Error naming the file
// for another magic ("not `what`") or a torn or corrupt payload.
std::string readFramedFile(const std::filesystem::path& file, const std::vector<std::string>& magics,
                           const std::string& what, std::string* magic = nullptr);
// An Error naming the file for a missing, torn, corrupt or foreign checkpoint.
Checkpoint readCheckpoint(const std::filesystem::path& folder);
// run.json, robot.xml, settings.json and the checkpoint must describe the same run: an edited or
// mixed-up folder is refused rather than continued with mixed data.
void checkCheckpointMatches(const EvolutionConfig& config, const pagmo::population& population,
                            const pagmo::algorithm& algorithm, unsigned generation, const std::filesystem::path& folder,
                            const std::string& robotXml, const RobotDescription& robot);

}  // namespace hormodular
