#!/usr/bin/env python3
"""Verification and cost studies of the immersed coupling.

Usage (from the repository root, after building in build/):
  python3 contrib/benchmarks/fsi_study.py ring     # ring relaxation over N: conservation, cost per step, 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py kernels  # ring relaxation at 64^2 with every kernel
  python3 contrib/benchmarks/fsi_study.py equilibrium  # stretched ring at equilibrium: u, p errors and orders over N
  python3 contrib/benchmarks/fsi_study.py shell    # stretched spherical shell at equilibrium (3D), 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py coupling # the ring at equilibrium: nodal against elemental (lumped, consistent) over N
  python3 contrib/benchmarks/fsi_study.py trade    # the ring at equilibrium at 64^2: mesh factor x kernel x coupling, error against cost
                                                   # (with matplotlib, e.g. /usr/bin/python3 on Debian: also doc/fsi_trade.png)
Each prints a Markdown table and writes it to doc/tables/<study>.md with the
command line that produced it.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import ifedrun  # noqa: E402


def fmt(x, digits=3):
    if x is None:
        return "-"
    try:
        return ("%." + str(digits) + "g") % x
    except TypeError:
        return str(x)


def ring_case(n, kernel="BSPLINE_3", ranks=1):
    """parameters/ring_relaxation_2d.prm at n^2 cells (mesh and dt scaled with h)."""
    return ifedrun.run(
        "ring_relaxation_2d.prm",
        {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (max(1, n // 32), n),
         "Structure/Write VTU": "false",
         "Fluid/Cells": "%d, %d" % (n, n),
         "Fluid/Time/Time step": repr(0.25 / n),
         "Fluid/Output/Write VTU": "false",
         "Coupling/Kernel": kernel},
        "fsi_ring_%s_n%d_np%d" % (kernel, n, ranks), ranks=ranks)


def per_cell_us(s, key, n):
    v = s.get(key)
    return None if v is None else v / (n * n) * 1e6


def ring():
    rows = []
    for n in (32, 64, 128, 256):
        for ranks in (1, 2):
            s, wall, _ = ring_case(n, ranks=ranks)
            step = sum(s.get(k, 0) for k in ("fsi_force_seconds_per_step", "fsi_spread_seconds_per_step",
                                              "fsi_fluid_seconds_per_step", "fsi_interpolation_seconds_per_step"))
            rows.append(["%d^2" % n, ranks, fmt(s.get("structure_nodes")), fmt(s.get("fsi_steps")),
                         fmt(s.get("enclosed_area_drift_max")), fmt(s.get("structure_area_drift_max")),
                         fmt(s.get("structure_net_force_relative_max")),
                         fmt(step * 1e3), fmt(per_cell_us(s, "fsi_force_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_spread_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_interpolation_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_fluid_seconds_per_step", n)),
                         fmt(wall), "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]])
    ifedrun.write_table("fsi_study.py", "ring", "fsi_ring",
                        ["grid", "ranks", "nodes", "steps", "enclosed area drift (max)", "ring area drift (max)",
                         "net force / max load", "ms per step", "force us/cell", "spread us/cell",
                         "interpolation (2x) us/cell", "fluid us/cell", "wall (s)", "status"], rows,
                        "Ring relaxation (parameters/ring_relaxation_2d.prm): P2 ring, n/32 x n quadrilaterals "
                        "(node spacing ~h), nodal coupling, BSPLINE_3, dt = h/4, t = 0 to 0.5. Drifts: the "
                        "largest relative change of the area inside the ring and of the ring's own area over "
                        "the run (both conserved by an incompressible flow). Costs: seconds per step of each "
                        "part, max over ranks, per fluid cell.")


def kernels():
    rows = []
    for kernel in ("PIECEWISE_LINEAR", "IB_3", "IB_4", "IB_6", "BSPLINE_3", "BSPLINE_4"):
        s, wall, _ = ring_case(64, kernel=kernel)
        n = 64
        rows.append([kernel, fmt(s.get("enclosed_area_drift_max")), fmt(s.get("structure_area_drift_max")),
                     fmt(per_cell_us(s, "fsi_spread_seconds_per_step", n)),
                     fmt(per_cell_us(s, "fsi_interpolation_seconds_per_step", n)), fmt(wall),
                     "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]])
    ifedrun.write_table("fsi_study.py", "kernels", "fsi_kernels",
                        ["kernel", "enclosed area drift (max)", "ring area drift (max)", "spread us/cell",
                         "interpolation (2x) us/cell", "wall (s)", "status"], rows,
                        "Ring relaxation at 64^2 (as in fsi_ring), each kernel.")


def equilibrium():
    import math
    rows = []
    previous = None
    for n in (32, 64, 128, 256):
        s, wall, _ = ifedrun.run(
            "ring_equilibrium_2d.prm",
            {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (max(1, n // 32), n),
             "Structure/Write VTU": "false",
             "Fluid/Cells": "%d, %d" % (n, n),
             "Fluid/Time/Time step": repr(0.25 / n),
             "Fluid/Time/End time": repr(32 * 0.25 / 64),
             "Fluid/Output/Write VTU": "false"},
            "fsi_equilibrium_n%d" % n)
        keys = ["velocity_error_l1", "velocity_error_l2", "velocity_error_linf",
                "pressure_error_l1", "pressure_error_l2", "pressure_error_linf"]
        e = [s.get(k) for k in keys]
        orders = []
        for k, v in enumerate(e):
            if previous is None or not v or not previous[k]:
                orders.append("")
            else:
                orders.append(fmt(math.log(previous[k] / v, 2), 2))
        previous = e
        row = ["%d^2" % n, fmt(s.get("fsi_steps"))]
        for k in range(6):
            row.append(fmt(e[k]) + (" (%s)" % orders[k] if orders[k] else ""))
        row += [fmt(s.get("enclosed_area_drift_max")), fmt(wall),
                "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]]
        rows.append(row)
    ifedrun.write_table("fsi_study.py", "equilibrium", "fsi_equilibrium",
                        ["grid", "steps", "u L1", "u L2", "u Linf", "p L1", "p L2", "p Linf",
                         "enclosed area drift", "wall (s)", "status"], rows,
                        "Stretched ring at equilibrium (parameters/ring_equilibrium_2d.prm): exact u = 0 and p "
                        "= s = 1.9571510427 Pa in the wall, 0 elsewhere (mean removed); P2 ring with n/32 x n "
                        "quadrilaterals, nodal coupling, BSPLINE_3, dt = h/4, errors at t = 0.125. In "
                        "parentheses: the observed order against the previous row.")


def shell():
    import math
    rows = []
    previous = None
    for n, cells in ((32, 384), (48, 768), (64, 1536)):
        for ranks in (1, 2):
            s, wall, _ = ifedrun.run(
                "shell_equilibrium_3d.prm",
                {"Structure/Mesh/Shell cells": cells,
                 "Structure/Write VTU": "false",
                 "Fluid/Cells": "%d, %d, %d" % (n, n, n),
                 "Fluid/Time/Time step": repr(0.25 / n),
                 "Fluid/Time/End time": repr(0.0625),
                 "Fluid/Output/Write VTU": "false"},
                "fsi_shell_n%d_np%d" % (n, ranks), ranks=ranks, timeout=3600)
            keys = ["velocity_error_l1", "velocity_error_l2", "pressure_error_l1", "pressure_error_l2",
                    "pressure_error_linf"]
            e = [s.get(k) for k in keys]
            orders = [""] * len(e)
            if ranks == 1:
                if previous is not None:
                    orders = [fmt(math.log(p / v) / math.log(n / previous[1]), 2) if p and v else ""
                              for p, v in zip(previous[0], e)]
                previous = (e, n)
            step = sum(s.get(k, 0) for k in ("fsi_force_seconds_per_step", "fsi_spread_seconds_per_step",
                                              "fsi_fluid_seconds_per_step", "fsi_interpolation_seconds_per_step"))
            row = ["%d^3" % n, ranks, fmt(s.get("structure_nodes"))]
            for k in range(len(e)):
                row.append(fmt(e[k]) + (" (%s)" % orders[k] if orders[k] else ""))
            row += [fmt(s.get("enclosed_volume_drift_max")), fmt(step * 1e3),
                    fmt(s.get("fsi_force_seconds_per_step", 0) * 1e3),
                    fmt((s.get("fsi_spread_seconds_per_step", 0) + s.get("fsi_interpolation_seconds_per_step", 0)) * 1e3),
                    fmt(s.get("fsi_fluid_seconds_per_step", 0) * 1e3), fmt(wall),
                    "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]]
            rows.append(row)
    ifedrun.write_table("fsi_study.py", "shell", "fsi_shell",
                        ["grid", "ranks", "nodes", "u L1", "u L2", "p L1", "p L2", "p Linf", "enclosed volume drift",
                         "ms per step", "force ms", "spread + 2 interpolations ms", "fluid ms", "wall (s)", "status"],
                        rows,
                        "Stretched spherical shell at equilibrium (parameters/shell_equilibrium_3d.prm): exact u = 0, "
                        "p = 3 Beta ln(1.1) = 2.8593 Pa in the shell (mean removed); P2 tetrahedra (hyper_shell "
                        "cells 384, 768, 1536: one layer through the wall, ~1.6 h along the spheres), nodal coupling, "
                        "BSPLINE_3, dt = h/4, errors at t = 0.0625. Orders (parentheses) against the previous grid.")


def coupling():
    rows = []
    for interaction, mass in (("nodal", "lumped"), ("elemental", "lumped"), ("elemental", "consistent")):
        for n in (32, 64, 128):
            s, wall, _ = ifedrun.run(
                "ring_equilibrium_2d.prm",
                {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (max(1, n // 32), n),
                 "Structure/Write VTU": "false",
                 "Fluid/Cells": "%d, %d" % (n, n),
                 "Fluid/Time/Time step": repr(0.25 / n),
                 "Fluid/Time/End time": repr(32 * 0.25 / 64),
                 "Fluid/Output/Write VTU": "false",
                 "Coupling/Interaction": interaction,
                 "Coupling/Mass matrix": mass},
                "fsi_coupling_%s_%s_n%d" % (interaction, mass, n))
            points = s.get("elemental_points", s.get("structure_nodes"))
            rows.append([interaction + ("" if interaction == "nodal" else " " + mass), "%d^2" % n, fmt(points),
                         fmt(s.get("velocity_error_l1")), fmt(s.get("velocity_error_l2")),
                         fmt(s.get("pressure_error_l1")), fmt(s.get("pressure_error_l2")),
                         fmt(s.get("enclosed_area_drift_max")), fmt(s.get("spread_force_error_max")),
                         fmt((s.get("fsi_spread_seconds_per_step", 0) + s.get("fsi_interpolation_seconds_per_step", 0)) * 1e3),
                         fmt(wall), "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]])
    ifedrun.write_table("fsi_study.py", "coupling", "fsi_coupling",
                        ["coupling", "grid", "interaction points", "u L1", "u L2", "p L1", "p L2",
                         "enclosed area drift", "spread force error", "spread + 2 interpolations ms/step",
                         "wall (s)", "status"], rows,
                        "The stretched ring at equilibrium (as in fsi_equilibrium): nodal coupling against the "
                        "elemental coupling of Griffith & Luo 2017 (Point density 2, lumped or consistent mass "
                        "matrix), BSPLINE_3, P2, dt = h/4, t = 0.125. Spread force error: |sum_x f h^2 - sum_i b_i| "
                        "/ sum_i |b_i|, the largest over the steps.")


def trade():
    """Mesh factor (P2 element size / h along the ring) x kernel x coupling on the ring at equilibrium, 64^2."""
    rows, points = [], []
    n = 64
    circumference = 2 * 3.141592653589793 * 0.28125 * 1.1  # mid-radius, deformed
    wall = 0.0625 * 1.1
    for mfac in (0.5, 1, 2, 4):
        n_theta = max(8, int(round(circumference * n / mfac)))
        n_r = max(1, int(round(wall * n / mfac)))
        for kernel in ("BSPLINE_3", "IB_4"):
            for interaction, mass in (("nodal", "lumped"), ("elemental", "consistent")):
                s, wall_s, _ = ifedrun.run(
                    "ring_equilibrium_2d.prm",
                    {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (n_r, n_theta),
                     "Structure/Write VTU": "false",
                     "Fluid/Output/Write VTU": "false",
                     "Coupling/Kernel": kernel,
                     "Coupling/Interaction": interaction,
                     "Coupling/Mass matrix": mass},
                    "fsi_trade_m%g_%s_%s" % (mfac, kernel, interaction))
                ok = s.get("_returncode") == 0
                step = sum(s.get(k, 0) for k in ("fsi_force_seconds_per_step", "fsi_spread_seconds_per_step",
                                                  "fsi_fluid_seconds_per_step", "fsi_interpolation_seconds_per_step"))
                label = "%s %s MFAC %g" % (kernel, interaction, mfac)
                rows.append([mfac, "%d x %d" % (n_r, n_theta), kernel, interaction, fmt(s.get("velocity_error_l2")),
                             fmt(s.get("pressure_error_l1")), fmt(s.get("enclosed_area_drift_max")),
                             fmt(step * 1e3), fmt(wall_s),
                             "ok" if ok else "stopped: " + s.get("_stderr", "")[:80]])
                if ok and s.get("pressure_error_l1"):
                    points.append((step * 1e3, s["pressure_error_l1"], label, interaction, kernel))
    ifedrun.write_table("fsi_study.py", "trade", "fsi_trade",
                        ["mesh factor", "quads (radial x circumferential)", "kernel", "coupling", "u L2", "p L1",
                         "enclosed area drift", "ms per step", "wall (s)", "status"], rows,
                        "The stretched ring at equilibrium at 64^2 (parameters/ring_equilibrium_2d.prm), 32 steps: "
                        "mesh factor = P2 element size / h along the ring (node spacing is half of it); elemental: "
                        "Point density 2, consistent mass. Cost: seconds per FSI step on one rank.")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(no matplotlib: no PNG)")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    for cost, err, label, interaction, kernel in points:
        ax.scatter(cost, err, marker="o" if interaction == "nodal" else "s",
                   color="C0" if kernel == "BSPLINE_3" else "C1")
        ax.annotate(label.split(" MFAC ")[1], (cost, err), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("ms per FSI step (1 rank)")
    ax.set_ylabel("pressure error L1")
    ax.set_title("ring at equilibrium, 64^2: circles nodal, squares elemental; blue BSPLINE_3, orange IB_4;\n"
                 "labels: mesh factor", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(ifedrun.ROOT, "doc", "fsi_trade.png"), dpi=120)


if __name__ == "__main__":
    study = sys.argv[1] if len(sys.argv) > 1 else "ring"
    {"ring": ring, "kernels": kernels, "equilibrium": equilibrium, "shell": shell, "coupling": coupling,
     "trade": trade}[study]()
