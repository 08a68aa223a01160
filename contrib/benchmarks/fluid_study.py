#!/usr/bin/env python3
"""Verification, stability and performance studies of the fluid solver.

Usage (from the repository root, after building in build/):
  python3 contrib/benchmarks/fluid_study.py order      # Taylor-Green 2D, Beltrami 3D: errors and orders
  python3 contrib/benchmarks/fluid_study.py cavity     # lid-driven cavity vs Ghia et al. 1982
  python3 contrib/benchmarks/fluid_study.py mg         # V-cycle factors 2D 64^2..1024^2, 3D 32^3..128^3
  python3 contrib/benchmarks/fluid_study.py stability  # Re 1..1e4, dt down to 1e-3 of the limit, grid sizes
  python3 contrib/benchmarks/fluid_study.py perf       # time per step and cell, split, 1 and 2 ranks, STREAM
  python3 contrib/benchmarks/fluid_study.py speedup    # 2-rank speed-up over five interleaved 1/2-rank pairs
  python3 contrib/benchmarks/fluid_study.py precision  # Multigrid precision: cost, FGMRES its, errors
  python3 contrib/benchmarks/fluid_study.py guess      # extrapolated FGMRES initial guess: its, cost
Each prints a Markdown table and writes it to doc/tables/fluid_<study>.md
with the command that produced it.
"""
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
import ifedrun  # noqa: E402

BENCH = os.path.join(ifedrun.BUILD, "ifed-bench")
TWO_PI = 6.283185307179586


def write(study, header, rows, notes=""):
    ifedrun.write_table("fluid_study.py", study, "fluid_" + study, header, rows, notes)


def g(x, digits=3):
    if x is None or x == "":
        return "-"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    return "%.*g" % (digits, x)


