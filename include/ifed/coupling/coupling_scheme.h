// ifed-heart: the time scheme of the coupling, apart from the method.
#ifndef ifed_coupling_coupling_scheme_h
#define ifed_coupling_coupling_scheme_h

#include <ifed/coupling/immersed_part.h>
#include <ifed/fluid/nested_grids.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ifed
{
  namespace coupling
  {
    /**
     * A time scheme of the immersed coupling: it advances every part and the
     * fluid by one step, composing the parts' operations (predict, forces,
     * spread, correct). The scene owns the parts and the fluid and calls
     * check_time_step() before any work.
     */
    template <int dim>
    class CouplingScheme
    {
    public:
      using Parts = std::vector<std::unique_ptr<ImmersedPart<dim>>>;

      virtual ~CouplingScheme() = default;

      /** Refuse @p dt (an InputError naming the parameters) when a part
       * cannot take it. */
      virtual void
      check_time_step(const double dt, const Parts &parts) const = 0;
      /** The largest time step the scheme proposes for these parts (s). */
      virtual double
      largest_stable_time_step(const Parts &parts) const = 0;
      /** One step of every part and of the fluid, dt = the fluid's next. */
      virtual void
      advance(Parts &parts, fluid::NestedGrids<dim> &levels) = 0;

      /** The largest |sum_x f h^dim - sum_parts sum_i b_i| / sum_parts
       * sum_i |b_i| over the steps so far. */
      double
      max_spread_error() const
      {
        return spread_error_max;
      }
      void
      set_max_spread_error(const double e)
      {
        spread_error_max = e;
      }
      /** Wall seconds of the fluid's steps on this rank. */
      double
      fluid_seconds() const
      {
        return fluid_wall_seconds;
      }

    protected:
      /** Compare the force spread on the grid @p f with the parts' loads. */
      void
      record_spread_error(const std::array<std::vector<double>, 3> &f,
                          const Parts                              &parts,
                          const fluid::NavierStokes<dim>           &fluid);

      double spread_error_max   = 0;
      double fluid_wall_seconds = 0;
    };

    /**
     * The explicit midpoint rule of IBAMR's IBExplicitHierarchyIntegrator
     * (the paper's scheme), with u the displacement, U the structure
     * velocity and v the fluid velocity, for every part:
     *   1. u* = u^n + dt/2 U^n (chi^{n+1/2} = X + u*);
     *   2. b = forces at chi^{n+1/2}, t^{n+1/2};
     *   3. f = sum over the parts of S[chi^{n+1/2}] b: the fluid's body force,
     *      every part spreading into one widened box whose ghost bands are
     *      summed into their owners once;
     *   4. the fluid step: v^{n+1}, p^{n+1/2};
     *   5. U^{n+1/2} = J[chi^{n+1/2}] (v^n + v^{n+1})/2,
     *      u^{n+1} = u^n + dt U^{n+1/2};
     *   6. U^{n+1} = J[chi^{n+1}] v^{n+1} for the next predictor and the
     *      outputs.
     * Stable below each part's volumetric estimate C h sqrt(rho / Beta).
     */
    template <int dim>
    class ExplicitMidpoint : public CouplingScheme<dim>
    {
    public:
      using typename CouplingScheme<dim>::Parts;

      void
      check_time_step(const double dt, const Parts &parts) const override;
      double
      largest_stable_time_step(const Parts &parts) const override;
      void
      advance(Parts &parts, fluid::NestedGrids<dim> &levels) override;

    private:
      /** Step 4; the fluid's InputError stops the run with the parts'
       * diagnoses. */
      void
      advance_fluid(const double             dt,
                    const Parts             &parts,
                    fluid::NestedGrids<dim> &levels);

      std::array<std::vector<double>, 3> mean_velocity;
      /** The parts' spread forces on the widened box, before their one
       * accumulation into the fluid's body force. */
      std::array<std::vector<double>, 3> wide_force;
    };
  } // namespace coupling
} // namespace ifed

#endif
