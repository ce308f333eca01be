#!/usr/bin/env python3
"""Lists the longest functions in the C++ sources: lines from the signature to the closing brace.

Usage: python3 scripts/function_lengths.py [--top N] [--over LINES] [DIR ...]
(default: the library and app folders core kinematics grasping learning perception robot_io apps).

A function is a brace block opened at namespace, class or file scope whose header has a parameter list and
is not a control statement or a lambda; lambdas count toward the function they are in. Comments and string
literals are removed before braces are counted. Exit code 1 with --over when a function is longer.
"""
import argparse
import pathlib
import re
import sys

DEFAULT_DIRS = ["core", "kinematics", "grasping", "learning", "perception", "robot_io", "apps"]
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else)\b")


def strip(text):
    """Removes comments, string and character literals; keeps newlines so that line numbers hold."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = strip(path.read_text(errors="replace"))
    stack = []  # (kind, start line, name)
    header_start = 0
    line = 1
    results = []
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c in ";{}":
            if c == "{":
                header = text[header_start:i]
                enclosing_is_scope = all(k in ("scope",) for k, _, _ in stack)
                kind = "block"
                name = None
                h = " ".join(header.split())
                if re.search(r"\b(namespace|class|struct|union|enum)\b[^(]*$", h) or h.startswith("extern"):
                    kind = "scope"
                elif enclosing_is_scope and "(" in h and not CONTROL.match(h) and not re.search(r"\]\s*\(", h) \
                        and not re.search(r"=\s*$", h):
                    kind = "function"
                    m = re.search(r"([~\w:]+(?:operator\s*[^\s(]+)?)\s*\(", h)
                    name = m.group(1) if m else h[:40]
                start = line - header.count("\n", len(header) - len(header.lstrip()))
                # the header's first non-blank line
                lead = len(header) - len(header.lstrip())
                start = line - header[lead:].count("\n")
                stack.append((kind, start, name))
            elif c == "}" and stack:
                kind, start, name = stack.pop()
                if kind == "function":
                    results.append((line - start + 1, str(path), start, name))
            header_start = i + 1
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="*", default=DEFAULT_DIRS)
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--over", type=int, default=None)
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parent.parent
    found = []
    for d in args.dirs:
        base = (root / d) if not pathlib.Path(d).is_absolute() else pathlib.Path(d)
        for p in sorted(list(base.rglob("*.cpp")) + list(base.rglob("*.hpp"))):
            found += [(n, str(pathlib.Path(f).relative_to(root)), s, name) for n, f, s, name in functions(p)]
    found.sort(key=lambda r: -r[0])
    rows = [r for r in found if args.over is None or r[0] > args.over] if args.over else found[: args.top]
    for n, f, s, name in rows:
        print(f"{n:5d}  {f}:{s}  {name}")
    if args.over is not None and rows:
        sys.exit(1)


if __name__ == "__main__":
    main()
