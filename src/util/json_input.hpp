// SPDX-License-Identifier: GPL-3.0-or-later
// Reading JSON: one way for every JSON file (settings, servos, boards, run folders), so each error
// names the file and says what is wrong in our words, never a library's exception text alone.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace hormodular {

// `text` as JSON, or an Error naming `origin` (and the line where it can): not JSON, a number too
// big for a double, a key given twice in one object (JSON leaves that open; we never silently take
// one of them), a NUL byte (the parser would stop there and ignore the rest).
nlohmann::json parseJson(std::string_view text, const std::string& origin);

}  // namespace hormodular
