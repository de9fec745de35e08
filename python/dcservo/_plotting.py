"""The plotting modules' one backend policy and shared style (dcservo.plot, plot_sweep,
plot_identify, plot_rt all import it; it imports none of them, so there is no cycle).

Backend: importing a plot module never chooses a matplotlib backend (a notebook keeps its
inline plots; without a display matplotlib falls back to Agg by itself). A command line
(``python3 -m dcservo.plot`` / ``plot_identify`` / ``plot_rt``, which the CLI runs) calls
:func:`use_file_backend` first: files only, Agg.

Style: the colour of each controller type, and the CSS, decode check and embedded image of
the self-contained HTML reports (the paper's and a sweep's).
"""
from __future__ import annotations

import base64
import html
from pathlib import Path

__all__ = ["use_file_backend", "CONTROLLER_ORDER", "controller_color", "CSS", "CHECK_JS", "img"]


def use_file_backend() -> None:
    """Agg, for a command line that writes files: the one place a backend is selected."""
    import matplotlib

    matplotlib.use("Agg")


#: Controller types in legend and table order.
CONTROLLER_ORDER = ("smc-fixed", "smc-adaptive", "lqr", "pid")
_COLORS = {"smc-fixed": "tab:red", "smc-adaptive": "tab:blue", "lqr": "tab:green", "pid": "tab:orange"}
_FALLBACK = ("tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan")


def controller_color(name: str, n: int) -> str:
    """The colour of controller ``name``, the ``n``-th drawn: its type's, else a fallback by position."""
    return _COLORS.get(name, _FALLBACK[n % len(_FALLBACK)])


# --------------------------------------------------------------------------- reports
CSS = """
:root { --fg:#1d2330; --muted:#5b6475; --line:#d8dde6; --ok:#1a7f37; --bad:#b42318; --warn:#b54708; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: var(--fg); margin: 0 auto; padding: 1.2rem 1.5rem 3rem; max-width: 1400px; }
h1 { font-size: 1.6rem; margin: .2rem 0 .4rem; }
h2 { font-size: 1.25rem; margin: 2rem 0 .6rem; border-bottom: 2px solid var(--line); padding-bottom: .2rem; }
h3 { font-size: 1.05rem; margin: 1.4rem 0 .5rem; }
p.note, .muted { color: var(--muted); }
nav { position: sticky; top: 0; background: #fff; padding: .4rem 0; border-bottom: 1px solid var(--line); z-index: 2; }
nav a { margin-right: .9rem; color: #1f5fbf; text-decoration: none; white-space: nowrap; }
.tables { display: grid; grid-template-columns: repeat(auto-fit, minmax(420px, 1fr)); gap: 0 2rem; }
table { border-collapse: collapse; margin: .3rem 0 1rem; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid var(--line); padding: .25rem .6rem; text-align: right; }
th:first-child, td:first-child { text-align: left; }
thead th { background: #f3f5f9; }
table.claims td, table.claims th { text-align: left; vertical-align: top; }
table.claims td:nth-child(7), table.claims td:nth-child(8) { font-size: .85rem; color: var(--muted); }
table.claims td:nth-child(3) { font-weight: 600; }
table.claims tr.holds td:nth-child(3) { color: var(--ok); }
table.claims tr.holds-but td:nth-child(3) { color: var(--warn); }
table.claims tr.fails td:nth-child(3), p.fails { color: var(--bad); }
table.provenance td, table.stated td:first-child { text-align: left; font-size: .9rem; }
table.figures { display: inline-table; margin-right: 1.5rem; vertical-align: top; }
p.shortened, p.plot-error { background: #fff4e5; border-left: 4px solid var(--warn); padding: .4rem .7rem; font-weight: 600; }
.figs { display: grid; grid-template-columns: repeat(auto-fill, minmax(440px, 1fr)); gap: .8rem; }
figure { margin: 0; border: 1px solid var(--line); border-radius: 6px; padding: .3rem; background: #fff; }
figure.wide { grid-column: span 2; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: .85rem; color: var(--muted); padding: .2rem .3rem 0; }
@media (max-width: 940px) { figure.wide { grid-column: auto; } }
"""

# Marks the page once every embedded image has decoded (headless checks read it).
CHECK_JS = """
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var n = 0; n < imgs.length; n++) if (imgs[n].complete && imgs[n].naturalWidth > 0) ok++;
  var el = document.getElementById('render-check');
  el.setAttribute('data-images-total', imgs.length);
  el.setAttribute('data-images-decoded', ok);
  el.textContent = ok + ' of ' + imgs.length + ' figures decoded';
});
"""


def img(path: Path, caption: str, wide: bool = False) -> str:
    """A PNG embedded as a <figure> (base64), with its caption."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    cls = ' class="wide"' if wide else ""
    return (f'<figure{cls}><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")
