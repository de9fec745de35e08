"""Where the bundled scenario files and the example motor are (dcservo.data_path)."""
from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _roots():
    """Candidate data folders, most specific first: the wheel's copy inside the
    package (pip), <prefix>/share/dcservo next to an installed package
    (cmake --install, the .deb: <prefix>/lib/python3/dist-packages/dcservo),
    then the source tree the package or its build copy sits in."""
    yield _PACKAGE / "_data"
    for parent in list(_PACKAGE.parents)[:6]:
        yield parent / "share" / "dcservo"
    for parent in list(_PACKAGE.parents)[:4]:
        yield parent


def data_path(name: str = "") -> Path:
    """The path of a bundled data file, e.g. ``data_path("scenarios/paper/case-2-2.toml")``
    or ``data_path("examples/lab-motor.toml")``; without a name, the folder that holds
    ``scenarios/`` and ``examples/``. Works from a pip install, an installed prefix, the
    Debian package and the source tree alike. Raises FileNotFoundError if none holds it."""
    tried = []
    for root in _roots():
        if (root / "scenarios" / "paper").is_dir() and (root / "examples" / "lab-motor.toml").is_file():
            path = root / name if name else root
            if path.exists():
                return path
        tried.append(str(root))
    raise FileNotFoundError(f"dcservo data file {name!r} not found; looked in: {', '.join(tried)}")
