#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""tools/check-architecture-doc.py passes a document whose paths and symbols exist, and names each
missing path, unknown symbol and symbol placed in the wrong file."""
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


def check(root, *layering):
    return subprocess.run([sys.executable, checker, root, os.path.join(root, "docs/architecture.md"), *layering],
                          capture_output=True, text=True)


true_doc = """# Architecture

`RealThing` (`src/a/thing.cpp`) does the work through `doWork()`; `thing.cpp` and `include/hm/`
hold it, with `kLimit` in `hm/limits.hpp`. Flags (`--time`), words (`tree`), `std::variant`, and
`build/table.txt` (a build output) are not checked as ours.

```text
GhostInADiagram  not/checked/in/fences.cpp
```

```text
core owns=src/core/,… depends=
sim owns=src/sim/ depends=core
```
"""

with tempfile.TemporaryDirectory() as root:
    write(root, "src/a/thing.cpp", "class RealThing {};\nvoid doWork() {}\n")
    write(root, "src/b/other.cpp", "int other() { return 0; }\n")
    write(root, "include/hm/limits.hpp", "constexpr int kLimit = 3;\n")
    write(root, "CMakeLists.txt", "file(WRITE ${PROJECT_BINARY_DIR}/table.txt)\n")
    write(root, "docs/architecture.md", true_doc)
    clean = check(root)
    assert clean.returncode == 0, clean.stdout + clean.stderr
    assert "0 not found" in clean.stdout, clean.stdout

    write(root, "docs/architecture.md", true_doc + """
`src/a/gone.cpp` is gone, `GhostThing` never was, `RealThing` (`src/b/other.cpp`) is elsewhere,
and `kLimit` in `src/b/other.cpp` too.
""")
    wrong = check(root)
    assert wrong.returncode == 1, wrong.stdout + wrong.stderr
    assert "docs/architecture.md:16: `src/a/gone.cpp` is not a path in the repository" in wrong.stderr, wrong.stderr
    assert "docs/architecture.md:16: `GhostThing` (in `GhostThing`) is not found in src/ or include/" in wrong.stderr, \
        wrong.stderr
    assert "docs/architecture.md:16: `RealThing` is not in `src/b/other.cpp`" in wrong.stderr, wrong.stderr
    assert "docs/architecture.md:17: `kLimit` is not in `src/b/other.cpp`" in wrong.stderr, wrong.stderr
    assert "4 not found" in wrong.stdout, wrong.stdout

    # The layering table, against the build's: a package's owned paths, its dependencies, all packages.
    write(root, "docs/architecture.md", true_doc)
    write(root, "layering.txt", "core owns=src/core/,include/core/ depends=\nsim owns=src/sim/ depends=core\n")
    same = check(root, os.path.join(root, "layering.txt"))
    assert same.returncode == 0, same.stdout + same.stderr
    write(root, "layering.txt", "core owns=src/base/ depends=\nsim owns=src/sim/ depends=core,gait\n"
                                "gait owns=src/gait/ depends=core\n")
    stale = check(root, os.path.join(root, "layering.txt"))
    assert stale.returncode == 1, stale.stdout + stale.stderr
    assert "docs/architecture.md:12: package core owns src/base/, not src/core/,…" in stale.stderr, stale.stderr
    assert "docs/architecture.md:13: package sim depends on core,gait, not core" in stale.stderr, stale.stderr
    assert "the layering table leaves out package gait" in stale.stderr, stale.stderr
print("ok")
