// ifed-heart: pressure-driven fluid sources (the venous return of the paper).
#ifndef ifed_fluid_pressure_source_h
#define ifed_fluid_pressure_source_h

#include <array>
#include <string>

namespace ifed
{
  namespace fluid
  {
    /**
     * A source of flow Q into the fluid driven by a pressure difference,
     *   L dQ/dt + R Q = p_source - p_sampled
     * (paper, "Blood and circulation": the pulmonary and caval veins into
     * the atria), p_sampled the fluid pressure averaged over the source's
     * ball with its weight. The flow enters as the divergence q(x) = Q psi(x)
     * with psi(x) = prod_d (1 + cos(pi (x_d - X_d)/eps)) / (2 eps) for
     * |x_d - X_d| < eps, normalised on the grid so that sum q h^dim = Q.
     * SI units: R in Pa s/m^3, L in Pa s^2/m^3, p in Pa, Q in m^3/s.
     */
    class PressureSource
    {
    public:
      PressureSource(const std::string           &name,
                     const std::array<double, 3> &centre,
                     double                       radius,
                     double                       R,
                     double                       L,
                     double                       p_source,
                     double                       Q0);

      /**
       * Q at the end of a step of @p dt from the pressure @p p_sampled by
       * backward Euler, (L/dt + R) Q_new = L/dt Q + p_source - p_sampled
       * (first order in dt, stable for any dt).
       */
      void
      advance(double dt, double p_sampled);

      double
      flow() const
      {
        return Q;
      }
      /** Restore the flow of a checkpoint (m^3/s). */
      void
      set_flow(const double Q_restored)
      {
        Q = Q_restored;
      }
      /** The unnormalised weight psi at @p x (1/m^dim). */
      double
      weight(const std::array<double, 3> &x, unsigned int dim) const;

      const std::string &
      name() const
      {
        return source_name;
      }
      const std::array<double, 3> &
      centre() const
      {
        return X;
      }
      double
      radius() const
      {
        return eps;
      }

    private:
      std::string           source_name;
      std::array<double, 3> X;
      double                eps, R, L, p_source, Q;
    };
  } // namespace fluid
} // namespace ifed

#endif
