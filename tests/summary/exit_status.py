#!/usr/bin/env python3
"""ifed's exit status and summary.json's "status" for each way a run ends.

The 2D Taylor-Green vortex (parameters/taylor_green_2d.prm) at 32 x 32 cells
for 8 steps, with its own Verification/Checks:
  (a) checks that hold: exit status 0, summary.json status "ok", the log
      reports PASS for each key;
  (b) the same plus a check whose reference is shifted far from the value
      (pressure_error_linf, 3.9e-3, against 5 +- 0.001): exit
      status 2, status "checks_failed", the log and checks.txt report FAIL
      for that key and PASS for the others.
Input errors, each stopping with exit status 1 and a message (on rank 0's
stderr, "ifed: error: ...") that names the parameter or file; summary.json
is not written for input errors (they stop before any work), and if one is
there it must not claim success:
  (c) a misspelt parameter name (Fluid/Viscosty): the message names it, the
      scene file and its line;
  (d) a structure mesh file that does not exist (Structure/Mesh/File): the
      message names the file (as resolved from the scene's folder) and the
      parameter;
  (e) non-physical values: a negative Fluid/Viscosity (refused by the
      parameter's pattern), a zero Fluid/Density (refused by the fluid's own
      check) and a negative neo-Hookean modulus Structure/Material 0/a: each
      message names the parameter;
  (f) the zero density again, in the folder of (a) (Overwrite output =
      true): the earlier run's summary.json, which said "ok", must not be
      left beside the new scene's parameters.
On 2 ranks every status must be the one of 1 rank and each message must
appear (at least once).
Usage: exit_status.py <ifed> <ranks> <source dir> <work dir>
"""
import json
import os
import re
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

FLUID = """include %(src)s/parameters/taylor_green_2d.prm
set Output directory = %(out)s
subsection Fluid
  set Cells = 32, 32
  %(fluid)s
  subsection Time
    set Time step = 0.05
    set End time  = 0.4
  end
  subsection Output
    set Write VTU = false
  end
end
subsection Verification
  set Checks = %(checks)s
end
"""

STRUCTURE = """include %(src)s/parameters/land_beam.prm
set Output directory = %(out)s
subsection Structure
  set Write VTU = false
  subsection Mesh
    %(mesh)s
  end
  subsection Material 0
    %(material)s
  end
end
"""

# checks that hold at 32 x 32 after 8 steps (measured: u L_inf 2.4e-4,
# relative divergence 3e-12); the shifted one (p L_inf 3.9e-3) cannot be met
GOOD_CHECKS = "velocity_error_linf: 0: 0.01; max_relative_divergence: 0: 1e-9"
BAD_CHECKS = GOOD_CHECKS + "; pressure_error_linf: 5: 0.001"


def fluid(checks=GOOD_CHECKS, line=""):
    return FLUID, {"checks": checks, "fluid": line}


def structure(mesh="", material=""):
    return STRUCTURE, {"mesh": mesh, "material": material}


# name: (scene text, its fill-ins, exit status, summary status or None (input
# error), [regular expressions the output must match])
CASES = [
    ("a_checks_pass", fluid(), 0, "ok",
     [r"(?m)^check velocity_error_linf = [^\n]*\bPASS\b", r"(?m)^check max_relative_divergence = [^\n]*\bPASS\b"]),
    ("b_check_fails", fluid(checks=BAD_CHECKS), 2, "checks_failed",
     [r"(?m)^check pressure_error_linf = [^\n]*\bFAIL\b", r"(?m)^check velocity_error_linf = [^\n]*\bPASS\b",
      r"(?m)^check max_relative_divergence = [^\n]*\bPASS\b"]),
    ("c_misspelt_parameter", fluid(line="set Viscosty = 0.1"), 1, None,
     [r"ifed: error: .*Line <5> of file <[^>]*c_misspelt_parameter\.prm>: No entry with name <Viscosty>"]),
    ("d_missing_mesh", structure(mesh="set Source = file\n    set File = no_such_mesh.msh"), 1, None,
     [r"ifed: error: .*Structure/Mesh/File.*no_such_mesh\.msh"]),
    ("e_negative_viscosity", fluid(line="set Viscosity = -0.1"), 1, None,
     [r"ifed: error: [^\n]*e_negative_viscosity\.prm[\s\S]*\s-0\.1\s[\s\S]*entry named\s+Viscosity\s"]),
    ("e_zero_density", fluid(line="set Density = 0"), 1, None,
     [r"ifed: error: .*Fluid/Density must be positive"]),
    ("e_negative_modulus", structure(material="set Preset = none\n    set Law = neo_hookean\n    set a = -1"), 1, None,
     [r"ifed: error: .*Structure/Material 0/a\b.*must be > 0"]),
    ("f_zero_density_over_a", fluid(line="set Density = 0"), 1, None,
     [r"ifed: error: .*Fluid/Density must be positive"]),
]
# cases that write into the folder of an earlier case
REUSE = {"f_zero_density_over_a": "a_checks_pass"}


def main():
    ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    problems = []
    for name, (text, fill), expected_rc, expected_status, patterns in CASES:
        out = os.path.join(work, REUSE.get(name, name))
        prm = os.path.join(work, name + ".prm")
        values = dict(fill, src=src, out=out)
        with open(prm, "w") as f:
            f.write(text % values)
        try:
            done = subprocess.run(ifed_command(ifed, ranks, prm), stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, timeout=240)
        except subprocess.TimeoutExpired:
            problems.append("%s: no end within 240 s (a rank waiting for another?)" % name)
            continue
        log = done.stdout
        with open(os.path.join(work, name + ".log"), "w") as f:
            f.write(log)
        wrong = []
        if done.returncode != expected_rc:
            wrong.append("exit status %d, expected %d" % (done.returncode, expected_rc))
        summary_file = os.path.join(out, "summary.json")
        status = None
        if os.path.exists(summary_file):
            with open(summary_file) as f:
                status = json.load(f).get("status")
        if expected_status is not None and status != expected_status:
            wrong.append("summary.json status %s, expected %s" % (status, expected_status))
        if expected_status is None and status not in (None, "failed"):
            wrong.append("an input error left summary.json with status %s" % status)
        for p in patterns:
            if not re.search(p, log):
                wrong.append("no match for /%s/ in the output" % p)
        if expected_status is not None:
            # checks.txt holds the same verdicts as the log
            checks_file = os.path.join(out, "checks.txt")
            checks = open(checks_file).read() if os.path.exists(checks_file) else ""
            if not all(re.search(p, checks) for p in patterns):
                wrong.append("checks.txt does not hold the verdicts of the log")
        if wrong:
            # the output may hold ifed's own FAIL lines: shown only when the test fails
            problems.append("%s: %s\n--- output of %s:\n%s---" % (name, "; ".join(wrong), name, log[-3000:]))
            continue
        first_error = re.search(r"ifed: error: (.*)", log)
        print("%s: exit status %d, summary.json %s%s" % (
            name, done.returncode, "status " + status if status else "not written",
            ": " + first_error.group(1)[:110] if first_error else ""))
    if problems:
        fail("%d of %d cases wrong on %d rank(s):\n%s" % (len(problems), len(CASES), ranks, "\n".join(problems)))
    print("PASS")


main()
