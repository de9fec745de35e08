"""Shared fixtures of the Python tests.

Environment (set by tests/cmake/python.cmake; guessed from the build tree otherwise):
  PYTHONPATH=<build>/python   the package with the compiled dcservo._dcservo
  DCSERVO_CLI                 the `dcservo` executable of the same build
  DCSERVO_SOURCE_DIR          the repository (scenarios/)
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import dcservo

SOURCE_DIR = Path(os.environ.get("DCSERVO_SOURCE_DIR", Path(__file__).resolve().parents[2]))
PACKAGE_PARENT = Path(dcservo.__file__).resolve().parent.parent  # <build>/python
#: The paper cases: every scenarios/paper/*.toml (the one place they are defined), by file stem.
PAPER_CASES = tuple(sorted(p.stem for p in (SOURCE_DIR / "scenarios" / "paper").glob("*.toml")))


def paper_profiles(paper_folder: Path) -> list[str]:
    """The sensor profiles a `dcservo paper` folder holds, as its summary.json lists them."""
    return list(load_json(paper_folder / "summary.json")["scenario"]["profiles"])
CHROMIUM = Path(os.environ.get("DCSERVO_CHROMIUM", "/usr/bin/chromium"))


def _cli_path() -> Path:
    env = os.environ.get("DCSERVO_CLI")
    if env:
        return Path(env)
    return PACKAGE_PARENT.parent / "dcservo"  # <build>/dcservo next to <build>/python


@pytest.fixture(scope="session")
def cli() -> Path:
    path = _cli_path()
    if not path.exists():
        pytest.fail(f"the dcservo CLI is not at {path}: build it, or set DCSERVO_CLI")
    return path


@pytest.fixture(scope="session")
def source_dir() -> Path:
    return SOURCE_DIR


def run_cli(cli: Path, *args: str, check: bool = True, env: dict | None = None) -> subprocess.CompletedProcess:
    full_env = dict(os.environ)
    full_env.update(env or {})
    proc = subprocess.run([str(cli), *args], capture_output=True, text=True, env=full_env, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{cli} {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def run_module(*args: str, env: dict | None = None, cwd: Path | None = None,
               timeout: float = 600) -> subprocess.CompletedProcess:
    """python3 -m <args> with this interpreter and the package under test on PYTHONPATH."""
    full_env = dict(os.environ)
    full_env["PYTHONPATH"] = str(PACKAGE_PARENT)
    full_env["PYTHONDONTWRITEBYTECODE"] = "1"
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, env=full_env,
                          cwd=cwd, timeout=timeout)


@pytest.fixture(scope="session")
def paper_dir(cli, tmp_path_factory) -> Path:
    """`dcservo paper --duration 1` with figures and report.html, plotted by this package."""
    out = tmp_path_factory.mktemp("paper") / "paper"
    run_cli(cli, "paper", "--duration", "1", "--out", str(out),
            env={"DCSERVO_PYTHON_PATH": str(PACKAGE_PARENT), "PYTHONDONTWRITEBYTECODE": "1"})
    return out


def load_json(path: Path) -> dict:
    with open(path, encoding="utf-8") as f:
        return json.load(f)
