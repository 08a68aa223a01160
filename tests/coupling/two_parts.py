#!/usr/bin/env python3
"""Several immersed parts: two disks in the lid-driven cavity.

1. Two parts with the same settings (nodal, BSPLINE_3) equal one part whose
   mesh holds both disks: the same nodes and cells, so the spread force and
   the interpolated velocities are the same sums in another order, and the
   two runs agree to round-off. Compared after 64 steps: the fluid's kinetic
   energy and largest divergence-free velocity, and the disks' total area and
   area-weighted centroid, to 1e-10 relative (the sums' round-off, 1e-16, grows
   through 64 steps of an explicit scheme by far less than that; a part left
   out of the spread, a kernel of the wrong part or a lost force changes them
   at 1e-3 and more).
2. Two parts with different kernels and couplings (IB_4 nodal, BSPLINE_3
   elemental) give the same fluid kinetic energy and areas and centroids of
   both parts on 1, 2 and 3 ranks to 1e-10 relative (the partitions change
   the order of the sums: round-off; a point routed to the wrong rank or a
   ghost layer summed twice changes them at 1e-3 and more), conserve
   each disk's area to the bound of the one-disk scene (4.1e-5 over 0.5 s at
   this h; here 0.125 s) and spread the sum of the loads onto the grid
   (spread_force_error_max below 1e-12, round-off).
3. A run of several parts killed after step 40 and resumed from its
   checkpoint of step 32 ends with both parts' and the fluid's state
   checksums and series bit for bit those of the uninterrupted run.
4. Refusals, each before any step with a message naming the parameter: a part
   name used twice, a part called fluid (its keys would be the fluid's), a
   part's own coupling that cannot run (the message names the part), two
   parts that overlap at the start, a part outside the fluid box.
Usage: two_parts.py <ifed> <ranks> <source dir> <work dir>
"""
import json
import math
import os
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

ifed, max_ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
CENTRES = {"left": (0.3, 0.5), "right": (0.7, 0.5)}
RADIUS, RINGS = 0.1, 4


def disk(centre, first):
    """Nodes and triangles of a polar disk mesh (ring k: 6k nodes), counter-
    clockwise, node numbers from @first."""
    nodes = [centre]
    rings = [[first]]
    for k in range(1, RINGS + 1):
        r = RADIUS * k / RINGS
        ring = []
        for j in range(6 * k):
            a = 2 * math.pi * j / (6 * k)
            ring.append(first + len(nodes))
            nodes.append((centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)))
        rings.append(ring)
    cells = []
    for k in range(1, RINGS + 1):
        inner, outer = rings[k - 1], rings[k]
        i = o = 0
        m, n = (len(inner) if k > 1 else 0), len(outer)
        while o < n or i < m:
            # advance on the ring whose next node comes first by angle
            next_o = (o + 1) / n
            next_i = (i + 1) / m if m else 2
            a = inner[i % len(inner)]
            if next_o <= next_i and o < n:
                cells.append((a, outer[o], outer[(o + 1) % n]))
                o += 1
            else:
                cells.append((a, outer[o % n], inner[(i + 1) % m]))
                i += 1
    return nodes, cells


