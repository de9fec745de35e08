"""dcservo.plot_identify — fit.png of ``dcservo identify`` and pareto.png of ``dcservo tune``.

Command line (used by the C++ commands)::

    python3 -m dcservo.plot_identify fit DIR      # DIR/fit.csv -> DIR/fit.png
    python3 -m dcservo.plot_identify pareto DIR   # DIR/pareto.csv -> DIR/pareto.png

fit.png: the logged and the simulated angle, the simulated velocity beside the
zero-phase filtered velocity of the log, and the angle residual, with the
held-out tail shaded. pareto.png: RMS error against energy (Eq. 40) of each
controller tuned for a range of energy weights W, one curve per controller.
Needs numpy and matplotlib only.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import matplotlib.pyplot as plt

from ._plotting import use_file_backend  # the one backend policy: none on import, Agg from main()


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, encoding="utf-8") as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def plot_fit(folder: str | Path) -> Path:
    folder = Path(folder)
    d = _read_csv(folder / "fit.csv")
    ident = json.loads((folder / "identification.json").read_text(encoding="utf-8"))
    t = d["t_s"]
    split = t[min(int(ident.get("fit_samples", len(t))), len(t) - 1)]
    fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    ax[0].plot(t, d["angle_rad"], label="logged", lw=1.0)
    ax[0].plot(t, d["simulated_angle_rad"], "--", label="model, open loop", lw=1.0)
    ax[0].set_ylabel("angle [rad]")
    ax[1].plot(t, d["filtered_velocity_rad_per_s"], label="log, zero-phase filtered", lw=0.8)
    ax[1].plot(t, d["simulated_velocity_rad_per_s"], "--", label="model", lw=0.8)
    ax[1].set_ylabel("velocity [rad/s]")
    ax[2].plot(t, d["residual_rad"], lw=0.8, color="k")
    ax[2].set_ylabel("residual [rad]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.axvspan(split, t[-1], color="0.9", zorder=0)
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="best")
    ax[1].legend(loc="best")
    ax[0].set_title(
        "A = %.4g ± %.2g 1/s, B = %.5g ± %.2g rad/s²/V, fit %.2f %% (shaded: held out)"
        % (ident["a_per_s"], ident["a_per_s_ci95"] or float("nan"), ident["b_rad_per_s2_per_v"],
           ident["b_rad_per_s2_per_v_ci95"] or float("nan"), ident["fit_percent"] or float("nan")))
    fig.tight_layout()
    out = folder / "fit.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_pareto(folder: str | Path) -> Path:
    folder = Path(folder)
    with open(folder / "pareto.csv", encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    col = {n: i for i, n in enumerate(header)}
    fig, ax = plt.subplots(figsize=(7, 5))
    for name in dict.fromkeys(r[col["controller"]] for r in rows):
        pts = sorted((float(r[col["energy_paper_j"]]), float(r[col["rms_error_deg"]]), float(r[col["energy_weight"]]))
                     for r in rows if r[col["controller"]] == name)
        e = [p[0] for p in pts]
        rms = [p[1] for p in pts]
        ax.plot(e, rms, "o-", label=name)
        for x, y, w in pts:
            ax.annotate("W=%g" % w, (x, y), fontsize=7, alpha=0.6)
    ax.set_xlabel("energy_paper_j [J] (Eq. 40)")
    ax.set_ylabel("rms_error_deg [°]")
    ax.set_title("Tuned for J = rms + W·energy, mean over the scenario set")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    out = folder / "pareto.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in ("fit", "pareto"):
        print("usage: python3 -m dcservo.plot_identify fit|pareto DIR", file=sys.stderr)
        return 2
    use_file_backend()
    (plot_fit if argv[0] == "fit" else plot_pareto)(argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
