// ifed-heart: the idealized left ventricle of Land et al. 2015 (Proc. R.
// Soc. A 471: 20150641), the one definition of its geometry.
#ifndef ifed_structure_land_ellipsoid_h
#define ifed_structure_land_ellipsoid_h

#include <deal.II/base/point.h>

#include <ifed/base/units.h>

#include <cmath>

namespace ifed
{
  namespace structure
  {
    /**
     * The truncated ellipsoidal shell of Land et al. 2015: at the transmural
     * coordinate t in [0, 1] (0: endocardium, 1: epicardium) the surface
     * (rho / r_s(t))^2 + (z / r_l(t))^2 = 1 with r_s = 7 + 3 t and
     * r_l = 17 + 3 t in mm, cut by the base plane z = 5 mm.
     */
    namespace land_ellipsoid
    {
      /** Short (equatorial) semi-axis r_s(t), mm. */
      inline double
      short_axis_mm(const double t)
      {
        return 7.0 + 3.0 * t;
      }
      /** Long semi-axis r_l(t), mm. */
      inline double
      long_axis_mm(const double t)
      {
        return 17.0 + 3.0 * t;
      }
      /** z of the base plane, mm. */
      constexpr double base_z_mm = 5.0;

      /**
       * @p X (m) moved onto the surface t along its ray from the origin; a
       * point on the base plane z = @p base_z (m) stays in that plane.
       */
      inline dealii::Point<3>
      project(dealii::Point<3> X, const double t, const double base_z)
      {
        const double a    = short_axis_mm(t) * units::mm;
        const double c    = long_axis_mm(t) * units::mm;
        const double rho2 = X[0] * X[0] + X[1] * X[1];
        if (std::abs(X[2] - base_z) < 1e-9 * c)
          {
            const double s =
              a * std::sqrt(1 - X[2] * X[2] / (c * c)) / std::sqrt(rho2);
            X[0] *= s;
            X[1] *= s;
          }
        else
          X *= 1.0 / std::sqrt(rho2 / (a * a) + X[2] * X[2] / (c * c));
        return X;
      }
    } // namespace land_ellipsoid
  }   // namespace structure
} // namespace ifed

#endif
