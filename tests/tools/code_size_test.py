#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""tools/check-code-size.py fails on a long file or function, names it, and is not fooled by
braces in comments, literals, default arguments or preprocessor lines."""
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
    return subprocess.run([sys.executable, checker, root], capture_output=True, text=True)


def function(signature, body_lines, filler="  x += 1;\n"):
    """A function of exactly body_lines + 2 lines."""
    return signature + " {\n" + filler * body_lines + "}\n"


tricky = (
    '#define OPEN {\n'
    'namespace hm {\n'
    'namespace {\n'
    '// a comment with a brace {\n'
    '/* and a block comment } { */\n'
    'const char* kText = "}{";\n'
    "const char kBrace = '{';\n"
    'constexpr const char* kRaw = R"(\n}\n{\n)";\n'
    'constexpr long kBig = 1\'000\'000;\n'
    'struct Settings { int x{0}; };\n'
    '}  // namespace\n'
    'class Thing {\n public:\n  Thing(int a, Settings s = {}) : a_{a}, b_(s.x) {}\n'
    + function("  int inlineMethod() const", 98, "    a_ += 1;\n") +
    ' private:\n  int a_;\n  int b_;\n};\n'
    + function("int Thing_free(int x)", 98) +
    '}  // namespace hm\n'
    'extern "C" {\n'
    + function("static int cFunction(void)", 98) +
    '}\n'
)

with tempfile.TemporaryDirectory() as root:
    write(root, "src/core/thing.cpp", tricky)
    write(root, "src/core/big.txt", "line\n" * 600)
    write(root, "firmware/module/module.c", "\n" * 700 + function("void setup(void)", 10))
    write(root, "tests/core/long_test.cpp", function("void longTest()", 300))
    clean = check(root)
    assert clean.returncode == 0, clean.stdout + clean.stderr
    assert "0 over the limits" in clean.stdout, clean.stdout

    # One line more in each: the method, the free function, the C function and the file.
    write(root, "src/core/thing.cpp", tricky.replace("    a_ += 1;\n", "    a_ += 1;\n    a_ += 1;\n", 1)
                                           .replace("int Thing_free(int x) {\n", "int Thing_free(int x) {\n  x += 1;\n")
                                           .replace("static int cFunction(void) {\n", "static int cFunction(void) {\n  x += 1;\n"))
    write(root, "src/core/big.txt", "line\n" * 601)
    long = check(root)
    assert long.returncode == 1, long.stdout + long.stderr
    assert "src/core/big.txt: 601 lines (at most 600" in long.stderr, long.stderr
    assert "src/core/thing.cpp:18: function inlineMethod is 101 lines" in long.stderr, long.stderr
    assert "src/core/thing.cpp:123: function Thing_free is 101 lines" in long.stderr, long.stderr
    assert "src/core/thing.cpp:226: function cFunction is 101 lines" in long.stderr, long.stderr
    assert "4 over the limits" in long.stdout, long.stdout

    # No file or function is allowed: the Python module and prepareRun, once allowed, are held too.
    os.remove(os.path.join(root, "src/core/big.txt"))
    write(root, "src/core/thing.cpp", "")
    write(root, "src/app/run_setup.cpp", function("RunSetup prepareRun(const Request& request)", 150))
    write(root, "src/python/module.cpp", function("void bindEverything()", 150) + "\n" * 700)
    held = check(root)
    assert held.returncode == 1, held.stdout + held.stderr
    assert "src/app/run_setup.cpp:1: function prepareRun is 152 lines" in held.stderr, held.stderr
    assert "src/python/module.cpp:1: function bindEverything is 152 lines" in held.stderr, held.stderr
    assert "src/python/module.cpp: 852 lines (at most 600" in held.stderr, held.stderr
    assert "3 over the limits" in held.stdout, held.stdout
print("ok")
