#!/usr/bin/env python3
"""Flows, pressures and volumes of a run against time, from its fluid_series.csv.

Usage: python3 contrib/plot_circulation.py <output directory> [file.png]

Three panels: the flows (flow meters meter_<name>_Q, Windkessels and pressure
sources <name>_Q_mL_per_s), the pressures (probes <name>_p, Windkessels
<name>_p_wk_mmHg and <name>_p_mmHg, sources <name>_p_sampled_mmHg) and the
volumes through the flow meters (meter_<name>_volume). Writes
<output directory>/circulation.png unless a file is given. Needs matplotlib.
"""
import csv
import os
import sys


def columns(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    return {name: [float(r[i]) for r in data] for i, name in enumerate(header)}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    directory = sys.argv[1]
    series = os.path.join(directory, "fluid_series.csv")
    if not os.path.exists(series):
        sys.exit("plot_circulation.py: no fluid_series.csv in " + directory)
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(directory, "circulation.png")
    c = columns(series)
    panels = [
        ("flow", [k for k in c if (k.startswith("meter_") and k.endswith("_Q")) or k.endswith("_Q_mL_per_s")]),
        ("pressure", [k for k in c if (k.endswith("_p") and k != "p") or k.endswith("_mmHg")]),
        ("volume", [k for k in c if k.startswith("meter_") and k.endswith("_volume")]),
    ]
    panels = [(title, keys) for title, keys in panels if keys]
    if not panels:
        sys.exit("plot_circulation.py: " + series + " has no flow meter, probe, Windkessel or source columns")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 3 * len(panels)), sharex=True, squeeze=False)
    for ax, (title, keys) in zip(axes[:, 0], panels):
        for k in keys:
            ax.plot(c["t"], c[k], label=k)
        ax.set_ylabel(title + " (units of the column)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote " + out)


if __name__ == "__main__":
    main()
