#!/usr/bin/env python3
"""What the circulation models and the checkpoints cost.

  python3 contrib/benchmarks/circulation_study.py cost   # doc/tables/circulation_cost.md

Each case runs a 3D scene of parameters/ with a checkpoint every few
steps, on 1 and 2 ranks, then resumes it from its last checkpoint (which
reads the checkpoint and stops: the run is finished). From summary.json:
the fluid step (fluid_step_seconds), the Windkessels, sources and flow
meters (fluid_circulation_seconds_per_step: the flux integrals over the
Windkessel regions, the ball averages of the pressure and the meters'
quadratures; the implicit Windkessels' correction of each step, their
response solves once per time step size apart), the mean wall time of writing one checkpoint and its size
per rank, and the time to read it back; the same for a coupled scene
(the disk in the cavity), whose checkpoint holds the structure too.
"""
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ifedrun  # noqa: E402

# scene, overrides, label, checkpoint interval
CASES = [
    ("circulation_box_3d.prm", {"Fluid/Time/End time": "0.25"},
     "two Windkessels, two meters, 16x16x32", 25),
    ("circulation_box_3d.prm", {"Fluid/Cells": "32, 32, 64", "Fluid/Time/End time": "0.05"},
     "two Windkessels, two meters, 32x32x64", 5),
    ("source_box_3d.prm", {"Fluid/Time/End time": "0.1"},
     "one pressure source, 16^3", 25),
    ("disk_cavity_2d.prm", {"Fluid/Time/End time": "0.125", "Structure/Write VTU": "false"},
     "coupled: the disk in the cavity (2D 64^2, nodal)", 32),
]

FSI_PARTS = ["fsi_force_seconds_per_step", "fsi_routing_seconds_per_step", "fsi_spread_seconds_per_step",
             "fsi_fluid_seconds_per_step", "fsi_interpolation_seconds_per_step"]


def step_seconds(s):
    """The fluid step, or the whole FSI step of a coupled scene."""
    if "fsi_fluid_seconds_per_step" in s:
        return sum(s[k] for k in FSI_PARTS)
    return s.get("fluid_step_seconds")


def resume_read_seconds(name, ranks):
    """Resume the finished run from its last checkpoint: the read time."""
    outdir = os.path.join(ifedrun.WORK, name)
    cmd = [ifedrun.IFED, "--resume", outdir]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--allow-run-as-root", "--oversubscribe"] + cmd
    subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    import json
    with open(os.path.join(outdir, "summary.json")) as f:
        return json.load(f).get("checkpoint_read_seconds")


def fmt(x, digits=3):
    return "—" if x is None else ("%.*g" % (digits, x))


def cost():
    rows = []
    for base, overrides, label, interval in CASES:
        for ranks in (1, 2):
            o = dict(overrides)
            o["Checkpoint/Interval steps"] = str(interval)
            o["Fluid/Output/Write VTU"] = "false"
            name = "circulation_cost_%s_%d_np%d" % (base.split(".")[0], len(rows), ranks)
            s, wall, _ = ifedrun.run(base, o, name, ranks=ranks)
            ok = s.get("status") in ("ok", "checks_failed")
            step = step_seconds(s)
            # a coupled scene here has no 0D models
            circ = None if "fsi_fluid_seconds_per_step" in s else s.get("fluid_circulation_seconds_per_step")
            write = s.get("checkpoint_write_seconds_mean")
            read = resume_read_seconds(name, ranks) if ok else None
            rows.append([label, ranks, fmt(s.get("fluid_steps")), fmt(step), fmt(circ),
                         fmt(100 * circ / step if step and circ is not None else None, 2),
                         fmt(s.get("fluid_windkessel_response_seconds")),
                         fmt(s.get("checkpoints_written")), fmt(write), fmt(s.get("checkpoint_megabytes_per_rank_max")),
                         fmt(write / step if step and write else None, 2), fmt(read),
                         "ok" if ok else "failed: " + s.get("_stderr", "")])
    ifedrun.write_table(
        "circulation_study.py", "cost", "circulation_cost",
        ["scene", "ranks", "steps", "step (s)", "0D models + meters per step (s)", "share of the step (%)", "implicit Windkessel responses (s, once)",
         "checkpoints", "write (s, mean)", "MB per rank", "write / step", "read on resume (s)", "status"],
        rows,
        notes="Windkessels, sources and flow meters per step (fluid_circulation_seconds_per_step, the largest "
              "over the ranks; the implicit Windkessels' response solves, once per time step size, apart: "
              "fluid_windkessel_response_seconds) against the fluid step (fluid_step_seconds; coupled: the whole FSI step, its five parts); one checkpoint's write time "
              "(checkpoint_write_seconds_mean, rank 0's clock, ends with a barrier), its size per rank, and the "
              "read on resume (checkpoint_read_seconds). Scenes: parameters/circulation_box_3d.prm (two "
              "Windkessels, flow meters at z = 2 and 6 cm) parameters/source_box_3d.prm and parameters/disk_cavity_2d.prm, VTU off.")


if __name__ == "__main__":
    study = sys.argv[1] if len(sys.argv) > 1 else "cost"
    {"cost": cost}[study]()
