// ifed-heart: the closed-form inflation of an incompressible neo-Hookean
// thick cylinder in plane strain (the 2D structure's verification).
#ifndef ifed_structure_thick_cylinder_h
#define ifed_structure_thick_cylinder_h

#include <ifed/base/bisection.h>

#include <cmath>

namespace ifed
{
  namespace structure
  {
    /**
     * A tube of radii A < B, W = mu/2 (I1 - 3), J = 1, plane strain, under an
     * inner pressure p (outer surface free). Incompressibility maps radius R
     * to r with r^2 = R^2 + a^2 - A^2 (a: the deformed inner radius), the
     * stretches are lambda_theta = r/R = 1/lambda_r, and radial equilibrium
     * d sigma_rr/dr = (sigma_tt - sigma_rr)/r = mu (lambda^2 - lambda^-2)/r
     * integrates, with dr/r = -d lambda / (lambda (lambda^2 - 1)), to
     *   p(a) = mu [ln(lambda_a / lambda_b) + 1/(2 lambda_b^2) - 1/(2
     * lambda_a^2)], lambda_a = a/A, lambda_b = b/B, b^2 = B^2 + a^2 - A^2.
     * Small strain: p = 2 mu (a/A - 1)(1 - A^2/B^2), the Lame solution.
     * doc/verification.md has the derivation.
     */
    namespace thick_cylinder
    {
      inline double
      inner_pressure(const double a,
                     const double A,
                     const double B,
                     const double mu)
      {
        const double la = a / A, lb = std::sqrt(B * B + a * a - A * A) / B;
        return mu * (std::log(la / lb) + 0.5 / (lb * lb) - 0.5 / (la * la));
      }

      /** The inner radius a at pressure p >= 0: p(a) increases with a;
       * bisection. */
      inline double
      inner_radius(const double p,
                   const double A,
                   const double B,
                   const double mu)
      {
        double hi = 2 * A;
        while (inner_pressure(hi, A, B, mu) < p && hi < 1e6 * A)
          hi *= 2;
        return bisect_increasing(
          [&](const double a) { return inner_pressure(a, A, B, mu); },
          p,
          A,
          hi);
      }
    } // namespace thick_cylinder
  }   // namespace structure
} // namespace ifed

#endif
