#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""No source file over 600 lines, no C or C++ function over 100 lines (outside tests/).

Usage: tools/check-code-size.py [ROOT]   (ROOT: the repository, default this script's parent)

Files: every file under src/ and firmware/ (firmware/module/module.c may be larger: it is split by
concern inside). Functions: every C and C++ source outside tests/ (src/, include/, firmware/,
bench/, tools/), measured from the first line of the signature to the closing brace. The scan
matches braces with comments, string and character literals and preprocessor lines taken out; a
function is a brace block at namespace, class or extern "C" scope whose signature has a parameter
list.
"""
import os
import re
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 100
FILE_SIZE_DIRS = ("src", "firmware")
FUNCTION_DIRS = ("src", "include", "firmware", "bench", "tools")
LARGE_FILES_ALLOWED = {"firmware/module/module.c"}
SOURCE_SUFFIXES = (".c", ".cpp", ".h", ".hpp")

def blank_out(text):
    """The text with comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    at_line_start = True

    def spaces(segment):
        return re.sub(r"[^\n]", " ", segment)

    while i < n:
        c = text[i]
        if at_line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if at_line_start and c == "#":
            end = i
            while True:  # a preprocessor line, with its continuations and the comments in it
                newline = text.find("\n", end)
                if newline < 0:
                    newline = n
                line = text[end:newline]
                comment = line.find("/*")
                if comment >= 0 and line.find("*/", comment) < 0:
                    close = text.find("*/", end + comment)
                    end = n if close < 0 else close + 2
                    continue
                if newline < n and text[newline - 1] == "\\":
                    end = newline + 1
                    continue
                end = newline
                break
            out.append(spaces(text[i:end]))
            i = end
            continue
        at_line_start = False
        if c == "\n":
            at_line_start = True
            out.append(c)
            i += 1
        elif text.startswith("//", i):
            end = text.find("\n", i)
            end = n if end < 0 else end
            out.append(spaces(text[i:end]))
            i = end
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append(spaces(text[i:end]))
            i = end
        elif c == '"' or c == "'":
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")  # a digit separator: 1'000
                i += 1
                continue
            raw = re.match(r'R"([^(\s]*)\(', text[i - 1:i + 20]) if c == '"' and i > 0 else None
            if raw and (i < 2 or not (text[i - 2].isalnum() or text[i - 2] == "_")):
                close = text.find(")" + raw.group(1) + '"', i)
                end = n if close < 0 else close + len(raw.group(1)) + 2
            else:
                end = i + 1
                while end < n and text[end] != c and text[end] != "\n":
                    end += 2 if text[end] == "\\" else 1
                end = min(end + 1, n)
            out.append(c + spaces(text[i + 1:end - 1]) + c if end - i >= 2 else spaces(text[i:end]))
            i = end
        else:
            out.append(c)
            i += 1
    return "".join(out)


CLASS_HEAD = re.compile(r"^(typedef\s+)?(template\s*<.*>\s*)?(class|struct|union)\b[^(]*$", re.S)
ENUM_HEAD = re.compile(r"^(typedef\s+)?enum\b", re.S)
ACCESS = re.compile(r"^\s*((public|private|protected)\s*:(?!:)\s*)+")
TEMPLATE = re.compile(r"^\s*template\s*<")


def strip_template_prefix(head):
    """The signature without its leading template<...> clauses."""
    while TEMPLATE.match(head):
        start = head.index("<")
        depth = 0
        for k in range(start, len(head)):
            depth += {"<": 1, ">": -1}.get(head[k], 0)
            if depth == 0:
                head = head[k + 1:]
                break
        else:
            return head
    return head


def top_level(head):
    """The characters of head outside parentheses, brackets and braces."""
    depth, kept = 0, []
    for ch in head:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif depth == 0:
            kept.append(ch)
    return "".join(kept)


def function_name(head):
    names = re.findall(r"(~?[A-Za-z_]\w*|operator\s*[^\s(]+)\s*\(", re.sub(r"\boperator\s*\(\s*\)", "operator()", head))
    keywords = {"decltype", "noexcept", "alignas", "sizeof", "requires", "__attribute__"}
    names = [name for name in names if name not in keywords]
    return names[0] if names else "?"


def classify(head):
    """What a '{' opens at namespace or class scope: scope, class, function, member-init or other."""
    core = strip_template_prefix(ACCESS.sub("", head)).strip()
    if re.search(r"\bnamespace\b", core) or re.fullmatch(r'extern\s*"\s*"', core):
        return "scope"
    if ENUM_HEAD.match(core):
        return "other"
    if CLASS_HEAD.match(core):
        return "class"
    operatorless = re.sub(r"\boperator\s*(\(\s*\)|[^\s(]+)", "operator", core)
    outside = top_level(operatorless)
    if re.search(r"(?<![=!<>])=(?!=)", outside) or "(" not in operatorless:
        return "other"  # an initialiser (= {...}, a lambda) or a braced member (int x{0})
    # Foo::Foo(...) : member_{...}, other_(...) {  -- a braced member initialiser, not the body.
    if re.search(r"[\w>]\s*$", core) and re.search(r"\)\s*(noexcept\s*)?:(?!:)", operatorless):
        return "member-init"
    return "function"


def functions(text):
    """(name, first line, last line) of every function defined in the C or C++ text."""
    code = blank_out(text)
    line_starts = [0] + [m.end() for m in re.finditer(r"\n", code)]

    def line_of(position):
        lo, hi = 0, len(line_starts) - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if line_starts[mid] <= position:
                lo = mid
            else:
                hi = mid - 1
        return lo + 1

    found = []

    def matching(position):
        depth = 0
        for k in range(position, len(code)):
            if code[k] == "{":
                depth += 1
            elif code[k] == "}":
                depth -= 1
                if depth == 0:
                    return k
        return len(code) - 1

    def scan(start, end):
        head_start = start
        k = start
        parens = 0
        while k < end:
            ch = code[k]
            if ch == "(":
                parens += 1
            elif ch == ")":
                parens = max(parens - 1, 0)
            elif parens and ch == "{":  # a braced argument, e.g. a default: Settings settings = {}
                k = matching(k) + 1
                continue
            elif ch in ";}":
                head_start = k + 1
            elif ch == "{":
                head = code[head_start:k]
                kind = classify(head)
                close = matching(k)
                if kind == "member-init":
                    k = close + 1
                    continue
                if kind in ("scope", "class"):
                    scan(k + 1, close)
                elif kind == "function":
                    offset = len(head) - len(ACCESS.sub("", head).lstrip())
                    first = line_of(head_start + offset)
                    found.append((function_name(strip_template_prefix(ACCESS.sub("", head))), first, line_of(close)))
                k = close
                head_start = close + 1
            k += 1

    scan(0, len(code))
    return found


def sources(root, dirs, suffixes=None):
    for top in dirs:
        for folder, subfolders, files in os.walk(os.path.join(root, top)):
            subfolders.sort()
            for name in sorted(files):
                if suffixes is None or name.endswith(suffixes):
                    full = os.path.join(folder, name)
                    yield os.path.relpath(full, root).replace(os.sep, "/"), full


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    problems = []
    for path, full in sources(root, FILE_SIZE_DIRS):
        with open(full, "rb") as f:
            lines = f.read().count(b"\n")
        if lines > MAX_FILE_LINES and path not in LARGE_FILES_ALLOWED:
            problems.append(f"{path}: {lines} lines (at most {MAX_FILE_LINES}: split it by concern)")
    for path, full in sources(root, FUNCTION_DIRS, SOURCE_SUFFIXES):
        with open(full, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for name, first, last in functions(text):
            length = last - first + 1
            if length > MAX_FUNCTION_LINES:
                problems.append(f"{path}:{first}: function {name} is {length} lines "
                                f"(at most {MAX_FUNCTION_LINES}: split it into named steps)")
    for line in problems:
        print(line, file=sys.stderr)
    print(f"{len(problems)} over the limits")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
