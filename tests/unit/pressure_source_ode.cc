// The pressure-driven source alone (fluid::PressureSource) against the exact
// response of L dQ/dt + R Q = p_source - p to a step of the pressure
// difference (the paper's left-atrial source: R = 0.15 mmHg s/mL, p_source =
// 10 mmHg, L = 1.2e-3 mmHg s^2/mL, so L/R = 8 ms; p = 0 from t = 0, Q(0) =
// 0): Q(t) = (p_source/R) (1 - exp(-R t/L)). Backward Euler is first order:
// the error at t = 20 ms falls with order in [0.9, 1.1] over dt = 0.4, 0.2,
// 0.1, 0.05 ms, and Q tends to p_source/R = 66.67 mL/s (to 1e-9 relative
// after 1 s); at dt = 12.5 L/R the step stays stable and monotone (0 < Q <=
// p_source/R after each of 10 steps; forward Euler would oscillate and grow
// by 11.5 per step). The weight psi is the product of cosine bumps: its
// integral over the ball is 1 (midpoint sum on a fine grid, 1e-6), zero
// outside.
#include <ifed/base/units.h>
#include <ifed/fluid/pressure_source.h>

#include <cmath>

#include "../tests.h"

using ifed::fluid::PressureSource;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  namespace u    = ifed::units;
  const double R = 0.15 * u::mmHg / u::mL, L = 1.2e-3 * u::mmHg / u::mL,
               ps = 10 * u::mmHg, T = 0.02;
  const auto   yes       = [](const bool ok) { return ifed_tests::yes(ok); };
  const double exact     = ps / R * (1 - std::exp(-R * T / L));
  double       previous  = 0;
  bool         orders_ok = true;
  for (const double dt : {4e-4, 2e-4, 1e-4, 5e-5})
    {
      PressureSource s("la", {{0, 0, 0}}, 0.01, R, L, ps, 0.0);
      for (int k = 0; k < int(std::lround(T / dt)); ++k)
        s.advance(dt, 0.0);
      const double error = std::abs(s.flow() - exact);
      if (previous > 0)
        {
          const double order = std::log2(previous / error);
          orders_ok          = orders_ok && order >= 0.9 && order <= 1.1;
        }
      previous = error;
    }
  PressureSource steady("la", {{0, 0, 0}}, 0.01, R, L, ps, 0.0);
  for (int k = 0; k < 10000; ++k)
    steady.advance(1e-4, 0.0);
  PressureSource large("la", {{0, 0, 0}}, 0.01, R, L, ps, 0.0);
  bool           monotone = true;
  double         last     = 0;
  for (int k = 0; k < 10; ++k)
    {
      large.advance(12.5 * L / R, 0.0);
      monotone = monotone && large.flow() > last && large.flow() <= ps / R;
      last     = large.flow();
    }
  dealii::deallog << "step response: first order " << yes(orders_ok)
                  << ", steady flow p_source/R "
                  << yes(std::abs(steady.flow() - ps / R) < 1e-9 * ps / R)
                  << ", stable and monotone at dt = 12.5 L/R " << yes(monotone)
                  << std::endl;

  // the weight: unit integral over its ball (midpoint rule, 200^3 points)
  PressureSource     ball("la", {{0.1, 0.2, 0.3}}, 0.01, R, L, ps, 0.0);
  const unsigned int n        = 200;
  const double       d        = 0.02 / n;
  double             integral = 0;
  for (unsigned int i = 0; i < n; ++i)
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int k = 0; k < n; ++k)
        integral += ball.weight({{0.09 + (i + 0.5) * d,
                                  0.19 + (j + 0.5) * d,
                                  0.29 + (k + 0.5) * d}},
                                3) *
                    d * d * d;
  dealii::deallog << "weight: unit integral "
                  << yes(std::abs(integral - 1) < 1e-6)
                  << ", zero outside the ball "
                  << yes(ball.weight({{0.1, 0.2, 0.3101}}, 3) == 0.0)
                  << std::endl;
}
