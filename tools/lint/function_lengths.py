#!/usr/bin/env python3
"""Lists the longest function bodies of the C++ sources (docs/regression.md, "Size limits").

    tools/lint/function_lengths.py [--top N] [--max-lines L] [--max-file-lines F] [PATH ...]

A function is a brace block at namespace or class level whose header (the text since the
previous ';', '}' or '{' at that level) ends in ')' plus optional qualifiers (const, noexcept,
override, a trailing return type, a member-initialiser list) and is not a control statement,
a lambda or an initialiser. Its length is the number of lines from the header's first line to
the closing brace. Comments, strings and preprocessor lines are blanked first, so braces in
them do not count. This is a lexical count, not a parse: it is meant for a size check, and
it errs towards reporting a block (an initializer of a struct with a ')' before '{' counts).

Prints the top N (default 10) as "lines  file:line  name"; with --max-lines, exits 1 when a
function is longer; with --max-file-lines, also exits 1 when a file has more lines.
Default paths: common sim solvers camera bench tools tests fuzz (the ones that exist).
"""
import argparse
import os
import re
import sys

EXTS = (".h", ".hpp", ".cpp", ".cc")
CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignas",
           "static_assert", "defined"}


def blank(src):
    """Replaces comments, string/char literals and preprocessor lines by spaces (keeps newlines)."""
    out = []
    i, n = 0, len(src)
    line_start = True
    while i < n:
        c = src[i]
        if line_start and c == "#":
            # preprocessor line (with continuations)
            while i < n and src[i] != "\n":
                if src[i] == "\\" and i + 1 < n and src[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        if c == "/" and i + 1 < n and src[i + 1] == "/":
            while i < n and src[i] != "\n":
                out.append(" ")
                i += 1
            continue
        if c == "/" and i + 1 < n and src[i + 1] == "*":
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
            continue
        if c == "R" and i + 1 < n and src[i + 1] == '"':
            m = re.match(r'R"([^(\s]*)\(', src[i:])
            if m:
                end = src.find(")" + m.group(1) + '"', i)
                j = n if end < 0 else end + len(m.group(1)) + 2
                out.append(re.sub(r"[^\n]", " ", src[i:j]))
                i = j
                continue
        if c in "\"'":
            if c == "'" and i > 0 and (src[i - 1].isalnum()):
                out.append(c)  # digit separator 1'000
                i += 1
                continue
            j = i + 1
            while j < n and src[j] != c and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
            continue
        out.append(c)
        line_start = c == "\n" or (line_start and c in " \t")
        i += 1
    return "".join(out)


def header_name(header):
    """The function name of a header ending in ')' + qualifiers, or None."""
    h = " ".join(header.split())
    if not h:
        return None
    # drop a member-initialiser list: ") : a_(x), b_{y}" -> ")"
    m = re.search(r"\)\s*(const|noexcept|override|final|mutable|\s)*(->[^{;]*)?(\s*:\s*[^;]*)?$", h)
    if not m:
        return None
    # the part before the parameter list
    depth = 0
    end = m.start() + 1  # index just after ')'
    k = end - 1
    while k >= 0:
        if h[k] == ")":
            depth += 1
        elif h[k] == "(":
            depth -= 1
            if depth == 0:
                break
        k -= 1
    if k <= 0:
        return None
    before = h[:k].rstrip()
    nm = re.search(r"([A-Za-z_~][\w:~<>]*|operator\s*\S+)$", before)
    if not nm:
        return None
    name = nm.group(1)
    last = name.split("::")[-1]
    if last in CONTROL or name in CONTROL:
        return None
    if before.endswith("]") or "=" in before.split("(")[0][-2:]:
        return None  # lambda or initialiser
    if re.search(r"(^|[^=!<>])=\s*[\w:<>]*$", before):
        return None  # `x = f(...) {`: an initialiser
    return name


def functions(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        src = blank(f.read())
    res = []
    stack = []  # for each open brace: (is_function, name, start_line, is_scope)
    seg_start = 0
    line_of = lambda pos: src.count("\n", 0, pos) + 1
    inside_fn = 0
    for i, c in enumerate(src):
        if c == ";" and not inside_fn:
            seg_start = i + 1
        elif c == "{":
            if inside_fn:
                stack.append((False, None, 0))
                continue
            header = src[seg_start:i]
            name = header_name(header)
            scope = re.search(r"\b(namespace|class|struct|union|enum)\b", header) and not name
            if name and not scope:
                first = seg_start + (len(header) - len(header.lstrip()))
                stack.append((True, name, line_of(first)))
                inside_fn += 1
            else:
                stack.append((False, None, 0))
            seg_start = i + 1
        elif c == "}":
            if not stack:
                continue
            is_fn, name, start = stack.pop()
            if is_fn:
                inside_fn -= 1
                res.append((line_of(i) - start + 1, path, start, name))
            if not inside_fn:
                seg_start = i + 1
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", nargs="*")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--max-lines", type=int)
    ap.add_argument("--max-file-lines", type=int)
    a = ap.parse_args()
    paths = a.paths or [p for p in ("common", "sim", "solvers", "camera", "bench", "tools", "tests", "fuzz")
                        if os.path.isdir(p)]
    files = []
    for p in paths:
        if os.path.isfile(p):
            files.append(p)
        for root, _, names in os.walk(p):
            files += [os.path.join(root, n) for n in sorted(names) if n.endswith(EXTS)]
    fns, long_files = [], []
    for f in sorted(set(files)):
        fns += functions(f)
        with open(f, encoding="utf-8", errors="replace") as fh:
            nlines = sum(1 for _ in fh)
        if a.max_file_lines and nlines > a.max_file_lines:
            long_files.append((nlines, f))
    fns.sort(key=lambda t: (-t[0], t[1], t[2]))
    for n, f, line, name in fns[: a.top]:
        print(f"{n:5d}  {f}:{line}  {name}")
    bad = 0
    if a.max_lines:
        over = [t for t in fns if t[0] > a.max_lines]
        if over:
            print(f"{len(over)} function(s) over {a.max_lines} lines", file=sys.stderr)
            bad = 1
    for n, f in sorted(long_files, reverse=True):
        print(f"file over {a.max_file_lines} lines: {f} ({n})", file=sys.stderr)
        bad = 1
    return bad


if __name__ == "__main__":
    sys.exit(main())
