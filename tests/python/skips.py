# SPDX-License-Identifier: GPL-3.0-or-later
"""When a test may skip: only when what it needs is truly missing from this machine, and never in
CI: `.ci/run` sets HORMODULAR_REQUIRE_ALL=1, where `./run deps` has installed everything, so a
skip there would hide a failure."""
import os

import pytest


def required():
    return os.environ.get("HORMODULAR_REQUIRE_ALL") == "1"


def skip_or_fail(reason):
    """Skips with `reason`, or fails with it when HORMODULAR_REQUIRE_ALL=1."""
    if required():
        pytest.fail(f"{reason}; HORMODULAR_REQUIRE_ALL=1 allows no skip")
    pytest.skip(reason)


# The renderer's own words when a machine has no offscreen OpenGL at all (src/viz/gl_context.cpp).
NO_OPENGL = "no offscreen OpenGL"