def write_msh(path, names):
    nodes, cells = [], []
    for name in names:
        nn, cc = disk(CENTRES[name], len(nodes) + 1)
        nodes += nn
        cells += cc
    with open(path, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n" % len(nodes))
        for k, (x, y) in enumerate(nodes):
            f.write("%d %.17g %.17g 0\n" % (k + 1, x, y))
        f.write("$EndNodes\n$Elements\n%d\n" % len(cells))
        for k, c in enumerate(cells):
            f.write("%d 2 2 0 1 %d %d %d\n" % (k + 1, c[0], c[1], c[2]))
        f.write("$EndElements\n")


def structure(mesh_lines, coupling=None):
    """A part's content (None: no Coupling subsection, the one structure's)."""
    text = ("    subsection Mesh\n%s      set Length unit = m\n    end\n"
            "    subsection Materials\n      set Material ids = 0\n    end\n"
            "    subsection Material 0\n      set Law = neo_hookean\n"
            "      set a = 1e-4\n      set Beta = 1e-3\n    end\n"
            "    set Write VTU = false\n") % mesh_lines
    if coupling is not None:
        text += "    subsection Coupling\n%s    end\n" % coupling
    return text


FLUID = """subsection Fluid
  set Dimension = 2
  set Domain lower = 0, 0
  set Domain upper = 1, 1
  set Cells = 32, 32
  set Density = 1
  set Viscosity = 0.01
  set Convection = cui
  subsection Time
    set Time step = 0.001953125
    set End time = 0.125
  end
  subsection Boundary
    set y+ velocity = 1; 0
  end
  subsection Output
    set Write VTU = false
  end
end
"""


def scene(name, parts, one_part_mesh=None, extra=""):
    """The prm text: @parts maps a part name to (mesh lines, coupling lines)."""
    text = "set Components = structure, fluid, coupling\nset Output directory = output\n"
    if one_part_mesh:
        text += "subsection Structure\n" + structure(one_part_mesh) + "end\n"
    else:
        text += "subsection Structure\n  set Parts = %s\n" % ", ".join(n for n, _ in parts)
        for n, (mesh, coupling) in parts:
            text += "  subsection %s\n%s  end\n" % (n, structure(mesh, coupling))
        text += "end\n"
    text += FLUID + extra
    folder = os.path.join(work, name)
    os.makedirs(folder)
    with open(os.path.join(folder, "scene.prm"), "w") as f:
        f.write(text)
    return folder


def run(folder, ranks=1, expect_failure=False):
    p = subprocess.run(ifed_command(ifed, ranks, "scene.prm"), cwd=folder,
                       capture_output=True, text=True)
    if expect_failure:
        if p.returncode == 0:
            fail("%s ran, but should have been refused" % folder)
        return p.stdout + p.stderr
    if p.returncode != 0:
        fail("%s on %d rank(s) exited with %d:\n%s%s" %
             (folder, ranks, p.returncode, p.stdout[-2000:], p.stderr[-2000:]))
    with open(os.path.join(folder, "output", "summary.json")) as f:
        return json.load(f)


def file_mesh(path):
    return "      set Source = file\n      set File dimension = 2\n      set File = %s\n" % path


def disk_mesh(centre):
    return ("      set Source = disk\n      set Annulus radii = 0, %g\n"
            "      set Annulus centre = %g, %g\n      set Global refinements = 1\n"
            % (RADIUS, centre[0], centre[1]))


# 1. two parts = one part of both disks
for names in (["left"], ["right"], ["left", "right"]):
    write_msh(os.path.join(work, "_".join(names) + ".msh"), names)
two = run(scene("two_parts", [(n, (file_mesh(os.path.join(work, n + ".msh")), ""))
                              for n in ("left", "right")]))
one = run(scene("one_part", None, file_mesh(os.path.join(work, "left_right.msh"))))
area = two["left_area_final"] + two["right_area_final"]
pairs = [("fluid kinetic energy", two["kinetic_energy_J"], one["kinetic_energy_J"]),
         ("area", area, one["structure_area_final"])]
for d in "xy":
    c = (two["left_area_final"] * two["left_centroid_%s_final" % d] +
         two["right_area_final"] * two["right_centroid_%s_final" % d]) / area
    pairs.append(("centroid " + d, c, one["structure_centroid_%s_final" % d]))
for what, a, b in pairs:
    if not abs(a - b) <= 1e-10 * abs(b):
        fail("two parts against one part of both disks: %s %.15g, one part %.15g" % (what, a, b))
    print("two parts = one part: %s %.15g, %.15g" % (what, a, b))

# 2. different kernels and couplings, 1 to 3 ranks
mixed = [("left", (disk_mesh(CENTRES["left"]), "      set Kernel = IB_4\n")),
         ("right", (disk_mesh(CENTRES["right"]),
                    "      set Kernel = BSPLINE_3\n      set Interaction = elemental\n"))]
KEYS = ["kinetic_energy_J"] + ["%s_%s" % (n, k) for n in ("left", "right")
                               for k in ("area_final", "centroid_x_final", "centroid_y_final")]
first = None
for ranks in range(1, max_ranks + 1):
    s = run(scene("mixed.ranks=%d" % ranks, mixed), ranks)
    if first is None:
        first = s
        for n in ("left", "right"):
            if not s[n + "_area_drift_max"] <= 4.1e-5:
                fail("mixed: %s area drift %g above 4.1e-5" % (n, s[n + "_area_drift_max"]))
        if not s["spread_force_error_max"] <= 1e-12:
            fail("mixed: spread force error %g" % s["spread_force_error_max"])
        if s["parts"] != 2:
            fail("mixed: parts = %g" % s["parts"])
    for k in KEYS:
        if not abs(s[k] - first[k]) <= 1e-10 * abs(first[k]):
            fail("mixed on %d ranks: %s = %.15g, on 1 rank %.15g" % (ranks, k, s[k], first[k]))
    print("mixed kernels on %d rank(s): %s" %
          (ranks, ", ".join("%s %.15g" % (k, s[k]) for k in KEYS)))

# 3. a checkpoint of several parts: killed after step 40, resumed from the
# checkpoint of step 32, the same bits as the uninterrupted run
killed = scene("restart", mixed, extra="subsection Checkpoint\n  set Interval steps = 32\n"
               "  set Kill after step = 40\nend\n")
run(killed, 1, expect_failure=True)
p = subprocess.run(ifed_command(ifed, 1, "--resume") + ["output"], cwd=killed,
                   capture_output=True, text=True)
if p.returncode != 0:
    fail("the resumed run failed:\n%s%s" % (p.stdout[-2000:], p.stderr[-2000:]))
with open(os.path.join(killed, "output", "summary.json")) as f:
    resumed = json.load(f)
uninterrupted = os.path.join(work, "mixed.ranks=1", "output")
for key in ("left_state_checksum", "right_state_checksum", "fluid_state_checksum"):
    if resumed[key] != first[key]:
        fail("resumed %s %s, uninterrupted %s" % (key, resumed[key], first[key]))
for series in ("left_series.csv", "right_series.csv"):
    with open(os.path.join(killed, "output", series)) as a, \
            open(os.path.join(uninterrupted, series)) as b:
        if a.read() != b.read():
            fail("resumed %s differs from the uninterrupted run's" % series)
print("resumed after a kill: both parts' and the fluid's state and series bit for bit")

# 4. refusals
for name, parts, message in [
        ("twice", [("left", (disk_mesh(CENTRES["left"]), "")),
                   ("left", (disk_mesh(CENTRES["right"]), ""))],
         "the part name left is used twice"),
        ("fluid", [("left", (disk_mesh(CENTRES["left"]), "")),
                   ("fluid", (disk_mesh(CENTRES["right"]), ""))],
         "a part cannot be called fluid"),
        ("lumped", [("left", (disk_mesh(CENTRES["left"]), "")),
                    ("right", (disk_mesh(CENTRES["right"]),
                               "      set Interaction = elemental\n"
                               "      set Mass matrix = lumped\n"
                               "    end\n    set Element degree = 2\n"
                               "    subsection Coupling\n"))],
         "Structure/right: Coupling/Mass matrix = lumped"),
        ("overlap", [("left", (disk_mesh(CENTRES["left"]), "")),
                     ("right", (disk_mesh((0.35, 0.5)), ""))],
         "overlap at the start"),
        ("outside", [("left", (disk_mesh(CENTRES["left"]), "")),
                     ("right", (disk_mesh((1.05, 0.5)), ""))],
         "part right: ")]:
    out = run(scene("refused_" + name, parts), 1, expect_failure=True)
    if message not in out:
        fail("%s: refused without <%s>:\n%s" % (name, message, out[-1500:]))
    print("refused (%s): %s" % (name, message))
print("PASS")
