"""Jitter figure of a `dcservo rt` run (docs/hardware.md).

    python3 -m dcservo.plot_rt DIR    # reads DIR/log.csv and DIR/summary.json, writes DIR/fig_jitter.png

Left: histogram of the period deviation |t_wake(k) - t_wake(k-1) - Ts|;
right: histogram of the wake-up latency t_wake(k) - (t0 + k Ts). Log-scaled
counts so the tail (p99, max) is visible. Needs numpy and matplotlib only.
"""
import json
import sys
from pathlib import Path

import numpy as np
import matplotlib.pyplot as plt

from ._plotting import use_file_backend  # the one backend policy: none on import, Agg from main()


def main(argv):
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    use_file_backend()
    d = Path(argv[0])
    log = np.genfromtxt(d / "log.csv", delimiter=",", names=True)
    ts_us = 1e6 * float(np.median(np.diff(log["t_s"]))) if log.size > 1 else 1000.0
    period = np.abs(log["period_us"][1:] - ts_us)
    latency = log["wake_latency_us"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, data, title in ((axes[0], period, "period jitter |T_k − Ts| [µs]"),
                            (axes[1], latency, "wake-up latency [µs]")):
        if data.size:
            ax.hist(data, bins=80, log=True, color="tab:blue")
            for q, style in ((50, "--"), (99, ":")):
                v = np.percentile(data, q)
                ax.axvline(v, color="k", linestyle=style, label=f"p{q} = {v:.1f} µs")
            ax.axvline(data.max(), color="tab:red", label=f"max = {data.max():.1f} µs")
            ax.legend(fontsize=8)
        ax.set_xlabel(title)
        ax.set_ylabel("samples")
    summary = d / "summary.json"
    if summary.exists():
        t = json.loads(summary.read_text()).get("timing", {})
        fig.suptitle(f"{t.get('samples', log.size)} samples, Ts = {ts_us:.0f} µs, "
                     f"overruns {t.get('overruns', '?')}", fontsize=10)
    fig.tight_layout()
    fig.savefig(d / "fig_jitter.png", dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
