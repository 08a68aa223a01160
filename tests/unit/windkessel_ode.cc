// The three-element Windkessel alone (fluid::Windkessel) with a prescribed
// outflow, against the exact solutions of C dp/dt + p/R_p = Q (the paper's
// aortic values: R_c = 0.033, R_p = 1.46 mmHg s/mL, C = 0.7 mL/mmHg, tau =
// R_p C = 1.022 s; in SI):
//  - Q = Q0 sin(w t), Q0 = 100 mL/s, w = 2 pi / 0.8 s, p(0) = 80 mmHg:
//    p = A sin(w t) + B cos(w t) + (p0 - B) exp(-t/tau), A = Q0 R_p / (1 +
//    (w tau)^2), B = -w tau A. The step is exact for a Q linear over the
//    step, so the error at t = 2 s is that of the linear interpolation of Q:
//    second order in dt (observed order in [1.9, 2.1] over dt = 10, 5, 2.5,
//    1.25 ms; measured 1.05e-2, 2.63e-3, 6.57e-4, 1.64e-4 mmHg), and below
//    2e-4 mmHg at dt = 1.25 ms (the measured error plus 20 %);
//  - Q = 0: p = p0 exp(-t/tau) exactly at any dt (relative 1e-12: the
//    round-off of a few hundred products);
//  - Q constant: p = R_p Q + (p0 - R_p Q) exp(-t/tau) exactly (1e-12);
//  - the boundary pressure is p + R_c Q.
#include <ifed/base/units.h>
#include <ifed/fluid/windkessel.h>

#include <cmath>

#include "../tests.h"

using ifed::fluid::Windkessel;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  namespace u      = ifed::units;
  const double R_c = 0.033 * u::mmHg / u::mL, R_p = 1.46 * u::mmHg / u::mL,
               C   = 0.7 * u::mL / u::mmHg;
  const double tau = R_p * C, p0 = 80 * u::mmHg, T = 2.0;
  const double pi = 3.14159265358979323846, w = 2 * pi / 0.8, Q0 = 100 * u::mL;
  const auto   yes = [](const bool ok) { return ifed_tests::yes(ok); };

  // sinusoidal outflow
  const double A = Q0 * R_p / (1 + w * tau * w * tau), B = -w * tau * A;
  const double exact =
    A * std::sin(w * T) + B * std::cos(w * T) + (p0 - B) * std::exp(-T / tau);
  double previous  = 0;
  bool   orders_ok = true;
  double finest    = 0;
  for (const double dt : {0.01, 0.005, 0.0025, 0.00125})
    {
      Windkessel wk("outlet", R_c, R_p, C, p0);
      const int  n = int(std::lround(T / dt));
      for (int k = 0; k < n; ++k)
        wk.advance(dt,
                   Q0 * std::sin(w * k * dt),
                   Q0 * std::sin(w * (k + 1) * dt));
      const double error = std::abs(wk.pressure() - exact) / u::mmHg;
      if (previous > 0)
        {
          const double order = std::log2(previous / error);
          orders_ok          = orders_ok && order >= 1.9 && order <= 2.1;
        }
      previous = error;
      finest   = error;
    }
  dealii::deallog << "sinusoidal outflow: second order " << yes(orders_ok)
                  << ", error at dt = 1.25 ms below 2e-4 mmHg "
                  << yes(finest < 2e-4) << std::endl;

  // no outflow: exponential decay; constant outflow: exponential approach
  for (const double Q : {0.0, Q0})
    {
      Windkessel wk("outlet", R_c, R_p, C, p0);
      for (int k = 0; k < 160; ++k)
        wk.advance(0.0125, Q, Q);
      const double e = R_p * Q + (p0 - R_p * Q) * std::exp(-2.0 / tau);
      dealii::deallog << (Q == 0 ? "no outflow: decay"
                                 : "constant outflow: approach")
                      << " exact "
                      << yes(std::abs(wk.pressure() - e) < 1e-12 * p0)
                      << ", boundary pressure p + R_c Q "
                      << yes(std::abs(wk.boundary_pressure(Q) - wk.pressure() -
                                      R_c * Q) < 1e-12 * p0)
                      << std::endl;
    }
}
