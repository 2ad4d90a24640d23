#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""include/hormodular/hormodular.hpp includes every public header under include/hormodular/, once,
and nothing that is not one: a header added to the library cannot be left out of the umbrella."""
import os
import re
import sys

include_dir = os.path.join(sys.argv[1], "include")
umbrella = "hormodular/hormodular.hpp"
public = set()
for folder, _, files in os.walk(os.path.join(include_dir, "hormodular")):
    for name in files:
        if name.endswith((".hpp", ".h")):
            public.add(os.path.relpath(os.path.join(folder, name), include_dir).replace(os.sep, "/"))
public.discard(umbrella)
assert public, f"no public headers under {include_dir}/hormodular"

with open(os.path.join(include_dir, umbrella), encoding="utf-8") as f:
    included = re.findall(r'^\s*#\s*include\s*["<]([^">]+)[">]', f.read(), re.M)

problems = [f"{umbrella} does not include {header}" for header in sorted(public - set(included))]
problems += [f"{umbrella} includes {header}, which is not a public header under include/"
             for header in sorted(set(included) - public)]
problems += [f"{umbrella} includes {header} twice" for header in sorted(set(included)) if included.count(header) > 1]
for problem in problems:
    print(problem, file=sys.stderr)
print(f"{len(public)} public headers, {len(problems)} problems")
sys.exit(1 if problems else 0)
