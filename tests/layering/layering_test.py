#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The layering check fails on an upward include and passes on the same tree without it."""
import os
import subprocess
import sys
import tempfile

checker = sys.argv[1]


def write(root, path, text):
    full = os.path.join(root, path)
    os.makedirs(os.path.dirname(full), exist_ok=True)
    with open(full, "w", encoding="utf-8") as f:
        f.write(text)


def check(root):
    return subprocess.run([sys.executable, checker, root, os.path.join(root, "layering.txt")],
                          capture_output=True, text=True)


with tempfile.TemporaryDirectory() as root:
    write(root, "layering.txt", "core owns=src/core/,include/hormodular/core/ depends=\n"
                                "gait owns=src/gait/,include/hormodular/gait/ depends=core\n"
                                "sim owns=src/sim/,include/hormodular/sim/ depends=gait\n"
                                "cli owns=src/cli/ depends=core,gait,sim\n")
    write(root, "include/hormodular/core/error.hpp", "#pragma once\n")
    write(root, "include/hormodular/gait/table.hpp", '#pragma once\n#include "hormodular/core/error.hpp"\n')
    write(root, "include/hormodular/sim/sim.hpp", '#pragma once\n#include "hormodular/gait/table.hpp"\n')
    write(root, "src/sim/sim.cpp", '#include "hormodular/sim/sim.hpp"\n#include "hormodular/core/error.hpp"\n')
    write(root, "src/cli/main.cpp", '#include "hormodular/sim/sim.hpp"\n')
    clean = check(root)
    assert clean.returncode == 0, clean.stderr

    write(root, "src/gait/table.cpp", '#include "hormodular/gait/table.hpp"\n\n#include "hormodular/sim/sim.hpp"\n')
    upward = check(root)
    assert upward.returncode == 1, upward
    assert 'src/gait/table.cpp:3: package gait includes "hormodular/sim/sim.hpp" of package sim' in upward.stderr, upward.stderr

    os.remove(os.path.join(root, "src/gait/table.cpp"))
    write(root, "include/hormodular/core/error.hpp", '#pragma once\n#include "cli/options.hpp"\n')
    write(root, "src/cli/options.hpp", "#pragma once\n")
    into_cli = check(root)
    assert into_cli.returncode == 1, into_cli
    assert "package core includes \"cli/options.hpp\" of package cli" in into_cli.stderr, into_cli.stderr

# The build's own table: the Python module and the CLI sit on the application layer, and neither
# may include the other (nor the application layer either of them).
table = open(sys.argv[2], encoding="utf-8").read()
with tempfile.TemporaryDirectory() as root:
    write(root, "layering.txt", table)
    write(root, "src/app/run_request.hpp", "#pragma once\n")
    write(root, "src/cli/run_options.hpp", '#pragma once\n#include "app/run_request.hpp"\n')
    write(root, "src/python/module.cpp", '#include "app/run_request.hpp"\n')
    clean = check(root)
    assert clean.returncode == 0, clean.stderr
    write(root, "src/python/module.cpp", '#include "app/run_request.hpp"\n#include "cli/run_options.hpp"\n')
    write(root, "src/app/options.cpp", '#include "cli/run_options.hpp"\n')
    into_cli = check(root)
    assert into_cli.returncode == 1, into_cli
    assert 'src/python/module.cpp:2: package python includes "cli/run_options.hpp" of package cli' in into_cli.stderr, \
        into_cli.stderr
    assert 'src/app/options.cpp:1: package app includes "cli/run_options.hpp" of package cli' in into_cli.stderr, \
        into_cli.stderr
print("layering check: clean tree passes, upward includes fail with file:line")
