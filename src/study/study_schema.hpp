// SPDX-License-Identifier: GPL-3.0-or-later
// The study database's file name and schema version (docs/studies.md), for the C++ and Python readers.
#pragma once

namespace hormodular::study {

// PRAGMA user_version of the schema this build writes and reads; a newer one is refused.
inline constexpr int kSchemaVersion = 1;
inline constexpr const char* kDatabaseFile = "study.sqlite";

}  // namespace hormodular::study
