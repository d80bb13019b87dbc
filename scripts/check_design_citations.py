#!/usr/bin/env python3
"""Every section of docs/DESIGN.md that the sources, tests and docs cite exists, and DESIGN's
section numbers are unique and in order.

A citation is "§N" or "§N.M[.K]" (a list "§6.1, §6.5" is several). Citations of the paper
(Szirmay-Kalos et al. 2004) or of other papers are told apart by the words before them on the
same line ("paper", "paper's", "et al."): those are not checked. Run from anywhere:
    scripts/check_design_citations.py [REPO]
Exit status 1 lists each bad citation as file:line, or each heading out of order."""
import os
import re
import sys

repo = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
design = os.path.join(repo, "docs", "DESIGN.md")

heading = re.compile(r"^(#{2,4}) (\d+(?:\.\d+)*)\.? ")
sections, problems = [], []
for n, line in enumerate(open(design, encoding="utf-8"), 1):
    m = heading.match(line)
    if m:
        sections.append((tuple(int(p) for p in m.group(2).split(".")), n))
numbers = [s for s, _ in sections]
for (prev, _), (cur, n) in zip(sections, sections[1:]):
    if cur <= prev:
        problems.append(f"docs/DESIGN.md:{n}: section {'.'.join(map(str, cur))} after {'.'.join(map(str, prev))}")
seen = set()
for s, n in sections:
    if s in seen:
        problems.append(f"docs/DESIGN.md:{n}: section {'.'.join(map(str, s))} twice")
    seen.add(s)

# A citation: § and a number; a paper's when "paper" or "et al." comes shortly before it.
citation = re.compile(r"§(\d+(?:\.\d+)*)")
external = re.compile(r"(paper|et al\.|Veach|Kelemen|PBRT|pbrt)[^§]{0,40}(§[\d.]+[^§]{0,12}){0,3}$", re.IGNORECASE)
roots = ["src", "tests", "docs", "python", "bench", "scripts", "examples", "tools", "README.md", "CMakeLists.txt"]
suffixes = (".h", ".cpp", ".md", ".py", ".txt", ".sh", ".json")
files = []
for root in roots:
    path = os.path.join(repo, root)
    if os.path.isfile(path):
        files.append(path)
    for dirpath, _, names in os.walk(path):
        files += [os.path.join(dirpath, f) for f in names if f.endswith(suffixes)]
checked = 0
for path in files:
    rel = os.path.relpath(path, repo)
    try:
        text = open(path, encoding="utf-8").read()
    except UnicodeDecodeError:
        continue
    for n, line in enumerate(text.split("\n"), 1):
        for m in citation.finditer(line):
            if external.search(line[: m.start()]):
                continue
            checked += 1
            number = tuple(int(p) for p in m.group(1).rstrip(".").split("."))
            if number not in seen:
                problems.append(f"{rel}:{n}: cites §{m.group(1)}, which docs/DESIGN.md does not have")
if problems:
    print("\n".join(problems))
    sys.exit(1)
print(f"{checked} citations of {len(sections)} sections of docs/DESIGN.md: all exist, sections in order")
