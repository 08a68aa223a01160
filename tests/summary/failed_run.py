#!/usr/bin/env python3
"""What a failed run leaves in summary.json.

Two scenes that stop with an error after they started (tests/errors has
their messages): a disk carried by a channel flow out through an open side
stops in the time loop at the step where a node comes within the kernel's
reach of that side; a ring placed against a wall is refused in setup. Each
run must exit with status 1 and leave summary.json with status "failed",
the message as "error", "failed_in" = "time loop" or "setup", and
"failed_after_step" = the steps completed: one less than the step the
message names in the loop, 0 in setup; the series written so far is kept.
Usage: failed_run.py <ifed> <ranks> <source dir> <work dir>
"""
import json
import os
import re
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

SCENES = {
    "loop": """include %(src)s/parameters/disk_cavity_2d.prm
set Output directory = %(out)s
subsection Structure
  subsection Mesh
    set Global refinements = 0
    set Annulus radii      = 0, 0.1
    set Annulus centre     = 1.6, 0.5
  end
end
subsection Fluid
  set Domain upper = 2, 1
  set Cells        = 64, 32
  set Viscosity    = 0.1
  subsection Time
    set Time step = 0.00390625
    set End time  = 4
  end
  subsection Boundary
    set y+ velocity = 0; 0
    set x- = open
    set x- pressure = 2
    set x+ = open
  end
  subsection Output
    set Write VTU = false
  end
end
""",
    "setup": """include %(src)s/parameters/ring_relaxation_2d.prm
set Output directory = %(out)s
subsection Fluid
  subsection Boundary
    set x- = wall
    set x+ = wall
    set y- = wall
    set y+ = wall
  end
end
subsection Coupling
  set Initial displacement = -0.17; 0
end
""",
}


def main():
    ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for stage, text in SCENES.items():
        out = os.path.join(work, stage)
        prm = os.path.join(work, stage + ".prm")
        with open(prm, "w") as f:
            f.write(text % {"src": src, "out": out})
        cmd = ifed_command(ifed, ranks, prm)
        done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if done.returncode != 1:
            fail("%s: exit status %d, expected 1\n%s" % (stage, done.returncode, done.stdout))
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        if s.get("status") != "failed" or "leaving the fluid domain" not in s.get("error", ""):
            fail("%s: status %s, error <%s>" % (stage, s.get("status"), s.get("error")))
        named = int(re.search(r"at step (\d+)", s["error"]).group(1))
        expected = ("time loop", named - 1) if stage == "loop" else ("setup", 0)
        if (s.get("failed_in"), s.get("failed_after_step")) != expected:
            fail("%s: failed_in %s after step %s, expected %s" % (stage, s.get("failed_in"),
                                                                   s.get("failed_after_step"), expected))
        if stage == "loop":
            with open(os.path.join(out, "structure_series.csv")) as f:
                rows = f.read().splitlines()
            if len(rows) < 2:
                fail("loop: the structure series was not kept")
        print("%s: %s after step %d: %s" % (stage, s["failed_in"], s["failed_after_step"], s["error"][:60]))
    print("PASS")


main()
