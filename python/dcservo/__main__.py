"""python3 -m dcservo — the ``dcservo`` command line itself (run, paper, keys, ...).

The arguments go to the same C++ entry point as the ``dcservo`` program
(src/cli/main.cpp, compiled into ``dcservo._dcservo``), so both take the same
subcommands and flags and give the same output and exit status. A pip install
also provides it as the console command ``dcservo``.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Runs ``dcservo`` with ``argv`` (default: sys.argv[1:]); returns the exit status."""
    from . import extension

    args = list(sys.argv[1:] if argv is None else argv)
    # The C++ side draws figures by running `-m dcservo.plot` with a Python: this package, this interpreter.
    os.environ.setdefault("DCSERVO_PYTHON_PATH", str(Path(__file__).resolve().parent.parent))
    words = [a for a in args if not a.startswith("-")]
    if words[:1] == ["analyze"]:  # frequency-domain analysis is Python (SciPy): dcservo.analyze
        from .analyze import main as analyze_main
        rest = list(args)
        rest.remove("analyze")
        return analyze_main(rest)
    if words[:1] == ["paper"] and not any(a == "--python" or a.startswith("--python=") for a in args):
        args += ["--python", sys.executable]
    sys.stdout.flush()
    sys.stderr.flush()
    return extension()._cli(["dcservo", *args])


if __name__ == "__main__":
    sys.exit(main())
