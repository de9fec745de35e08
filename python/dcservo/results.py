"""Results of :func:`dcservo.run` for notebooks and scripts.

:class:`RunResult` is a sequence of :class:`ControllerResult` (scenario order),
also indexable by controller name. Both print readably, render as an HTML
table of figures in Jupyter (``_repr_html_``, numbers formatted by the same
C++ rule as the CLI and report: 3 significant figures), convert to pandas
(``to_pandas()``) and plot (``plot()``, returns the matplotlib figure).

Units follow the key names: ``*_deg`` degrees, ``*_j`` joules, ``*_v`` volts,
``*_pct`` percent, ``saturation_fraction`` a share in [0, 1]; signals are the
CSV columns (``t_s`` seconds, ``theta_rad`` radians, ...).
"""
from __future__ import annotations

from typing import Iterator

def _ext():
    from . import extension
    return extension()


def _cell(value) -> str:
    """One table cell: numbers by the C++ significant-figure rule, None as '—'."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _ext()._format_number(value, 3)
    return str(value)


def figures_table(controllers, fmt: str = "html") -> str:
    """The figures of controller results as the table ``dcservo run`` prints
    (fmt: 'html', 'markdown' or 'text'); the columns are defined once, in C++."""
    return _ext()._figures_table([c.summary() for c in controllers], fmt, "dcservo-figures")


class ControllerResult:
    """One controller's run: ``name``, ``type``, ``figures`` (docs/model.md §9, the
    keys of summary.json, units in the key names) and ``signals`` ({name: NumPy
    array}, the CSV columns: ``t_s`` [s], ``theta_rad`` [rad], ``voltage_v`` [V], ...)
    and ``moves`` (summary.json's "moves": one dict per segment of a move or step
    reference, docs/model.md §9 "Figures per move"; empty for other references)."""

    __slots__ = ("name", "type", "figures", "signals", "moves")

    def __init__(self, name: str, type: str, figures: dict, signals: dict, moves: list | None = None):
        self.name, self.type, self.figures, self.signals = name, type, figures, signals
        self.moves = list(moves or [])

    def summary(self) -> dict:
        """The object summary.json holds for this controller: {"type", "name", ...figures[, "moves"]}."""
        out = {"type": self.type, "name": self.name, **self.figures}
        if self.moves:
            out["moves"] = self.moves
        return out

    def __getitem__(self, key: str):
        if key in self.signals:
            return self.signals[key]
        return self.figures[key]

    def to_pandas(self):
        """The time series as a pandas DataFrame: one column per signal (units in the
        names: t_s [s], theta_rad [rad], voltage_v [V], ...), one row per sample."""
        import pandas as pd
        return pd.DataFrame({k: v for k, v in self.signals.items()})

    def plot(self, figure: str = "angle", ax=None, fig=None):
        """Draws one figure of the paper's set ('angle', 'error', 'estimates', 'rho',
        'voltage', 'phase', 'energy') or 'moves' for this controller; returns the matplotlib Figure."""
        from . import plot as _plot
        if figure == "moves":
            return _plot.plot_moves(self, ax=ax, fig=fig)
        return _plot.plot(figure, {self.name: self.signals}, ax=ax, fig=fig)

    def __repr__(self) -> str:
        f = self.figures
        return (f"ControllerResult(name={self.name!r}, type={self.type!r}, "
                f"rms_error_deg={f.get('rms_error_deg')!r}, energy_paper_j={f.get('energy_paper_j')!r}, "
                f"samples={f.get('samples')!r})")

    def _repr_html_(self) -> str:
        return figures_table([self], "html")


class RunResult:
    """The results of :func:`dcservo.run`: a sequence of ControllerResult (scenario
    order), also indexable by controller name; ``scenario`` is summary.json's
    "scenario", ``provenance`` its "provenance" (version, git revision, the full
    resolved scenario, integrator, duration run)."""

    def __init__(self, scenario: dict, controllers: list[ControllerResult], provenance: dict | None = None,
                 warnings: list[dict] | None = None):
        self.scenario = scenario
        self.controllers = controllers
        self.provenance = provenance or {}
        #: summary.json's "warnings": [{"code", "controller", "message"}], [] when there are none
        self.warnings = list(warnings or [])

    def __iter__(self) -> Iterator[ControllerResult]:
        return iter(self.controllers)

    def __len__(self) -> int:
        return len(self.controllers)

    def __getitem__(self, key):
        if isinstance(key, str):
            for c in self.controllers:
                if c.name == key:
                    return c
            raise KeyError(f"no controller named {key!r} (have: {', '.join(self.names)})")
        return self.controllers[key]

    @property
    def moves(self) -> list[dict]:
        """The figures per move of every controller (docs/model.md §9, "Figures per
        move"): one dict per controller and segment, with a ``controller`` key first,
        ready for ``pandas.DataFrame(result.moves)``. Null figures are None."""
        return [{"controller": c.name, **m} for c in self.controllers for m in c.moves]

    @property
    def names(self) -> list[str]:
        """Controller names in scenario order."""
        return [c.name for c in self.controllers]

    def summary(self) -> dict:
        """The same object as the CLI's summary.json."""
        out = {"scenario": self.scenario, "controllers": [c.summary() for c in self.controllers],
               "diverged": any(c.figures.get("diverged") for c in self.controllers)}
        if self.provenance:
            out["provenance"] = self.provenance
        if self.warnings:
            out["warnings"] = self.warnings
        return out

    def to_pandas(self, signals: bool = False):
        """pandas DataFrame of the figures (one row per controller, indexed by name;
        units in the column names), or with ``signals=True`` every time series in long
        form (a ``controller`` column, then t_s [s], theta_rad [rad], ...)."""
        import pandas as pd
        if signals:
            frames = []
            for c in self.controllers:
                df = c.to_pandas()
                df.insert(0, "controller", c.name)
                frames.append(df)
            return pd.concat(frames, ignore_index=True)
        rows = [{"type": c.type, **c.figures} for c in self.controllers]
        return pd.DataFrame(rows, index=pd.Index(self.names, name="controller"))

    def table(self, fmt: str = "text") -> str:
        """The figures as a 'text', 'markdown' or 'html' table (3 significant figures)."""
        return figures_table(self.controllers, fmt)

    def plot(self, figure: str = "angle", ax=None, fig=None):
        """Draws one figure of the paper's set ('angle', 'error', 'estimates', 'rho',
        'voltage', 'phase', 'energy') or 'moves' (θ, θ_d, the settling band and the
        settling marks of each segment) with every controller; returns the matplotlib Figure."""
        from . import plot as _plot
        if figure == "moves":
            return _plot.plot_moves(self, ax=ax, fig=fig)
        return _plot.plot(figure, self, ax=ax, fig=fig)

    def __repr__(self) -> str:
        dur = self.provenance.get("duration_run_s")
        extra = f", duration_run_s={dur!r}" if dur is not None else ""
        return f"RunResult({self.scenario.get('name')!r}, controllers={self.names}{extra})"

    def _repr_html_(self) -> str:
        p = self.provenance
        name = self.scenario.get("name", "")
        meta = ""
        if p:
            meta = (f"<p style=\"color:#5b6475;font-size:90%\">dcservo {p.get('dcservo_version')} "
                    f"({p.get('git_revision')}), {p.get('integrator')}, "
                    f"{_cell(p.get('duration_run_s'))} s run</p>")
        import html
        return f"<p><b>{html.escape(str(name))}</b></p>{meta}{figures_table(self.controllers, 'html')}"
