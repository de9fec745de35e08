#!/usr/bin/python3
"""Size limits of the C++ in include/ and src/: no class over 300 lines, no
function over 120 lines (lines from the opening to the closing line, as
universal-ctags reports them). Prints each breach; exit status 1 if any.

Usage: scripts/check_sizes.py [SOURCE_DIR]
"""
import json
import pathlib
import subprocess
import sys

LIMITS = {"class": 300, "struct": 300, "function": 120}


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    files = sorted(str(p) for d in ("include", "src") for p in (root / d).rglob("*") if p.suffix in (".hpp", ".cpp"))
    out = subprocess.run(["ctags", "--output-format=json", "--fields=+ne", "--languages=C++", "-f", "-", *files],
                         check=True, capture_output=True, text=True).stdout
    breaches = []
    for line in out.splitlines():
        tag = json.loads(line)
        limit = LIMITS.get(tag.get("kind"))
        if limit is None or "end" not in tag:
            continue
        length = tag["end"] - tag["line"] + 1
        if length > limit:
            path = pathlib.Path(tag["path"]).relative_to(root)
            breaches.append(f"{path}:{tag['line']}: {tag['kind']} {tag['name']} has {length} lines (limit {limit})")
    for b in breaches:
        print(b)
    print(f"{len(files)} files checked, {len(breaches)} over the limits")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
