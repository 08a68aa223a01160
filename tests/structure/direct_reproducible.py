#!/usr/bin/env python3
"""The direct solver gives the same bits in every run on several ranks.

MUMPS factorising on several processes schedules its work dynamically, so
its round-off changes from run to run (three 3-rank runs of the thick
cylinder gave three different state checksums). Linear solver = direct
therefore gathers the matrix on rank 0 and factorises it there. This test
runs two direct quasi-static scenes (the 2D thick cylinder, the 3D mixed
P2-P1 Land LV) three times each and requires the state checksum and every
column of load_steps.csv but the wall time to be identical. It also runs
Linear solver = direct distributed once and requires its inner radius to
agree with the gathered run to 1e-9 relative: both solve each Newton system
to round-off and Newton converges to 1e-9 of the initial residual, while a
wrong gather or scatter of the right-hand side or solution misses by far more.
Usage: direct_reproducible.py <ifed> <ranks> <source dir> <work dir>
"""
import csv
import json
import os
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
SCENES = ["thick_cylinder_2d", "land_lv_passive_mixed_direct_coarse"]


def run(scene, name, solver):
    folder = os.path.join(work, name)
    os.makedirs(folder)
    with open(os.path.join(src, "tests", "scenes", scene + ".prm.in")) as f:
        text = f.read().replace("@SOURCE_DIR@", os.path.join(src, "tests", "scenes"))
    text += ("subsection Structure\n  subsection Nonlinear solver\n"
             "    set Linear solver = %s\n  end\nend\n" % solver)
    with open(os.path.join(folder, "scene.prm"), "w") as f:
        f.write(text)
    p = subprocess.run(ifed_command(ifed, ranks, "scene.prm"), cwd=folder,
                       capture_output=True, text=True)
    if p.returncode != 0:
        fail("%s exited with %d:\n%s%s" % (name, p.returncode, p.stdout[-2000:], p.stderr[-2000:]))
    out = [d for d in os.listdir(folder) if d.startswith("output")][0]
    with open(os.path.join(folder, out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(folder, out, "load_steps.csv")) as f:
        steps = [{k: v for k, v in row.items() if k != "wall_seconds"} for row in csv.DictReader(f)]
    return summary, steps


for scene in SCENES:
    first, first_steps = run(scene, scene + ".0", "direct")
    for k in (1, 2):
        summary, steps = run(scene, "%s.%d" % (scene, k), "direct")
        if summary["structure_state_checksum"] != first["structure_state_checksum"]:
            fail("%s on %d rank(s), run %d: checksum %s, run 0: %s" %
                 (scene, ranks, k, summary["structure_state_checksum"],
                  first["structure_state_checksum"]))
        if steps != first_steps:
            fail("%s on %d rank(s), run %d: load_steps.csv differs from run 0" % (scene, ranks, k))
    print("%s on %d rank(s): three runs, checksum %s each" %
          (scene, ranks, first["structure_state_checksum"]))

summary, _ = run("thick_cylinder_2d", "distributed", "direct distributed")
gathered, _ = run("thick_cylinder_2d", "gathered", "direct")
a = summary["thick_cylinder_inner_radius_mm"]
b = gathered["thick_cylinder_inner_radius_mm"]
if abs(a - b) > 1e-9 * abs(b):
    fail("direct distributed: inner radius %.15g mm, gathered %.15g mm" % (a, b))
print("direct distributed: inner radius %.15g mm, gathered %.15g mm" % (a, b))
print("PASS")