def median(values):
    return sorted(values)[len(values) // 2]


def vortex_overrides(dim, N, nu, steps, extra=None):
    """The performance runs of the Taylor-Green / Beltrami scenes: N^dim
    cells, dt = 0.25 * 2 pi / N, `steps` steps, no files, no checks. At
    nu <= 1e-3 FGMRES starts from the last step's solution: these vortices
    then barely change over a step and the extrapolated guess meets the
    tolerance with no iteration, which says nothing about a heart's flow.
    `extra`: further entries."""
    o = {"Fluid/Cells": ", ".join([str(N)] * dim), "Fluid/Viscosity": nu,
         "Fluid/Time/Time step": 0.25 * TWO_PI / N, "Fluid/Time/Maximum steps": steps,
         "Fluid/Solver/Extrapolated initial guess": "true" if nu > 1e-3 else "false",
         "Fluid/Output/Write VTU": "false", "Verification/Checks": ""}
    o.update(extra or {})
    return o


def status(s):
    if s.get("_returncode") == 0:
        return "ok"
    if s.get("_returncode") == 2:
        return "check fails"
    return "stops: " + s.get("_stderr", "?").replace("ifed: error: ", "")[:160]


def order(a, b, na, nb):
    if not a or not b or a <= 0 or b <= 0:
        return "-"
    return "%.2f" % (math.log(a / b) / math.log(nb / na))


# ---------------------------------------------------------------- order
def study_order():
    rows = []
    for scene, Ns, cfl_u in (("taylor_green_2d.prm", [32, 64, 128, 256], 1.0),
                             ("beltrami_3d.prm", [16, 32, 64], 2.0)):
        dim = 2 if "2d" in scene else 3
        prev = None
        for N in Ns:
            dt = 0.25 * TWO_PI / N  # CFL 0.25 (2D, max|u| = 1) or 0.5 (3D, max|u| = 2)
            cells = ", ".join([str(N)] * dim)
            s, wall, _ = ifedrun.run(scene, {"Fluid/Cells": cells, "Fluid/Time/Time step": dt,
                                             "Fluid/Time/End time": 1,
                                             "Fluid/Output/Write VTU": "false",
                                             "Verification/Checks": ""},
                                     "fluid-order-%s-%d" % (scene[:-4], N))
            e = [s.get(k) for k in ("velocity_error_l2", "velocity_error_linf",
                                    "pressure_error_l2", "pressure_error_linf")]
            o = ["-"] * 4 if prev is None else [order(prev[1][q], e[q], prev[0], N) for q in range(4)]
            rows.append([scene[:-4], "%d^%d" % (N, dim), g(dt), g(e[0]), o[0], g(e[1]), o[1], g(e[2]), o[2],
                         g(e[3]), o[3], g(s.get("krylov_iterations_mean")), g(s.get("max_relative_divergence")),
                         g(wall), status(s)])
            prev = (N, e)
    write("order", ["scene", "cells", "dt", "u L2", "order", "u Linf", "order", "p L2", "order", "p Linf",
                    "order", "FGMRES its/step", "max rel. div", "wall (s)", "status"], rows,
          "Observed order at fixed CFL (dt ~ h) against the exact solutions, t = 1 (p at t - dt/2); "
          "1 rank. The acceptance thresholds are >= 1.9 (u) and >= 1.8 (p).")


# ---------------------------------------------------------------- cavity
def profile_extremum(path, line, kind):
    """Extremum of a centre-line profile (centrelines.csv): the discrete
    extreme refined by the parabola through it and its two neighbours."""
    pts = []
    with open(path) as f:
        for r in list(csv.reader(f))[1:]:
            if r[0] == line:
                pts.append((float(r[1]), float(r[2])))
    vals = [v for _, v in pts]
    i = vals.index(min(vals) if kind == "min" else max(vals))
    i = min(max(i, 1), len(pts) - 2)
    (x0, y0), (x1, y1), (x2, y2) = pts[i - 1], pts[i], pts[i + 1]
    hh = x1 - x0
    a = (y0 - 2 * y1 + y2) / (2 * hh * hh)
    b = (y2 - y0) / (2 * hh)
    if a == 0:
        return y1, x1
    dx = -b / (2 * a)
    return y1 + b * dx + a * dx * dx, x1 + dx


def reference_extrema():
    ref = {}
    with open(os.path.join(ifedrun.ROOT, "contrib", "benchmarks", "cavity_extrema.csv")) as f:
        rows = [r for r in csv.reader(l for l in f if not l.startswith("#"))][1:]
    for r in rows:
        ref[(int(r[0]), r[1])] = float(r[2])
    return ref


def study_cavity():
    rows = []
    extrema = reference_extrema()
    for re, nu, cases in ((100, 0.01, [(32, 15), (64, 20), (128, 30)]),
                          (1000, 0.001, [(64, 50), (128, 50), (256, 50)])):
        for N, t_end in cases:
            dt = 0.5 / N  # CFL 0.5 at the lid
            name = "fluid-cavity-re%d-%d" % (re, N)
            summary_path = os.path.join(ifedrun.WORK, name, "summary.json")
            if os.environ.get("IFED_REUSE") and os.path.exists(summary_path):
                with open(summary_path) as f:
                    s = json.load(f)
                s["_returncode"] = 0 if s.get("status") == "ok" else 1
                wall = s.get("wall_seconds", 0)
            else:
                s, wall, _ = ifedrun.run("cavity_re100.prm",
                                     {"Fluid/Cells": "%d, %d" % (N, N), "Fluid/Viscosity": nu,
                                      "Fluid/Time/Time step": dt, "Fluid/Time/End time": t_end,
                                      "Fluid/Output/Write VTU": "false",
                                      "Fluid/Output/Series interval": 100,
                                      "Fluid/Output/Reference column": "re%d" % re,
                                      "Fluid/Output/Reference profiles":
                                          os.path.join(ifedrun.ROOT, "contrib", "benchmarks", "ghia1982.csv"),
                                      "Verification/Checks": ""},
                                     "fluid-cavity-re%d-%d" % (re, N), timeout=7200)
            path = os.path.join(ifedrun.WORK, "fluid-cavity-re%d-%d" % (re, N), "centrelines.csv")
            ext = []
            for line, kind, key in (("u_vertical", "min", "u_min_vertical"), ("v_horizontal", "max", "v_max_horizontal"),
                                    ("v_horizontal", "min", "v_min_horizontal")):
                if os.path.exists(path):
                    value, _ = profile_extremum(path, line, kind)
                    ext.append("%.5f (%+.1e)" % (value, value - extrema[(re, key)]))
                else:
                    ext.append("-")
            rows.append([re, "%d^2" % N, t_end, g(s.get("profile_u_max_error")), g(s.get("profile_v_max_error"))]
                        + ext + [g(s.get("krylov_iterations_mean")), g(s.get("fluid_steady_step_seconds")), g(wall),
                                 status(s)])
    write("cavity", ["Re", "cells", "t end", "max abs(u - Ghia)", "max abs(v - Ghia)",
                     "u_min (minus Botella-Peyret)", "v_max (minus B-P)", "v_min (minus B-P)", "FGMRES its/step",
                     "s/step", "wall (s)", "status"], rows,
          "Lid-driven cavity (cui convection, CFL 0.5 at the lid, 1 rank). Against Ghia, Ghia & Shin 1982 "
          "Tables I-II (contrib/benchmarks/ghia1982.csv): largest difference over their 17 + 17 points, "
          "our profile linearly interpolated. Against the spectral extrema of Botella & Peyret 1998 "
          "(contrib/benchmarks/cavity_extrema.csv): our centre-line extrema (parabola through the discrete "
          "extreme and its neighbours). Set IFED_REUSE=1 to rebuild the table from earlier runs.")


# ---------------------------------------------------------------- mg
def study_mg():
    rows = []
    for dim, Ns in ((2, [64, 128, 256, 512, 1024]), (3, [32, 64, 128])):
        for bc in ("wall", "open", "periodic"):
            for centring, alpha, label in ((-1, 0.0, "Poisson (p)"), (0, 0.0, "Laplace (u_x faces)")):
                for N in Ns:
                    words = subprocess.run([BENCH, "mg", str(dim), str(N), bc, str(centring), str(alpha)],
                                           capture_output=True, text=True).stdout.split()
                    out = dict(zip(words[::2], words[1::2]))  # "key value" pairs
                    f = float(out["factor"]) if "factor" in out else None
                    rows.append(["%dD" % dim, bc, label, "%d^%d" % (N, dim), out.get("levels", "-"), g(f),
                                 g(float(out["vcycle_seconds"]) / N ** dim * 1e9) if f else "-",
                                 "yes" if f is not None and f <= 0.15 else "NO"])
    write("mg", ["dim", "boundary", "operator", "cells", "levels", "factor per V(2,2)", "ns/cell per V-cycle",
                 "<= 0.15"], rows,
          "Residual reduction per V(2,2)-cycle (red-black Gauss-Seidel) of x <- x + V(b - A x), geometric "
          "mean over up to 10 cycles, deterministic right-hand side, 1 rank (`build/ifed-bench mg ...`). "
          "beta = 1, alpha = 0 (the hardest case: the Helmholtz operators of a time step have alpha = "
          "rho/dt > 0 and converge faster).")


# ---------------------------------------------------------------- stability
def study_stability():
    rows = []
    # Reynolds number: cavity 64^2, CFL 0.5, to t = 10
    for re in (1, 10, 100, 1000, 10000):
        s, wall, _ = ifedrun.run("cavity_re100.prm",
                                 {"Fluid/Cells": "64, 64", "Fluid/Viscosity": 1.0 / re,
                                  "Fluid/Time/Time step": 0.5 / 64, "Fluid/Time/End time": 10,
                                  "Fluid/Output/Write VTU": "false", "Fluid/Output/Centreline profiles": "false",
                                  "Fluid/Output/Reference profiles": "", "Fluid/Output/Series interval": 100,
                                  "Verification/Checks": ""},
                                 "fluid-stab-re%d" % re, timeout=3600)
        rows.append(["cavity Re = %g" % re, "64^2", "CFL 0.5", g(s.get("kinetic_energy_J")),
                     g(s.get("max_relative_divergence")), g(s.get("krylov_iterations_max")), g(wall), status(s)])
    # time step: Taylor-Green 64^2 from the convective limit down to 1e-3 of it
    for frac in (1.0, 0.5, 0.1, 0.01, 0.001):
        h = TWO_PI / 64
        dt = frac * h  # max|u| = 1: the CFL limit 1 is dt = h
        s, wall, _ = ifedrun.run("taylor_green_2d.prm",
                                 {"Fluid/Time/Time step": dt, "Fluid/Time/End time": 0.5,
                                  "Fluid/Output/Write VTU": "false", "Fluid/Output/Series interval": 1000,
                                  "Verification/Checks": ""},
                                 "fluid-stab-dt%g" % frac, timeout=3600)
        rows.append(["Taylor-Green dt = %g x limit" % frac, "64^2", "u Linf %s" % g(s.get("velocity_error_linf")),
                     g(s.get("kinetic_energy_J")), g(s.get("max_relative_divergence")),
                     g(s.get("krylov_iterations_max")), g(wall), status(s)])
    # above the limit: refused before the run
    s, wall, _ = ifedrun.run("taylor_green_2d.prm", {"Fluid/Time/Time step": 1.5 * TWO_PI / 64,
                                                     "Fluid/Output/Write VTU": "false", "Verification/Checks": ""},
                             "fluid-stab-dt-above")
    rows.append(["Taylor-Green dt = 1.5 x limit", "64^2", "-", "-", "-", "-", g(wall), status(s)])
    # grid size: 2D Taylor-Green, 3D Beltrami, 5 steps at CFL 0.25 / 0.5
    for scene, dim, Ns in (("taylor_green_2d.prm", 2, [16, 128, 512, 1024, 2048]),
                           ("beltrami_3d.prm", 3, [16, 64, 128, 192])):
        for N in Ns:
            s, wall, _ = ifedrun.run(scene, {"Fluid/Cells": ", ".join([str(N)] * dim),
                                             "Fluid/Time/Time step": 0.25 * TWO_PI / N,
                                             "Fluid/Time/Maximum steps": 5,
                                             "Fluid/Output/Write VTU": "false", "Verification/Checks": ""},
                                     "fluid-stab-%s-%d" % (scene[:-4], N), timeout=3600)
            rows.append(["%s, 5 steps" % scene[:-4], "%d^%d" % (N, dim),
                         "u Linf %s" % g(s.get("velocity_error_linf")), g(s.get("kinetic_energy_J")),
                         g(s.get("max_relative_divergence")), g(s.get("krylov_iterations_max")), g(wall), status(s)])
    # backflow through the open outlet discs: reversing inflow sin(2 pi t),
    # mu = 1e-5 (peak Re ~ 8e4), centred convection, 16 x 16 x 32, CFL 0.5
    for stabilised in (True, False):
        regions = ("left: z+: disc 0.3, 0.5, 2, 0.15%s; right: z+: disc 0.7, 0.5, 2, 0.15%s"
                   % ((": backflow",) * 2 if stabilised else ("", "")))
        s, wall, _ = ifedrun.run("pulsatile_box_3d.prm",
                                 {"Fluid/Cells": "16, 16, 32", "Fluid/Viscosity": 1e-5,
                                  "Fluid/Convection": "centred",
                                  "Fluid/Boundary/z- velocity":
                                      "0; 0; if((x-0.5)^2+(y-0.5)^2 < R^2, U*(1-((x-0.5)^2+(y-0.5)^2)/R^2)"
                                      "*sin(2*pi*t), 0)",
                                  "Fluid/Boundary/Open regions": regions,
                                  "Fluid/Output/Write VTU": "false", "Fluid/Output/Series interval": 10},
                                 "fluid-stab-backflow-%s" % ("on" if stabilised else "off"), timeout=3600)
        rows.append(["pulsatile box, reversing flow, Re ~ 8e4, backflow stabilisation %s"
                     % ("on" if stabilised else "off"), "16x16x32", "mass %s" % g(s.get("max_mass_imbalance")),
                     g(s.get("kinetic_energy_J")), g(s.get("max_relative_divergence")),
                     g(s.get("krylov_iterations_max")), g(wall), status(s)])
    write("stability", ["case", "cells", "accuracy", "kinetic energy (J)", "max rel. div", "max FGMRES its",
                        "wall (s)", "status"], rows,
          "Stability at the extremes (1 rank). 'ok' = ran to the end with finite fields and the divergence at "
          "solver tolerance; a refused case names its reason.")


# ---------------------------------------------------------------- perf
def bytes_per_cell(dim, its, helmholtz_single=True):
    """A model of the memory traffic of one step, bytes per cell (doubles):
    per FGMRES iteration the projection preconditioner (dim Helmholtz + 1
    Poisson V(2,2)-cycles, each ~ (4 sweeps x 24 B (both colours in one
    pass: read x, b, write x) + residual 24 B +
    transfers 16 B) x 8/7 for the coarse levels (3D; 4/3 in 2D)), the operator
    (reads dim+1 arrays, writes dim+1: 16 (dim+1) B) and the Gram-Schmidt
    work (~ 2 x 24 (dim+1) B per previous vector, its/2 on average); per step
    the convection, explicit part and residual (~ 40 dim B)."""
    coarse = 4.0 / 3.0 if dim == 2 else 8.0 / 7.0
    vcycle = (4 * 24 + 24 + 16) * coarse
    # the Helmholtz cycles in float (the default 'single velocity'): half
    # the bytes, plus rounding b to float and x back (24 B)
    helmholtz = vcycle / 2 + 24 if helmholtz_single else vcycle
    per_it = dim * helmholtz + vcycle + 16 * (dim + 1) + 48 * (dim + 1) * (its + 1) / 2
    return its * per_it + 40 * dim


def study_perf():
    triad = {}
    for ranks in (1, 2):
        cmd = [BENCH, "stream"]
        if ranks > 1:
            cmd = ["mpirun", "-np", "2", "--allow-run-as-root", "--oversubscribe"] + cmd
        out = subprocess.run(cmd, capture_output=True, text=True).stdout.split()
        triad[ranks] = float(out[1])
    rows = []
    base_time = {}
    for scene, dim, N, steps, ranks, nu in (("taylor_green_2d.prm", 2, 256, 60, 1, 0.1),
                                            ("taylor_green_2d.prm", 2, 512, 24, 1, 0.1),
                                            ("taylor_green_2d.prm", 2, 1024, 12, 1, 0.1),
                                            ("taylor_green_2d.prm", 2, 1024, 12, 2, 0.1),
                                            ("taylor_green_2d.prm", 2, 1024, 12, 1, 1e-4),
                                            ("beltrami_3d.prm", 3, 64, 20, 1, 0.1),
                                            ("beltrami_3d.prm", 3, 128, 8, 1, 0.1),
                                            ("beltrami_3d.prm", 3, 128, 8, 2, 0.1)):
        # best of three runs (the machine's timing noise is +-20 % on short runs)
        best = None
        for rep in range(3):
            s, wall, _ = ifedrun.run(scene, vortex_overrides(dim, N, nu, steps),
                                     "fluid-perf-%dd-%d-np%d-nu%g" % (dim, N, ranks, nu), ranks=ranks,
                                     timeout=3600)
            if best is None or s.get("fluid_steady_step_seconds", 1e300) < best[0].get("fluid_steady_step_seconds",
                                                                                         1e300):
                best = (s, wall)
        s, wall = best
        cells = N ** dim
        n = s.get("fluid_steps", 1)
        step = s.get("fluid_steady_step_seconds", 0)
        us = lambda key: g(s.get(key, 0) / n / cells * 1e6)  # noqa: E731
        its = s.get("krylov_iterations_mean", 0)
        bpc = bytes_per_cell(dim, its)
        bound_us = bpc / (triad[ranks] * 1e9) * 1e6
        key = (dim, N, nu)
        if ranks == 1:
            base_time[key] = step
        speedup = g(base_time[key] / step) if ranks > 1 and key in base_time and step else "-"
        rows.append(["%dD" % dim, "%d^%d" % (N, dim), g(nu), ranks, g(step), g(step / cells * 1e6),
                     us("fluid_convection_seconds"), us("fluid_helmholtz_seconds"), us("fluid_poisson_seconds"),
                     us("fluid_exchange_seconds"), g(its), g(s.get("helmholtz_vcycles", 0) / n),
                     g(s.get("poisson_vcycles", 0) / n), "%.0f" % bpc, g(bound_us), speedup,
                     g(s.get("_max_rss_mb"), 3), status(s)])
    write("perf", ["dim", "cells", "nu", "ranks", "s/step", "us/cell/step", "convection", "Helmholtz", "Poisson",
                   "ghost exchange", "FGMRES its/step", "Helmholtz V-cycles/step (per component)",
                   "Poisson V-cycles/step", "bytes/cell/step (model)", "bandwidth bound us/cell", "speed-up",
                   "memory per rank (MB)", "status"], rows,
          "Taylor-Green 2D / Beltrami 3D at CFL 0.25-0.5, centred convection, defaults (FGMRES tolerance 1e-11, "
          "V(2,2)); best of three runs. s/step: mean over the steps after the first two (the first takes two cycles and touches "
          "the memory first). Part columns: us per cell per step over all steps (ghost exchange also counts "
          "inside the V-cycles). STREAM triad on this machine: %.1f GB/s (1 rank), %.1f GB/s (2 ranks) "
          "(`build/ifed-bench stream`). The bandwidth bound is the modelled bytes per cell (see "
          "bytes_per_cell() in the script) over the triad bandwidth. nu = 1e-4: rho h^2/(dt mu) is large and "
          "the Helmholtz solves are fine-level smoothing only (as at the heart's time step); these rows start FGMRES "
          "from the last step's solution (Extrapolated initial guess = false): the vortex then barely changes over "
          "a step, and the extrapolated guess meets the tolerance with no iteration at all, which says nothing "
          "about a heart's flow." % (triad[1], triad[2]))


def study_speedup():
    # The 2-rank speed-up over interleaved pairs of runs (1 rank, then 2
    # ranks, five times): the machine's speed drifts by 10-20 % over minutes,
    # so a ratio of two best-of-three values from different minutes is noisy.
    speed_rows = []
    for scene, dim, N, steps in (("taylor_green_2d.prm", 2, 1024, 12), ("beltrami_3d.prm", 3, 128, 8)):
        times = {1: [], 2: []}
        for rep in range(5):
            for ranks in (1, 2):
                s, wall, _ = ifedrun.run(scene, vortex_overrides(dim, N, 0.1, steps),
                                         "fluid-speedup-%dd-%d-np%d" % (dim, N, ranks), ranks=ranks, timeout=3600)
                times[ranks].append(s.get("fluid_steady_step_seconds", float("nan")))
        ratios = sorted(a / b for a, b in zip(times[1], times[2]))
        speed_rows.append(["%dD" % dim, "%d^%d" % (N, dim), g(median(times[1])), g(median(times[2])),
                           g(median(ratios)), g(ratios[0]), g(ratios[-1]),
                           "%d of %d" % (sum(r >= 1.7 for r in ratios), len(ratios))])
    write("speedup", ["dim", "cells", "1 rank s/step (median)", "2 ranks s/step (median)",
                      "speed-up (median of pairs)", "min", "max", "pairs >= 1.7"], speed_rows,
          "Five interleaved pairs (1 rank, then 2 ranks) of the perf study's 2D 1024^2 and 3D 128^3 runs (nu = 0.1, "
          "defaults); speed-up of "
          "a pair = its 1-rank s/step over its 2-rank s/step.")


def study_precision():
    # The cost and the accuracy of Solver/Multigrid precision: three
    # interleaved rounds over the settings (the machine drifts by 10-20 %
    # over minutes), medians; FGMRES stops at the same tolerance in each.
    rows = []
    cases = (("taylor_green_2d.prm", 2, 1024, 12, 0.1, 1), ("beltrami_3d.prm", 3, 128, 8, 0.1, 1),
             ("beltrami_3d.prm", 3, 128, 8, 0.1, 2), ("beltrami_3d.prm", 3, 128, 8, 1e-4, 1))
    settings = ("double", "single velocity", "single")
    for scene, dim, N, steps, nu, ranks in cases:
        runs = {p: [] for p in settings}
        for rep in range(3):
            for p in settings:
                s, wall, _ = ifedrun.run(scene, vortex_overrides(dim, N, nu, steps,
                                                                 {"Fluid/Solver/Multigrid precision": p}),
                                         "fluid-precision-%dd-%d-np%d" % (dim, N, ranks), ranks=ranks,
                                         timeout=3600)
                runs[p].append(s)
        base = median([s.get("fluid_steady_step_seconds", float("nan")) for s in runs["double"]])
        for p in settings:
            ss = runs[p]
            n = ss[0].get("fluid_steps", 1)
            step = median([s.get("fluid_steady_step_seconds", float("nan")) for s in ss])
            part = lambda key: g(median([s.get(key, 0) for s in ss]) / n)  # noqa: E731
            rows.append(["%dD" % dim, "%d^%d" % (N, dim), g(nu), ranks, p, g(step), g(step / base),
                         g(ss[0].get("krylov_iterations_mean")), part("fluid_helmholtz_seconds"),
                         part("fluid_poisson_seconds"), g(ss[0].get("velocity_error_l2"), 6),
                         g(ss[0].get("pressure_error_l2"), 6), g(max(s.get("max_relative_divergence", 0) for s in ss)),
                         status(ss[0])])
    write("precision", ["dim", "cells", "nu", "ranks", "Multigrid precision", "s/step (median of 3)",
                        "relative to double", "FGMRES its/step", "Helmholtz s/step", "Poisson s/step",
                        "velocity L2 error", "pressure L2 error", "max rel. div", "status"], rows,
          "Taylor-Green 2D 1024^2 and Beltrami 3D 128^3 at CFL 0.25 (nu = 0.1; nu = 1e-4: Helmholtz cycles are "
          "fine-level sweeps only, as in FSI, and stay double; without the extrapolated initial guess, see the perf "
          "table), each setting three times, interleaved; times are "
          "medians, the part columns per step over all steps (first two included). The errors are against the "
          "exact solution after the run's steps.")


def study_guess():
    # Solver/Extrapolated initial guess on a flow that changes over a step
    # (the pulsatile box: inflow sin(2 pi t), two open outlets, CFL-limited
    # dt) and on the Beltrami benchmark; three interleaved rounds, medians.
    rows = []
    cases = (("pulsatile_box_3d.prm", {"Fluid/Cells": "32, 32, 64", "Fluid/Time/End time": 0.5}, "32x32x64", 1),
             ("beltrami_3d.prm", {"Fluid/Cells": "128, 128, 128", "Fluid/Time/Time step": 0.25 * TWO_PI / 128,
                                  "Fluid/Time/Maximum steps": 8}, "128^3", 1),
             ("beltrami_3d.prm", {"Fluid/Cells": "128, 128, 128", "Fluid/Time/Time step": 0.25 * TWO_PI / 128,
                                  "Fluid/Time/Maximum steps": 8}, "128^3", 2))
    for scene, overrides, cells, ranks in cases:
        runs = {True: [], False: []}
        for rep in range(3):
            for guess in (False, True):
                o = dict(overrides)
                o.update({"Fluid/Solver/Extrapolated initial guess": "true" if guess else "false",
                          "Fluid/Output/Write VTU": "false", "Verification/Checks": ""})
                s, wall, _ = ifedrun.run(scene, o, "fluid-guess-%s-np%d" % (scene.split(".")[0], ranks),
                                         ranks=ranks, timeout=3600)
                runs[guess].append(s)
        base = median([s.get("fluid_steps_seconds", float("nan")) for s in runs[False]])
        for guess in (False, True):
            ss = runs[guess]
            t = median([s.get("fluid_steps_seconds", float("nan")) for s in ss])
            rows.append([scene.replace(".prm", ""), cells, ranks, "extrapolated" if guess else "previous step",
                         ss[0].get("fluid_steps"), g(ss[0].get("krylov_iterations_mean")),
                         g(ss[0].get("krylov_iterations_max")), g(t), g(t / base),
                         g(max(s.get("max_relative_divergence", 0) for s in ss)),
                         g(ss[0].get("max_mass_imbalance")) if "max_mass_imbalance" in ss[0] else "-",
                         g(ss[0].get("velocity_error_l2"), 6) if "velocity_error_l2" in ss[0] else "-",
                         status(ss[0])])
    write("guess", ["scene", "cells", "ranks", "initial guess", "steps", "FGMRES its/step", "max its",
                    "time of the steps (s, median of 3)", "relative", "max rel. div", "mass imbalance",
                    "velocity L2 error", "status"], rows,
          "FGMRES initial guess: the last step's u and p, or both extrapolated linearly in time from the last "
          "two steps (Solver/Extrapolated initial guess, the default). The same tolerance (1e-11 relative to "
          "the right-hand side) in both; times: all steps of the run.")


if __name__ == "__main__":
    studies = {"order": study_order, "cavity": study_cavity, "mg": study_mg, "stability": study_stability,
               "perf": study_perf, "speedup": study_speedup, "precision": study_precision,
               "guess": study_guess}
    if len(sys.argv) != 2 or sys.argv[1] not in studies:
        print(__doc__)
        sys.exit(1)
    studies[sys.argv[1]]()
