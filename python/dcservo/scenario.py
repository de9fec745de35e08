"""dcservo.scenario — a scenario dict (the TOML keys of docs/model.md §10) as TOML text.

The compiled loader reads TOML only, so ``dcservo.run(dict)`` serialises the
dict with :func:`to_toml` and loads the text with the same C++ loader as the
CLI: every key is validated by the same schema, with the same messages (the
line numbers then refer to the generated text, see ``to_toml``).

Mapping: dict → table (``[a.b]``), list of dicts → array of tables
(``[[controller]]``), list of numbers → array, str/bool/int/float → the TOML
value (floats with ``repr`` precision, so every double round-trips exactly).
"""
from __future__ import annotations

import math
import os
import re
from typing import Any, Mapping

__all__ = ["to_toml", "is_scenario_path"]

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: Any) -> str:
    if not isinstance(k, str):
        raise TypeError(f"scenario keys must be strings, got {k!r}")
    return k if _BARE.match(k) else _string(k)


def _string(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\r":
            out.append("\\r")
        elif o < 0x20 or o == 0x7F:
            out.append(f"\\u{o:04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        text = float.__repr__(float(v))  # shortest round-trip form, also for NumPy floats
        return text if any(c in text for c in ".eE") else text + ".0"
    if hasattr(v, "item") and callable(v.item) and getattr(v, "shape", None) == ():
        return _value(v.item(), where)  # NumPy scalar
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, os.PathLike):
        return _string(os.fspath(v))
    if isinstance(v, (list, tuple)) or (hasattr(v, "tolist") and hasattr(v, "shape")):
        items = v.tolist() if hasattr(v, "tolist") else v
        return "[" + ", ".join(_value(x, where) for x in items) + "]"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_value(x, where)}" for k, x in v.items()) + "}"
    raise TypeError(f"scenario value at '{where}' has unsupported type {type(v).__name__}")


def _is_table_array(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, Mapping) for x in v)


def _emit(table: Mapping, path: list[str], lines: list[str]) -> None:
    nested = []
    for k, v in table.items():
        if isinstance(v, Mapping) or _is_table_array(v):
            nested.append((k, v))
        else:
            lines.append(f"{_key(k)} = {_value(v, '.'.join(path + [str(k)]))}")
    for k, v in nested:
        sub = path + [_key(k)]
        if isinstance(v, Mapping):
            lines.append("")
            lines.append("[" + ".".join(sub) + "]")
            _emit(v, sub, lines)
        else:
            for item in v:
                lines.append("")
                lines.append("[[" + ".".join(sub) + "]]")
                _emit(item, sub, lines)


def to_toml(scenario: Mapping) -> str:
    """The TOML text of a scenario dict (keys as in ``scenarios/*.toml``)."""
    if not isinstance(scenario, Mapping):
        raise TypeError(f"a scenario dict is a mapping, got {type(scenario).__name__}")
    lines: list[str] = []
    _emit(scenario, [], lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def is_scenario_path(x: Any) -> bool:
    return isinstance(x, (str, bytes, os.PathLike))
