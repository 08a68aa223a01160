#!/usr/bin/env python3
"""The pressure-driven source in the fluid against its ODE with the sampled pressure.

parameters/source_box_3d.prm (a source in a box of blood with an open top)
runs from rest for 0.1 s (three time constants L/R of the source, L fixed
at 0.005 mmHg s^2/mL) at two time steps. Each run's fluid_series.csv holds
at every step t_n the flow Q^n of the source and the pressure p it was
advanced with, the ball average of the fluid pressure of the step before
(p^{n-3/2}, at t_n - 3 dt / 2; the first step's is the rest state's). The reference is the exact solution of
L dQ/dt + R Q = p_source - p(t), Q(0) = 0, with p(t) the piecewise-linear
interpolant of those samples, the first held back to t = 0 (exact per
piece for a linear right-hand side). The source takes backward-Euler steps from the lagged pressure, a
first-order scheme: the largest error over the run must halve with the
time step (ratio within [1.6, 2.5], the first-order ratio 2 with the
O(dt^2) remainder at these steps), and the error constant max|Q - Q_ref| /
(Q_inf dt / tau) must stay below 0.25: backward Euler on the exponential
alone has e^-1 / 2 = 0.184 at its largest, and the lag of 3/2 steps in p
adds 1.5 dt |dp/dt| / R, small here (measured 0.183 and 0.185).
Usage: source_transient.py <ifed> <ranks> <source dir> <work dir>
"""
import bisect
import csv
import math
import os
import shutil
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

R, L, P_SOURCE = 0.15, 0.005, 10.0  # mmHg s/mL, mmHg s^2/mL, mmHg
TAU = L / R
END = 0.1


def run(ifed, ranks, src, work, dt):
    name = "dt%g" % (dt * 1e3)
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write("""include %s/parameters/source_box_3d.prm
set Output directory = %s
subsection Fluid
  set Pressure sources = la: 0.02, 0.02, 0.015, 0.005, %g, %g, %g
  subsection Time
    set Time step = %g
    set End time  = %g
  end
  subsection Output
    set Series interval = 1
  end
end
""" % (src, os.path.join(work, name), R, L, P_SOURCE, dt, END))
    cmd = ifed_command(ifed, ranks, prm)
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        print(done.stdout)
        fail("the run at dt = %g failed" % dt)
    with open(os.path.join(work, name, "fluid_series.csv")) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    Q = [float(r["la_Q_mL_per_s"]) for r in rows]
    p = [float(r["la_p_sampled_mmHg"]) for r in rows]
    return t, Q, p


def reference(t, p, dt):
    """Q(t_n) of the ODE with p piecewise linear through (t_n - 3 dt / 2, p_n), from Q(0) = 0."""
    # the samples at their times (the first row's is the rest state's, at
    # -dt/2); the first pressure of the flow holds back to t = 0
    times = [0.0] + [tn - 1.5 * dt for tn in t[1:]]
    values = [p[1]] + p[1:]

    def pressure(s):
        k = min(max(bisect.bisect_right(times, s) - 1, 0), len(times) - 2)
        w = (s - times[k]) / (times[k + 1] - times[k])
        return values[k] + w * (values[k + 1] - values[k])

    # exact steps of tau Q' + Q = g / R with g = p_source - p linear between the break points
    breaks = sorted(set([0.0] + times[1:] + t))
    Q, out, j = 0.0, {}, 0
    for a, b in zip(breaks[:-1], breaks[1:]):
        ga, gb = P_SOURCE - pressure(a), P_SOURCE - pressure(b)
        slope = (gb - ga) / (b - a)
        # particular solution Q_p(s) = (g(s) - tau g') / R
        qa = (ga - TAU * slope) / R
        qb = (gb - TAU * slope) / R
        Q = qb + (Q - qa) * math.exp(-(b - a) / TAU)
        out[b] = Q
    return [out[tn] for tn in t]


def main():
    ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    q_inf = P_SOURCE / R
    errors = []
    print("dt (ms) | steps | Q(0.1 s) mL/s | Q_ref | max |Q - Q_ref| mL/s | error / (Q_inf dt / tau)")
    for dt in (1e-3, 5e-4):
        t, Q, p = run(ifed, ranks, src, work, dt)
        if abs(t[-1] - END) > 1e-9:
            fail("the run at dt = %g ended at t = %g" % (dt, t[-1]))
        Qr = reference(t, p, dt)
        e = max(abs(a - b) for a, b in zip(Q, Qr))
        errors.append(e)
        print("%g | %d | %.6f | %.6f | %.4e | %.3f" % (dt * 1e3, len(t), Q[-1], Qr[-1], e, e / (q_inf * dt / TAU)))
        if not e / (q_inf * dt / TAU) < 0.25:
            fail("the error constant at dt = %g is not below 0.25" % dt)
    ratio = errors[0] / errors[1]
    print("error ratio dt / (dt / 2) = %.3f (first order: 2)" % ratio)
    if not 1.6 <= ratio <= 2.5:
        fail("the source's flow does not converge at first order to the ODE with the sampled pressure")
    print("PASS")


main()
