"""dcservo.errors — the Python side of dcservo::io::ConfigError, and the warning class of run warnings."""
from __future__ import annotations

import errno
import os


class ConfigError(ValueError):
    """A scenario that cannot be loaded: the CLI's message, with its parts.

    ``str(e)`` reads ``FILE:LINE:COLUMN: key 'SECTION.KEY': PROBLEM`` exactly
    as ``dcservo run`` prints it (after ``error: ``). ``file``, ``line``,
    ``column``, ``key`` and ``problem`` hold the parts (line/column 0 and key
    "" when unknown).
    """

    def __init__(self, message: str, file: str = "", line: int = 0, column: int = 0,
                 key: str = "", problem: str = ""):
        super().__init__(message)
        self.file = file
        self.line = line
        self.column = column
        self.key = key
        self.problem = problem or message


class DcservoWarning(UserWarning):
    """A result that is not what it looks like (src/run/run_warnings.cpp, docs/scenario.md
    "Warnings"): ``code`` (estimate-off, voltage-saturation, current-limit,
    gain-on-bound), ``controller`` and the message, as in summary.json's "warnings"."""

    def __init__(self, message: str, code: str = "", controller: str = ""):
        super().__init__(message)
        self.code = code
        self.controller = controller


class ScenarioFileNotFoundError(ConfigError, FileNotFoundError):
    """A scenario file (or a file it extends) that does not exist: both a
    ConfigError, with the CLI's message, and a FileNotFoundError (errno ENOENT,
    ``filename`` the path)."""

    def __init__(self, message: str, file: str = "", line: int = 0, column: int = 0,
                 key: str = "", problem: str = ""):
        ConfigError.__init__(self, message, file, line, column, key, problem)
        self.errno = errno.ENOENT
        self.strerror = os.strerror(errno.ENOENT)
        self.filename = file

    def __str__(self) -> str:  # the CLI's message, not OSError's "[Errno 2] ..."
        return str(self.args[0]) if self.args else ""


def not_found_as_file_error(e: ConfigError, path) -> ConfigError:
    """e as a ScenarioFileNotFoundError when the file it names (or ``path``) does not exist."""
    name = e.file or (os.fsdecode(path) if path is not None else "")
    if name and not os.path.exists(name) and "cannot open" in str(e):
        return ScenarioFileNotFoundError(str(e), name, e.line, e.column, e.key, e.problem)
    return e
