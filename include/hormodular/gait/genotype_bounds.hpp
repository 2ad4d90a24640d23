// SPDX-License-Identifier: GPL-3.0-or-later
// The range of every gene of a genotype: what evolution searches and what the seed's normalised
// vectors map onto (docs/spec.md §7). Serialisable for checkpoints (Boost's archives call serialize()).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/genotype.hpp"

namespace hormodular {

// Bounds of each gene. Defaults from the thesis (docs/spec.md §7).
struct GenotypeBounds {
  double amplitudeMin = 0, amplitudeMax = 60;
  double offsetMin = -15, offsetMax = 15;
  double phaseMin = 0, phaseMax = 360;
  double frequencyMin = 0, frequencyMax = 1.5;
  // A gait model's own genes ("K=0:20"); a column not listed ranges over its documented range.
  struct Extra {
    std::string name;
    double min = 0, max = 0;
    bool operator==(const Extra&) const = default;
    template <class Archive>
    void serialize(Archive& ar, unsigned) {
      ar& name& min& max;
    }
  };
  std::vector<Extra> extra;

  // "A=0:80,O=-45:45,PHI=0:360,F=0:1.5,K=2:20" (any subset, in any order); throws Error when
  // malformed. Names other than A O PHI F are a gait model's genes (checked by rangeOf()).
  static GenotypeBounds parse(const std::string& text) { return parse(text, GenotypeBounds{}); }
  static GenotypeBounds parse(const std::string& text, GenotypeBounds base);
  std::string toString() const;
  void validate() const;
  bool operator==(const GenotypeBounds&) const = default;

  // The bounds of the model's column: the given ones, else its documented range. Throws Error for
  // a given gene the model does not have, or bounds outside the column's range.
  std::pair<double, double> rangeOf(const GaitColumn& column) const;
  void checkFits(const GaitModel& model) const;

  template <class Archive>
  void serialize(Archive& ar, unsigned version) {
    ar& amplitudeMin& amplitudeMax& offsetMin& offsetMax& phaseMin& phaseMax& frequencyMin& frequencyMax;
    if (version >= 1) ar& extra;
  }
};

// The seed's normalised vectors: every gene in [-1, 1] maps linearly onto its bounds.
Genotype denormalizeGenotype(const Genotype& normalized, const GenotypeBounds& bounds, const std::string& where = "");

}  // namespace hormodular
