#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fails when a package includes a header of a package that is not below it.

usage: check-layering.py SOURCE_DIR LAYERING_TABLE
The table (written by CMake's hormodular_package) has one line per package:
  NAME owns=PREFIX,PREFIX… depends=NAME,NAME…
A file belongs to the package whose prefix matches it longest; a package may include its own
headers and those of every package it depends on, directly or not.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def read_table(path):
    owns, depends = {}, {}
    with open(path, encoding="utf-8") as table:
        for number, line in enumerate(table, 1):
            fields = line.split()
            if not fields:
                continue
            values = dict(f.split("=", 1) for f in fields[1:])
            if "owns" not in values or "depends" not in values:
                sys.exit(f"{path}:{number}: expected NAME owns=… depends=…")
            owns[fields[0]] = [p for p in values["owns"].split(",") if p]
            depends[fields[0]] = [d for d in values["depends"].split(",") if d]
    return owns, depends


def below(package, depends, seen=None):
    seen = set() if seen is None else seen
    for d in depends.get(package, []):
        if d not in seen:
            seen.add(d)
            below(d, depends, seen)
    return seen


def owner(path, owns):
    best, length = None, -1
    for package, prefixes in owns.items():
        for prefix in prefixes:
            if path.startswith(prefix) and len(prefix) > length:
                best, length = package, len(prefix)
    return best


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source_dir, table = sys.argv[1], sys.argv[2]
    owns, depends = read_table(table)
    problems = []
    for root in ("src", "include"):
        for folder, _, files in os.walk(os.path.join(source_dir, root)):
            for name in sorted(files):
                if not name.endswith((".cpp", ".hpp", ".h")):
                    continue
                path = os.path.relpath(os.path.join(folder, name), source_dir)
                package = owner(path, owns)
                if package is None:
                    continue  # the CLI and the bindings sit on top of every package
                allowed = below(package, depends) | {package}
                with open(os.path.join(source_dir, path), encoding="utf-8") as source:
                    for number, line in enumerate(source, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        included = m.group(1)
                        for candidate in (os.path.join("include", included), os.path.join("src", included)):
                            target = owner(candidate, owns)
                            if target is not None:
                                break
                        if target is not None and target not in allowed:
                            problems.append(f"{path}:{number}: package {package} includes \"{included}\" of package "
                                            f"{target}, which is not below it (it depends on: "
                                            f"{', '.join(sorted(allowed - {package})) or 'nothing'})")
    for p in problems:
        print(p, file=sys.stderr)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
