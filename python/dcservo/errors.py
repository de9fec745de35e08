"""dcservo.errors — the Python side of dcservo::io::ConfigError."""
from __future__ import annotations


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
