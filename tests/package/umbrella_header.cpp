// SPDX-License-Identifier: GPL-3.0-or-later
// The umbrella header compiles on its own, first in its translation unit.
#include "hormodular/hormodular.hpp"
