// ifed-heart: pressure-driven fluid sources.
#include <ifed/fluid/pressure_source.h>

#include <cmath>

namespace ifed
{
  namespace fluid
  {
    PressureSource::PressureSource(const std::string           &name,
                                   const std::array<double, 3> &centre,
                                   const double                 radius,
                                   const double                 R,
                                   const double                 L,
                                   const double                 p_source,
                                   const double                 Q0)
        : source_name(name)
        , X(centre)
        , eps(radius)
        , R(R)
        , L(L)
        , p_source(p_source)
        , Q(Q0)
    {
    }

    void
    PressureSource::advance(const double dt, const double p_sampled)
    {
      Q = (L / dt * Q + p_source - p_sampled) / (L / dt + R);
    }

    double
    PressureSource::weight(const std::array<double, 3> &x,
                           const unsigned int           dim) const
    {
      const double pi = 3.14159265358979323846;
      double       w  = 1;
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double r = std::abs(x[d] - X[d]);
          if (r >= eps)
            return 0;
          w *= (1 + std::cos(pi * r / eps)) / (2 * eps);
        }
      return w;
    }
  } // namespace fluid
} // namespace ifed
