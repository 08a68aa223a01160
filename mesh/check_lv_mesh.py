#!/usr/bin/env python3
"""Sanity checks for an LV mesh written by lv_ellipsoid.geo in MSH 2.2 ASCII.

Usage:  python3 check_lv_mesh.py lv.msh [z_base]

Prints element counts per (gmsh element type, physical tag), tet orientation,
wall volume (sum of |tet volumes|) and cavity volume (from the endocardial
triangles, closed by the base plane) against the analytic truncated-ellipsoid
values, and checks that every boundary face of the tet mesh carries exactly one
of the surface tags 1/2/3. Pure Python (no numpy). Exit code 1 on failure.
"""
import math
import sys
from collections import Counter

fn = sys.argv[1]
z0 = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0

lines = open(fn).read().split('\n')
assert lines[1].split()[0].startswith('2.2'), 'expects MSH 2.2 (use -format msh22)'
i = lines.index('$Nodes')
X = {}
for l in lines[i + 2:i + 2 + int(lines[i + 1])]:
    t = l.split()
    X[int(t[0])] = tuple(map(float, t[1:4]))
i = lines.index('$Elements')
elems = []
for l in lines[i + 2:i + 2 + int(lines[i + 1])]:
    t = list(map(int, l.split()))
    elems.append((t[1], t[3] if t[2] > 0 else None, t[3 + t[2]:]))

ok = True
print('nodes', len(X))
for (ty, ph), c in sorted(Counter((e[0], e[1]) for e in elems).items(), key=str):
    print(f'  element type {ty} physical {ph}: {c}')
tets = [e[2] for e in elems if e[0] == 4]
tris = {ph: [e[2] for e in elems if e[0] == 2 and e[1] == ph] for ph in (1, 2, 3)}
if set(e[0] for e in elems) - {2, 4}:
    print('FAIL: element types other than triangles/tets present'); ok = False
if set(e[1] for e in elems if e[0] == 4) != {0}:
    print('FAIL: tets not all in physical volume 0'); ok = False


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


vols = []
for t in tets:
    a, b, c, d = (X[v] for v in t)
    vols.append(dot(cross(sub(b, a), sub(c, a)), sub(d, a)) / 6.0)
neg = sum(v < 0 for v in vols)
print('tets', len(tets), 'negatively oriented', neg, 'min |vol|', min(map(abs, vols)))
if min(map(abs, vols)) <= 0: print('FAIL: degenerate tet'); ok = False


def trunc(a, c): return math.pi * a * a * (z0 - z0 ** 3 / (3 * c * c) + 2 * c / 3)


Vendo = trunc(7, 17); Vwall = trunc(10, 20) - Vendo
Vm = sum(map(abs, vols))
print(f'wall volume   mesh {Vm:.3f}  analytic {Vwall:.3f}  rel.err {(Vm - Vwall) / Vwall:+.3e}')
Vc = 0.0
for t in tris[1]:
    p0, p1, p2 = (X[v] for v in t)
    Vc += ((p0[2] + p1[2] + p2[2]) / 3 - z0) * 0.5 * cross(sub(p1, p0), sub(p2, p0))[2]
Vc = abs(Vc)
print(f'cavity volume mesh {Vc:.3f}  analytic {Vendo:.3f}  rel.err {(Vc - Vendo) / Vendo:+.3e}')

fc = Counter(tuple(sorted((t[p], t[q], t[r]))) for t in tets
             for p, q, r in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)))
bnd = {f for f, k in fc.items() if k == 1}
lab = Counter(tuple(sorted(t)) for T in tris.values() for t in T)
un, extra, multi = len(bnd - set(lab)), len(set(lab) - bnd), sum(k > 1 for k in lab.values())
print('boundary faces', len(bnd), 'unlabelled', un, 'labelled-but-interior', extra, 'multiply labelled', multi)
if un or extra or multi or max(fc.values()) > 2: print('FAIL: boundary labelling'); ok = False


def chi(T):
    V = {v for t in T for v in t}
    E = {tuple(sorted((t[a], t[b]))) for t in T for a, b in ((0, 1), (1, 2), (0, 2))}
    return len(V) - len(E) + len(T)


c = (chi(tris[1]), chi(tris[2]), chi(tris[3]), chi(tris[1] + tris[2] + tris[3]))
print('Euler characteristic endo/epi/base/all', c, '(expected (1, 1, 0, 2))')
if c != (1, 1, 0, 2): print('FAIL: surface topology'); ok = False
for ph, (rs, rl) in ((1, (7, 17)), (2, (10, 20))):
    P = [X[v] for v in {v for t in tris[ph] for v in t}]
    res = max(abs(math.sqrt((p[0] ** 2 + p[1] ** 2) / rs ** 2 + p[2] ** 2 / rl ** 2) - 1) for p in P)
    print(f'surface {ph}: {len(tris[ph])} tris, max |ellipsoid residual| {res:.1e}')
    if res > 1e-6: print(f'FAIL: surface {ph} nodes off the ellipsoid'); ok = False
zb = [X[v][2] for t in tris[3] for v in t]
print(f'surface 3: {len(tris[3])} tris, z in [{min(zb):.9f}, {max(zb):.9f}]')
if max(abs(z - z0) for z in zb) > 1e-6: print('FAIL: base nodes off z = z_base'); ok = False
B = {v for T in tris.values() for t in T for v in t}
print('interior nodes', len(X) - len(B), '; tets with all 4 vertices on the boundary',
      sum(all(v in B for v in t) for t in tets))
print('OK' if ok else 'FAILED')
sys.exit(0 if ok else 1)
