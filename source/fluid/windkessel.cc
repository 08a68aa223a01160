// ifed-heart: the three-element Windkessel.
#include <ifed/base/exceptions.h>
#include <ifed/fluid/windkessel.h>

#include <cmath>

namespace ifed
{
  namespace fluid
  {
    Windkessel::Windkessel(const std::string &region, const double R_c, const double R_p, const double C,
                           const double p0)
      : region_name(region)
      , R_c(R_c)
      , R_p(R_p)
      , C(C)
      , p(p0)
    {}

    void
    Windkessel::advance(const double dt, const double Q_old, const double Q_new)
    {
      // p' = (R_p Q(s) - p) / tau with R_p Q(s) = g0 + k s: p(s) = g(s) - k tau
      // + (p0 - g0 + k tau) exp(-s/tau); (a - 1) tau / dt by expm1 without
      // cancellation when dt << tau
      const double tau = R_p * C;
      const double x   = dt / tau;
      const double a   = std::exp(-x);
      const double phi = x > 0 ? std::expm1(-x) / x : -1.0;
      p                = R_p * Q_new + (p - R_p * Q_old) * a + R_p * (Q_new - Q_old) * phi;
    }
  } // namespace fluid
} // namespace ifed
