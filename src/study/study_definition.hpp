// SPDX-License-Identifier: GPL-3.0-or-later
// A study (docs/studies.md): a grid of evolution runs — robots × gait models × terrains, each cell
// run once per seed — read from a study file whose every key is checked.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hormodular/evolve/evolution.hpp"

namespace hormodular::study {

struct StudyRobot {
  std::filesystem::path file;  // as resolved against the study file's folder
  std::string given;           // as the study file names it
  std::string xml;             // its text when the study was read
  std::string name;            // the file's stem: the cell names' first part
  std::string bounds;          // its own gene bounds, or the study's
};

struct StudyCell {
  std::string name;  // ROBOT/GAIT_MODEL/TERRAIN: the folder under runs/ too
  std::size_t robot = 0;
  std::string gaitModel;
  std::string terrain;  // the spec as given
};

struct StudyDefinition {
  std::string name;
  std::filesystem::path file;
  std::vector<StudyRobot> robots;
  std::vector<std::string> gaitModels;
  std::vector<std::string> terrains;
  std::vector<unsigned> seeds;
  EvolutionConfig base;  // algorithm, population, generations, time, bounds, settings, protocol
  std::vector<StudyCell> cells;

  // The configuration of one replicate: the cell's robot bounds, gait model and terrain, the seed.
  EvolutionConfig configFor(const StudyCell& cell, unsigned seed) const;
  // Every run, in the order they run: cell by cell, seed by seed (index i is the database's run i + 1
  // and the MPI problem i).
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

// Reads and checks a study file: an Error naming the file and the key for anything unknown, missing
// or out of range, a robot that does not load, a gait model or terrain that does not exist, an empty
// or repeated seed list, two cells with one name.
StudyDefinition readStudyFile(const std::filesystem::path& file);

}  // namespace hormodular::study
