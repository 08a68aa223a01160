// ifed-heart: the closed-form inflation of an incompressible neo-Hookean
// thick sphere (the limit point of pressure loading).
#ifndef ifed_structure_thick_sphere_h
#define ifed_structure_thick_sphere_h

#include <ifed/base/bisection.h>

#include <cmath>

namespace ifed
{
  namespace structure
  {
    /**
     * A spherical shell of radii A < B, W = mu/2 (I1 - 3), J = 1, under an
     * inner pressure p (outer surface free). Incompressibility maps radius R
     * to r with r^3 = R^3 + a^3 - A^3, the stretches are lambda_theta =
     * lambda_phi = r/R = lambda_r^(-1/2), and radial equilibrium
     * d sigma_rr/dr = 2 (sigma_tt - sigma_rr)/r = 2 mu (lambda^2 - lambda^-4)/r
     * integrates, with dr/r = -d lambda / (lambda (lambda^3 - 1)), to
     *   p(a) = 2 mu [1/lambda_b + 1/(4 lambda_b^4) - 1/lambda_a - 1/(4
     * lambda_a^4)], lambda_a = a/A, lambda_b = b/B, b^3 = B^3 + a^3 - A^3. p
     * rises to a maximum (the limit pressure) and falls towards 0 as a grows:
     * past it no pressure-controlled equilibrium exists. doc/verification.md
     * has the derivation.
     */
    namespace thick_sphere
    {
      inline double
      inner_pressure(const double a,
                     const double A,
                     const double B,
                     const double mu)
      {
        const double la = a / A,
                     lb = std::cbrt(B * B * B + a * a * a - A * A * A) / B;
        return 2 * mu *
               (1 / lb + 0.25 / std::pow(lb, 4) - 1 / la -
                0.25 / std::pow(la, 4));
      }

      /** The inner radius of the limit pressure (dp/da = 0), by golden-section
       * search. */
      inline double
      limit_radius(const double A, const double B, const double mu)
      {
        // p(a) is unimodal: it rises from p(A) = 0 to one maximum and falls;
        // 100 A bounds the maximum for any B > A of interest
        double       lo = A, hi = 100 * A;
        const double g = 0.5 * (std::sqrt(5.0) - 1);
        for (unsigned int it = 0; it < 200; ++it)
          {
            const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
            if (inner_pressure(x1, A, B, mu) < inner_pressure(x2, A, B, mu))
              lo = x1;
            else
              hi = x2;
          }
        return 0.5 * (lo + hi);
      }

      /** The inner radius a <= limit_radius() at a pressure p below the limit
       * pressure; bisection. */
      inline double
      inner_radius(const double p,
                   const double A,
                   const double B,
                   const double mu)
      {
        return bisect_increasing(
          [&](const double a) { return inner_pressure(a, A, B, mu); },
          p,
          A,
          limit_radius(A, B, mu));
      }
    } // namespace thick_sphere
  }   // namespace structure
} // namespace ifed

#endif
