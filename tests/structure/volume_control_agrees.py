#!/usr/bin/env python3
"""Pressure and volume control trace the same pressure-volume curve.

Land et al. 2015 problem 2 and the Klotz EDPVR scene (both on the coarse
gmsh mesh h = 4 mm) run twice: under pressure control as shipped, and under
volume control with Cavity volume = the volumes the first run found at its
load levels (mL, one per level) and no Pressure on the cavity. Both runs
solve for the same equilibria, so at every level the volume-controlled
cavity pressure must equal the prescribed one and the apex positions must
agree. Tolerance: both runs converge Newton to the relative residual 1e-9 and
the volumes are passed with 12 significant digits, so the pressures agree to
about 1e-7 relative; 1e-5 relative (and 1e-5 mm) bounds that, while a wrong
volume gradient, sign or scaling of the multiplier misses by percents.
Usage: volume_control_agrees.py <ifed> <ranks> <source dir> <work dir>
"""
import csv
import json
import os
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import ifed_command  # noqa: E402

ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

SCENES = {"land_lv_passive": ("kPa", 1.0, "10"), "klotz_lv": ("mmHg", 0.133322387, "30")}


def run(name, scene, extra):
    out = os.path.join(work, name)
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write("include %s/parameters/%s.prm\nset Output directory = %s\n"
                "subsection Structure\n  set Write VTU = false\n  subsection Mesh\n    set Mesh size = 4\n  end\n"
                "%s\nend\n" % (src, scene, out, extra))
    cmd = ifed_command(ifed, ranks, prm)
    p = subprocess.run(cmd, capture_output=True, text=True)
    # both scenes' Verification/Checks hold at h = 4 mm (Land 2's apex
    # positions, the Klotz RMSE), under either control: status 2 is a failure
    if p.returncode != 0:
        print("FAIL: %s exited with %d, expected 0:\n%s%s" % (name, p.returncode, p.stdout[-2000:],
                                                              p.stderr[-2000:]))
        sys.exit(1)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("status") != "ok":
        print("FAIL: %s: summary.json status %s, expected ok" % (name, summary.get("status")))
        sys.exit(1)
    with open(os.path.join(out, "load_levels.csv")) as f:
        levels = list(csv.DictReader(f))
    return summary, levels


failures = []
for scene, (unit, kpa_per_unit, _) in SCENES.items():
    s_p, by_pressure = run(scene + "_pressure", scene, "")
    volumes = ", ".join("%.12g" % float(r["cavity_volume_ml"]) for r in by_pressure[1:])
    s_v, by_volume = run(scene + "_volume", scene,
                         "  subsection Boundary conditions\n    set Pressure =\n"
                         "    set Cavity volume = %s\n    set Cavity volume unit = mL\n  end" % volumes)
    # one row per level in both runs (row 0: the unloaded state), so that
    # every level is compared, not only the common prefix of the two
    if len(by_volume) != len(by_pressure) or len(by_pressure) < 2:
        print("%s: %d load levels under pressure control, %d under volume control (differs)" % (
            scene, len(by_pressure), len(by_volume)))
        failures.append(scene + " levels")
    for a, b in zip(by_pressure[1:], by_volume[1:]):
        pa, pb = float(a["cavity_pressure_kpa"]), float(b["cavity_pressure_kpa"])
        ok = abs(pb - pa) <= 1e-5 * abs(pa)
        print("%s load %s: pressure control %.9g kPa, volume control %.9g kPa (%s)" % (
            scene, a["load"], pa, pb, "ok" if ok else "differs"))
        if not ok:
            failures.append(scene)
    for key in ("endo_apex_z_mm", "epi_apex_z_mm"):
        if key in s_p:
            ok = abs(s_p[key] - s_v[key]) <= 1e-5
            print("%s %s: %.9g against %.9g (%s)" % (scene, key, s_p[key], s_v[key], "ok" if ok else "differs"))
            if not ok:
                failures.append(scene + " " + key)
    if "klotz_rmse_mmhg" in s_p:
        # the same levels: the same Klotz comparison
        ok = abs(s_p["klotz_rmse_mmhg"] - s_v["klotz_rmse_mmhg"]) <= 1e-4
        print("%s klotz_rmse_mmhg: %.9g against %.9g (%s)" % (
            scene, s_p["klotz_rmse_mmhg"], s_v["klotz_rmse_mmhg"], "ok" if ok else "differs"))
        if not ok:
            failures.append(scene + " klotz")
print("FAIL: " + ", ".join(failures) if failures else "PASS")
