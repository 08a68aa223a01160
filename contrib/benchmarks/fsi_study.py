#!/usr/bin/env python3
"""Verification and cost studies of the immersed coupling.

Usage (from the repository root, after building in build/):
  python3 contrib/benchmarks/fsi_study.py ring     # ring relaxation over N: conservation, cost per step, 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py kernels  # ring relaxation at 64^2 with every kernel
  python3 contrib/benchmarks/fsi_study.py equilibrium  # stretched ring at equilibrium: u, p errors and orders over N
  python3 contrib/benchmarks/fsi_study.py shell    # stretched spherical shell at equilibrium (3D), 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py shell_split  # the shell's pressure jump: nodal, elemental, elemental with split forces
  python3 contrib/benchmarks/fsi_study.py stability    # the largest stable dt against Beta and h (disk in the cavity, band; P1, P2), by bisection
  python3 contrib/benchmarks/fsi_study.py kernel_stability  # the band's largest stable dt for each kernel, nodal and elemental
  python3 contrib/benchmarks/fsi_study.py kernel_stability_disk  # the same on the disk in the cavity, away from walls
  python3 contrib/benchmarks/fsi_study.py band     # the elastic band under a differential pressure over N, against its static reference
  python3 contrib/benchmarks/fsi_study.py band_trade  # the band: N x kernel x coupling x P1/P2 x mesh factor, error against cost, Pareto front
  python3 contrib/benchmarks/fsi_study.py turek_hron  # Turek & Hron 2006, the steady cases: CFD2 (rigid body) and FSI1 over N
  python3 contrib/benchmarks/fsi_study.py turek_hron_periodic  # the periodic cases: CFD3 (rigid body) and FSI3 over N
  python3 contrib/benchmarks/fsi_study.py turek_hron_fine  # FSI3 at 768 x 128 to t = 6 s on 2 ranks (~35 min)
  python3 contrib/benchmarks/fsi_study.py turek_hron_dt  # FSI3 over dt: 384 x 64 at 2e-4-5e-5 s, 3.2 mm at 1e-4, 5e-5 s (~1.5 h)
  python3 contrib/benchmarks/fsi_study.py turek_hron_refined  # CFD2 and FSI3 on a coarse grid with a refined box (~1 h)
  python3 contrib/benchmarks/fsi_study.py turek_hron_refined_fine  # FSI3 at 1.6 mm: a box 8x around the structure (~2 h)
  python3 contrib/benchmarks/fsi_study.py turek_hron_fsi1_refined  # FSI1 at 3.2 mm: 192 x 32 with a box 4x, to t = 60 s (~1 h)
  python3 contrib/benchmarks/fsi_study.py turek_hron_refined_cost  # FSI3 per step: uniform 768 x 128 against the box, 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py extremes # stiff (chordae) and large-Re disks in the cavity: converge, or stop naming the cause
  python3 contrib/benchmarks/fsi_study.py turek_hron_fsi2  # FSI2 (rho_s = 10 rho_f) at 192 x 32 and 384 x 64 to t = 15 s, springs 25-200 Hz (~20 min)
  python3 contrib/benchmarks/fsi_study.py turek_hron_trade  # FSI3 over N, kernel, coupling, element, mesh size: the trade (~1.5 h)
  python3 contrib/benchmarks/fsi_study.py turek_hron_cost  # FSI3 at 384 x 64 and 768 x 128: cost per step, its parts, 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py coupling # the ring at equilibrium: nodal against elemental (consistent) over N
  python3 contrib/benchmarks/fsi_study.py tension  # IBAMR ex0 (ring of linear fibres): smooth and sharp case, nodal and elemental, over N
  python3 contrib/benchmarks/fsi_study.py ibamr    # the issue's IBAMR configurations (ex0, ex4): cost per step and its parts, 1 and 2 ranks
  python3 contrib/benchmarks/fsi_study.py points   # elemental rule by degree (IBAMR's) against by spacing: ex0 errors over N, ex4
  python3 contrib/benchmarks/fsi_study.py scaling  # 1 against 2 ranks in interleaved pairs: ex0 and the 3D sphere in the cavity
  python3 contrib/benchmarks/fsi_study.py leak     # ex0 smooth: mesh factor 0.25-4, nodal and elemental: area drift, pressure jump
  python3 contrib/benchmarks/fsi_study.py trade    # ex0 smooth: N x mesh factor x kernel x coupling, error against cost, Pareto front
                                                   # (with matplotlib, e.g. /usr/bin/python3 on Debian: also doc/fsi_trade.png)
Each prints a Markdown table and writes it to doc/tables/<study>.md with the
command line that produced it.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import ifedrun  # noqa: E402


def pyplot():
    """matplotlib's pyplot without a display, or None (and a line saying so) where it is missing."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        print("(no matplotlib: no PNG)")
        return None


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


STEP_KEYS = ("fsi_force_seconds_per_step", "fsi_routing_seconds_per_step", "fsi_spread_seconds_per_step",
             "fsi_fluid_seconds_per_step", "fsi_interpolation_seconds_per_step")


def step_seconds(s):
    """Seconds per FSI step: force, routing, spread, fluid and the two interpolations."""
    return sum(s.get(k, 0) for k in STEP_KEYS)


def status(s):
    return "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]


