#!/usr/bin/env python3
"""Every ```cpp block in docs/*.md must be a verbatim excerpt of a source file
the build compiles (under plugins/, core/, app/, tests/ or docs/examples/), so
documentation snippets cannot drift from code that builds.

usage: check_snippets.py SOURCE_DIR"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
sources = []
for folder in ["core", "plugins", "app", "tests", "docs/examples"]:
    for path in (root / folder).rglob("*"):
        if path.suffix in {".h", ".cpp"} and "build" not in path.parts:
            sources.append(path.read_text(encoding="utf-8", errors="replace"))
corpus = "\n".join(sources)
failures = []
count = 0
for doc in sorted((root / "docs").rglob("*.md")):
    text = doc.read_text(encoding="utf-8")
    for match in re.finditer(r"```(?:cpp|c\+\+)\n(.*?)```", text, re.S):
        count += 1
        snippet = match.group(1).rstrip("\n")
        if snippet not in corpus:
            line = text[: match.start()].count("\n") + 1
            failures.append(f"{doc.relative_to(root)}:{line}: this cpp block is not an excerpt of any compiled file")
for failure in failures:
    print(failure)
print(f"{count} cpp snippets checked, {len(failures)} not found in the sources")
sys.exit(1 if failures else 0)
