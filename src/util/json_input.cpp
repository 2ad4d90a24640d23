// SPDX-License-Identifier: GPL-3.0-or-later
#include "util/json_input.hpp"

#include <algorithm>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {

using nlohmann::json;

int lineAt(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

// nlohmann's "[json.exception.parse_error.101] parse error at line 2, column 3: syntax error while
// parsing object - unexpected '}'; expected string literal" → "at column 3: unexpected '}'; …".
std::string parseProblem(const std::string& what) {
  std::string detail = what;
  std::string column;
  if (const size_t at = detail.find(", column "); at != std::string::npos) {
    const size_t end = detail.find(": ", at);
    column = detail.substr(at + 9, end == std::string::npos ? std::string::npos : end - at - 9);
    detail = end == std::string::npos ? "" : detail.substr(end + 2);
  } else if (const size_t bracket = detail.find("] "); bracket != std::string::npos) {
    detail = detail.substr(bracket + 2);
  }
  if (detail.starts_with("syntax error while parsing ")) {
    const size_t dash = detail.find(" - ");
    if (dash != std::string::npos) detail = detail.substr(dash + 3);
  }
  return (column.empty() ? "" : "at column " + column + ": ") + detail;
}

// The keys of every object being read, innermost last: a key given twice in one of them is an error.
class DuplicateKeys {
 public:
  explicit DuplicateKeys(const std::string& origin) : origin_(origin) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        objects_.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!objects_.empty()) objects_.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!objects_.empty() && !objects_.back().insert(key).second)
          throw Error({origin_, 0}, "the key \"" + key + "\" is given twice in one object (which one is meant?)");
        break;
      }
      default:
        break;
    }
    return true;
  }

 private:
  const std::string& origin_;
  std::vector<std::set<std::string>> objects_;
};

}  // namespace

json parseJson(std::string_view text, const std::string& origin) {
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw Error({origin, lineAt(text, nul)}, "holds a NUL byte: not JSON text");
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw Error({origin, 0}, "is empty: expected JSON text");
  try {
    DuplicateKeys keys(origin);
    return json::parse(text.begin(), text.end(), std::ref(keys));
  } catch (const json::parse_error& e) {
    // e.byte counts from 1 and points at the last byte read.
    throw Error({origin, lineAt(text, e.byte == 0 ? 0 : e.byte - 1)}, "not valid JSON: " + parseProblem(e.what()));
  } catch (const json::out_of_range& e) {  // a number too big for a double: "number overflow parsing '1e999'"
    const std::string what = e.what();
    const size_t open = what.find('\'');
    const size_t close = what.rfind('\'');
    const std::string number = open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "";
    const size_t at = number.empty() ? std::string_view::npos : text.find(number);
    throw Error(
        {origin, at == std::string_view::npos ? 0 : lineAt(text, at)},
        "not valid JSON: number overflow: " + (number.empty() ? "a number" : number) + " is too large for a double");
  } catch (const json::exception& e) {
    throw Error({origin, 0}, "not valid JSON: " + parseProblem(e.what()));
  }
}

}  // namespace hormodular
