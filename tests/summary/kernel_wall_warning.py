#!/usr/bin/env python3
"""The kernel advisory: a structure at a wall (Coupling/Wall contact) with
IB_3, IB_4 or IB_6, whose explicit coupling was measured unstable below the
volumetric estimate on the elastic band, gets a warning in the log and as
"coupling_warning" in summary.json; PIECEWISE_LINEAR and BSPLINE_3 (stable
above the estimate there) and a structure away from walls get none. The
elastic band (parameters/elastic_band_2d.prm, walls y- and y+) at 32 x 16
cells for four steps, and the relaxing ring in its periodic box
(parameters/ring_relaxation_2d.prm, no wall) with IB_4.
Usage: kernel_wall_warning.py <ifed> <ranks> <source dir> <work dir>
"""
import json
import os
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

BAND = """include %(src)s/parameters/elastic_band_2d.prm
set Output directory = %(out)s
subsection Structure
  subsection Mesh
    set Beam subdivisions = 2, 20, 1
  end
  set Write VTU = false
end
subsection Fluid
  set Cells = 32, 16
  subsection Time
    set Time step = 0.001953125
    set End time  = 0.0078125
  end
  subsection Output
    set Write VTU = false
  end
end
subsection Coupling
  set Kernel       = %(kernel)s
  set Wall contact = y-, y+
end
"""

RING = """include %(src)s/parameters/ring_relaxation_2d.prm
set Output directory = %(out)s
subsection Structure
  set Write VTU = false
end
subsection Fluid
  set Cells = 32, 32
  subsection Time
    set Time step = 0.0078125
    set End time  = 0.03125
  end
  subsection Output
    set Write VTU = false
  end
end
subsection Coupling
  set Kernel = %(kernel)s
end
"""

# (scene, kernel, warned)
CASES = [("band", "IB_4", True), ("band", "IB_3", True), ("band", "IB_6", True), ("band", "BSPLINE_3", False),
         ("band", "PIECEWISE_LINEAR", False), ("ring", "IB_4", False)]


def main():
    ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for k, (scene, kernel, warned) in enumerate(CASES):
        out = os.path.join(work, "case%d" % k)
        prm = os.path.join(work, "case%d.prm" % k)
        with open(prm, "w") as f:
            f.write((BAND if scene == "band" else RING) % {"src": src, "out": out, "kernel": kernel})
        cmd = ifed_command(ifed, ranks, prm)
        done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if done.returncode != 0:
            fail("%s, %s: exit status %d\n%s" % (scene, kernel, done.returncode, done.stdout))
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        warning = s.get("coupling_warning", "")
        in_log = "warning: kernel " + kernel in done.stdout
        if warned != bool(warning) or warned != in_log or (warned and not warning.startswith("kernel %s " % kernel)):
            fail("%s, %s: expected %s, summary <%s>, in the log: %s" %
                 (scene, kernel, "a warning" if warned else "none", warning, in_log))
        print("%s, %s: %s" % (scene, kernel, "warned" if warned else "no warning"))
    print("PASS")


main()
