#!/usr/bin/env python3
"""Lists the functions of src/ longer than a limit (default 80 lines, the code rule), longest first:
    scripts/long_functions.py [--limit N] [PATH...]
A brace counter, not a parser: comments and string literals are blanked, and a '{' opens a
function when the text since the previous ';', '{' or '}' ends in ')' (with const, noexcept,
override, a trailing return type or a constructor's initialisers after it) and does not start
with a control keyword; functions are only looked for at namespace and class scope (a lambda
counts as part of its function). Exit status 0 always: this is a list to read, not a gate."""
import os
import re
import sys

args = sys.argv[1:]
limit = 80
if args[:1] == ["--limit"]:
    limit, args = int(args[1]), args[2:]
repo = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
paths = args or [os.path.join(repo, "src")]

def blank(text):
    """Comments and string/char literals replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return "".join(out)

control = re.compile(r"^\s*(if|for|while|switch|catch|do|else|return)\b")
signature = re.compile(r"\)\s*(const|noexcept|override|final|mutable|->[^{]*|:[^{]*|\s)*$", re.S)
scope_kw = re.compile(r"\b(namespace|class|struct|union|enum)\b[^;{]*$")

found = []
for root in paths:
    walk = [(root, [], [os.path.basename(root)])] if os.path.isfile(root) else os.walk(root)
    for dirpath, _, names in walk:
        for name in names:
            path = dirpath if os.path.isfile(dirpath) else os.path.join(dirpath, name)
            if not path.endswith((".cpp", ".h")):
                continue
            text = blank(open(path, encoding="utf-8").read())
            stack, start, line = [], 0, 1  # stack of (kind, open line, name)
            for i, c in enumerate(text):
                if c == "\n":
                    line += 1
                elif c == "{":
                    head = text[start:i]
                    in_scope = all(kind == "scope" for kind, _, _ in stack)
                    if scope_kw.search(head) and "(" not in head.split("=")[0][-1:]:
                        stack.append(("scope", line, ""))
                    elif in_scope and signature.search(head) and not control.match(head) and "(" in head:
                        words = re.findall(r"[~\w:<>]+(?=\s*\()", head)
                        stack.append(("function", line, words[0] if words else "?"))
                    else:
                        stack.append(("block", line, ""))
                    start = i + 1
                elif c == "}":
                    if stack:
                        kind, first, fname = stack.pop()
                        if kind == "function" and line - first + 1 > limit:
                            shown = os.path.relpath(path, repo)
                            found.append((line - first + 1, path if shown.startswith("..") else shown, first, fname))
                    start = i + 1
                elif c == ";":
                    start = i + 1
for length, path, first, fname in sorted(found, reverse=True):
    print(f"{length:5d}  {path}:{first}  {fname}")
print(f"{len(found)} functions over {limit} lines", file=sys.stderr)
