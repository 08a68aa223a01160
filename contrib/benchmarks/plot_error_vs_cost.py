#!/usr/bin/python3
"""Error against cost plots from the study tables (needs Debian's
python3-matplotlib):
  beam: |tip z - 4.17 mm| against DoFs, wall time and memory for P1 and P2,
        from doc/tables/beam.md (structure_study.py beam)
        -> doc/beam_error_vs_cost.png
  lv:   |endo apex z - reference| against DoFs, wall time and memory for the
        Land problems 2 and 3 (P2), from doc/tables/lv.md
        (structure_study.py lv) -> doc/lv_error_vs_cost.png
Usage: /usr/bin/python3 contrib/benchmarks/plot_error_vs_cost.py [beam|lv]"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def table(name):
    """Rows of a Markdown table as lists of cell strings, header first."""
    rows = []
    for line in open(os.path.join(ROOT, "doc", "tables", name + ".md")):
        if line.startswith("|") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def plot(series, ylabel, title, out):
    """series: {label: [(dofs, wall, memory, error), ...]}"""
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    for label, data in sorted(series.items()):
        # each panel takes the points whose cost in it was measured
        for k, (a, kind) in enumerate(zip(ax, ("loglog", "loglog", "semilogy"))):
            pts = [(d[k], d[3]) for d in data if d[k] == d[k] and d[3] == d[3]]
            if pts:
                x, err = zip(*pts)
                getattr(a, kind)(x, err, "o-", label=label)  # memory spans less than a decade: linear x
    for a, xl in zip(ax, ("DoFs", "wall time (s)", "memory (MB, per rank)")):
        a.set_xlabel(xl)
        a.set_ylabel(ylabel)
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


def number(s):
    try:
        return float(s)
    except ValueError:
        return float("nan")


def beam():
    rows = table("beam")
    head = rows[0]
    col = {h: i for i, h in enumerate(head)}
    series = {}
    for r in rows[1:]:
        series.setdefault(r[0], []).append((number(r[col["DoFs"]]), number(r[col["wall (s)"]]),
                                            number(r[col.get("memory (MB)", col["wall (s)"])]),
                                            abs(number(r[col["z - 4.17"]]))))
    plot(series, "|tip z - 4.17| (mm)", "Land 2015 problem 1, Beta = 50 C (structure_study.py beam, 1 rank)",
         os.path.join(ROOT, "doc", "beam_error_vs_cost.png"))


def lv():
    rows = table("lv")
    col = {h: i for i, h in enumerate(rows[0])}
    series = {}
    for r in rows[1:]:
        if r[col["ranks"]] != "1":  # the error-cost trade on one rank; the 2-rank row is the speed-up
            continue
        label = ("problem 2" if "passive" in r[0] else "problem 3") + ", " + r[col["formulation"]].split(",")[0] \
            + (" (Beta %s)" % r[col["formulation"]].split(",")[1].split()[1] if "," in r[col["formulation"]] else "")
        series.setdefault(label, []).append((number(r[col["DoFs"]]), number(r[col["wall (s)"]]),
                                             number(r[col["memory per rank (MB)"]]),
                                             abs(number(r[rows[0].index("error")]))))  # the first: endo apex
    plot(series, "|endo apex z - reference| (mm)",
         "Land 2015 problems 2 and 3, P2 curved (structure_study.py lv, 1 rank)",
         os.path.join(ROOT, "doc", "lv_error_vs_cost.png"))


if __name__ == "__main__":
    which = sys.argv[1] if len(sys.argv) > 1 else "beam"
    {"beam": beam, "lv": lv}[which]()
