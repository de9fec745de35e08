"""dcservo.sweeps — Monte Carlo sweeps (docs/sweeps.md) as a pandas DataFrame.

``sweep(spec)`` runs a sweep file (or a dict with the same keys) on every
core of this machine; ``sweep(spec, client)`` sends it to a
``dask.distributed`` cluster as shards of about ``seconds_per_shard`` of work
each (a task costs Dask 0.2–1 ms, so one task per run would double the
cost), gathered as they complete. Either way the rows are those of
``dcservo sweep``'s runs.csv, in the same order, with the same digits: every
shard runs the same C++ (``dcservo._dcservo._sweep_shard_rows``) from the
sweep and scenario texts, so workers need no files.
"""
from __future__ import annotations

import io
import os
import time
from typing import Any, Mapping

from .scenario import to_toml

__all__ = ["sweep", "load_sweep", "SweepSource"]


class SweepSource:
    """The texts a sweep depends on: the sweep file's and the base scenario's, with their names."""

    __slots__ = ("sweep_text", "sweep_source", "scenario_text", "scenario_source")

    def __init__(self, sweep_text: str, sweep_source: str, scenario_text: str, scenario_source: str):
        self.sweep_text, self.sweep_source = sweep_text, sweep_source
        self.scenario_text, self.scenario_source = scenario_text, scenario_source

    def args(self) -> tuple[str, str, str, str]:
        return (self.sweep_text, self.sweep_source, self.scenario_text, self.scenario_source)


def _read(path: str) -> str:
    """The file through the CLI's bounded reader (a regular file of at most 16 MiB; /dev/zero or a
    FIFO raise ConfigError at once, unread)."""
    from . import extension
    return extension()._read_input(os.fsencode(path)).decode("utf-8")


def _standalone(text: str, source: str) -> str:
    """The base scenario with `extends` resolved here, so that a worker on
    another host needs no files; a scenario that does not load is sent as it
    is, for the C++ sweep loader to report with the sweep file's line."""
    if "extends" not in text:
        return text
    from . import extension
    try:
        return extension()._resolved_text(text, source)
    except ValueError:
        return text


def load_sweep(spec: Any) -> SweepSource:
    """A sweep file path, or a dict {"scenario": path or scenario dict, "runs", "seed", "vary": [...]}."""
    if isinstance(spec, (str, os.PathLike)):
        path = os.fspath(spec)
        text = _read(path)
        import tomllib
        scenario = tomllib.loads(text).get("scenario")
        if not isinstance(scenario, str):
            # let the C++ loader give its message
            return SweepSource(text, path, "", "")
        base = scenario if os.path.isabs(scenario) else os.path.join(os.path.dirname(path), scenario)
        base = os.path.normpath(base)
        return SweepSource(text, path, _standalone(_read(base), base), base)
    if isinstance(spec, Mapping):
        d = dict(spec)
        scenario = d.get("scenario")
        if isinstance(scenario, Mapping):
            scenario_source = "<scenario dict>"
            scenario_text = _standalone(to_toml(scenario), scenario_source)
            d["scenario"] = scenario_source
        elif isinstance(scenario, (str, os.PathLike)):
            scenario_source = os.fspath(scenario)
            scenario_text = _standalone(_read(scenario_source), scenario_source)
            d["scenario"] = scenario_source
        else:
            raise TypeError("spec['scenario'] must be a scenario path or dict")
        return SweepSource(to_toml(d), "<sweep dict>", scenario_text, scenario_source)
    raise TypeError(f"spec must be a sweep file path or a dict, got {type(spec).__name__}")


def _shard_rows(args: tuple[str, str, str, str], index: int, count: int, jobs: int = 1) -> tuple[int, bytes]:
    """One shard's runs.csv rows (runs on a Dask worker; importable by name)."""
    from . import extension
    return index, extension()._sweep_shard_rows(*args, index, count, jobs)


def _interleave(parts: list[bytes], per_run: int, runs: int) -> bytes:
    """Rows of shards 0…N−1 (each in run order) back into run order: run r is in shard r mod N."""
    count = len(parts)
    lines = [p.splitlines(keepends=True) for p in parts]
    out = []
    pos = [0] * count
    for r in range(runs):
        k = r % count
        out.extend(lines[k][pos[k]:pos[k] + per_run])
        pos[k] += per_run
    return b"".join(out)


def sweep(spec: Any, client: Any = None, *, jobs: int = 0, seconds_per_shard: float = 1.0,
          shards: int | None = None, csv_text: bool = False):
    """Runs a sweep; returns a pandas DataFrame with the rows of runs.csv.

    ``spec``: a sweep file path or a dict with its keys. ``client``: a
    ``dask.distributed.Client`` or None (this machine, ``jobs`` threads, 0 =
    every core). With a client the runs go out as ``shards`` shards (default:
    enough for ``seconds_per_shard`` of work each, from the time of run 0 on
    this machine). ``csv_text=True`` returns the runs.csv text instead.
    Raises ConfigError like ``dcservo sweep``.
    """
    from . import extension
    ext = extension()
    src = load_sweep(spec)
    info = ext._sweep_info(*src.args())
    runs, per_run, header = info["runs"], info["controllers"], info["header"].encode()
    if client is None:
        body = ext._sweep_shard_rows(*src.args(), 0, 1, jobs)
    else:
        if shards is None:
            start = time.perf_counter()
            ext._sweep_run_rows(*src.args(), 0)
            per_run_s = max(time.perf_counter() - start, 1e-6)
            shards = int(min(runs, max(1, round(runs * per_run_s / seconds_per_shard))))
        shards = int(max(1, min(shards, runs)))
        from distributed import as_completed
        args = src.args()
        futures = [client.submit(_shard_rows, args, k, shards, 1, pure=False) for k in range(shards)]
        parts: list[bytes] = [b""] * shards
        for future in as_completed(futures):
            index, rows = future.result()
            parts[index] = rows
            future.release()
        body = _interleave(parts, per_run, runs)
    text = header + body
    if csv_text:
        return text.decode()
    import pandas as pd
    return pd.read_csv(io.BytesIO(text), float_precision="round_trip")  # every digit, as written
