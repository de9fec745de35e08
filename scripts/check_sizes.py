#!/usr/bin/python3
"""Size limits of the C++ in include/, src/ and python/ (the bindings): no class over 300 lines, no
function over 120 lines (lines from the opening to the closing line, as
universal-ctags reports them). Prints each breach; exit status 1 if any.

Usage: scripts/check_sizes.py [SOURCE_DIR]
"""
import json
import pathlib
import subprocess
import sys

LIMITS = {"class": 300, "struct": 300, "function": 120}
# Breaches to split next, each named: listed here they are reported but do not
# fail the check; any other breach does (and a listed one that is gone must leave the list).
KNOWN: set[tuple[str, str]] = {
    # the hybrid plant's modes, events and energies belong in hybrid_zoh.hpp's mode objects, not in DcMotor
    ("include/dcservo/dc_motor.hpp", "DcMotor"),
}


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    files = sorted(str(p) for d in ("include", "src", "python") for p in (root / d).rglob("*") if p.suffix in (".hpp", ".cpp"))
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
            breaches.append((str(path), tag["name"], f"{path}:{tag['line']}: {tag['kind']} {tag['name']} has {length} lines (limit {limit})"))
    new = [b for b in breaches if (b[0], b[1]) not in KNOWN]
    gone = KNOWN - {(b[0], b[1]) for b in breaches}
    for b in breaches:
        print(("known: " if (b[0], b[1]) in KNOWN else "") + b[2])
    for g in sorted(gone):
        print(f"{g[0]}: {g[1]} is within the limits now: remove it from KNOWN")
    print(f"{len(files)} files checked, {len(breaches)} over the limits ({len(new)} not in KNOWN)")
    return 1 if new or gone else 0


if __name__ == "__main__":
    sys.exit(main())
