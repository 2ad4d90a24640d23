// SPDX-License-Identifier: GPL-3.0-or-later
// A study (docs/studies.md): a grid of evolution runs — robots × gait models × terrains, and body
// evolutions, each cell run once per seed — read from a study file whose every key is checked.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bodies/body_evolution.hpp"
#include "hormodular/evolve/evolution.hpp"

namespace hormodular::study {

struct StudyRobot {
  std::filesystem::path file;  // as resolved against the study file's folder
  std::string given;           // as the study file names it
  std::string xml;             // its text when the study was read
  std::string name;            // the file's stem: the cell names' first part
  std::string bounds;          // its own gene bounds, or the study's
};

// A file a study's runs read (a robot, a heightmap, a settings file), by its content when the study
// was read: a resumed study whose inputs changed is refused, naming the file.
struct StudyInput {
  std::string key;             // the study file's key naming it: "robots[0]", "terrains[1]", "options.settings"
  std::string given;           // as the study file names it
  std::filesystem::path file;  // resolved against the study file's folder
  std::string contentHash;     // FNV-1a of its bytes
};

// A body cell (the study file's "bodies"): each seed one `evolve-body` run of these options.
struct StudyBodyCell {
  std::string name;                    // as given, a folder name: the cell is bodies/NAME
  bodies::BodyEvolutionConfig config;  // the seed aside: each run's is the study's
};

struct StudyCell {
  std::string name;  // ROBOT/GAIT_MODEL/TERRAIN, or bodies/NAME: the folder under runs/ too
  std::size_t robot = 0;
  std::string gaitModel;
  std::string terrain;                // the spec as given ("flat" for a body cell)
  std::optional<std::size_t> bodies;  // a body cell: its index in StudyDefinition::bodyCells
};

struct StudyDefinition {
  std::string name;
  std::filesystem::path file;
  std::vector<StudyRobot> robots;
  std::vector<std::string> gaitModels;
  std::vector<std::string> terrains;
  std::vector<unsigned> seeds;
  EvolutionConfig base;  // algorithm, population, generations, time, bounds, settings, protocol
  std::vector<StudyBodyCell> bodyCells;
  std::vector<StudyCell> cells;  // the robots' cells, then the body cells
  std::vector<StudyInput> inputs;

  // The configuration of one replicate: the cell's robot bounds, gait model and terrain, the seed.
  EvolutionConfig configFor(const StudyCell& cell, unsigned seed) const;
  // A body cell's run of `seed`.
  bodies::BodyEvolutionConfig bodyConfigFor(const StudyCell& cell, unsigned seed) const;
  // Every run, in the order they run: cell by cell, seed by seed (index i is the database's run i + 1
  // and the MPI problem i; the body cells' runs come last and are no MPI problem).
  struct Run {
    std::size_t cell = 0;
    unsigned seed = 0;
  };
  std::vector<Run> runs() const;
  // The problem run `index` evolves (what an MPI worker evaluates for it).
  GaitProblem problemOfRun(std::size_t index) const;
  // Everything that decides the study's results, as canonical JSON text (the robots by their
  // content): two definitions with the same fingerprint give the same runs.
  std::string fingerprint() const;
};

// At most this many seeds, robots, terrains and runs in one study: a list longer than that is a
// mistake, refused before any work.
inline constexpr std::size_t kMaxSeeds = 10000, kMaxRobots = 1000, kMaxTerrains = 1000, kMaxBodyCells = 1000,
                             kMaxRuns = 100000;

// The part of a cell name, and of its folder, that a robot file's stem or a terrain spec gives:
// letters, digits, `.`, `-` and `_`, every other character a `-`, and a leading `.` a `-` (so that
// no name is `.`, `..` or hidden, and none reaches outside the study folder's runs/).
std::string folderNameOf(const std::string& text);

// Reads and checks a study file: an Error naming the file and the key for anything unknown, missing
// or out of range, a robot that does not load, a gait model or terrain that does not exist, an empty
// or repeated seed list, two cells with one name, a body cell's option out of range (named as
// "bodies[I].KEY"). Every key is checked (cheaply: no file is read)
// before the robots, heightmaps and settings it names are read.
StudyDefinition readStudyFile(const std::filesystem::path& file);

}  // namespace hormodular::study
