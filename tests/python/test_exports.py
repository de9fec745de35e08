"""The module's public surface (python/dcservo/__init__.py): __all__ and dir()
name the API only, every name resolves, and dcservo.data_path finds the
bundled scenario files."""
from __future__ import annotations

import subprocess
import sys

import pytest

import dcservo

from conftest import SOURCE_DIR

HELPERS = {"Any", "Mapping", "importlib", "os", "sys", "annotations"}


def test_all_and_dir_hold_no_helpers():
    assert not HELPERS & set(dcservo.__all__)
    assert not HELPERS & set(dir(dcservo))
    assert not [n for n in dir(dcservo) if n.startswith("_") and n != "__version__"]


def test_namespace_holds_no_public_helpers():
    """Not only dir(): the module's own namespace (what ``from dcservo import *`` without
    __all__, or a look at vars(), would show) names no imported helper."""
    public = {n for n in vars(dcservo) if not n.startswith("_")}
    modules = {n for n in public if type(getattr(dcservo, n)).__name__ == "module"}
    assert public - modules <= set(dcservo.__all__), sorted(public - modules - set(dcservo.__all__))


def test_every_public_name_resolves():
    for name in dcservo.__all__:
        assert getattr(dcservo, name) is not None, name
    assert dcservo.__version__ == (SOURCE_DIR / "VERSION").read_text().strip()


def test_dir_is_all_plus_submodules():
    extra = set(dir(dcservo)) - set(dcservo.__all__) - {"__version__"}
    for name in extra:
        assert type(getattr(dcservo, name)).__name__ == "module", name


def test_dir_clean_in_a_fresh_interpreter():
    """What a user sees right after `import dcservo` (before anything is loaded lazily)."""
    out = subprocess.run([sys.executable, "-c", "import dcservo; print(' '.join(dir(dcservo)))"],
                         capture_output=True, text=True, check=True).stdout.split()
    assert not HELPERS & set(out), out
    assert "run" in out and "data_path" in out and "DcMotor" in out


def test_data_path_finds_the_bundled_files():
    case = dcservo.data_path("scenarios/paper/case-2-2.toml")
    assert case.is_file() and case.read_bytes() == (SOURCE_DIR / "scenarios/paper/case-2-2.toml").read_bytes()
    assert dcservo.data_path("examples/lab-motor.toml").is_file()
    assert (dcservo.data_path() / "scenarios" / "paper").is_dir()
    assert dcservo.run(dcservo.data_path("scenarios/paper/case-1-1.toml"))  # a Path is a scenario path


def test_data_path_of_a_missing_file_is_file_not_found():
    with pytest.raises(FileNotFoundError, match="no-such.toml"):
        dcservo.data_path("scenarios/no-such.toml")
