#!/usr/bin/python3
"""Plot |tip z - 4.17 mm| against DoFs and wall time for P1 and P2 from
doc/tables/beam.md (written by structure_study.py beam) into
doc/beam_error_vs_cost.png. Needs Debian's python3-matplotlib."""
import os
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
rows = {}
for line in open(os.path.join(ROOT, "doc", "tables", "beam.md")):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) < 8 or not cells[0].startswith("P") or cells[0] == "element":
        continue
    rows.setdefault(cells[0], []).append((float(cells[3]), abs(float(cells[5])), float(cells[7])))
fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
for element, data in sorted(rows.items()):
    dofs, err, wall = zip(*data)
    ax[0].loglog(dofs, err, "o-", label=element)
    ax[1].loglog(wall, err, "o-", label=element)
ax[0].set_xlabel("DoFs"); ax[1].set_xlabel("wall time (s), 1 rank")
for a in ax:
    a.set_ylabel("|tip z - 4.17| (mm)"); a.grid(True, which="both", alpha=0.3); a.legend()
fig.suptitle("Land 2015 problem 1, Beta = 50 C (structure_study.py beam)")
fig.tight_layout()
out = os.path.join(ROOT, "doc", "beam_error_vs_cost.png")
fig.savefig(out, dpi=110)
print(out)
