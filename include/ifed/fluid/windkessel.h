// ifed-heart: the three-element Windkessel of an outlet.
#ifndef ifed_fluid_windkessel_h
#define ifed_fluid_windkessel_h

#include <string>

namespace ifed
{
  namespace fluid
  {
    /**
     * A three-element Windkessel (paper, "Blood and circulation"; its
     * equation as printed has a misprint, the model is C dp/dt + p/R_p = Q):
     * the outflow Q through an open region charges the compliance C, which
     * drains through the peripheral resistance R_p, and the region's
     * pressure is p + R_c Q with the characteristic resistance R_c. SI
     * units: R in Pa s/m^3, C in m^3/Pa, p in Pa, Q in m^3/s.
     */
    class Windkessel
    {
    public:
      Windkessel(const std::string &region,
                 double             R_c,
                 double             R_p,
                 double             C,
                 double             p0);

      /**
       * Advance p over @p dt with Q varying linearly from @p Q_old to
       * @p Q_new over the step: the exact solution for such a Q,
       *   p(dt) = R_p Q_new + (p - R_p Q_old) a + R_p (Q_new - Q_old) (a - 1)
       * tau / dt, a = exp(-dt / tau), tau = R_p C (no stability limit on dt;
       * second order in dt for a smooth Q).
       */
      void
      advance(double dt, double Q_old, double Q_new);

      /**
       * How the region's pressure at the end of advance(dt, Q_old, Q_new)
       * changes with Q_new: R_c + R_p (1 + (a - 1) tau / dt). The implicit
       * coupling solves for the outflow with it.
       */
      double
      boundary_pressure_slope(double dt) const;

      /** The compliance pressure p (Pa). */
      double
      pressure() const
      {
        return p;
      }

      /** Restore the compliance pressure of a checkpoint (Pa). */
      void
      set_pressure(const double p_restored)
      {
        p = p_restored;
      }

      /** The pressure of the region when the outflow is @p Q: p + R_c Q (Pa).
       */
      double
      boundary_pressure(double Q) const
      {
        return p + R_c * Q;
      }

      const std::string &
      region() const
      {
        return region_name;
      }

    private:
      std::string region_name;
      double      R_c, R_p, C, p;
    };
  } // namespace fluid
} // namespace ifed

#endif
