#!/usr/bin/python3
"""One name per quantity (docs/names.md): every entry of a field list in
include/ and src/, `field("KEY", &S::MEMBER, …)` or `slice("KEY", &S::MEMBER, …)`,
names its member like its key (KEY == MEMBER), and so does every signal
column read from a member, `signal_column("COLUMN", &R::MEMBER, …)` of
sample_record.hpp (COLUMN == MEMBER; a computed_column has no member), and
every log.csv column `log_column(NAME, &V::MEMBER, …)` of src/rt, NAME being
"COLUMN" or `signal_name(&R::COLUMN)`. The exceptions are listed below with
their reason, as in docs/names.md; any other mismatch fails, and so does a
listed exception that no longer occurs. Prints one line per problem.

Usage: scripts/check_field_names.py [SOURCE_DIR]
"""
import pathlib
import re
import sys

# (key, member): why the member cannot be spelt like the key.
EXCEPTIONS = {
    # the key is the integrator asked for (auto, exact, rk4); Scenario::integrator is the one that runs
    ("integrator", "integrator_choice"),
    # one key, two members: the sine's amplitude (amplitude_rad) and the step's height
    ("amplitude_rad", "height_rad"),
    # slices: element 2 of the arrays initial_estimate and prior_covariance has a key of its own
    ("initial_load_estimate", "initial_estimate"),
    ("load_prior_covariance", "prior_covariance"),
}
ENTRY = re.compile(r'\b(?:field|slice|signal_column)\(\s*"([^"]+)"\s*,\s*&[\w:<>]+::(\w+)\b'
                   r'|\blog_column\(\s*(?:"([^"]+)"|signal_name\(&[\w:<>]+::(\w+)\))\s*,\s*&[\w:<>]+::(\w+)\b')
# a log.csv column named by another list (motor_log_column(...).name): checked there, not here


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    seen: set[tuple[str, str]] = set()
    problems = []
    entries = 0
    for path in sorted(p for d in ("include", "src") for p in (root / d).rglob("*") if p.suffix in (".hpp", ".cpp")):
        text = path.read_text(encoding="utf-8")
        for m in ENTRY.finditer(text):
            entries += 1
            key = m.group(1) or m.group(3) or m.group(4)
            member = m.group(2) or m.group(5)
            if key == member:
                continue
            line = text.count("\n", 0, m.start()) + 1
            if (key, member) in EXCEPTIONS:
                seen.add((key, member))
            else:
                problems.append(f"{path.relative_to(root)}:{line}: key or column '{key}' reaches member '{member}' "
                                f"(spell the member like the key, or list the exception here and in docs/names.md)")
    problems += [f"listed exception ('{k}', '{m}') no longer occurs: remove it" for k, m in sorted(EXCEPTIONS - seen)]
    for p in problems:
        print(p)
    print(f"{entries} field list and column entries checked, {len(problems)} problems")
    return 1 if problems or entries == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
