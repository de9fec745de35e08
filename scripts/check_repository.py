#!/usr/bin/python3
"""Checks that the repository stands on its own (run by CTest as repository.stands_alone).

- nothing points outside the repository into ../shared, and no file cites a
  "SPEC" that users cannot read: the contract is docs/model.md;
- every "docs/model.md §N" cited in code and docs names a section that exists;
- LICENSE, CITATION.cff and CHANGELOG.md exist, and the newest CHANGELOG
  entry, CITATION.cff and VERSION name the same version.
Prints one line per problem and exits 1 if there is any.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1]
TEXT_SUFFIXES = {".hpp", ".cpp", ".h", ".py", ".md", ".toml", ".txt", ".cmake", ".sh", ".in", ".cff", ".ipynb", ".sbatch"}
SKIP_DIRS = {".git", "build", "results", "__pycache__"}
# This script names the patterns it looks for.
SELF = Path(__file__).resolve()


def text_files():
    for path in ROOT.rglob("*"):
        if any(part in SKIP_DIRS or part.startswith("build") for part in path.relative_to(ROOT).parts[:-1]):
            continue
        if path.is_file() and (path.suffix in TEXT_SUFFIXES or path.name == "CMakeLists.txt") and path.resolve() != SELF:
            yield path


def main() -> int:
    problems: list[str] = []
    model = ROOT / "docs" / "model.md"
    sections = set()
    if model.exists():
        sections = {int(m.group(1)) for m in re.finditer(r"^## (\d+)\. ", model.read_text(encoding="utf-8"), re.M)}
    else:
        problems.append("docs/model.md is missing")
    outside = re.compile(r"\.\./shared|shared/SPEC|\bSPEC\.md\b|\bSPEC section")
    cite = re.compile(r"docs/model\.md §(\d+)(?:[–-](\d+))?")
    for path in text_files():
        rel = path.relative_to(ROOT)
        for lineno, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if outside.search(line):
                problems.append(f"{rel}:{lineno}: points outside the repository: {line.strip()[:100]}")
            for m in cite.finditer(line):
                lo = int(m.group(1))
                hi = int(m.group(2) or lo)
                for n in range(lo, hi + 1):
                    if n not in sections:
                        problems.append(f"{rel}:{lineno}: cites docs/model.md §{n}, which does not exist")
    for name in ("LICENSE", "CITATION.cff", "CHANGELOG.md", "VERSION"):
        if not (ROOT / name).exists():
            problems.append(f"{name} is missing")
    if not problems:
        version = (ROOT / "VERSION").read_text().strip()
        entry = re.search(r"^## \[(\d+\.\d+\.\d+)\]", (ROOT / "CHANGELOG.md").read_text(encoding="utf-8"), re.M)
        if not entry or entry.group(1) != version:
            problems.append(f"CHANGELOG.md's newest entry is {entry.group(1) if entry else 'missing'}, VERSION is {version}")
        cff = re.search(r'^version:\s*"?([^"\n]+)"?', (ROOT / "CITATION.cff").read_text(encoding="utf-8"), re.M)
        if not cff or cff.group(1).strip() != version:
            problems.append(f"CITATION.cff's version is {cff.group(1) if cff else 'missing'}, VERSION is {version}")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