def equilibrium_case(n, extra, name):
    """parameters/ring_equilibrium_2d.prm at n^2 cells (mesh and dt scaled with h, t = 0.125), plus @extra."""
    overrides = {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (max(1, n // 32), n),
                 "Structure/Write VTU": "false",
                 "Fluid/Cells": "%d, %d" % (n, n),
                 "Fluid/Time/Time step": repr(0.25 / n),
                 "Fluid/Time/End time": repr(32 * 0.25 / 64),
                 "Fluid/Output/Write VTU": "false"}
    overrides.update(extra)
    return ifedrun.run("ring_equilibrium_2d.prm", overrides, name)


def per_cell_us(s, key, n):
    v = s.get(key)
    return None if v is None else v / (n * n) * 1e6


def ring():
    rows = []
    for n in (32, 64, 128, 256):
        for ranks in (1, 2):
            s, wall, _ = ring_case(n, ranks=ranks)
            step = step_seconds(s)
            rows.append(["%d^2" % n, ranks, fmt(s.get("structure_nodes")), fmt(s.get("fsi_steps")),
                         fmt(s.get("enclosed_area_drift_max")), fmt(s.get("structure_area_drift_max")),
                         fmt(s.get("structure_net_force_relative_max")),
                         fmt(step * 1e3), fmt(per_cell_us(s, "fsi_force_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_routing_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_spread_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_interpolation_seconds_per_step", n)),
                         fmt(per_cell_us(s, "fsi_fluid_seconds_per_step", n)),
                         fmt(wall), "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]])
    ifedrun.write_table("fsi_study.py", "ring", "fsi_ring",
                        ["grid", "ranks", "nodes", "steps", "enclosed area drift (max)", "ring area drift (max)",
                         "net force / max load", "ms per step", "force us/cell", "routing (2x) us/cell",
                         "spread us/cell",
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
        s, wall, _ = equilibrium_case(n, {}, "fsi_equilibrium_n%d" % n)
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
            step = step_seconds(s)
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


def shell_split():
    """The 3D shell's sharp pressure jump: nodal, elemental, and elemental with split forces, over N (1 rank)."""
    import math
    rows = []
    variants = (("nodal", {}),
                ("elemental", {"Coupling/Interaction": "elemental", "Coupling/Mass matrix": "consistent"}),
                ("elemental, split forces", {"Coupling/Interaction": "elemental", "Coupling/Mass matrix": "consistent",
                                             "Coupling/Split forces": "true"}))
    previous = {}
    for n, cells in ((32, 384), (48, 768), (64, 1536)):
        for label, extra in variants:
            overrides = {"Structure/Mesh/Shell cells": cells, "Structure/Write VTU": "false",
                         "Fluid/Cells": "%d, %d, %d" % (n, n, n), "Fluid/Time/Time step": repr(0.25 / n),
                         "Fluid/Time/End time": repr(0.0625), "Fluid/Output/Write VTU": "false"}
            overrides.update(extra)
            s, wall, _ = ifedrun.run("shell_equilibrium_3d.prm", overrides,
                                     "fsi_shell_split_n%d_%s" % (n, label.replace(", ", "_").replace(" ", "_")),
                                     timeout=3600)
            keys = ["velocity_error_l1", "pressure_error_l1", "pressure_error_l2", "pressure_error_linf"]
            e = [s.get(k) for k in keys]
            orders = [""] * len(e)
            if label in previous:
                pe, pn = previous[label]
                orders = [fmt(math.log(p / v) / math.log(n / pn), 2) if p and v else "" for p, v in zip(pe, e)]
            previous[label] = (e, n)
            row = ["%d^3" % n, label, fmt(s.get("elemental_points", s.get("structure_nodes")))]
            for k in range(len(e)):
                row.append(fmt(e[k]) + (" (%s)" % orders[k] if orders[k] else ""))
            row += [fmt(s.get("enclosed_volume_drift_max")), fmt(s.get("structure_net_force_relative_max")),
                    fmt(step_seconds(s) * 1e3), fmt(wall), status(s)]
            rows.append(row)
    ifedrun.write_table("fsi_study.py", "shell_split", "fsi_shell_split",
                        ["grid", "coupling", "interaction points", "u L1", "p L1", "p L2", "p Linf",
                         "enclosed volume drift", "net force / max load", "ms per step", "wall (s)", "status"], rows,
                        "Stretched spherical shell at equilibrium (parameters/shell_equilibrium_3d.prm, as in the "
                        "shell study: exact u = 0 and a pressure jump of 3 Beta ln(1.1) across each sphere), "
                        "BSPLINE_3, dt = h/4, errors at t = 0.0625, one rank; elemental: consistent mass, point "
                        "density 2; split forces: the boundary traction -P N spread from points on the shell's "
                        "two spheres. Orders (parentheses) against the previous grid of the same coupling.")


def stable(s):
    """A run is stable if it finished, J stayed above 1/2 and the area drifted by less than 1 %."""
    return (s.get("_returncode") == 0 and s.get("structure_min_J", 0) > 0.5
            and abs(s.get("structure_area_drift_max", 1)) < 1e-2)


def stability_case(n, beta_pa, interaction, dt, name, refinements=2, degree=2, kernel="BSPLINE_3", steps=None):
    """The disk in the lid-driven cavity (parameters/disk_cavity_2d.prm) at n^2 for 0.1 s (or @p steps steps, at
    most 2.5 s: the lid's flow brings the disk within IB_6's reach of a wall at t = 3.1 s)."""
    overrides = {"Fluid/Cells": "%d, %d" % (n, n), "Fluid/Time/Time step": repr(dt),
                 "Structure/Mesh/Global refinements": str(refinements),
                 "Fluid/Time/End time": repr(0.1 if steps is None else min(steps * dt, 2.5)),
                 "Fluid/Output/Write VTU": "false",
                 "Structure/Write VTU": "false", "Structure/Material 0/Beta": repr(beta_pa / 1e3),
                 "Coupling/Interaction": interaction, "Coupling/Stability constant": "1e9",
                 "Coupling/Series interval": "1000000", "Fluid/Output/Series interval": "1000000"}
    if interaction == "elemental":
        overrides["Coupling/Mass matrix"] = "consistent"
    if degree == 1:
        overrides["Structure/Element degree"] = "1"
    if kernel != "BSPLINE_3":
        overrides["Coupling/Kernel"] = kernel
    return ifedrun.run("disk_cavity_2d.prm", overrides, name)[0]


BAND_STABILITY_STEPS = 1000


def band_stability_case(n, beta_pa, interaction, dt, name, degree=2, kernel="BSPLINE_3"):
    """The elastic band (parameters/elastic_band_2d.prm) on 2n x n cells under the full +-5 Pa from t = 0,
    BAND_STABILITY_STEPS steps; P2 elements of about h, P1 of h/2 (the same node spacing)."""
    overrides = {"Fluid/Cells": "%d, %d" % (2 * n, n), "Fluid/Time/Time step": repr(dt),
                 "Structure/Mesh/Beam subdivisions": band_mesh(n if degree == 2 else 2 * n),
                 "Structure/Element degree": str(degree),
                 "Fluid/Time/End time": repr(BAND_STABILITY_STEPS * dt), "Fluid/Output/Write VTU": "false",
                 "Fluid/Boundary/x- pressure": "5", "Fluid/Boundary/x+ pressure": "-5",
                 "Structure/Write VTU": "false", "Structure/Material 0/Beta": repr(beta_pa / 1e3),
                 "Structure/Material 1/Beta": repr(beta_pa / 1e3),
                 "Coupling/Interaction": interaction, "Coupling/Stability constant": "1e9",
                 "Coupling/Series interval": "1000000", "Fluid/Output/Series interval": "1000000"}
    if interaction == "elemental":
        overrides["Coupling/Mass matrix"] = "consistent"
    if kernel != "BSPLINE_3":
        overrides["Coupling/Kernel"] = kernel
    return ifedrun.run("elastic_band_2d.prm", overrides, name)[0]


def largest_stable_dt(run, estimate, cap, cap_label):
    """Bisection in log dt (8 steps: within 2.5 %) between a quarter of the estimate and min(64 x estimate, cap).
    run(dt, tag) -> summary. Returns (largest stable dt or None, what stopped the next larger one)."""
    import math
    hi = min(64 * estimate, cap)
    lo = min(estimate / 4, hi / 4)
    s_hi = run(hi, "hi")
    if stable(s_hi):
        return hi, (cap_label if hi == cap else "stable at 64x the estimate")
    s_lo = run(lo, "lo")
    if not stable(s_lo):
        return None, "unstable at a quarter of the estimate: " + s_lo.get("_stderr", "")[:60]
    for k in range(8):
        mid = math.sqrt(lo * hi)
        s_mid = run(mid, str(k))
        if stable(s_mid):
            lo = mid
        else:
            hi, s_hi = mid, s_mid
    return lo, (s_hi.get("_stderr", "") or "min J %.2g, area drift %.2g" % (
        s_hi.get("structure_min_J", 0), s_hi.get("structure_area_drift_max", 0)))[:70]


STABILITY_HEADER = ["coupling", "element", "grid", "Beta (Pa)", "Beta / mu_s", "1.25 h sqrt(rho/Beta) (s)",
                    "largest stable dt (s)", "dt / estimate", "C = dt / (h sqrt(rho/Beta))", "first unstable run"]


def stability_rows(cases, mu, betas):
    """cases: (coupling, degree, h, grid label, cap on dt, its label, run(beta, dt, name) -> summary, name prefix);
    one row per case and Beta, and the points to plot."""
    import math
    rows, points = [], []
    for interaction, degree, h, grid, cap, cap_label, run, prefix in cases:
        for beta in betas:
            estimate = 1.25 * h * math.sqrt(1.0 / beta)
            name = "%s_b%g" % (prefix, beta)
            dt, reason = largest_stable_dt(lambda dt, k: run(beta, dt, name + "_" + k), estimate, cap, cap_label)
            element = "P%d" % degree
            if dt is None:
                rows.append([interaction, element, grid, fmt(beta), fmt(beta / mu), fmt(estimate), "", "", "", reason])
                continue
            constant = dt / (h * math.sqrt(1.0 / beta))
            points.append(("%s %s, %s" % (interaction, element, grid), beta / mu, constant, reason == cap_label))
            rows.append([interaction, element, grid, fmt(beta), fmt(beta / mu), fmt(estimate), fmt(dt),
                         fmt(dt / estimate), fmt(constant), reason])
    return rows, points


def plot_stability(ax, points, title):
    """Filled: the volumetric limit found; hollow: stable up to the cap (a lower bound)."""
    labels = sorted(set(p[0] for p in points), key=[p[0] for p in points].index)
    for k, label in enumerate(labels):
        mine = [(x, c, capped) for (l, x, c, capped) in points if l == label]
        colour, marker = "C%d" % (k % 10), "os^vD<>"[k % 7]
        ax.loglog([x for x, c, _ in mine], [c for x, c, _ in mine], color=colour, linestyle=":")
        ax.loglog([x for x, c, capped in mine if not capped], [c for x, c, capped in mine if not capped],
                  marker=marker, color=colour, linestyle="", label=label)
        ax.loglog([x for x, c, capped in mine if capped], [c for x, c, capped in mine if capped], marker=marker,
                  color=colour, linestyle="", markerfacecolor="none")
    ax.axhline(1.25, color="k", linestyle="--", label="the paper's 1.25")
    ax.set_xlabel("Beta / mu_s")
    ax.set_ylabel("largest stable dt / (h sqrt(rho / Beta))")
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6)


def stability():
    """The largest stable dt against Beta and h, by bisection, against 1.25 h sqrt(rho/Beta): the disk in the
    cavity and the elastic band, nodal and elemental, P2 and P1."""
    import functools
    disk, band = [], []
    cfl = "CFL bound (stable at 0.99 h)"
    for interaction in ("nodal", "elemental"):
        # the disk: the scene's mesh (Global refinements 2: node spacing about 1.2 h at 64^2) on two grids, the
        # disk refined with the grid (refinements 1 at 32^2: the mesh factor of 64^2), and P1 at P2's node spacing
        for n, refinements, degree in ((32, 2, 2), (64, 2, 2), (32, 1, 2), (32, 3, 1), (64, 3, 1)):
            run = functools.partial(lambda n, r, d, c, beta, dt, name: stability_case(n, beta, c, dt, name, r, d),
                                    n, refinements, degree, interaction)
            prefix = "fsi_stability_%s_n%d_r%d" % (interaction, n, refinements) + ("_p1" if degree == 1 else "")
            # the lid moves at 1: the fluid's CFL guard bounds dt by about h
            disk.append((interaction, degree, 1.0 / n, "%d^2, disk refinements %d" % (n, refinements), 0.99 / n,
                         cfl, run, prefix))
        for n, degree in ((16, 2), (32, 2), (16, 1), (32, 1)):
            run = functools.partial(lambda n, d, c, beta, dt, name: band_stability_case(n, beta, c, dt, name, d),
                                    n, degree, interaction)
            band.append((interaction, degree, 1.0 / n, "%d x %d" % (2 * n, n), 1.0 / n, "stable at dt = h", run,
                         "fsi_stability_band_%s_n%d_p%d" % (interaction, n, degree)))
    disk_rows, disk_points = stability_rows(disk, 0.1, (1e1, 1e2, 1e3, 1e4, 1e5))
    ifedrun.write_table("fsi_study.py", "stability", "fsi_stability", STABILITY_HEADER, disk_rows,
                        "The disk in the lid-driven cavity (parameters/disk_cavity_2d.prm: neo-Hookean "
                        "mu_s = 0.1 Pa, BSPLINE_3, rho = 1), Beta varied, 0.1 s of the run from rest; "
                        "Coupling/Stability constant raised so that the scene's own guard does not refuse. P2 as the "
                        "scene; P1 one refinement finer (the same node spacing). A run "
                        "is stable if it finishes with min J > 0.5 and an area drift below 1 %; the largest stable "
                        "dt by bisection in log dt (8 steps: within 2.5 %) between a quarter of the estimate and 64x "
                        "it (or 0.99 h, the fluid's CFL bound at the lid). Elemental: consistent mass, point density 2.")
    band_rows, band_points = stability_rows(band, 200.0, (2e3, 2e4, 2e5, 2e6, 2e7, 2e8))
    ifedrun.write_table("fsi_study.py", "stability", "fsi_stability_band", STABILITY_HEADER, band_rows,
                        "The elastic band (parameters/elastic_band_2d.prm: neo-Hookean mu_s = 200 Pa, BSPLINE_3, "
                        "rho = 1, tethered blocks kappa = 1e6 Pa/m^2) under the full +-5 Pa from t = 0 (a step load), "
                        "%d steps, Beta of band and blocks varied; P2 elements of about h, P1 of h/2 (the same node "
                        "spacing). Stable: as for the disk (finishes, min J > 0.5, area drift < 1 %%); bisection "
                        "between a quarter of the estimate and min(64x it, h)." % BAND_STABILITY_STEPS)
    plt = pyplot()
    if plt is None:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    plot_stability(axes[0], disk_points, "Disk in the cavity (hollow: CFL-bound, a lower bound)")
    plot_stability(axes[1], band_points, "Elastic band, step load (hollow: stable at dt = h)")
    fig.tight_layout()
    fig.savefig(os.path.join(ifedrun.ROOT, "doc", "fsi_stability.png"), dpi=120)


def kernel_stability():
    """The band's largest stable dt for each kernel (step load, 32 x 16, P2), nodal and elemental, at the scene's
    Beta and at 1e3 mu_s, by bisection as in stability()."""
    import functools
    cases = []
    for kernel in ("PIECEWISE_LINEAR", "IB_3", "IB_4", "BSPLINE_3", "IB_6"):
        for interaction in ("nodal", "elemental"):
            run = functools.partial(lambda k, c, beta, dt, name: band_stability_case(16, beta, c, dt, name, 2, k),
                                    kernel, interaction)
            cases.append((interaction + " " + kernel, 2, 1.0 / 16, "32 x 16", 1.0 / 16, "stable at dt = h", run,
                          "fsi_kernel_stability_%s_%s" % (kernel, interaction)))
    rows, _ = stability_rows(cases, 200.0, (933.3333333, 2e5))
    ifedrun.write_table("fsi_study.py", "kernel_stability", "fsi_kernel_stability", STABILITY_HEADER, rows,
                        "The elastic band (parameters/elastic_band_2d.prm: neo-Hookean mu_s = 200 Pa, its Beta = "
                        "933 Pa and 2e5 Pa = 1e3 mu_s) on 32 x 16 cells, P2, under the full +-5 Pa from t = 0, %d "
                        "steps, for each kernel; stable and the bisection as in fsi_study.py stability."
                        % BAND_STABILITY_STEPS)


DISK_STABILITY_STEPS = 500


def kernel_stability_disk():
    """The disk in the cavity's largest stable dt for each kernel (32^2, P2, the scene's mesh), nodal and
    elemental, at 1e2 and 1e4 mu_s: the disk lies 6.4 cells from the nearest wall, farther than any kernel
    reaches, so that walls and kernel width are separated (the band touches the walls)."""
    import functools
    cases = []
    for kernel in ("PIECEWISE_LINEAR", "IB_3", "IB_4", "BSPLINE_3", "IB_6"):
        for interaction in ("nodal", "elemental"):
            run = functools.partial(lambda k, c, beta, dt, name: stability_case(32, beta, c, dt, name, 2, 2, k,
                                                                                DISK_STABILITY_STEPS),
                                    kernel, interaction)
            cases.append((interaction + " " + kernel, 2, 1.0 / 32, "32^2, disk refinements 2", 0.99 / 32,
                          "CFL bound (stable at 0.99 h)", run, "fsi_kernel_stability_disk_%s_%s" % (kernel, interaction)))
    rows, _ = stability_rows(cases, 0.1, (1e1, 1e3))
    ifedrun.write_table("fsi_study.py", "kernel_stability_disk", "fsi_kernel_stability_disk", STABILITY_HEADER, rows,
                        "The disk in the lid-driven cavity (parameters/disk_cavity_2d.prm: neo-Hookean mu_s = 0.1 Pa, "
                        "rho = 1, R = 0.2 at (0.6, 0.5): 6.4 cells from the nearest wall at 32^2) on 32^2 cells, P2, "
                        "Beta = 1e2 and 1e4 mu_s, %d steps from rest (the lid moving at 1) but at most 2.5 s (the "
                        "lid's flow brings the disk within IB_6's reach of a wall at t = 3.1 s), for each kernel; stable "
                        "and the bisection as in fsi_study.py stability (cap: the fluid's CFL bound at the lid)."
                        % DISK_STABILITY_STEPS)


def band_mesh(n):
    """The band's rectangle for n cells across the channel: elements of about the fluid's h."""
    k = max(2, int(round(n / 10.0)))
    return "%d, %d, 1" % (k, 10 * k)


# The band's steady state without the fluid: at rest the fluid only transmits
# the pressures (+5 Pa on the band's left side, boundary id 1; -5 Pa on its
# right side, id 2) as follower loads, and inside the band its pressure keeps
# the immersed solid incompressible: the incompressible limit of the band's
# law (mixed formulation, Beta = 5e5 G) with the same tethered blocks.
BAND_STATIC = {"Components": "structure", "Structure/Volumetric formulation": "mixed",
               "Structure/Material 0/Beta": "1e5", "Structure/Material 1/Beta": "1e5",
               "Structure/Boundary conditions/Pressure": "1: 5; 2: -5",
               "Structure/Boundary conditions/Pressure unit": "Pa",
               "Structure/Boundary conditions/Body damping": "",
               "Structure/Nonlinear solver/Load levels": "0.25, 0.5, 0.75, 1",
               "Structure/Nonlinear solver/Linear solver": "direct", "Structure/Write VTU": "false"}


def band_reference(n=240):
    """The static reference on a 24 x 240 mesh: the u_x of the band's centre and of its right face's middle (m)."""
    overrides = dict(BAND_STATIC)
    overrides["Structure/Mesh/Beam subdivisions"] = band_mesh(n)
    s, _, _ = ifedrun.run("elastic_band_2d.prm", overrides, "fsi_band_static_%d" % n)
    return s["centre_x_mm"] / 1e3 - 1.0, s["right_x_mm"] / 1e3 - 1.05


def band_overrides(n):
    """parameters/elastic_band_2d.prm at 2n x n cells, its mesh with the grid, dt = h/32, no VTU."""
    return {"Structure/Mesh/Beam subdivisions": band_mesh(n), "Structure/Write VTU": "false",
            "Fluid/Cells": "%d, %d" % (2 * n, n), "Fluid/Time/Time step": repr(1.0 / n / 32),
            "Fluid/Output/Write VTU": "false"}


def band():
    """The elastic band (parameters/elastic_band_2d.prm) over N, nodal and elemental, dt = h/32, to t = 20."""
    ref_centre, ref_right = band_reference()
    rows = []
    for n in (16, 32, 64):
        for interaction in ("elemental", "nodal"):
            s, wall, _ = ifedrun.run("elastic_band_2d.prm",
                                     dict(band_overrides(n), **{"Coupling/Interaction": interaction}),
                                     "fsi_band_n%d_%s" % (n, interaction), timeout=7200)
            c = s.get("centre_ux")
            p_left, p_right = s.get("left_p"), s.get("right_p")
            rows.append(["%d x %d" % (2 * n, n), interaction, fmt(p_left - 5 if p_left is not None else None),
                         fmt(p_right + 5 if p_right is not None else None),
                         fmt(s.get("velocity_error_l1")), fmt(s.get("velocity_error_l2")),
                         fmt(s.get("velocity_error_linf")), fmt(c, 5),
                         fmt(abs(c - ref_centre) / ref_centre) if c is not None else "",
                         fmt(s.get("structure_area_drift_max")), fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])
    ifedrun.write_table("fsi_study.py", "band", "fsi_band",
                        ["grid", "coupling", "p left - 5", "p right + 5", "u L1", "u L2", "u Linf", "centre u_x (m)",
                         "centre u_x error", "area drift", "ms per step", "wall (s)", "status"], rows,
                        "Elastic band under a differential pressure (parameters/elastic_band_2d.prm: exact steady "
                        "state u = 0, p = +5 left (probe at (0.5, 0.5)) and -5 right (probe at (1.5, 0.5))), "
                        "P2 elements of about h, BSPLINE_3, dt = h/32, values at t = 20 on one rank. The centre's "
                        "steady deflection against the incompressible static solution (fsi_study.py BAND_STATIC: "
                        "the same scene as a quasi-static structure under the follower pressures +-5 Pa) on a "
                        "24 x 240 mesh: u_x = %.6f m (the right face's "
                        "middle %.6f m)." % (ref_centre, ref_right))


def finish_trade_plot(fig, ax, kernels, xlabel, ylabel, title, png):
    """The legend (kernel colours, nodal circles, elemental squares), log axes and labels; saved as doc/<png>."""
    for k, kernel in enumerate(kernels):
        ax.scatter([], [], color="C%d" % k, label=kernel)
    ax.scatter([], [], marker="o", color="grey", label="nodal")
    ax.scatter([], [], marker="s", color="grey", label="elemental")
    ax.legend(fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(ifedrun.ROOT, "doc", png), dpi=120)


def plot_kernel_trade(points, kernels, small_n, ylabel, title, png):
    """points: (cost, error, n, degree, kernel, interaction, row); small markers for n == small_n, P1 faint."""
    plt = pyplot()
    if plt is None:
        return
    fig, ax = plt.subplots(figsize=(8, 6))
    for cost, err, n, degree, kernel, interaction, _ in points:
        ax.scatter(cost, err, s=20 if n == small_n else 50, marker="o" if interaction == "nodal" else "s",
                   color="C%d" % kernels.index(kernel), alpha=0.9 if degree == 2 else 0.4)
    finish_trade_plot(fig, ax, kernels, "wall s per simulated s (1 rank)", ylabel, title, png)


def pareto(points):
    """points: (cost, error, ...); the indices of those no other point beats in both (cheaper and not worse, or
    not dearer and better)."""
    return {k for k, (c0, e0, *_) in enumerate(points)
            if not any(c <= c0 and e < e0 or c < c0 and e <= e0 for c, e, *_ in points)}


def band_trade():
    """The elastic band over N x kernel x coupling x element (P1, P2) x mesh factor: error against cost."""
    ref_centre, _ = band_reference()
    kernels = ("PIECEWISE_LINEAR", "IB_3", "IB_4", "BSPLINE_3", "IB_6")
    rows, points = [], []
    for n in (16, 32):
        h = 1.0 / n
        # element size / h along the band (1 m long; across its 0.1 m at least 2 elements): P1 at half the P2
        # size has the same node spacing
        for degree, mfac in ((2, 1), (2, 2), (1, 0.5), (1, 1)):
            k = int(round(1.0 / (mfac * h)))
            for kernel in kernels:
                for interaction in ("nodal", "elemental"):
                    overrides = {"Structure/Mesh/Beam subdivisions": "%d, %d, 1" % (max(2, round(k / 10)), k),
                                 "Structure/Element degree": str(degree), "Structure/Write VTU": "false",
                                 "Fluid/Cells": "%d, %d" % (2 * n, n), "Fluid/Time/Time step": repr(h / 32),
                                 "Fluid/Output/Write VTU": "false", "Coupling/Interaction": interaction,
                                 "Coupling/Kernel": kernel, "Coupling/Mass matrix": "consistent"}
                    name = "fsi_band_trade_n%d_p%d_m%g_%s_%s" % (n, degree, mfac, kernel, interaction)
                    s, wall, _ = ifedrun.run("elastic_band_2d.prm", overrides, name, timeout=3600)
                    ok = s.get("_returncode") == 0
                    c, p_left = s.get("centre_ux"), s.get("left_p")
                    error = abs(c - ref_centre) / ref_centre if ok and c is not None else None
                    per_second = step_seconds(s) / (h / 32)
                    rows.append(["%d x %d" % (2 * n, n), "P%d" % degree, "%.2g" % (1.0 / k / h), kernel,
                                 interaction, fmt(error), fmt(abs(p_left - 5) if ok and p_left is not None else None),
                                 fmt(s.get("velocity_error_l2") if ok else None), fmt(per_second),
                                 fmt(s.get("_max_rss_mb")), outcome(s)])
                    if ok and error:
                        points.append((per_second, error, n, degree, kernel, interaction, len(rows) - 1))
    front = pareto(points)
    for k, point in enumerate(points):
        rows[point[-1]].insert(-1, "front" if k in front else "")
    for row in rows:
        if len(row) == 11:
            row.insert(-1, "")
    ifedrun.write_table("fsi_study.py", "band_trade", "fsi_band_trade",
                        ["grid", "element", "mesh factor", "kernel", "coupling", "centre u_x error", "|p left - 5|",
                         "u L2", "s per simulated s", "memory (MB)", "Pareto", "status"], rows,
                        "The elastic band (parameters/elastic_band_2d.prm) at t = 20 s, dt = h/32 (0.76 of its "
                        "volumetric estimate), one rank: the centre's steady deflection against the static "
                        "reference (fsi_study.py band, u_x = %.6f m), the left pressure against 5 Pa, the velocity "
                        "against 0. Mesh factor: element size / h along the band, at least 2 elements across its 0.1 m "
                        "(P1 at half the P2 size: the same node spacing); "
                        "elemental: consistent mass, point density 2. Cost: wall seconds per simulated second "
                        "(force, routing, spread, fluid, interpolation; one run each, +-20 %% noise), memory: the "
                        "largest resident set. Pareto 'front': no other setting is both cheaper and more accurate "
                        "in the centre's deflection." % ref_centre)
    plot_kernel_trade(points, kernels, 16, "centre deflection error (relative)",
                      "elastic band: 32 x 16 (small) and 64 x 32 (large), P2 solid, P1 faint", "fsi_band_trade.png")


# Turek & Hron 2006: CFD2 and FSI1 (steady) and FSI3 (mean, amplitude [frequency]);
# tip displacements in mm, forces in N/m.
TH_CFD2 = {"drag": 136.7, "lift": 10.53}
TH_FSI1 = {"u_x(A)": 0.0227, "u_y(A)": 0.8209, "drag": 14.295, "lift": 0.7638}
# the published CFD3 frequency is the lift's for both (the drag's own period is half of it)
TH_CFD3 = {"drag": (439.45, 5.6183, 4.3956), "lift": (-11.893, 437.81, 4.3956)}
TH_FSI2 = {"u_x(A)": (-14.58, 12.44, 3.8), "u_y(A)": (1.23, 80.6, 2.0), "drag": (208.83, 73.75, 3.8),
           "lift": (0.88, 234.2, 2.0)}
TH_FSI3 = {"u_x(A)": (-2.69, 2.53, 10.9), "u_y(A)": (1.48, 34.38, 5.3), "drag": (457.3, 22.66, 10.9),
           "lift": (2.22, 149.78, 5.3)}


def turek_hron_row(case, scene, n, dt, overrides, name):
    """One Turek & Hron run at 6N x N cells: its table row (values in mm and N/m) and its summary."""
    base = {"Structure/Write VTU": "false", "Fluid/Cells": "%d, %d" % (6 * n, n), "Fluid/Time/Time step": repr(dt),
            "Fluid/Output/Write VTU": "false"}
    if n > 64:
        # the structure refined with the grid: the mesh factor of 384 x 64 (with 0.01 m the run inverts at once)
        base["Structure/Mesh/Mesh size"] = repr(0.01 * 64 / n)
    base.update(overrides)
    s, wall, _ = ifedrun.run(scene, base, name, timeout=7200)
    return ["%s" % case, "%d x %d" % (6 * n, n), "%.4g" % (0.41 / n), "%g" % dt], s, wall


def relative(value, reference):
    return "%.4g (%+.0f %%)" % (value, 100 * (value / reference - 1)) if value is not None else ""


def turek_hron():
    """The steady cases: CFD2 at 6N x N cells (N = 32, 64, 128) and FSI1 (N = 32, 64), nodal coupling, one rank."""
    rows = []
    for n, dt in ((32, 4e-4), (64, 2e-4), (128, 1e-4)):
        head, s, wall = turek_hron_row("CFD2", "turek_hron_cfd2.prm", n, dt, {}, "fsi_th_cfd2_body_n%d" % n)
        rows.append(head + ["", "", relative(-s.get("structure_force_x_mean"), TH_CFD2["drag"]),
                            relative(-s.get("structure_force_y_mean"), TH_CFD2["lift"]),
                            fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])
    # FSI1 relaxes on the channel's slowest viscous time scale H^2 / (pi^2 nu) = 17 s: run to t = 60 s
    for n, dt in ((32, 8e-4), (64, 4e-4)):
        head, s, wall = turek_hron_row("FSI1", "turek_hron_fsi1.prm", n, dt,
                                       {"Fluid/Time/End time": "60", "Coupling/Averages from": "55"},
                                       "fsi_th_fsi1_n%d" % n)
        # the final value; +- half its range over the averaged 5 s (how far from steady it still is)
        tip = lambda key, ref: relative(s.get(key, 0) * 1e3, ref) + " ±%.2g" % (s.get(key + "_amplitude", 0) * 1e3)
        rows.append(head + [tip("A_ux", TH_FSI1["u_x(A)"]), tip("A_uy", TH_FSI1["u_y(A)"]),
                            relative(-s.get("structure_force_x_mean"), TH_FSI1["drag"]),
                            relative(-s.get("structure_force_y_mean"), TH_FSI1["lift"]),
                            fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])
    rows.append(["FSI1 reference", "", "", ""] + ["%g" % TH_FSI1[k] for k in ("u_x(A)", "u_y(A)", "drag", "lift")] +
                ["", "", ""])
    ifedrun.write_table("fsi_study.py", "turek_hron", "fsi_turek_hron",
                        ["case", "grid", "h (m)", "dt (s)", "u_x(A) (mm)", "u_y(A) (mm)", "drag (N/m)", "lift (N/m)",
                         "ms per step", "wall (s)", "status"], rows,
                        "Turek & Hron 2006 in IBAMR's 2.46 m channel (parameters/turek_hron_cfd2.prm, "
                        "turek_hron_fsi1.prm), nodal coupling, BSPLINE_3, P2 structure (mesh size 0.01 m; 0.005 m at "
                        "768 x 128, the mesh factor of 384 x 64), one rank. Drag and lift: -int F dX, the net force "
                        "of the structure on the fluid (at rest: the fluid's force on the structure). CFD2 (cylinder "
                        "and beam held by tethers, steady, Re = 100): the mean over 3 <= t <= 5 s, reference drag "
                        "%g, lift %g N/m. FSI1 (steady, Re = 20): tip displacement at t = 60 s +- half its range over "
                        "55 <= t <= 60 s (its remaining drift), forces averaged over 55 <= t <= 60 s; reference in the "
                        "row 'FSI1 reference'. The periodic cases: fsi_study.py turek_hron_periodic."
                        % (TH_CFD2["drag"], TH_CFD2["lift"]))


def series_statistics(name, start, columns):
    """{column: (midrange, amplitude, frequency)} of a run's structure_series.csv over t >= start, by the program
    itself (ifed --statistics: the statistic of Coupling/Averages from)."""
    import subprocess
    path = os.path.join(ifedrun.WORK, name, "structure_series.csv")
    out = subprocess.run([ifedrun.IFED, "--statistics", path, repr(start)] + list(columns), capture_output=True,
                         text=True, check=True).stdout
    return {f[0]: tuple(float(v) for v in f[1:4]) for f in (line.split() for line in out.splitlines())
            if f and f[0] != "#"}


def periodic_cells(s, name, start, keys):
    """midrange +- amplitude [frequency] over t >= start of each (series column, scale) of a finished run."""
    if s.get("_returncode") != 0:
        return [""] * len(keys)
    stats = series_statistics(name, start, [key for key, _ in keys])
    return ["%.3g ± %.3g [%.2f]" % (scale * stats[key][0], abs(scale) * stats[key][1], stats[key][2])
            for key, scale in keys]


TIP_AND_FORCES = (("A_ux", 1e3), ("A_uy", 1e3), ("traction_x", 1), ("traction_y", 1))


def turek_hron_periodic():
    """CFD3 (rigid, Re = 200) and FSI3 at 6N x N cells (N = 32, 64), nodal coupling (FSI3 at N = 64 also
    elemental), one rank; FSI3 at N = 128: turek_hron_fine."""
    rows = []
    for n, dt in ((32, 4e-4), (64, 2e-4)):
        head, s, wall = turek_hron_row("CFD3", "turek_hron_cfd3.prm", n, dt, {}, "fsi_th_cfd3_n%d" % n)
        rows.append(head + ["", ""] + periodic_cells(s, "fsi_th_cfd3_n%d" % n, 6, TIP_AND_FORCES[2:]) +
                    [fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])
    for n, dt, interaction in ((32, 4e-4, "nodal"), (64, 2e-4, "nodal"), (64, 1e-4, "elemental")):
        name = "fsi_th_fsi3_n%d" % n + ("" if interaction == "nodal" else "_" + interaction)
        head, s, wall = turek_hron_row("FSI3" + ("" if interaction == "nodal" else " (elemental)"),
                                       "turek_hron_fsi3.prm", n, dt,
                                       {"Coupling/Interaction": interaction, "Coupling/Averages from": "4"}, name)
        rows.append(head + periodic_cells(s, name, 4, TIP_AND_FORCES) + [fmt(step_seconds(s) * 1e3), fmt(wall),
                                                                         status(s)])
    rows.append(["CFD3 reference", "", "", "", "", ""] + ["%g ± %g [%g]" % TH_CFD3[k] for k in ("drag", "lift")] +
                ["", "", ""])
    rows.append(["FSI3 reference", "", "", ""] + ["%g ± %g [%g]" % TH_FSI3[k] for k in ("u_x(A)", "u_y(A)", "drag",
                                                                                       "lift")] + ["", "", ""])
    ifedrun.write_table("fsi_study.py", "turek_hron_periodic", "fsi_turek_hron_periodic",
                        ["case", "grid", "h (m)", "dt (s)", "u_x(A) (mm)", "u_y(A) (mm)", "drag (N/m)", "lift (N/m)",
                         "ms per step", "wall (s)", "status"], rows,
                        "Turek & Hron 2006 in IBAMR's 2.46 m channel (parameters/turek_hron_cfd3.prm, "
                        "turek_hron_fsi3.prm), nodal coupling unless stated (elemental: consistent mass, point "
                        "density 2), BSPLINE_3, P2 structure (mesh size 0.01 m), one rank. Drag and lift: the fluid's "
                        "force on the structure (traction_x, traction_y: its momentum rate less int F dX). Midrange "
                        "+- amplitude [frequency in Hz] of the series rows over 6 <= t <= 8 s (CFD3) and 4 <= t <= 6 s "
                        "(FSI3) by ifed --statistics (the statistic of Coupling/Averages from: (max + min)/2, "
                        "(max - min)/2 and the upward crossings of the midrange, each after the signal fell below "
                        "midrange - amplitude/2); the last rows are the published values.")


def turek_hron_fsi2():
    """FSI2 (the beam ten times denser than the fluid: the excess mass on springs) at 6N x N cells, N = 32, 64,
    128 (about 80 minutes), to t = 15 s, one rank; statistics over 10 <= t <= 15 s."""
    rows = []
    # the scene's springs (100 Hz), and at N = 32 softer and stiffer ones: the trade of the excess mass's model
    for n, dt, f in ((32, 4e-4, 100), (64, 2e-4, 100), (128, 1e-4, 100), (32, 4e-4, 25), (32, 4e-4, 50),
                     (32, 4e-4, 200)):
        name = "fsi_th_fsi2_n%d_f%d" % (n, f)
        head, s, wall = turek_hron_row("FSI2" + ("" if f == 100 else ", springs %d Hz" % f), "turek_hron_fsi2.prm", n,
                                       dt, {"Coupling/Averages from": "10", "Coupling/Excess mass frequency": str(f)},
                                       name)
        rows.append(head + periodic_cells(s, name, 10, TIP_AND_FORCES) +
                    [fmt(s.get("excess_mass_max_lag_cells")), fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])
    rows.append(["FSI2 reference", "", "", ""] + ["%g ± %g [%g]" % TH_FSI2[k] for k in ("u_x(A)", "u_y(A)", "drag",
                                                                                       "lift")] + ["", "", "", ""])
    ifedrun.write_table("fsi_study.py", "turek_hron_fsi2", "fsi_turek_hron_fsi2",
                        ["case", "grid", "h (m)", "dt (s)", "u_x(A) (mm)", "u_y(A) (mm)", "drag (N/m)", "lift (N/m)",
                         "copy's largest lag (cells)", "ms per step", "wall (s)", "status"], rows,
                        "Turek & Hron 2006 FSI2 in IBAMR's 2.46 m channel (parameters/turek_hron_fsi2.prm: rho_s = 10 "
                        "rho_f, the excess mass on a copy held by 100 Hz springs unless stated), nodal coupling, BSPLINE_3, P2 "
                        "structure (mesh size 0.01 m; 0.005 m at 768 x 128), one rank, to t = 15 s. Drag and lift: the fluid's force on the "
                        "structure (traction_x, traction_y). Midrange +- amplitude [frequency in Hz] over "
                        "10 <= t <= 15 s by ifed --statistics as in fsi_study.py turek_hron_periodic; the copy's lag: "
                        "the largest distance of the massive copy from the beam's nodes over the run, in fluid cells; "
                        "the last row is the published values.")


def turek_hron_trade():
    """FSI3 over N x kernel x coupling x element (P1, P2) x mesh size, one rank: the tip's amplitude and
    frequency errors against the cost per simulated second. A run that goes unstable is repeated once at half
    the time step (the table says which dt ran)."""
    kernels = ("PIECEWISE_LINEAR", "IB_3", "IB_4", "BSPLINE_3", "IB_6")
    ref_mid, ref_amp, ref_freq = TH_FSI3["u_y(A)"]
    cases = [(32, 4e-4, degree, size, kernel, interaction) for degree, size in ((2, 0.01), (1, 0.005))
             for kernel in kernels for interaction in ("nodal", "elemental")]
    cases += [(64, 2e-4, 2, 0.01, kernel, "nodal") for kernel in kernels]
    cases += [(64, 2e-4, 2, 0.02, "BSPLINE_3", "nodal"), (64, 2e-4, 1, 0.005, "BSPLINE_3", "nodal"),
              (64, 1e-4, 2, 0.01, "IB_3", "elemental")]
    rows, points = [], []
    for n, dt, degree, size, kernel, interaction in cases:
        for attempt in range(2):
            name = "fsi_th_trade_n%d_p%d_s%g_%s_%s_dt%g" % (n, degree, size, kernel, interaction, dt)
            overrides = {"Structure/Element degree": str(degree), "Structure/Mesh/Mesh size": repr(size),
                         "Coupling/Kernel": kernel, "Coupling/Interaction": interaction,
                         "Coupling/Mass matrix": "consistent", "Coupling/Averages from": "4"}
            head, s, wall = turek_hron_row("FSI3", "turek_hron_fsi3.prm", n, dt, overrides, name)
            if s.get("_returncode") == 0 or "went unstable" not in (s.get("error") or s.get("_stderr", "")):
                break
            dt /= 2
        ok = s.get("_returncode") == 0
        stats = series_statistics(name, 4, ["A_uy"])["A_uy"] if ok else None
        amp_error = abs(1e3 * stats[1] / ref_amp - 1) if ok else None
        freq_error = abs(stats[2] / ref_freq - 1) if ok else None
        per_second = step_seconds(s) / dt
        rows.append(["%d x %d" % (6 * n, n), "%g" % dt, "P%d" % degree, "%g" % size, kernel, interaction,
                     "%.3g ± %.3g [%.2f]" % (1e3 * stats[0], 1e3 * stats[1], stats[2]) if ok else "-",
                     fmt(amp_error), fmt(freq_error), fmt(per_second), fmt(s.get("_max_rss_mb")), outcome(s)])
        if ok:
            points.append((per_second, amp_error, n, degree, kernel, interaction, len(rows) - 1))
    front = pareto(points)
    for row in rows:
        row.insert(-1, "")
    for k, point in enumerate(points):
        rows[point[-1]][-2] = "front" if k in front else ""
    ifedrun.write_table("fsi_study.py", "turek_hron_trade", "fsi_turek_hron_trade",
                        ["grid", "dt (s)", "element", "mesh size (m)", "kernel", "coupling", "u_y(A) (mm)",
                         "amplitude error", "frequency error", "s per simulated s", "memory (MB)", "Pareto",
                         "status"], rows,
                        "Turek & Hron FSI3 (parameters/turek_hron_fsi3.prm) to t = 6 s, one rank: the tip's "
                        "u_y(A) midrange +- amplitude [frequency] over 4 <= t <= 6 s (ifed --statistics) against "
                        "the published %g +- %g mm [%g Hz]; P1 at half the P2 mesh size has the same node "
                        "spacing; elemental: consistent mass, point density 2. A run that went unstable was "
                        "repeated once at half the time step (dt is the one that ran). Cost: wall seconds per "
                        "simulated second (force, routing, spread, fluid, interpolation; one run each, +-20 %% "
                        "noise), memory: the largest resident set. Pareto 'front': no other setting is both "
                        "cheaper and closer in amplitude." % (ref_mid, ref_amp, ref_freq))
    plot_kernel_trade(points, kernels, 32, "u_y(A) amplitude error (relative)",
                      "Turek & Hron FSI3: 192 x 32 (small) and 384 x 64 (large), P2 solid, P1 faint",
                      "fsi_turek_hron_trade.png")


def turek_hron_fine():
    """FSI3 at 768 x 128 (h = H/128) to t = 6 s on 2 ranks (about 35 minutes): the third resolution."""
    # dt = 1e-4 (dt / (h sqrt(rho / (lambda + 2 mu))) = 3.4, as at 384 x 64 with 2e-4) blew up at t = 3.43 s
    # (max |u| 36 m/s within 4 steps): 5e-5
    overrides = {"Structure/Write VTU": "false", "Fluid/Cells": "768, 128", "Fluid/Time/Time step": "5e-5",
                 "Fluid/Output/Write VTU": "false", "Structure/Mesh/Mesh size": "0.005",
                 "Coupling/Averages from": "4"}
    s, wall, _ = ifedrun.run("turek_hron_fsi3.prm", overrides, "fsi_th_fsi3_n128_np2", ranks=2, timeout=4 * 3600)
    rows = [["FSI3", "768 x 128", "0.003203", "5e-5"] + periodic_cells(s, "fsi_th_fsi3_n128_np2", 4, TIP_AND_FORCES) +
            [fmt(step_seconds(s) * 1e3), fmt(wall), status(s)],
            ["FSI3 reference", "", "", ""] + ["%g ± %g [%g]" % TH_FSI3[k] for k in ("u_x(A)", "u_y(A)", "drag",
                                                                                   "lift")] + ["", "", ""]]
    ifedrun.write_table("fsi_study.py", "turek_hron_fine", "fsi_turek_hron_fine",
                        ["case", "grid", "h (m)", "dt (s)", "u_x(A) (mm)", "u_y(A) (mm)", "drag (N/m)", "lift (N/m)",
                         "ms per step", "wall (s)", "status"], rows,
                        "Turek & Hron FSI3 (parameters/turek_hron_fsi3.prm) at 768 x 128 cells, structure mesh size "
                        "0.005 m, nodal, BSPLINE_3, dt = 5e-5 s, to t = 6 s on 2 ranks; statistics over 4 <= t <= 6 "
                        "s as in fsi_study.py turek_hron_periodic.")


# the columns of the refined-box tables (turek_hron_refined, turek_hron_refined_fine, turek_hron_fsi1_refined)
REFINED_COLUMNS = ["case", "grid", "h near the body (m)", "dt (s)", "u_x(A) (mm)", "u_y(A) (mm)", "drag (N/m)",
                   "lift (N/m)", "ms per step", "wall (s)", "status"]


def fsi3_reference_row():
    """Turek & Hron's FSI3 values as a row of the refined-box tables."""
    return ["FSI3 reference", "", "", ""] + ["%g ± %g [%g]" % TH_FSI3[k] for k in ("u_x(A)", "u_y(A)", "drag",
                                                                                  "lift")] + ["", "", ""]


def fsi3_refined_row(dt, name):
    """FSI3 as parameters/turek_hron_fsi3_refined.prm (192 x 32, box 4x: h = 3.2 mm near the structure; its dt is
    5e-5 s) at time step dt: the table row (REFINED_COLUMNS)."""
    overrides = {"Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false", "Coupling/Averages from": "4"}
    if dt != 5e-5:
        overrides["Fluid/Time/Time step"] = repr(dt)
    s, wall, _ = ifedrun.run("turek_hron_fsi3_refined.prm", overrides, name, timeout=4 * 3600)
    return (["FSI3", "192 x 32, box 4x", "0.003203", "%g" % dt] + periodic_cells(s, name, 4, TIP_AND_FORCES) +
            [fmt(step_seconds(s) * 1e3), fmt(wall), status(s)])


def turek_hron_dt():
    """FSI3 at 384 x 64 (h = 6.4 mm), nodal, BSPLINE_3, P2 of 0.01 m over dt = 2e-4, 1e-4, 5e-5 s: how much of
    the amplitude's error is the time step's; one rank (~30 min)."""
    rows = []
    for dt in (2e-4, 1e-4, 5e-5):
        name = "fsi_th_fsi3_dt_n64_%g" % dt
        head, s, wall = turek_hron_row("FSI3", "turek_hron_fsi3.prm", 64, dt, {"Coupling/Averages from": "4"}, name)
        rows.append(head + periodic_cells(s, name, 4, TIP_AND_FORCES) + [fmt(step_seconds(s) * 1e3), fmt(wall),
                                                                         status(s)])
    # h = 3.2 mm near the structure: parameters/turek_hron_fsi3_refined.prm (dt = 5e-5 s: the run of
    # fsi_study.py turek_hron_refined, the same name and overrides) and at twice its dt
    rows.append(fsi3_refined_row(1e-4, "fsi_th_fsi3_refined_dt1e-4"))
    rows.append(fsi3_refined_row(5e-5, "fsi_th_fsi3_refined"))
    rows.append(fsi3_reference_row())
    ifedrun.write_table("fsi_study.py", "turek_hron_dt", "fsi_turek_hron_dt", REFINED_COLUMNS, rows,
                        "Turek & Hron 2006 FSI3 over the time step, nodal, BSPLINE_3, one rank: at 384 x 64 cells "
                        "(h = 6.4 mm; parameters/turek_hron_fsi3.prm, P2 structure of size 0.01 m) and on 192 x 32 "
                        "with the box [0, 1.025] x [0, 0.41] m refined 4x (h = 3.2 mm near the structure; "
                        "parameters/turek_hron_fsi3_refined.prm, P2 of 0.005 m); statistics over 4 <= t <= 6 s as "
                        "in fsi_study.py turek_hron_periodic. With IFED_STUDY_REUSE=1 the runs of the same settings "
                        "are read back, not repeated.")


def turek_hron_refined():
    """CFD2 and FSI3 with the upstream part of the channel, [0, 1.025] x [0, 0.41] m, refined (Fluid/Refinement)
    on a coarse 192 x 32 or 96 x 16 grid, against the uniform grids of the same h near the body; one rank."""
    box = {"Fluid/Refinement/Box lower": "0, 0", "Fluid/Refinement/Box upper": "1.025, 0.41",
           "Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false"}
    rows = []
    # CFD2: (coarse N, ratio, dt, structure mesh size) -> the h of the uniform 6N r x N r grid near the body
    for n, ratio, dt in ((16, 2, 4e-4), (32, 2, 2e-4), (32, 4, 1e-4)):
        overrides = dict(box, **{"Fluid/Cells": "%d, %d" % (6 * n, n), "Fluid/Refinement/Ratio": str(ratio),
                                 "Fluid/Time/Time step": repr(dt)})
        if n * ratio > 64:
            overrides["Structure/Mesh/Mesh size"] = repr(0.01 * 64 / (n * ratio))
        name = "fsi_th_cfd2_refined_n%d_r%d" % (n, ratio)
        s, wall, _ = ifedrun.run("turek_hron_cfd2.prm", overrides, name, timeout=7200)
        rows.append(["CFD2", "%d x %d, box %dx" % (6 * n, n, ratio), "%.4g" % (0.41 / (n * ratio)), "%g" % dt, "", "",
                     relative(-s.get("structure_force_x_mean"), TH_CFD2["drag"]),
                     relative(-s.get("structure_force_y_mean"), TH_CFD2["lift"]), fmt(step_seconds(s) * 1e3),
                     fmt(wall), status(s)])
    rows.append(fsi3_refined_row(5e-5, "fsi_th_fsi3_refined"))
    rows.append(fsi3_reference_row())
    ifedrun.write_table("fsi_study.py", "turek_hron_refined", "fsi_turek_hron_refined", REFINED_COLUMNS, rows,
                        "Turek & Hron 2006 (parameters/turek_hron_cfd2.prm, turek_hron_fsi3_refined.prm) on a coarse "
                        "grid with [0, 1.025] x [0, 0.41] m refined 2x or 4x (Fluid/Refinement), nodal, BSPLINE_3, "
                        "P2 structure of size 0.01 m (0.005 m at h = 3.2 mm), one rank. CFD2: -int F dX averaged over "
                        "3 <= t <= 5 s (reference drag %g, lift %g N/m); FSI3: statistics over 4 <= t <= 6 s as in "
                        "fsi_study.py turek_hron_periodic. The uniform grids of the same h near the body are in the "
                        "tables fsi_turek_hron, fsi_turek_hron_periodic and fsi_turek_hron_fine."
                        % (TH_CFD2["drag"], TH_CFD2["lift"]))


def turek_hron_refined_fine():
    """FSI3 at h = 1.6 mm near the structure: 192 x 32 with a box 8x around the cylinder and the beam only
    (coarse cells [9, 56) x [8, 24)), P2 of size 0.0025 m (the mesh factor of the 3.2 mm run), dt = 2.5e-5 s
    (the 3.2 mm run's 5e-5 halved with h); one rank, ~2 h."""
    name = "fsi_th_fsi3_refined_r8"
    overrides = {"Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false", "Coupling/Averages from": "4",
                 "Structure/Mesh/Mesh size": "0.0025", "Fluid/Time/Time step": "2.5e-5",
                 "Fluid/Refinement/Ratio": "8", "Fluid/Refinement/Box lower": "0.1153125, 0.1025",
                 "Fluid/Refinement/Box upper": "0.7175, 0.3075", "Fluid/Output/Series interval": "40",
                 "Coupling/Series interval": "40"}
    s, wall, _ = ifedrun.run("turek_hron_fsi3_refined.prm", overrides, name, timeout=6 * 3600)
    rows = [["FSI3", "192 x 32, box 8x over [0.115, 0.718] x [0.103, 0.308]", "0.001602", "2.5e-5"] +
            periodic_cells(s, name, 4, TIP_AND_FORCES) + [fmt(step_seconds(s) * 1e3), fmt(wall), status(s)],
            fsi3_reference_row()]
    ifedrun.write_table("fsi_study.py", "turek_hron_refined_fine", "fsi_turek_hron_refined_fine", REFINED_COLUMNS,
                        rows,
                        "Turek & Hron 2006 FSI3 (parameters/turek_hron_fsi3_refined.prm) at h = 1.6 mm near the "
                        "structure: the coarse 192 x 32 grid (12.8 mm) with a box refined 8x around the cylinder and "
                        "the beam, nodal, BSPLINE_3, P2 structure of size 0.0025 m, one rank; statistics over "
                        "4 <= t <= 6 s as in fsi_study.py turek_hron_periodic. The 3.2 mm run is in the table "
                        "fsi_turek_hron_refined.")


def turek_hron_fsi1_refined():
    """FSI1 at h = 3.2 mm near the structure: 192 x 32 with [0, 1.025] x [0, 0.41] m refined 4x, P2 of size 0.005 m,
    dt = 2e-4 s (the 6.4 mm run's 4e-4 halved with h), to t = 60 s; one rank, ~1 h."""
    name = "fsi_th_fsi1_refined"
    overrides = {"Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false", "Fluid/Cells": "192, 32",
                 "Structure/Mesh/Mesh size": "0.005", "Fluid/Time/Time step": "2e-4", "Fluid/Time/End time": "60",
                 "Coupling/Averages from": "55", "Fluid/Refinement/Ratio": "4",
                 "Fluid/Refinement/Box lower": "0, 0", "Fluid/Refinement/Box upper": "1.025, 0.41",
                 "Fluid/Output/Series interval": "50", "Coupling/Series interval": "50"}
    s, wall, _ = ifedrun.run("turek_hron_fsi1.prm", overrides, name, timeout=6 * 3600)
    tip = lambda key, ref: relative(s.get(key, 0) * 1e3, ref) + " ±%.2g" % (s.get(key + "_amplitude", 0) * 1e3)
    rows = [["FSI1", "192 x 32, box 4x", "0.003203", "2e-4", tip("A_ux", TH_FSI1["u_x(A)"]),
             tip("A_uy", TH_FSI1["u_y(A)"]), relative(-s.get("structure_force_x_mean"), TH_FSI1["drag"]),
             relative(-s.get("structure_force_y_mean"), TH_FSI1["lift"]), fmt(step_seconds(s) * 1e3), fmt(wall),
             status(s)],
            ["FSI1 reference", "", "", ""] + ["%g" % TH_FSI1[k] for k in ("u_x(A)", "u_y(A)", "drag", "lift")] +
            ["", "", ""]]
    ifedrun.write_table("fsi_study.py", "turek_hron_fsi1_refined", "fsi_turek_hron_fsi1_refined", REFINED_COLUMNS,
                        rows,
                        "Turek & Hron 2006 FSI1 (parameters/turek_hron_fsi1.prm) at h = 3.2 mm near the structure: "
                        "192 x 32 with [0, 1.025] x [0, 0.41] m refined 4x (Fluid/Refinement), nodal, BSPLINE_3, P2 "
                        "structure of size 0.005 m, one rank; as in fsi_study.py turek_hron: the tip at t = 60 s +- "
                        "half its range over 55 <= t <= 60 s, forces averaged over 55 <= t <= 60 s. The uniform "
                        "192 x 32 and 384 x 64 grids are in the table fsi_turek_hron.")


def extremes_case(overrides, name):
    """The disk in the lid-driven cavity (parameters/disk_cavity_2d.prm) with @overrides, one rank."""
    base = {"Fluid/Output/Write VTU": "false", "Structure/Write VTU": "false"}
    base.update(overrides)
    return ifedrun.run("disk_cavity_2d.prm", base, name)


def outcome(s):
    """'ok' or the run's message (from summary.json, else stderr), shortened to its cause."""
    if s.get("_returncode") == 0:
        return "ok"
    message = s.get("error") or s.get("_stderr", "")
    head = message[:110] + ("..." if len(message) > 110 else "")
    return "stopped: " + head + (" **... the explicit coupling went unstable ...**" if "went unstable" in message
                                 else "")


def extremes():
    """Stiff structures and large Re in the disk-in-cavity scene: runs converge, or stop with a message naming the
    cause."""
    # the chordae's prestrain (gamma_f = 0.15) is an initial stress for chordae held at both ends: a free disk
    # would snap, so it is off
    chordae = {"Structure/Material 0/Preset": "chordae_mitral_posterior_marginal", "Structure/Material 0/Law": "",
               "Structure/Material 0/a": "", "Structure/Material 0/Beta": "40000",
               "Structure/Material 0/Prestrain gamma_f": "0"}
    soft_bulk = dict(chordae, **{"Structure/Material 0/Beta": "1"})
    h, rho, beta = 1.0 / 64, 1.0, 4e7
    estimate = 1.25 * h * (rho / beta) ** 0.5
    cases = [
        ("stiffest chordae (a = 1.105e4, a_f = 3.177e5, Beta = 4e4 kPa), the scene's dt", chordae, 0.0009765625, 0.1),
        ("the same at 0.9 x the volumetric estimate", chordae, 0.9 * estimate, 0.02),
        ("the same with Beta = 1 kPa at 5e-4 s (below its volumetric estimate 6.2e-4 s)", soft_bulk, 5e-4, 0.1),
        ("the same with Beta = 1 kPa at 2e-5 s", soft_bulk, 2e-5, 0.02),
        ("the same with Beta = 1 kPa at 3e-6 s", soft_bulk, 3e-6, 0.02),
    ]
    for re in (1e3, 1e4):
        for n in (64, 128):
            cases.append(("Re = %g (mu = %g), %d^2" % (re, 1 / re, n),
                          {"Fluid/Viscosity": repr(1 / re), "Fluid/Cells": "%d, %d" % (n, n),
                           "Structure/Mesh/Global refinements": "2" if n == 64 else "3"}, 1.0 / (16 * n), 2.0))
    rows = []
    for k, (label, overrides, dt, end) in enumerate(cases):
        o = dict(overrides, **{"Fluid/Time/Time step": repr(dt), "Fluid/Time/End time": repr(end),
                               "Coupling/Series interval": "16", "Fluid/Output/Series interval": "16"})
        s, wall, _ = extremes_case(o, "fsi_extremes_%d" % k)
        ok = s.get("_returncode") == 0
        rows.append([label, "%.3g" % dt, fmt(s.get("fsi_steps", s.get("failed_after_step")))] +
                    [fmt(s.get(k)) if ok else "-" for k in ("structure_area_drift_max", "structure_min_J", "max_cfl")] +
                    [fmt(wall), outcome(s)])
    ifedrun.write_table("fsi_study.py", "extremes", "fsi_extremes",
                        ["case", "dt (s)", "steps", "area drift", "min J", "max CFL", "wall (s)", "outcome"], rows,
                        "The disk in the lid-driven cavity (parameters/disk_cavity_2d.prm: R = 0.2, P2, rho = 1, "
                        "lid u = 1, 64^2 cells unless stated, nodal coupling, BSPLINE_3), one rank. Stiff: the "
                        "paper's stiffest chordae law (preset chordae_mitral_posterior_marginal, without its prestrain) "
                        "for the disk, whose volumetric estimate 1.25 h sqrt(rho / Beta) is %.3g s at Beta = 4e4 kPa. "
                        "Large Re: the "
                        "scene's soft disk (mu_s = 0.1 Pa) at mu = 1e-3 and 1e-4 Pa s, dt = h/16, to t = 2 s. "
                        "Outcome: ok, or the start of the run's message (summary.json 'error'), in bold when it says "
                        "that the explicit coupling went unstable." % estimate)


def turek_hron_cost():
    """FSI3 to t = 0.5 s on 1 and 2 ranks: ms per step and its parts, as shipped (384 x 64, dt = 2e-4) and at
    768 x 128 (dt = 1e-4, the structure's mesh size 0.005 m)."""
    rows = []
    cases = (("384 x 64", 2e-4, {}, "fsi_th_cost_np%d"),
             ("768 x 128", 1e-4, {"Fluid/Cells": "768, 128", "Fluid/Time/Time step": "1e-4",
                                  "Structure/Mesh/Mesh size": "0.005"}, "fsi_th_cost_n128_np%d"))
    for grid, dt, extra, name in cases:
        for ranks in (1, 2):
            overrides = {"Structure/Write VTU": "false", "Fluid/Time/End time": "0.5", "Fluid/Output/Write VTU": "false"}
            overrides.update(extra)
            s, wall, _ = ifedrun.run("turek_hron_fsi3.prm", overrides, name % ranks, ranks=ranks)
            parts = [s.get(k, 0) * 1e3 for k in STEP_KEYS]
            per_step = sum(parts)
            rows.append([grid, str(ranks), fmt(s.get("structure_nodes")), fmt(s.get("fluid_cells"))] +
                        [fmt(v) for v in parts] + [fmt(per_step), fmt(per_step * 1e-3 / dt), fmt(wall), status(s)])
    ifedrun.write_table("fsi_study.py", "turek_hron_cost", "fsi_turek_hron_cost",
                        ["grid", "ranks", "nodes", "fluid cells", "force", "routing", "spread", "fluid",
                         "interpolation", "ms per step", "s per simulated s", "wall (s)", "status"], rows,
                        "Turek & Hron FSI3 (parameters/turek_hron_fsi3.prm: nodal, BSPLINE_3) as shipped (384 x 64 "
                        "cells, 813 P2 nodes, dt = 2e-4 s) and at 768 x 128 (dt = 1e-4 s, mesh size 0.005 m) to "
                        "t = 0.5 s: ms per step by part, one run each.")


def turek_hron_refined_cost():
    """FSI3 to t = 0.25 s on 1 and 2 ranks at h = 3.2 mm near the structure: the uniform 768 x 128 grid against
    192 x 32 with [0, 1.025] x [0, 0.41] m refined 4x (parameters/turek_hron_fsi3_refined.prm); ms per step by part."""
    rows = []
    cases = (("768 x 128", "turek_hron_fsi3.prm", {"Fluid/Cells": "768, 128", "Fluid/Time/Time step": "5e-5",
                                                   "Structure/Mesh/Mesh size": "0.005"}, "fsi_th_cost_uniform_np%d"),
             ("192 x 32, box 4x", "turek_hron_fsi3_refined.prm", {}, "fsi_th_cost_refined_np%d"))
    for grid, scene, extra, name in cases:
        for ranks in (1, 2):
            overrides = {"Structure/Write VTU": "false", "Fluid/Time/End time": "0.25", "Fluid/Output/Write VTU": "false"}
            overrides.update(extra)
            s, wall, _ = ifedrun.run(scene, overrides, name % ranks, ranks=ranks)
            parts = [s.get(k, 0) * 1e3 for k in STEP_KEYS]
            per_step = sum(parts)
            cells = s.get("fluid_cells", 0) + s.get("level1_fluid_cells", 0)
            # the fluid part split: the coarse grid's step, the box's, the transfers between them
            split = ""
            if "level1_fluid_step_seconds" in s:
                split = "%s + %s + %s" % (fmt(s.get("fluid_step_seconds", 0) * 1e3),
                                          fmt(s.get("level1_fluid_step_seconds", 0) * 1e3),
                                          fmt(s.get("refinement_transfer_seconds_per_step", 0) * 1e3))
            rows.append([grid, str(ranks), fmt(cells)] + [fmt(v) for v in parts] +
                        [split, fmt(per_step), fmt(per_step * 1e-3 / 5e-5), fmt(wall), status(s)])
    ifedrun.write_table("fsi_study.py", "turek_hron_refined_cost", "fsi_turek_hron_refined_cost",
                        ["grid", "ranks", "fluid cells", "force", "routing", "spread", "fluid", "interpolation",
                         "fluid: coarse + box + transfers", "ms per step", "s per simulated s", "wall (s)", "status"],
                        rows,
                        "Turek & Hron FSI3 at h = 3.2 mm near the structure (nodal, BSPLINE_3, P2 of size 0.005 m, "
                        "dt = 5e-5 s) to t = 0.25 s: the uniform 768 x 128 grid (parameters/turek_hron_fsi3.prm) "
                        "against 192 x 32 with the box [0, 1.025] x [0, 0.41] m refined 4x "
                        "(parameters/turek_hron_fsi3_refined.prm; the fluid part is both grids' steps and the "
                        "transfers between them); ms per step by part, one run each.")


def coupling():
    rows = []
    for interaction, mass in (("nodal", "lumped"), ("elemental", "consistent")):
        for n in (32, 64, 128):
            s, wall, _ = equilibrium_case(n, {"Coupling/Interaction": interaction, "Coupling/Mass matrix": mass},
                                          "fsi_coupling_%s_%s_n%d" % (interaction, mass, n))
            points = s.get("elemental_points", s.get("structure_nodes"))
            rows.append([interaction + ("" if interaction == "nodal" else " " + mass), "%d^2" % n, fmt(points),
                         fmt(s.get("velocity_error_l1")), fmt(s.get("velocity_error_l2")),
                         fmt(s.get("pressure_error_l1")), fmt(s.get("pressure_error_l2")),
                         fmt(s.get("enclosed_area_drift_max")), fmt(s.get("spread_force_error_max")),
                         fmt((step_seconds(s) - s.get("fsi_force_seconds_per_step", 0) -
                              s.get("fsi_fluid_seconds_per_step", 0)) * 1e3),
                         fmt(wall), "ok" if s.get("_returncode") == 0 else "stopped: " + s.get("_stderr", "")[:80]])
    ifedrun.write_table("fsi_study.py", "coupling", "fsi_coupling",
                        ["coupling", "grid", "interaction points", "u L1", "u L2", "p L1", "p L2",
                         "enclosed area drift", "spread force error", "routing + spread + 2 interpolations ms/step",
                         "wall (s)", "status"], rows,
                        "The stretched ring at equilibrium (as in fsi_equilibrium): nodal coupling against the "
                        "elemental coupling of Griffith & Luo 2017 (Point density 2, consistent mass matrix; the "
                        "lumped one is refused for P2), BSPLINE_3, P2, dt = h/4, t = 0.125. Spread force error: |sum_x f h^2 - sum_i b_i| "
                        "/ sum_i |b_i|, the largest over the steps.")


def tension_case(n, case, interaction, mfac, kernel="IB_4", steps=None, name=None, ranks=1, extra=None):
    """parameters/ring_tension_2d.prm (IBAMR ex0) at n^2 with P2 elements of mfac h along the ring."""
    circumference = 2 * 3.141592653589793 * 0.28125
    n_theta = max(8, int(round(circumference * n / mfac)))
    n_r = max(1, int(round(0.0625 * n / mfac)))
    dt = 0.25 / n
    overrides = {"Structure/Mesh/Annulus subdivisions": "%d, %d" % (n_r, n_theta),
                 "Structure/Write VTU": "false",
                 "Fluid/Cells": "%d, %d" % (n, n),
                 "Fluid/Time/Time step": repr(dt),
                 "Fluid/Time/End time": repr(dt * (steps if steps else n / 2)),
                 "Fluid/Output/Write VTU": "false",
                 "Coupling/Kernel": kernel,
                 "Coupling/Interaction": interaction}
    if case == "smooth":
        # P = (mu/w) F e_s (x) e_s: fibres along the ring only
        overrides["Structure/Material 0/a"] = "0"
        overrides["Structure/Material 0/a_f"] = "0.016"
        overrides["Fluid/Exact solution/Pressure"] = (
            "(sqrt((x-0.5)^2+(y-0.5)^2) < 0.25) ? 4 : ((sqrt((x-0.5)^2+(y-0.5)^2) <= 0.3125) ? "
            "64*(0.3125-sqrt((x-0.5)^2+(y-0.5)^2)) : 0)")
    overrides.update(extra or {})
    return ifedrun.run("ring_tension_2d.prm", overrides,
                       name or "fsi_tension_%s_%s_m%g_%s_n%d_np%d" % (case, interaction, mfac, kernel, n, ranks),
                       ranks=ranks)


def tension():
    """IBAMR ex0: smooth and sharp case, nodal (mesh factor 2) and elemental (mesh factor 4), over N."""
    import math
    rows = []
    keys = ["velocity_error_l1", "velocity_error_l2", "velocity_error_linf",
            "pressure_error_l1", "pressure_error_l2", "pressure_error_linf"]
    for case in ("smooth", "sharp"):
        for interaction, mfac in (("nodal", 2), ("elemental", 4)):
            previous = None
            for n in (32, 64, 128, 256):
                s, wall, _ = tension_case(n, case, interaction, mfac)
                e = [s.get(k) for k in keys]
                row = [case, "%s (mesh factor %g)" % (interaction, mfac), "%d^2" % n, fmt(s.get("fsi_steps"))]
                for k in range(len(keys)):
                    order = ""
                    if previous is not None and e[k] and previous[k]:
                        order = " (%s)" % fmt(math.log(previous[k] / e[k], 2), 2)
                    row.append(fmt(e[k]) + order)
                previous = e
                row += [fmt(s.get("enclosed_area_drift_max")), fmt(step_seconds(s) * 1e3), fmt(wall), status(s)]
                rows.append(row)
    ifedrun.write_table("fsi_study.py", "tension", "fsi_tension",
                        ["case", "coupling", "grid", "steps", "u L1", "u L2", "u Linf", "p L1", "p L2", "p Linf",
                         "enclosed area drift", "ms per step", "wall (s)", "status"], rows,
                        "IBAMR's ex0 (parameters/ring_tension_2d.prm): the ring of linear fibres P = (mu/w) F "
                        "(sharp) or P = (mu/w) F e_s e_s (smooth) at equilibrium, exact u = 0 and the piecewise "
                        "pressure (mean removed); P2 triangles, IB_4, dt = h/4, N/2 steps (t = 0.125); elemental: "
                        "Point density 2, consistent mass. Orders (parentheses) against the previous grid.")


def leak():
    """Mesh factor 0.25-4 on IBAMR's ex0 ring (smooth case) at 64^2 for 1 s: where nodal coupling leaks."""
    rows, points = [], []
    probes = {"Fluid/Output/Probes": "inside: 0.5, 0.5; outside: 0.02, 0.02"}
    for kernel in ("BSPLINE_3", "IB_4"):
        for coupling in ("nodal", "elemental", "elemental, spacing"):
            interaction, spacing = coupling.split(", ")[0], coupling.endswith("spacing")
            extra = dict(probes, **({"Coupling/Interaction points": "spacing"} if spacing else {}))
            for mfac in (0.25, 0.5, 1, 2, 3, 4):
                name = "fsi_leak_%s_%s%s_m%g" % (kernel, interaction, "_spacing" if spacing else "", mfac)
                s, wall, _ = tension_case(64, "smooth", interaction, mfac, kernel=kernel, steps=256, name=name,
                                          extra=extra)
                jump = s.get("inside_p", 0) - s.get("outside_p", 0)
                # the exact jump mu_s / R = 4 Pa between the ring's inside and the fluid outside it
                jump_error = abs(jump - 4.0) / 4.0
                rows.append([kernel, coupling, mfac, fmt(s.get("enclosed_area_drift_max")), fmt(jump, 5),
                             fmt(jump_error), fmt(s.get("pressure_error_l1")), fmt(s.get("velocity_error_l2")),
                             fmt(step_seconds(s) * 1e3), status(s)])
                if s.get("_returncode") == 0:
                    points.append((kernel, coupling, mfac, s.get("enclosed_area_drift_max"),
                                   s.get("pressure_error_l1")))
    ifedrun.write_table("fsi_study.py", "leak", "fsi_leak",
                        ["kernel", "coupling", "mesh factor", "enclosed area drift (max)", "p inside - p outside",
                         "jump error", "p L1", "u L2", "ms per step", "status"], rows,
                        "IBAMR's ex0 ring, smooth case (parameters/ring_tension_2d.prm with a = 0, a_f = 0.016: exact "
                        "u = 0, p = 4 Pa inside the ring, 0 outside) at 64^2, dt = h/4, 256 steps (t = 1 s). Mesh "
                        "factor = P2 element size / h along the ring (the node spacing is half of it); elemental: "
                        "point density 2, consistent mass, points by degree (IBAMR's) or by spacing "
                        "(Coupling/Interaction points). The jump is p at the centre minus p at (0.02, 0.02), "
                        "against 4; the enclosed area drift is the largest relative change of the area inside the "
                        "ring: the fluid that passes through the wall.")
    plt = pyplot()
    if plt is None:
        return
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for kernel, style in (("BSPLINE_3", "-"), ("IB_4", "--")):
        for interaction, marker in (("nodal", "o"), ("elemental", "s"), ("elemental, spacing", "^")):
            mine = [(m, a, j) for k, i, m, a, j in points if k == kernel and i == interaction]
            label = "%s, %s" % (interaction, kernel)
            axes[0].loglog([m for m, a, j in mine], [max(a, 1e-12) for m, a, j in mine], style, marker=marker,
                           label=label)
            axes[1].loglog([m for m, a, j in mine], [max(j, 1e-12) for m, a, j in mine], style, marker=marker,
                           label=label)
    axes[0].set_ylabel("enclosed area drift (max, relative)")
    axes[1].set_ylabel("pressure error L1")
    for ax in axes:
        ax.set_xlabel("mesh factor (element size / h; node spacing = half)")
        ax.legend(fontsize=7)
    fig.suptitle("IBAMR ex0 ring (smooth), 64^2, 256 steps: nodal coupling leaks at coarse meshes", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(ifedrun.ROOT, "doc", "fsi_leak.png"), dpi=120)


def median(values):
    v = sorted(values)
    return v[len(v) // 2]


def ibamr():
    """The issue's IBAMR configurations: ex0 (ring, 128^2) and ex4 (disk in the cavity, 64^2), per-step costs."""
    rows = []
    cases = []
    # ex0: 128^2, P2 triangles at mesh factor 4 (QUAD9 in IBAMR), IB_4, elemental, point density 2, dt = h/4
    cases.append(("ex0 ring, 128^2, mesh factor 4, elemental", 34.4, lambda r, k: tension_case(
        128, "sharp", "elemental", 4, steps=32, name="fsi_ibamr_ex0_np%d_%d" % (r, k), ranks=r)))
    # ex4: 64^2, polar_disk of edge 2h (mesh factor 2, TRI6 in IBAMR), IB_4, elemental, point density 3, dt = h/32
    ex4 = {"Structure/Mesh/Source": "polar_disk", "Structure/Mesh/Mesh size": "0.03125",
           "Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false",
           "Fluid/Time/Time step": "0.00048828125", "Fluid/Time/End time": "0.125",
           "Coupling/Kernel": "IB_4", "Coupling/Interaction": "elemental", "Coupling/Point density": "3",
           "Coupling/Mass matrix": "consistent"}
    cases.append(("ex4 disk, 64^2, mesh factor 2, elemental", 10.8, lambda r, k: ifedrun.run(
        "disk_cavity_2d.prm", ex4, "fsi_ibamr_ex4_np%d_%d" % (r, k), ranks=r)))
    spaced4 = dict(ex4, **{"Coupling/Interaction points": "spacing"})
    cases.append(("ex4 disk, 64^2, mesh factor 2, elemental, points by spacing", 10.8, lambda r, k: ifedrun.run(
        "disk_cavity_2d.prm", spaced4, "fsi_ibamr_ex4s_np%d_%d" % (r, k), ranks=r)))
    nodal4 = dict(ex4)
    nodal4["Coupling/Interaction"] = "nodal"
    cases.append(("ex4 disk, 64^2, mesh factor 2, nodal", 10.8, lambda r, k: ifedrun.run(
        "disk_cavity_2d.prm", nodal4, "fsi_ibamr_ex4n_np%d_%d" % (r, k), ranks=r)))
    for label, reference_ms, run in cases:
        for ranks in (1, 2):
            runs = [run(ranks, k)[0] for k in range(3)]
            parts = {key: median([r.get(key, 0) for r in runs]) * 1e3 for key in STEP_KEYS}
            total = median([step_seconds(r) for r in runs]) * 1e3
            points = runs[0].get("elemental_points", runs[0].get("structure_nodes"))
            rows.append([label, ranks, fmt(points)] + [fmt(parts[k]) for k in STEP_KEYS] +
                        [fmt(total), fmt(reference_ms), fmt(reference_ms / total, 2) if ranks == 1 else "",
                         fmt((parts[STEP_KEYS[0]] + parts[STEP_KEYS[1]] + parts[STEP_KEYS[2]] +
                              parts[STEP_KEYS[4]]) / parts[STEP_KEYS[3]], 2), status(runs[0])])
    ifedrun.write_table("fsi_study.py", "ibamr", "fsi_ibamr",
                        ["configuration", "ranks", "interaction points", "force ms", "routing (2x) ms", "spread ms",
                         "fluid ms", "interpolation (2x) ms", "total ms per step", "IBAMR ms per step (1 rank)",
                         "IBAMR / ours", "coupling / fluid", "status"], rows,
                        "The issue's IBAMR figures (one rank, this machine kind) against our step on the same grid, "
                        "dt, kernel and coupling: ex0 = parameters/ring_tension_2d.prm at 128^2 (P2 triangles of 4h "
                        "along the ring for IBAMR's QUAD9 at mesh factor 4, 32 steps); ex4 = parameters/"
                        "disk_cavity_2d.prm with Source = polar_disk of edge 2h (IBAMR: Triangle's TRI6 of edge "
                        "~2h), 256 steps of h/32; points by spacing: Coupling/Interaction points = spacing (fsi_study.py "
                        "points). Medians of three runs of each part (summary.json); coupling = "
                        "force + routing + spread + interpolation.")


def points():
    """The elemental rule by degree (IBAMR's) against the rule by spacing (Coupling/Interaction points): IBAMR's
    ex0 (smooth and sharp, mesh factor 4, point density 2) over N, and ex4 (disk in the cavity, point density 3)."""
    import math
    rows = []
    keys = ["velocity_error_l2", "pressure_error_l1", "pressure_error_linf"]
    for case in ("smooth", "sharp"):
        for rule in ("degree", "spacing"):
            previous = None
            for n in (32, 64, 128, 256):
                s, wall, _ = tension_case(n, case, "elemental", 4, name="fsi_points_%s_%s_n%d" % (case, rule, n),
                                          extra={"Coupling/Interaction points": rule})
                e = [s.get(k) for k in keys]
                row = ["ex0 " + case, rule, "%d^2" % n, fmt(s.get("elemental_points"))]
                for k in range(len(keys)):
                    order = ""
                    if previous is not None and e[k] and previous[k]:
                        order = " (%s)" % fmt(math.log(previous[k] / e[k], 2), 2)
                    row.append(fmt(e[k]) + order)
                previous = e
                coupling = sum(s.get(k, 0) for k in STEP_KEYS) - s.get("fsi_fluid_seconds_per_step", 0)
                rows.append(row + ["", fmt(s.get("enclosed_area_drift_max")), fmt(coupling * 1e3),
                                   fmt(s.get("fsi_fluid_seconds_per_step", 0) * 1e3), status(s)])
    for rule in ("degree", "spacing"):
        # ex4 as in fsi_study.py ibamr, to t = 2 (the disk's first passage near the lid)
        ex4 = {"Structure/Mesh/Source": "polar_disk", "Structure/Mesh/Mesh size": "0.03125",
               "Structure/Write VTU": "false", "Fluid/Output/Write VTU": "false",
               "Fluid/Time/Time step": "0.00048828125", "Coupling/Kernel": "IB_4",
               "Coupling/Interaction": "elemental", "Coupling/Point density": "3",
               "Coupling/Mass matrix": "consistent", "Coupling/Interaction points": rule}
        s, wall, _ = ifedrun.run("disk_cavity_2d.prm", ex4, "fsi_points_ex4_%s" % rule)
        coupling = sum(s.get(k, 0) for k in STEP_KEYS) - s.get("fsi_fluid_seconds_per_step", 0)
        rows.append(["ex4 to t = 2", rule, "64^2", fmt(s.get("elemental_points")), "", "", "", "",
                     fmt(s.get("structure_area_drift_max")), fmt(coupling * 1e3),
                     fmt(s.get("fsi_fluid_seconds_per_step", 0) * 1e3), status(s)])
    for rule in ("degree", "spacing"):
        # 3D: the stretched spherical shell as shipped (32^3, P2 tetrahedra, point density 2, 8 steps)
        s, wall, _ = ifedrun.run("shell_equilibrium_3d.prm", {"Structure/Write VTU": "false",
                                                              "Fluid/Output/Write VTU": "false",
                                                              "Coupling/Interaction": "elemental",
                                                              "Coupling/Mass matrix": "consistent",
                                                              "Coupling/Interaction points": rule},
                                 "fsi_points_shell_%s" % rule)
        coupling = sum(s.get(k, 0) for k in STEP_KEYS) - s.get("fsi_fluid_seconds_per_step", 0)
        rows.append(["shell 3D", rule, "32^3", fmt(s.get("elemental_points"))] +
                    [fmt(s.get(k)) for k in keys] +
                    ["", fmt(s.get("enclosed_volume_drift_max")), fmt(coupling * 1e3),
                     fmt(s.get("fsi_fluid_seconds_per_step", 0) * 1e3), status(s)])
    for rule in ("degree", "spacing"):
        # the elastic band as in fsi_study.py band (P2 of about h, BSPLINE_3, point density 2, dt = h/32, t = 20)
        for n in (16, 32, 64):
            s, wall, _ = ifedrun.run("elastic_band_2d.prm",
                                     dict(band_overrides(n), **{"Coupling/Interaction points": rule}),
                                     "fsi_points_band_%s_n%d" % (rule, n), timeout=7200)
            jump = s.get("left_p", 0) - s.get("right_p", 0)
            coupling = sum(s.get(k, 0) for k in STEP_KEYS) - s.get("fsi_fluid_seconds_per_step", 0)
            rows.append(["band", rule, "%d x %d" % (2 * n, n), fmt(s.get("elemental_points")),
                         fmt(s.get("velocity_error_l2")), "", "", fmt(abs(jump - 10)),
                         fmt(s.get("structure_area_drift_max")), fmt(coupling * 1e3),
                         fmt(s.get("fsi_fluid_seconds_per_step", 0) * 1e3), status(s)])
    ifedrun.write_table("fsi_study.py", "points", "fsi_points",
                        ["case", "interaction points", "grid", "points", "u L2", "p L1", "p Linf", "p jump error",
                         "area drift", "coupling ms per step", "fluid ms per step", "status"], rows,
                        "The elemental coupling's rule per element with m points per direction: degree (the "
                        "spacing of m Gauss points per direction: a symmetric rule exact to 2m - 1 up to m = 7, "
                        "above that copies of such rules on sub-simplices, as IBAMR's Gauss rules) against spacing "
                        "(the fewest points of a symmetric rule or its copies exact to degree 4 on the reference "
                        "simplex with at least m^2/2 points in 2D). "
                        "ex0 = parameters/ring_tension_2d.prm (IBAMR's ex0: P2 at mesh factor 4, IB_4, point "
                        "density 2, dt = h/4, N/2 steps; exact u = 0 and piecewise p; area drift: the enclosed "
                        "area's); ex4 = parameters/disk_cavity_2d.prm with a polar_disk of edge 2h, IB_4, point "
                        "density 3, dt = h/32 to t = 2 (area drift: the structure's); shell 3D = parameters/"
                        "shell_equilibrium_3d.prm as shipped (32^3, P2 tetrahedra, point density 2; rule by spacing: "
                        "at least m^3/6 points; drift: the enclosed volume's); band = parameters/elastic_band_2d.prm "
                        "as in fsi_study.py band (P2 of about h, BSPLINE_3, point density 2, dt = h/32, at t = 20; "
                        "exact u = 0 and p jump 10 Pa between the probes; drift: the band's area). Coupling = force + routing "
                        "+ spread + interpolation. One run each, one rank; orders (parentheses) against the "
                        "previous grid.")


def scaling():
    """1 against 2 ranks, interleaved pairs: the issue's ex0 case and the largest coupled case (3D)."""
    sphere = {"Fluid/Cells": "64, 64, 64", "Fluid/Time/Time step": "0.0009765625", "Fluid/Time/End time": "0.015625",
              "Structure/Mesh/Global refinements": "2", "Structure/Write VTU": "false",
              "Fluid/Output/Write VTU": "false"}
    # the largest: 128^3 with the structure refined once more (116k nodes), 8 steps of h/16
    sphere_large = dict(sphere)
    sphere_large.update({"Fluid/Cells": "128, 128, 128", "Fluid/Time/Time step": "0.00048828125",
                         "Fluid/Time/End time": "0.00390625", "Structure/Mesh/Global refinements": "3"})
    sphere_el = dict(sphere)
    sphere_el.update({"Coupling/Interaction": "elemental", "Coupling/Mass matrix": "consistent"})
    cases = [
        ("ex0 ring, 2D 128^2, elemental (IBAMR's configuration)", lambda r, k: tension_case(
            128, "sharp", "elemental", 4, steps=32, name="fsi_scaling_ex0_np%d_%d" % (r, k), ranks=r)),
        ("sphere in the 3D cavity, 64^3, nodal", lambda r, k: ifedrun.run(
            "sphere_cavity_3d.prm", sphere, "fsi_scaling_sphere_np%d_%d" % (r, k), ranks=r)),
        ("sphere in the 3D cavity, 64^3, elemental", lambda r, k: ifedrun.run(
            "sphere_cavity_3d.prm", sphere_el, "fsi_scaling_sphere_el_np%d_%d" % (r, k), ranks=r)),
        ("sphere in the 3D cavity, 128^3, nodal (the largest)", lambda r, k: ifedrun.run(
            "sphere_cavity_3d.prm", sphere_large, "fsi_scaling_sphere_large_np%d_%d" % (r, k), ranks=r)),
    ]
    rows = []
    for label, run in cases:
        one, two, ratios = [], [], []
        for k in range(3):
            a = run(1, k)[0]
            b = run(2, k)[0]
            one.append(step_seconds(a))
            two.append(step_seconds(b))
            ratios.append(one[-1] / two[-1])
        points = a.get("elemental_points", a.get("structure_nodes"))
        rows.append([label, fmt(points), fmt(a.get("fluid_cells", 0)), fmt(median(one) * 1e3), fmt(median(two) * 1e3),
                     fmt(median(ratios), 3), fmt(min(ratios), 3), fmt(max(ratios), 3), status(b)])
    ifedrun.write_table("fsi_study.py", "scaling", "fsi_scaling",
                        ["case", "interaction points", "fluid cells", "1 rank ms per step (median)",
                         "2 ranks ms per step (median)", "speed-up (median of pairs)", "min", "max", "status"], rows,
                        "Three interleaved pairs per case (a 1-rank run, then at once a 2-rank run: the machine's "
                        "speed drifts over minutes); ms per step = force + routing + spread + fluid + "
                        "interpolation (summary.json). ex0 as in the ibamr study; the sphere: parameters/"
                        "sphere_cavity_3d.prm at 64^3 with Global refinements 2, 16 steps of h/16, and at 128^3 with "
                        "Global refinements 3, 8 steps of h/16.")


def trade():
    """Mesh factor x kernel x coupling x N on IBAMR's ex0 ring (smooth case): error against cost."""
    rows, points = [], []
    kernels = ("PIECEWISE_LINEAR", "IB_3", "IB_4", "BSPLINE_3", "IB_6")
    for n in (32, 64, 128):
        for mfac in (0.5, 1, 2, 4):
            for kernel in kernels:
                for interaction in ("nodal", "elemental"):
                    s, wall_s, _ = tension_case(n, "smooth", interaction, mfac, kernel=kernel, steps=16,
                                                name="fsi_trade_n%d_m%g_%s_%s" % (n, mfac, kernel, interaction))
                    ok = s.get("_returncode") == 0
                    step = step_seconds(s)
                    rows.append(["%d^2" % n, mfac, kernel, interaction, fmt(s.get("velocity_error_l2")),
                                 fmt(s.get("pressure_error_l1")), fmt(s.get("enclosed_area_drift_max")),
                                 fmt(step * 1e3), fmt(wall_s), status(s)])
                    if ok and s.get("pressure_error_l1"):
                        points.append((step * 1e3, s["pressure_error_l1"], n, mfac, kernel, interaction, len(rows) - 1))
    # the Pareto front: no other setting is both cheaper and more accurate
    front = pareto(points)
    for k, point in enumerate(points):
        rows[point[-1]].insert(-1, "front" if k in front else "")
    for row in rows:
        if len(row) == 10:
            row.insert(-1, "")
    ifedrun.write_table("fsi_study.py", "trade", "fsi_trade",
                        ["grid", "mesh factor", "kernel", "coupling", "u L2", "p L1", "enclosed area drift",
                         "ms per step", "wall (s)", "Pareto", "status"], rows,
                        "IBAMR's ex0 ring, smooth case (parameters/ring_tension_2d.prm with a = 0, a_f = 0.016), 16 "
                        "steps of h/4: mesh factor = P2 element size / h along the ring (node spacing is half of it); "
                        "elemental: Point density 2, consistent mass. Cost: seconds per FSI step on one rank (one run "
                        "each: +-20 % noise on this machine). Pareto 'front': no other setting is both cheaper and "
                        "more accurate in p L1.")
    plt = pyplot()
    if plt is None:
        return
    fig, ax = plt.subplots(figsize=(8, 6))
    sizes = {32: 12, 64: 30, 128: 60}
    for cost, err, n, mfac, kernel, interaction, _ in points:
        ax.scatter(cost, err, s=sizes[n], marker="o" if interaction == "nodal" else "s",
                   color="C%d" % kernels.index(kernel), alpha=0.8)
    finish_trade_plot(fig, ax, kernels, "ms per FSI step (1 rank)", "pressure error L1",
                      "IBAMR ex0 ring (smooth), N = 32, 64, 128 (marker size), mesh factor 0.5-4", "fsi_trade.png")


if __name__ == "__main__":
    study = sys.argv[1] if len(sys.argv) > 1 else "ring"
    {"ring": ring, "kernels": kernels, "equilibrium": equilibrium, "shell": shell, "coupling": coupling,
     "trade": trade, "tension": tension, "ibamr": ibamr, "scaling": scaling, "shell_split": shell_split,
     "stability": stability, "band": band, "turek_hron": turek_hron,
     "turek_hron_periodic": turek_hron_periodic, "extremes": extremes, "band_trade": band_trade,
     "kernel_stability": kernel_stability, "kernel_stability_disk": kernel_stability_disk,     "turek_hron_cost": turek_hron_cost, "turek_hron_trade": turek_hron_trade, "turek_hron_fsi2": turek_hron_fsi2, "turek_hron_fine": turek_hron_fine, "turek_hron_refined": turek_hron_refined,
     "turek_hron_refined_fine": turek_hron_refined_fine,
     "turek_hron_fsi1_refined": turek_hron_fsi1_refined, "points": points,
     "turek_hron_refined_cost": turek_hron_refined_cost, "leak": leak, "turek_hron_dt": turek_hron_dt}[study]()
