// SPDX-License-Identifier: GPL-3.0-or-later
// A genotype: the oscillator parameters of every module, by module index, plus the shared
// frequency (docs/spec.md §7). The file has one "A O Φ" line per module, then one line with f.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/oscillator.hpp"

namespace hormodular {

struct Genotype {
  std::vector<OscillatorParams> modules;
  double frequency = 0;  // Hz
  bool operator==(const Genotype&) const = default;
};

// Throws Error (file:line) on a malformed genotype or one whose module count differs from
// `expectedModules` (when >= 0). Rows with |O| + A > 90 add a warning to notes.
// `checkRanges = false` reads raw numbers (the seed's normalised genotypes, genes in [-1, 1]).
// `frequency`, when given, replaces the file's frequency row, and the file may have none (the
// seed's open-loop gait files: one "A O Phi" row per module, the frequency on the command line).
// A row holds A O Phi and then the gait model's own columns (cpg: "A O Phi K").
Genotype parseGenotype(const std::string& text, const std::string& fileName, int expectedModules, Diagnostics* notes,
                       bool checkRanges = true, std::optional<double> frequency = std::nullopt,
                       const GaitModel& model = *defaultGaitModel());
Genotype readGenotype(const std::filesystem::path& file, int expectedModules, Diagnostics* notes,
                      bool checkRanges = true, std::optional<double> frequency = std::nullopt,
                      const GaitModel& model = *defaultGaitModel());
// A genotype written as one vector of 3·modules + 1 numbers (A O Phi per module, then f) on one line
// or many, separated by spaces, commas, semicolons or newlines — as the thesis printed its
// normalised vectors ("v = [ 0.434181, 0.845216, … ];"). No range checks: the genes are raw.
Genotype parseGeneVector(const std::string& text, const std::string& fileName, int modules);
// A genotype from 3·modules + 1 numbers (A O Phi per module, then f), with a genotype file's checks;
// errors name `where` and the module.
// With a gait model of more columns, (3 + its columns)·modules + 1 numbers.
Genotype genotypeFromGenes(const std::vector<double>& genes, int modules, const std::string& where,
                           const GaitModel& model = *defaultGaitModel());
std::string formatGenotype(const Genotype& genotype);
void writeGenotype(const Genotype& genotype, const std::filesystem::path& file);

}  // namespace hormodular
