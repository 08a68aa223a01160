#!/usr/bin/env python3
"""A structure driven past its limit load under pressure control.

The thick sphere of parameters/thick_sphere.prm (coarsest mesh) under an
inner pressure of 5.2 kPa, above its limit pressure 4.9352 kPa (closed
form, include/ifed/structure/thick_sphere.h): no equilibrium exists past the
limit, the load step collapses, and the run must exit with status 1, a
message that names the likely limit load and volume control as the way past
it (and does not suggest the mixed formulation the scene already uses), and
summary.json with status failed, failed_in "load step", failed_after_step =
load_steps, the attempted and the last converged load, and the last
converged cavity pressure near the limit pressure: on this mesh the discrete
limit is 0.2 % above the closed form's (doc/tables/thick_sphere.md), the
smallest load step 5e-4 kPa, so within -1 % and +0.5 % of it.
Usage: limit_load.py <ifed> <ranks> <source dir> <work dir>
"""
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
out = os.path.join(work, "out")
prm = os.path.join(work, "past_limit.prm")
with open(prm, "w") as f:
    f.write("""include %s/parameters/thick_sphere.prm
set Output directory = %s
subsection Structure
  set Write VTU = false
  subsection Mesh
    set Global refinements = 0
  end
  subsection Boundary conditions
    set Cavity volume =
    set Pressure      = 1: 5.2
  end
  subsection Nonlinear solver
    set Load levels = 0.5, 1
  end
end
""" % (src, out))
cmd = ifed_command(ifed, ranks, prm)
p = subprocess.run(cmd, capture_output=True, text=True)
failures = []


def expect(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


expect(p.returncode == 1, "exit status 1 (got %d)" % p.returncode)
# the error line (mpirun adds its own lines after it)
lines = [l for l in p.stderr.splitlines() if l.startswith("ifed: error: ")]
message = lines[0] if lines else ""
print("message: " + message)
expect("limit load" in message, "the message names the limit load")
expect("Cavity volume" in message, "the message names volume control (Cavity volume)")
expect("Volumetric formulation" not in message, "no remedy the scene already uses (mixed)")
with open(os.path.join(out, "summary.json")) as f:
    s = json.load(f)
expect(s.get("status") == "failed", "status failed")
expect(s.get("error") == message.replace("ifed: error: ", ""), "the message as error")
expect(s.get("failed_in") == "load step", "failed_in = load step (got %s)" % s.get("failed_in"))
expect(s.get("failed_after_step") == s.get("load_steps"), "failed_after_step = load_steps")
expect(s.get("limit_load_suspected") == 1, "limit_load_suspected = 1")
expect(s.get("failed_at_load", 0) > s.get("last_converged_load", 1), "failed_at_load > last_converged_load")
p_limit = 4.9351893444
pc = s.get("last_converged_cavity_pressure_kpa", 0)
expect(-0.01 <= (pc - p_limit) / p_limit <= 0.005,
       "last converged cavity pressure %.6g kPa within -1 %%, +0.5 %% of the limit %.6g kPa" % (pc, p_limit))
expect(os.path.exists(os.path.join(out, "load_levels.csv")), "load_levels.csv kept")
print("FAIL: " + "; ".join(failures) if failures else "PASS")
