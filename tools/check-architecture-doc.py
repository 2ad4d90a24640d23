#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""docs/architecture.md names only what exists: every repository path and every symbol of ours it
writes in backticks.

Usage: tools/check-architecture-doc.py [ROOT [DOC [LAYERING]]]
       (default: this repository, docs/architecture.md; LAYERING: the build's layering.txt)

Paths: a backticked word with a '/' or a source file's extension (`src/hormones/protocols.cpp`,
`tests/`, `hormone.hpp`). It exists as written from the root, under include/, include/hormodular/
or src/, or as the end of a path in the repository (`study/study_schema.hpp`); a bare file name
anywhere in it. `build/…` is a build output (CMake must name it); installed paths (libexec/, …)
are not checked. Symbols: a backticked identifier that is ours by its form: CamelCase
(`RobotDescription`), lowerCamelCase (`prepareRun`, `kMaxSimulatedModules`), a call (`advance(t)`),
a MACRO_NAME, each part of `Class::member`; found as a word in src/, include/, firmware/, the tests'
shared headers or the CMake files. A symbol placed in a file (`Symbol` (`file`), `Symbol` in
`file`) is in that file. Fenced blocks (diagrams) are not read, except the layering table: given
LAYERING, its lines (`NAME owns=… depends=…`) are the build's, an `owns` list ending in … a prefix.
"""
import fnmatch
import os
import re
import sys

SOURCE_EXTENSIONS = (".c", ".cpp", ".h", ".hpp", ".py", ".pyi", ".md", ".json", ".txt", ".sh", ".cmake", ".mjs",
                     ".xml", ".in")
INSTALLED_PREFIXES = ("libexec/", "bin/", "share/", "lib/", "/usr/", "/")
NOT_OURS = {"std", "mjModel", "mjData", "find_package", "what"}
SYMBOL_ROOTS = ("src", "include", "firmware", "cmake")
SKIPPED_FOLDERS = {".git", "build", "build-debug", "build-asan", "node_modules", "__pycache__"}


def repository_files(root):
    files = []
    for folder, subfolders, names in os.walk(root):
        subfolders[:] = sorted(d for d in subfolders if d not in SKIPPED_FOLDERS and not d.startswith("build"))
        rel = os.path.relpath(folder, root).replace(os.sep, "/")
        for name in names:
            files.append(name if rel == "." else rel + "/" + name)
    return files


def spans(doc_text):
    """(line, text) of every inline code span outside fenced blocks."""
    blanked = re.sub(r"```.*?```", lambda m: re.sub(r"[^\n]", " ", m.group(0)), doc_text, flags=re.S)
    for m in re.finditer(r"`([^`]+)`", blanked):
        if "\n\n" in m.group(1):
            continue
        yield blanked.count("\n", 0, m.start()) + 1, " ".join(m.group(1).split())


def path_tokens(span):
    for token in span.split():
        if token.startswith("-") or "=" in token or token.startswith("<"):
            continue
        if re.fullmatch(r"\.[a-z]+", token):  # an extension named alone: `.cpp`
            continue
        looks_like_path = "/" in token or token.endswith(SOURCE_EXTENSIONS) or token == ".clang-format"
        if looks_like_path and re.fullmatch(r"[\w.\-/…*]+", token):
            yield token


def path_exists(token, root, files, dirs, cmake_text):
    if token.startswith(INSTALLED_PREFIXES):
        return True
    if token.startswith("build/"):
        return os.path.basename(token.rstrip("/")) in cmake_text
    token = token.split("…")[0].split("...")[0]
    if not token:
        return True
    wanted = token.rstrip("/")
    is_glob = "*" in wanted
    candidates = [wanted, "include/" + wanted, "include/hormodular/" + wanted, "src/" + wanted]
    for candidate in candidates:
        if is_glob:
            if any(fnmatch.fnmatch(f, candidate) or fnmatch.fnmatch(f, "*/" + candidate) for f in files):
                return True
        elif candidate in dirs or os.path.isfile(os.path.join(root, candidate)):
            return True
    if is_glob:
        return False
    if "/" in wanted:
        return any(f.endswith("/" + wanted) for f in files) or any(d.endswith("/" + wanted) for d in dirs)
    return any(os.path.basename(f) == wanted for f in files)


def resolved_files(token, root, files):
    """The repository files a path token names (a folder: every file under it)."""
    wanted = token.split("…")[0].rstrip("/")
    for candidate in (wanted, "include/" + wanted, "include/hormodular/" + wanted, "src/" + wanted):
        if os.path.isfile(os.path.join(root, candidate)):
            return [candidate]
    under = [f for f in files if f.startswith(wanted + "/")]
    if under:
        return under
    if "/" in wanted:
        return [f for f in files if f.endswith("/" + wanted)]
    return [f for f in files if os.path.basename(f) == wanted]


# `Symbol` (`file`), `Symbol` in `file`, `file` (`Symbol`): the symbol is in that file.
PLACED = re.compile(r"`([^`]+)`(\s*\(|\s+in\s+)`([^`]+)`")


def placement_problems(text, root, files, doc_name):
    problems = []
    for m in PLACED.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        first, second = " ".join(m.group(1).split()), " ".join(m.group(3).split())
        for symbol_span, path_span in ((first, second), (second, first)):
            names = symbol_names(symbol_span)
            paths = list(path_tokens(path_span))
            if not names or len(paths) != 1 or paths[0].startswith(("build/",) + INSTALLED_PREFIXES):
                continue
            targets = resolved_files(paths[0], root, files)
            if not targets:
                continue  # reported as a missing path
            texts = [open(os.path.join(root, f), encoding="utf-8", errors="replace").read() for f in targets]
            if not any(re.search(r"\b" + re.escape(names[-1]) + r"\b", t) for t in texts):
                problems.append(f"{doc_name}:{line}: `{names[-1]}` is not in `{paths[0]}` ({', '.join(targets[:3])})")
    return problems


SYMBOL = re.compile(r"(?:hormodular::)?((?:[A-Za-z_]\w*::)*[A-Za-z_]\w*)(\(.*\))?")


def symbol_names(span):
    m = SYMBOL.fullmatch(re.sub(r"=\S*$", "", span))  # HORMODULAR_REQUIRE_ALL=1: the variable
    if not m:
        return []
    parts = m.group(1).split("::")
    if parts[0] in NOT_OURS:
        return []
    called = m.group(2) is not None
    ours = []
    for part in parts:
        camel = re.fullmatch(r"[A-Z][a-z0-9]+\w*", part) or re.fullmatch(r"[a-z][a-z0-9]*[A-Z]\w*", part)
        macro = re.fullmatch(r"[A-Z][A-Z0-9]*_[A-Z0-9_]+", part)
        if part in NOT_OURS:
            continue
        if camel or macro or (called and part == parts[-1]) or (len(parts) > 1 and part == parts[-1]):
            ours.append(part)
    return ours


LAYERING_LINE = re.compile(r"^(\w+) owns=(\S*) depends=(\S*)$", re.M)


def layering_problems(text, table_file, doc_name):
    """The document's layering table against the build's, package by package."""
    with open(table_file, encoding="utf-8") as f:
        built = {m.group(1): m for m in LAYERING_LINE.finditer(f.read())}
    documented = {m.group(1): m for m in LAYERING_LINE.finditer(text)}
    problems = []
    for name, m in documented.items():
        line = text.count("\n", 0, m.start()) + 1
        if name not in built:
            problems.append(f"{doc_name}:{line}: package {name} is not in the build's layering table")
            continue
        owns, actual_owns = m.group(2), built[name].group(2)
        owns_ok = actual_owns.startswith(owns[:-1]) if owns.endswith("…") else owns == actual_owns
        if not owns_ok:
            problems.append(f"{doc_name}:{line}: package {name} owns {actual_owns}, not {owns}")
        if m.group(3) != built[name].group(3):
            problems.append(f"{doc_name}:{line}: package {name} depends on {built[name].group(3) or 'nothing'}, "
                            f"not {m.group(3) or 'nothing'}")
    problems += [f"{doc_name}: the layering table leaves out package {name}" for name in built if name not in documented]
    return problems


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    doc = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "docs/architecture.md")
    doc_name = os.path.relpath(doc, root).replace(os.sep, "/")
    files = repository_files(root)
    dirs = {f.rsplit("/", k)[0] for f in files for k in range(1, f.count("/") + 1)}
    cmake_files = [f for f in files if f.endswith(("CMakeLists.txt", ".cmake", ".cmake.in"))]
    cmake_text = "\n".join(open(os.path.join(root, f), encoding="utf-8", errors="replace").read() for f in cmake_files)
    symbol_files = [f for f in files if f.split("/")[0] in SYMBOL_ROOTS or (f.startswith("tests/") and f.endswith(
        (".hpp", ".h"))) or f in cmake_files]
    corpus = "\n".join(open(os.path.join(root, f), encoding="utf-8", errors="replace").read() for f in symbol_files)
    words = set(re.findall(r"[A-Za-z_]\w*", corpus))

    with open(doc, encoding="utf-8") as f:
        text = f.read()
    problems = []
    checked_paths, checked_symbols = set(), set()
    for line, span in spans(text):
        for token in path_tokens(span):
            checked_paths.add(token)
            if not path_exists(token, root, files, dirs, cmake_text):
                problems.append(f"{doc_name}:{line}: `{token}` is not a path in the repository")
        for name in symbol_names(span):
            checked_symbols.add(name)
            if name not in words:
                problems.append(f"{doc_name}:{line}: `{name}` (in `{span}`) is not found in src/ or include/")
    blanked = re.sub(r"```.*?```", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    problems += placement_problems(blanked, root, files, doc_name)
    if len(sys.argv) > 3:
        problems += layering_problems(text, sys.argv[3], doc_name)
    for problem in problems:
        print(problem, file=sys.stderr)
    print(f"{doc_name}: {len(checked_paths)} paths and {len(checked_symbols)} symbols checked, "
          f"{len(problems)} not found")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
