// SPDX-License-Identifier: GPL-3.0-or-later
// One form for every named thing a user can choose (docs/architecture.md "Registries"): gait
// models, terrain kinds, fitness measures, evolution algorithms and protocols are each a class with
// a name() and a one-line help(), registered once in a Registry of that kind. The CLI's help, the
// Python docstrings and the "not a … (known: …)" errors all read the registry, so a kind added by
// a test, a user's program or a plugin (hormodular/plugins.hpp) reaches every face.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

// "a, b or c"
std::string namesInWords(const std::vector<std::string>& names);
// "a gait model", "an evolution algorithm"
std::string withArticle(const std::string& what);
// Refuses a name a user could not type as one word of a command line.
void requireRegistrableName(const std::string& name, const std::string& what);

// A number of a spec such as "slope:DEG[:AZIMUTH_DEG]" or "direction:DEG" (a kind's name, then
// its numbers after colons).
struct SpecParameter {
  std::string name;                    // in errors: "the slope is missing"
  NumberRule rule;                     // its range
  std::optional<double> defaultValue;  // nullopt: it must be given
  bool alwaysWritten = false;          // written in the spec even at its default (a seed)
};
// The fields after a spec's name as the parameters' numbers (defaults filled in); throws Error
// naming `what`: ""slope:x" is not of the form slope:DEG[:AZIMUTH_DEG]", "the slope nan is …".
std::vector<double> parseSpecNumbers(const std::vector<std::string>& fields,
                                     const std::vector<SpecParameter>& parameters, const std::string& spec,
                                     const std::string& form, const std::string& what);
// The numbers ":"-joined, trailing defaults left out.
std::string specNumbersText(const std::vector<double>& numbers, const std::vector<SpecParameter>& parameters);
// "a:b:c" → {"a", "b", "c"} ("a:" → {"a", ""}).
std::vector<std::string> splitSpec(const std::string& text, char separator = ':');

// The entries of one kind by name. Entries are shared and immutable; registering is thread-safe and
// refuses an empty name, a name with blanks or colons, and a name given twice.
template <class Entry>
class Registry {
 public:
  using Pointer = std::shared_ptr<const Entry>;
  // `what`: the kind in words ("gait model"); `check`: the entry's own checks (e.g. that its help
  // example parses), run before it is added.
  explicit Registry(std::string what, std::function<void(const Entry&)> check = {})
      : what_(std::move(what)), check_(std::move(check)) {}
  // With the built-in entries, added (and checked) as any other.
  Registry(std::string what, const std::vector<Pointer>& builtIn, std::function<void(const Entry&)> check = {})
      : Registry(std::move(what), std::move(check)) {
    for (const auto& entry : builtIn) add(entry);
  }

  void add(Pointer entry) {
    if (!entry) throw Error("registering " + withArticle(what_) + ": the entry is null");
    const std::string name = entry->name();
    requireRegistrableName(name, what_);
    if (entry->help().empty()) throw Error("registering the " + what_ + " \"" + name + "\": it has no help text");
    if (check_) check_(*entry);
    const std::lock_guard lock(mutex_);
    if (entries_.count(name) != 0)
      throw Error("registering the " + what_ + " \"" + name + "\": " + withArticle(what_) +
                  " of that name is registered already");
    entries_.emplace(name, std::move(entry));
  }
  Pointer find(const std::string& name) const {
    const std::lock_guard lock(mutex_);
    const auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : it->second;
  }
  // Throws Error: "`context`: "name" is not a gait model (known: a, b or c)".
  Pointer get(const std::string& name, const std::string& context = {}) const {
    if (auto entry = find(name)) return entry;
    throw Error((context.empty() ? "" : context + ": ") + "\"" + name + "\" is not " + withArticle(what_) +
                " (known: " + namesText() + ")");
  }
  bool contains(const std::string& name) const { return find(name) != nullptr; }
  std::vector<std::string> names() const {
    const std::lock_guard lock(mutex_);
    std::vector<std::string> names;
    for (const auto& [name, entry] : entries_) names.push_back(name);
    return names;
  }
  std::vector<Pointer> entries() const {
    const std::lock_guard lock(mutex_);
    std::vector<Pointer> all;
    for (const auto& [name, entry] : entries_) all.push_back(entry);
    return all;
  }
  std::string namesText() const { return namesInWords(names()); }
  // One line per entry, "  name  help", for --help texts and docstrings.
  std::string helpText(const std::string& indent = "  ") const {
    std::string text;
    for (const auto& entry : entries()) text += indent + entry->name() + ": " + entry->help() + "\n";
    return text;
  }
  const std::string& what() const { return what_; }

 private:
  std::string what_;
  std::function<void(const Entry&)> check_;
  mutable std::mutex mutex_;
  std::map<std::string, Pointer> entries_;
};

}  // namespace hormodular
