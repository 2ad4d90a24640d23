// SPDX-License-Identifier: GPL-3.0-or-later
// The kill -9 tests' hook (tests/study/study_kill_test.cpp): with HORMODULAR_TEST_KILL_AT=N in the
// environment, the process kills itself (SIGKILL) at the Nth step where a kill could leave a file or
// a database half made: a file written beside its place, then in its place (OutputFile); a
// transaction about to commit, then committed (the study database). Without the variable it does
// nothing.
#pragma once

namespace hormodular {

void killPointForTests();

}  // namespace hormodular
