#!/usr/bin/env python3
"""The 0D reference of parameters/circulation_box_3d.prm: two three-element
Windkessels fed in parallel by the plug inflow Q_in(t) = Q_peak sin^2(pi t/T)
through a node of one pressure (the rigid box),

    C_a p_a' = Q_a - p_a/R_pa,   C_p p_p' = Q_p - p_p/R_pp,
    p_a + R_ca Q_a = p_p + R_cp Q_p,   Q_a + Q_p = Q_in,

integrated by the classical Runge-Kutta method at dt = T/20000 (its error,
dt^4, is far below the 3D model's). Prints p_a, p_p, Q_a, Q_p at the end of
each period and the change of p_a, p_p from the period before (the
periodicity of the state).

Usage: python3 contrib/benchmarks/circulation_0d.py [p_a0 p_p0 periods]
(mmHg, mmHg; default: the scene's starting pressures and six periods).
"""
import math
import sys

R_ca, R_pa, C_a = 0.033, 1.46, 0.7      # mmHg s/mL, mL/mmHg (paper, aorta)
R_cp, R_pp, C_p = 0.0219, 0.08, 5.56    # (paper, pulmonary arteries)
Q_peak, T = 80.0, 0.8                   # mL/s (L^2 U0 = 16 cm^2 x 5 cm/s), s


def flows(t, p_a, p_p):
    q_in = Q_peak * math.sin(math.pi * t / T) ** 2
    q_a = (p_p - p_a + R_cp * q_in) / (R_ca + R_cp)
    return q_a, q_in - q_a


def rhs(t, p):
    q_a, q_p = flows(t, p[0], p[1])
    return [(q_a - p[0] / R_pa) / C_a, (q_p - p[1] / R_pp) / C_p]


def main():
    p = [float(sys.argv[1]), float(sys.argv[2])] if len(sys.argv) > 2 else [4.0, 4.0]
    periods = int(sys.argv[3]) if len(sys.argv) > 3 else 6
    n = 20000
    dt = T / n
    t = 0.0
    last = list(p)
    print("period  t_s  p_aorta_mmHg  p_pulmonary_mmHg  Q_aorta_mL_per_s  Q_pulmonary_mL_per_s  change_aorta  change_pulmonary")
    for k in range(1, periods + 1):
        for _ in range(n):
            k1 = rhs(t, p)
            k2 = rhs(t + dt / 2, [p[i] + dt / 2 * k1[i] for i in range(2)])
            k3 = rhs(t + dt / 2, [p[i] + dt / 2 * k2[i] for i in range(2)])
            k4 = rhs(t + dt, [p[i] + dt * k3[i] for i in range(2)])
            p = [p[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(2)]
            t += dt
        q_a, q_p = flows(t, p[0], p[1])
        print("%d  %.3f  %.10f  %.10f  %.8f  %.8f  %.3e  %.3e" % (k, t, p[0], p[1], q_a, q_p, p[0] - last[0], p[1] - last[1]))
        last = list(p)


if __name__ == "__main__":
    main()
