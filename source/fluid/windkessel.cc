// ifed-heart: the three-element Windkessel.
#include <ifed/base/exceptions.h>
#include <ifed/fluid/windkessel.h>

#include <cmath>

namespace ifed
{
  namespace fluid
  {
    Windkessel::Windkessel(const std::string &region,
                           const double       R_c,
                           const double       R_p,
                           const double       C,
                           const double       p0)
        : region_name(region)
        , R_c(R_c)
        , R_p(R_p)
        , C(C)
        , p(p0)
    {
    }

    namespace
    {
      /** (a - 1) tau / dt with a = exp(-dt / tau), by expm1 without
       * cancellation when dt << tau. */
      double
      relaxation_factor(const double x)
      {
        return x > 0 ? std::expm1(-x) / x : -1.0;
      }
    } // namespace

    void
    Windkessel::advance(const double dt, const double Q_old, const double Q_new)
    {
      // p' = (R_p Q(s) - p) / tau with R_p Q(s) = g0 + k s: p(s) = g(s) - k tau
      // + (p0 - g0 + k tau) exp(-s/tau)
      const double x   = dt / (R_p * C);
      const double phi = relaxation_factor(x);
      p                = R_p * Q_new + (p - R_p * Q_old) * std::exp(-x) +
          R_p * (Q_new - Q_old) * phi;
    }

    double
    Windkessel::boundary_pressure_slope(const double dt) const
    {
      return R_c + R_p * (1 + relaxation_factor(dt / (R_p * C)));
    }
  } // namespace fluid
} // namespace ifed
