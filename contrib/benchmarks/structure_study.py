#!/usr/bin/env python3
"""Verification and cost studies of the structure solver.

Usage (from the repository root, after building in build/):
  python3 contrib/benchmarks/structure_study.py beam      # Land P1, P1/P2 mesh sequence
  python3 contrib/benchmarks/structure_study.py lv        # Land P2 and P3, P2 mesh sequence
  python3 contrib/benchmarks/structure_study.py beta      # Beta from 1e2 to 1e6 times mu: P1, P2, mean dilatation, mixed
  python3 contrib/benchmarks/structure_study.py extremes  # stiff chordae, 30 mmHg, T_a = 120 kPa
  python3 contrib/benchmarks/structure_study.py klotz     # Klotz EDPVR
  python3 contrib/benchmarks/structure_study.py perf      # assembly rate, Newton+solve time, 1 and 2 ranks
  python3 contrib/benchmarks/structure_study.py thick_cylinder  # 2D plane-strain thick cylinder against its closed form
  python3 contrib/benchmarks/structure_study.py thick_sphere    # thick sphere past its limit point: volume and pressure control
Each prints a Markdown table and writes it to doc/tables/<study>.md, with
the command line that produced it. Error columns are against the published
reference values named in the table header.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import ifedrun  # noqa: E402



def write(study, header, rows, notes=""):
    ifedrun.write_table("structure_study.py", study, "" + study, header, rows, notes)


def fmt(x, digits=4):
    if isinstance(x, (int,)) or x is None:
        return str(x)
    try:
        return ("%." + str(digits) + "g") % x
    except TypeError:
        return str(x)


def status(s):
    rc = s.get("_returncode")
    if rc == 0:
        return "ok, checks pass"
    if rc == 2:
        return "ok, checks fail"
    return "stopped: " + s.get("_stderr", "")[:160]


def beam():
    ref = 4.17
    rows = []
    # P1 and P2 with U(J) at every quadrature point, and the mixed P2-P1
    # formulation (Taylor-Hood)
    for degree, formulation in ((1, "pointwise"), (2, "pointwise"), (2, "mixed")):
        for refinements in (0, 1, 2, 3) if degree == 1 else (0, 1, 2):
            s, wall, _ = ifedrun.run(
                "land_beam.prm",
                {"Structure/Element degree": degree,
                 "Structure/Volumetric formulation": formulation,
                 "Structure/Mesh/Global refinements": refinements,
                 "Structure/Nonlinear solver/Linear solver": "direct",
                 "Structure/Write VTU": "false"},
                "beam_p%d_%s_r%d" % (degree, formulation, refinements))
            z = s.get("tip_z_mm", float("nan"))
            rows.append(["P%d" % degree + ("-P1 mixed" if formulation == "mixed" else ""),
                         refinements, fmt(s.get("structure_cells")),
                         fmt(s.get("structure_dofs")), fmt(z, 6), fmt(z - ref, 3),
                         fmt(s.get("newton_iterations")), fmt(wall, 3), fmt(s.get("_max_rss_mb"), 3),
                         status(s)])
    write("beam", ["element", "refinements", "tets", "DoFs", "tip z (mm)",
                   "z - 4.17", "Newton its", "wall (s)", "memory (MB)", "status"], rows,
          "Land et al. 2015 problem 1 (Beta = 100 kPa = 50 C); reference: the codes of Land et al. converge to about 4.17 mm.")


def lv():
    rows = []
    mixed_1e6 = {"Structure/Volumetric formulation": "mixed", "Structure/Material 0/Beta": 5.0e6,
                 "Structure/Nonlinear solver/Linear solver": "amg"}
    # (scene, label, overrides, meshes): problem 2 as shipped (pointwise P2,
    # Beta = 1000 mu, MUMPS) and with the mixed formulation at Beta = 1e6 mu;
    # problem 3 as shipped (mixed, Beta = 1e6 kPa, FGMRES + AMG) on the gmsh
    # meshes and the layered mesh ("L2": 2 layered refinements), the finest
    # also on 2 ranks (the same answer, and the speed-up)
    cases = (("land_lv_passive.prm", "P1 pointwise, Beta 1000 mu, MUMPS", {"Structure/Element degree": 1},
              ((4, 1), (2, 1), (1, 1))),
             ("land_lv_passive.prm", "pointwise, Beta 1000 mu, MUMPS", {}, ((4, 1), (2, 1))),
             ("land_lv_passive.prm", "mixed, Beta 1e6 mu, FGMRES+AMG", mixed_1e6, ((4, 1), (2, 1))),
             ("land_lv_active.prm", "mixed, Beta 2.8e5 mu, FGMRES+AMG", {},
              ((4, 1), (2, 1), ("L2", 1), ("L2", 2))))
    for scene, label, ov, meshes in cases:
        refs = (-26.5, -28.2) if "passive" in scene else (-12.5, -15.5)
        for h, ranks in meshes:
            if h == "L2":
                mesh = {"Structure/Mesh/Source": "lv_layered", "Structure/Mesh/Layered refinements": 2}
            else:
                mesh = {"Structure/Mesh/Source": "lv_ellipsoid", "Structure/Mesh/Mesh size": h}
            s, wall, _ = ifedrun.run(
                scene, dict(mesh, **ov, **{"Structure/Write VTU": "false"}),
                "%s_%s_h%s_np%d" % (scene[:-4], label.split(",")[0].replace(" ", "_"), h, ranks), ranks=ranks,
                timeout=7200)
            ze, zp = s.get("endo_apex_z_mm", float("nan")), s.get("epi_apex_z_mm", float("nan"))
            rows.append([scene, label, h, fmt(s.get("structure_cells")), fmt(s.get("structure_dofs")),
                         fmt(ze, 5), fmt(ze - refs[0], 3), fmt(zp, 5), fmt(zp - refs[1], 3),
                         fmt(s.get("cavity_volume_ml"), 5), fmt(s.get("body_volume_change"), 2),
                         fmt(s.get("newton_iterations")), fmt(s.get("linear_iterations_per_newton"), 3),
                         ranks, fmt(wall, 3), fmt(s.get("_max_rss_mb"), 3), status(s)])
    write("lv", ["scene", "formulation", "mesh (gmsh h in mm; L2: layered, 4 layers)", "tets", "DoFs",
                 "endo apex z", "error", "epi apex z", "error", "cavity V (mL)", "body volume change",
                 "Newton its", "linear its / Newton", "ranks", "wall (s)", "memory per rank (MB)",
                 "status"], rows,
          "Land 2015 problems 2 (references -26.5 / -28.2 mm) and 3 (-12.5 / -15.5 mm); P2 (curved geometry) unless the formulation says P1. "
          "DoFs: displacement plus, for mixed, pressure. mu = 5 kPa (problem 2), 3.58 kPa (problem 3).")


def beta():
    rows = []
    # land_isotropic: mu = C b_t / 2 = 5 kPa.
    mu = 5.0
    # (degree, Structure/Volumetric formulation, linear solver): P1 and P2
    # with U(J) at every quadrature point, P2 with U of the element's mean
    # dilatation, and the mixed Taylor-Hood P2-P1 formulation with MUMPS and
    # with FGMRES + the block preconditioner (AMG on the displacement block)
    variants = ((1, "pointwise", "direct"), (2, "pointwise", "direct"),
                (2, "mean dilatation", "direct"), (2, "mixed", "direct"), (2, "mixed", "amg"))
    for factor in (1e2, 1e3, 1e4, 1e5, 1e6):
        for degree, formulation, solver in variants:
            s, wall, _ = ifedrun.run(
                "land_lv_passive.prm",
                {"Structure/Element degree": degree,
                 "Structure/Volumetric formulation": formulation,
                 "Structure/Material 0/Beta": factor * mu,
                 "Structure/Mesh/Mesh size": 4,
                 "Structure/Nonlinear solver/Minimum load step": 1e-3,
                 "Structure/Nonlinear solver/Linear solver": solver,
                 "Structure/Write VTU": "false"},
                "beta_%g_p%d_%s_%s" % (factor, degree, formulation.replace(" ", "_"), solver),
                ranks=1, timeout=900)
            label = "P%d %s" % (degree, formulation) + (" (FGMRES + AMG)" if solver == "amg" else "")
            rows.append(["%g" % factor, label,
                         fmt(s.get("structure_dofs")), fmt(s.get("endo_apex_z_mm"), 5),
                         fmt(s.get("cavity_volume_ml"), 5), fmt(s.get("body_volume_change"), 3),
                         fmt(s.get("newton_iterations")), fmt(s.get("load_step_cuts")),
                         fmt(s.get("linear_iterations_per_newton"), 3), fmt(wall, 3), status(s)])
    write("beta", ["Beta / mu", "element / formulation", "DoFs", "endo apex z (mm)", "cavity V (mL)",
                   "body volume change", "Newton its", "step cuts", "linear its / Newton",
                   "wall 1 rank (s)", "status"], rows,
          "Land problem 2 (h = 4 mm gmsh mesh, 1 rank) at 10 kPa; mu = 5 kPa; MUMPS unless the row says FGMRES + AMG. "
          "References: endo apex -26.5 mm (incompressible). Body volume change: int (J - 1) dX / int dX at 10 kPa.")


def extremes():
    rows = []
    coarse = {"Structure/Mesh/Source": "lv_ellipsoid", "Structure/Mesh/Mesh size": 4}
    cases = [
        ("klotz_lv.prm", dict(coarse), "HO ventricles to 30 mmHg, Beta = 1000 kPa (h = 4)"),
        ("klotz_lv.prm", dict(coarse, **{"Structure/Material 0/Beta": 4.0e4}),
         "HO ventricles to 30 mmHg, Beta = 4e4 kPa, the paper's value (h = 4)"),
        ("land_lv_active.prm", dict(coarse, **{"Structure/Active contraction/Active tension": 120}),
         "Land P3 with T_a = 120 kPa (h = 4)"),
        ("land_beam.prm", {"Structure/Material 0/Preset": "chordae_mitral_posterior_marginal",
                           "Structure/Boundary conditions/Pressure": "5: 400",
                           "Structure/Material 0/Beta": 4.0e4,
                           "Structure/Material 0/Prestrain gamma_f": 0,
                           "Structure/Nonlinear solver/Linear solver": "direct"},
         "stiffest chordae (a_f = 3.177e5 kPa, Beta = 4e4 kPa) as the beam, 400 kPa"),
    ]
    for i, (scene, ov, what) in enumerate(cases):
        ov = dict(ov)
        ov["Structure/Write VTU"] = "false"
        s, wall, _ = ifedrun.run(scene, ov, "extreme_%d" % i, ranks=1, timeout=600)
        rows.append([what, fmt(s.get("load_steps")), fmt(s.get("load_step_cuts")),
                     fmt(s.get("newton_iterations")), fmt(wall, 3), status(s)])
    write("extremes", ["case", "load steps", "step cuts", "Newton its", "wall 1 rank (s)",
                       "status"], rows)


def klotz():
    s, wall, _ = ifedrun.run("klotz_lv.prm", {"Structure/Write VTU": "false"}, "klotz", ranks=2)
    rows = []
    for p in (5, 10, 15, 20, 25, 30):
        rows.append([p, fmt(s.get("volume_at_%d_mmhg_ml" % p), 5)])
    write("klotz", ["pressure (mmHg)", "volume (mL)"], rows,
          "V0 = %s mL; RMSE against Klotz (5..30 mmHg) = %s mmHg, (5..25 mmHg) = %s mmHg; wall %s s on 2 ranks; status %s" % (
              fmt(s.get("cavity_volume_reference_ml"), 5), fmt(s.get("klotz_rmse_mmhg"), 3),
              fmt(s.get("klotz_rmse_5_25_mmhg"), 3), fmt(wall, 3), status(s)))


def perf():
    rows = []
    # pure-displacement P1 and P2 at Beta = 20 mu (where AMG on that system
    # still converges), then the mixed P2-P1 formulation at the scene's Beta =
    # 1000 mu (block preconditioner); 1 and 2 ranks
    cases = [(1, "pointwise", h, 100) for h in (2, 1)] + \
            [(2, "pointwise", h, 100) for h in (4, 2)] + \
            [(2, "mixed", h, 5000) for h in (4, 2, 1)]
    for degree, formulation, h, beta in cases:
        for solver in ("amg", "direct"):
            for ranks in (1, 2):
                s, wall, _ = ifedrun.run(
                    "land_lv_passive.prm",
                    {"Structure/Element degree": degree,
                     "Structure/Volumetric formulation": formulation,
                     "Structure/Mesh/Mesh size": h,
                     "Structure/Material 0/Beta": beta,
                     "Structure/Nonlinear solver/Linear solver": solver,
                     "Structure/Nonlinear solver/Load levels": 1,
                     "Structure/Nonlinear solver/Initial load steps": 1,
                     "Structure/Boundary conditions/Pressure": "1: 2",
                     "Structure/Nonlinear solver/Maximum linear iterations": 500,
                     "Structure/Write VTU": "false"},
                    "perf_p%d_%s_h%s_%s_np%d" % (degree, formulation, h, solver, ranks), ranks=ranks,
                    timeout=1800)
                n = max(1, s.get("newton_iterations", 1))
                rows.append(["P%d" % degree + (" mixed" if formulation == "mixed" else ""),
                             "%g" % (beta / 5.0), h, fmt(s.get("structure_dofs")), solver, ranks,
                             fmt(s.get("assembly_cells_per_second"), 3),
                             fmt(s.get("assembly_seconds", 0) / n, 3),
                             fmt(s.get("linear_solve_seconds", 0) / n, 3),
                             fmt(s.get("linear_iterations_per_newton"), 3),
                             fmt(wall, 3), fmt(s.get("_max_rss_mb"), 3), status(s)])
    write("perf", ["element", "Beta / mu", "gmsh h", "DoFs", "solver", "ranks", "assembly cells/s",
                   "assembly s / Newton", "solve s / Newton", "linear its / Newton",
                   "wall (s)", "memory per rank (MB)", "status"], rows,
          "Land LV geometry, Guccione C = 10 kPa (mu = 5 kPa), one load step to 2 kPa; AMG: GMRES + ML "
          "(pointwise) or FGMRES + the block-triangular preconditioner (mixed), at most 500 iterations.")


def cylinder():
    rows = []
    for degree, formulation in ((2, "mixed"), (2, "pointwise"), (1, "pointwise")):
        previous = None
        for refinements in (0, 1, 2, 3):
            s, wall, _ = ifedrun.run(
                "thick_cylinder_2d.prm",
                {"Structure/Element degree": degree,
                 "Structure/Volumetric formulation": formulation,
                 "Structure/Mesh/Global refinements": refinements,
                 "Structure/Write VTU": "false"},
                "cylinder_p%d_%s_r%d" % (degree, formulation, refinements))
            e = s.get("thick_cylinder_radius_error_max", float("nan"))
            order = "" if previous is None or not e > 0 else fmt(math.log(previous / e, 2), 3)
            previous = e
            rows.append(["P%d" % degree + ("-P1 mixed" if formulation == "mixed" else " pointwise"),
                         "%dx%d" % (4 << refinements, 8 << refinements), fmt(s.get("structure_cells")),
                         fmt(s.get("structure_dofs")), fmt(s.get("thick_cylinder_inner_radius_mm"), 8),
                         fmt(e, 3), order, fmt(s.get("newton_iterations")), fmt(wall, 3), status(s)])
    write("thick_cylinder", ["element", "quads (radial x circumferential)", "triangles", "DoFs",
                             "a at 4 kPa (mm)", "max error in a - A", "order (in h)", "Newton its",
                             "wall (s)", "status"], rows,
          "Plane-strain inflation of an incompressible neo-Hookean thick cylinder (A = 10 mm, B = 20 mm, "
          "mu = 10 kPa, Beta = 1e6 kPa, inner pressure 1, 2, 3, 4 kPa); error: the largest over the four "
          "levels of |a - a_exact| / (a_exact - A), a_exact = 10.7350, 11.6443, 12.8158, 14.4224 mm from "
          "the closed form p(a) (doc/verification.md). Beta = 1e5 mu leaves a compressibility error of "
          "order mu/Beta = 1e-5.")


def sphere():
    """The thick sphere past its limit point (volume control) and below it (pressure control)."""
    p_limit, a_limit = 4.9351893444, 16.0343435813  # closed form (include/ifed/structure/thick_sphere.h)
    rows = []
    # (label, overrides): the scene's mixed P2-P1 at Beta = 1e5 mu, and the
    # other volumetric formulations at Beta = 1e3 mu (at 1e5 mu they lock:
    # mean-dilatation P2 took 18 Newton steps per load step past the limit)
    soft = {"Structure/Material 0/Beta": 1e4}
    forms = (("P2-P1 mixed", {}),
             ("P2-P1 mixed, Beta 1e3 mu", dict(soft)),
             ("P2 mean dilatation, Beta 1e3 mu", dict(soft, **{"Structure/Volumetric formulation": "mean dilatation"})),
             ("P2 pointwise, Beta 1e3 mu", dict(soft, **{"Structure/Volumetric formulation": "pointwise"})),
             ("P1 mean dilatation, Beta 1e3 mu", dict(soft, **{"Structure/Element degree": 1,
                                                              "Structure/Volumetric formulation": "mean dilatation"})))
    for label, ov in forms:
        for refinements in ((0, 1, 2) if label.startswith("P2-P1") else (1,)):
            for control in ("volume", "pressure"):
                o = dict(ov, **{"Structure/Mesh/Global refinements": refinements, "Structure/Write VTU": "false"})
                if control == "pressure":
                    o.update({"Structure/Boundary conditions/Cavity volume": "",
                              "Structure/Boundary conditions/Pressure": "1: 4.9",
                              "Structure/Nonlinear solver/Load levels": "0.25, 0.5, 0.75, 0.9, 1"})
                s, wall, _ = ifedrun.run("thick_sphere.prm", o, "sphere_%s_%s_r%d" % (
                    label.replace(",", "").replace(" ", "_"), control, refinements))
                if control == "volume":
                    pl, al = s.get("thick_sphere_limit_pressure_kpa", float("nan")), \
                        s.get("thick_sphere_limit_radius_mm", float("nan"))
                    results = [fmt(s.get("thick_sphere_pressure_error_max"), 3), fmt(pl, 6),
                               fmt((pl - p_limit) / p_limit, 3), fmt(al, 6), fmt((al - a_limit) / (a_limit - 10), 3),
                               ""]
                else:
                    results = ["", "", "", "", "", fmt(s.get("thick_sphere_radius_error_max"), 3)]
                v0 = s.get("cavity_volume_reference_ml", float("nan"))
                rows.append([label, control, refinements, fmt(s.get("structure_cells")), fmt(s.get("structure_dofs")),
                             fmt((v0 - math.pi * 1e3 / 6 * 1e-3) / (math.pi * 1e3 / 6 * 1e-3), 3)] + results +
                            [fmt(s.get("newton_iterations")), fmt(wall, 3), status(s)])
    write("thick_sphere", ["formulation", "control", "refinements", "tets", "DoFs", "V0 error",
                           "max pressure error / p_lim", "limit p (kPa)", "error", "limit a (mm)",
                           "error in a - A", "max error in a - A (pressure control)", "Newton its", "wall (s)",
                           "status"], rows,
          "Inflation of an incompressible neo-Hookean thick sphere (octant, A = 10 mm, B = 15 mm, mu = 10 kPa, "
          "Beta = 1e6 kPa = 1e5 mu unless stated: at 1e3 mu the compressibility error is of order 1e-3), "
          "parameters/thick_sphere.prm. Volume control: the cavity volume raised "
          "to 6 V0 in 20 levels (a = 18.17 mm, past the limit); error: the largest |P - p(a)| over the levels "
          "relative to the limit pressure, p(a) the closed form at the measured inner radius; the limit: the "
          "largest level pressure refined by the parabola through its neighbours, against the closed form's "
          "maximum 4.9352 kPa at a = 16.0343 mm. Pressure control: to 4.9 kPa (99.3 % of the limit) in 5 levels; "
          "error: the largest |a - a_exact| / (a_exact - A). V0 error: the discrete unloaded cavity against pi A^3 / 6.")


if __name__ == "__main__":
    study = sys.argv[1] if len(sys.argv) > 1 else "beam"
    {"beam": beam, "lv": lv, "beta": beta, "extremes": extremes, "klotz": klotz,
     "perf": perf, "thick_cylinder": cylinder, "thick_sphere": sphere}[study]()
