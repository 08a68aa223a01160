// ifed-heart: a structure denser than the fluid, by a massive copy on springs
// (the penalty immersed boundary method of Kim & Peskin, Phys. Fluids 2007).
#ifndef ifed_coupling_excess_mass_h
#define ifed_coupling_excess_mass_h

#include <deal.II/lac/trilinos_vector.h>

#include <ifed/structure/part.h>

#include <iosfwd>
#include <map>

namespace ifed
{
  namespace coupling
  {
    /**
     * The IFED structure moves with the fluid and carries the fluid's
     * density. The excess density rho_s - rho_f of the denser materials sits
     * on a massive copy Y of the structure's DoFs, held to the structure's
     * positions x by springs of angular frequency omega:
     *   M_i dV_i/dt = -M_i omega^2 (Y_i - x_i),  dY_i/dt = V_i,
     * and the spring force M_i omega^2 (Y_i - x_i) is added to the nodal load
     * that the coupling spreads onto the fluid, so the fluid carries the excess
     * inertia, and the total momentum (fluid + copy) is conserved exactly.
     * M_i is the excess mass of DoF i by diagonal scaling of the consistent
     * mass matrix (positive for P1 and P2). Integrated by drift-kick-drift
     * (position Verlet) at the coupling's midpoint: stable for omega dt < 2.
     */
    template <int dim>
    class ExcessMass
    {
    public:
      /**
       * @p densities: kg/m^3 per material id (others: the fluid's); the
       * copy starts at the displacement @p u and velocity @p U.
       */
      ExcessMass(const structure::Part<dim>                  &part,
                 const std::map<unsigned int, double>        &densities,
                 double                                       fluid_density,
                 double                                       frequency,
                 const dealii::TrilinosWrappers::MPI::Vector &u,
                 const dealii::TrilinosWrappers::MPI::Vector &U);

      /**
       * One step of length @p dt with the structure at the midpoint
       * displacement @p u_half: adds the springs' force to @p load (owned)
       * and advances the copy from t^n to t^{n+1}.
       */
      void
      step(const dealii::TrilinosWrappers::MPI::Vector &u_half,
           double                                       dt,
           dealii::TrilinosWrappers::MPI::Vector       &load);

      /** 1/2 sum_i M_i V_i^2 (J; J/m in 2D). Collective. */
      double
      kinetic_energy() const;
      /** The total excess mass (kg; kg/m in 2D). Collective. */
      double
      total_mass() const;
      /** The largest |Y_i - x_i| over the steps so far (m). Collective. */
      double
      max_lag() const;

      void
      save_state(std::ostream &out) const;
      void
      load_state(std::istream &in);

    private:
      dealii::TrilinosWrappers::MPI::Vector mass; ///< M_i (owned)
      dealii::TrilinosWrappers::MPI::Vector
        displacement; ///< Y_i - X_i at t^n (owned)
      dealii::TrilinosWrappers::MPI::Vector velocity; ///< V_i at t^n (owned)
      const double                          omega2;
      double                                lag = 0;
    };
  } // namespace coupling
} // namespace ifed

#endif
