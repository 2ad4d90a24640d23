// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hormodular {

// Where a problem was found. An empty file means "not tied to a file"; line 0 means "whole file".
struct SourceLocation {
  std::string file;
  int line = 0;
};

std::string formatLocated(const SourceLocation& where, const std::string& message);

// Every error the library raises: a message plus the place it refers to.
// what() is "<file>:<line>: <message>" (or just the message when there is no file).
class Error : public std::runtime_error {
 public:
  explicit Error(std::string message);
  Error(SourceLocation where, std::string message);

  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

// A note or warning the library found while loading something; the CLI decides how to show it.
struct Diagnostic {
  enum class Severity { Note, Warning };
  Severity severity = Severity::Note;
  SourceLocation where;
  std::string message;

  std::string format() const;
};

using Diagnostics = std::vector<Diagnostic>;

}  // namespace hormodular
