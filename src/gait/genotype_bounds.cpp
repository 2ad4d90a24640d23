// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/genotype_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {
void setRange(const std::string& text, double& low, double& high) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) throw Error("bounds: expected min:max, got \"" + text + "\"");
  auto number = [&](const std::string& s) {
    const auto v = parseNumber(s);
    if (!v) throw Error("bounds: \"" + s + "\" is not a number");
    return *v;
  };
  low = number(text.substr(0, colon));
  high = number(text.substr(colon + 1));
}
}  // namespace

namespace {
// The genes the gait models add ("K" of cpg), in the models' order.
bool isGaitModelGene(const std::string& name) {
  const auto& models = gaitModels();
  for (const auto& model : models.names())
    for (const auto& column : models.get(model)->extraColumns())
      if (column.name == name) return true;
  return false;
}
std::string gaitModelGenesText() {
  const auto& models = gaitModels();
  std::string text;
  for (const auto& model : models.names())
    for (const auto& column : models.get(model)->extraColumns())
      text += (text.empty() ? "" : ", ") + column.name + " of " + model;
  return text;
}
}  // namespace

GenotypeBounds GenotypeBounds::parse(const std::string& text, GenotypeBounds b) {
  std::istringstream in(text);
  std::string item;
  std::set<std::string> given;
  if (!text.empty() && text.back() == ',')
    throw Error("bounds: an empty entry in \"" + text + "\" (two commas, or one at an end)");
  while (std::getline(in, item, ',')) {
    if (item.empty()) throw Error("bounds: an empty entry in \"" + text + "\" (two commas, or one at an end)");
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw Error("bounds: expected KEY=min:max, got \"" + item + "\"");
    std::string key = item.substr(0, eq);
    for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    // A gene given twice would silently take its last range.
    if (!given.insert(key).second) throw Error("bounds: " + key + " is given twice in \"" + text + "\"; give it once");
    const std::string range = item.substr(eq + 1);
    if (key == "A")
      setRange(range, b.amplitudeMin, b.amplitudeMax);
    else if (key == "O")
      setRange(range, b.offsetMin, b.offsetMax);
    else if (key == "PHI")
      setRange(range, b.phaseMin, b.phaseMax);
    else if (key == "F")
      setRange(range, b.frequencyMin, b.frequencyMax);
    else if (isGaitModelGene(key)) {
      auto it = std::find_if(b.extra.begin(), b.extra.end(), [&](const Extra& e) { return e.name == key; });
      if (it == b.extra.end()) it = b.extra.insert(b.extra.end(), Extra{key, 0, 0});
      setRange(range, it->min, it->max);
      if (it->min > it->max)
        throw Error("bounds: " + key + " min " + formatNumber(it->min) + " is greater than max " +
                    formatNumber(it->max));
    } else {
      throw Error("bounds: unknown gene \"" + key +
                  "\" (use A, O, PHI, F, or a gait model's own: " + gaitModelGenesText() + ")");
    }
  }
  b.validate();
  return b;
}

std::string GenotypeBounds::toString() const {
  return "A=" + formatNumber(amplitudeMin) + ":" + formatNumber(amplitudeMax) + ",O=" + formatNumber(offsetMin) + ":" +
         formatNumber(offsetMax) + ",PHI=" + formatNumber(phaseMin) + ":" + formatNumber(phaseMax) +
         ",F=" + formatNumber(frequencyMin) + ":" + formatNumber(frequencyMax) + [this] {
           std::string more;
           for (const auto& e : extra) more += "," + e.name + "=" + formatNumber(e.min) + ":" + formatNumber(e.max);
           return more;
         }();
}

std::pair<double, double> GenotypeBounds::rangeOf(const GaitColumn& column) const {
  for (const auto& e : extra)
    if (e.name == column.name) {
      if (!std::isfinite(e.min) || !std::isfinite(e.max) || e.min < column.rule.low || e.max > column.rule.high)
        throw Error("bounds: " + e.name + " (" + column.description + ") must stay within [" +
                    formatNumber(column.rule.low) + ", " + formatNumber(column.rule.high) + "]");
      return {e.min, e.max};
    }
  return {column.rule.low, column.rule.high};
}

void GenotypeBounds::checkFits(const GaitModel& model) const {
  const auto columns = model.extraColumns();
  for (const auto& e : extra) {
    const auto column =
        std::find_if(columns.begin(), columns.end(), [&](const GaitColumn& c) { return c.name == e.name; });
    if (column == columns.end())
      throw Error("bounds: the " + model.name() + " gait model has no gene " + e.name +
                  (columns.empty() ? std::string(" (its genes are A, O, PHI and F)")
                                   : " (its own: " + gaitTableColumnsText(model).substr(11) + ")"));
    rangeOf(*column);
  }
}

void GenotypeBounds::validate() const {
  auto check = [](const char* gene, double low, double high, double lowest, double highest) {
    if (low > high)
      throw Error(std::string("bounds: ") + gene + " min " + formatNumber(low) + " is greater than max " +
                  formatNumber(high));
    if (low < lowest || high > highest)
      throw Error(std::string("bounds: ") + gene + " must stay within [" + formatNumber(lowest) + ", " +
                  formatNumber(highest) + "]");
  };
  check("A", amplitudeMin, amplitudeMax, 0, kJointLimitDeg);
  check("O", offsetMin, offsetMax, -kJointLimitDeg, kJointLimitDeg);
  check("PHI", phaseMin, phaseMax, 0, 360);
  check("F", frequencyMin, frequencyMax, 0, 10);
}

Genotype denormalizeGenotype(const Genotype& normalized, const GenotypeBounds& b, const std::string& where) {
  auto map = [&where](double v, double low, double high, const std::string& gene) {
    if (v < -1 || v > 1) throw Error({where, 0}, gene + ": normalised " + formatNumber(v) + " is outside [-1, 1]");
    return low + (v + 1) / 2 * (high - low);
  };
  Genotype g;
  for (size_t i = 0; i < normalized.modules.size(); ++i) {
    const auto& p = normalized.modules[i];
    const std::string module = "module " + std::to_string(i) + " ";
    g.modules.push_back({map(p.amplitude, b.amplitudeMin, b.amplitudeMax, module + "A"),
                         map(p.offset, b.offsetMin, b.offsetMax, module + "O"),
                         map(p.phase, b.phaseMin, b.phaseMax, module + "PHI")});
  }
  g.frequency = map(normalized.frequency, b.frequencyMin, b.frequencyMax, "F");
  return g;
}

}  // namespace hormodular
