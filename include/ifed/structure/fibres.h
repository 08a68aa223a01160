// ifed-heart: fibre frames at the quadrature points of the structure.
#ifndef ifed_structure_fibres_h
#define ifed_structure_fibres_h

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>

#include <ifed/structure/material.h>
#include <ifed/structure/structure_parameters.h>

#include <vector>

namespace ifed
{
  namespace structure
  {
    /**
     * Orthonormal frames (f, s, n) per locally owned cell and quadrature
     * point, from one of the rules of StructureParameters::fibre_rule.
     */
    class FibreField
    {
    public:
      void
      compute(const StructureParameters &parameters,
              const DoFHandler<3>       &dof_handler,
              const Mapping<3>          &mapping,
              const Quadrature<3>       &quadrature,
              const MPI_Comm             comm);

      const std::vector<FibreFrame> &
      at(const unsigned int active_cell_index) const
      {
        return frames[active_cell_index];
      }

      /** Largest |f.f-1|, |f.s|, ... over all points and ranks. */
      double
      orthonormality_error(const MPI_Comm comm) const;

      /** Range of the transmural Laplace field (laplace_transmural only). */
      double phi_min = 0, phi_max = 0;

      /**
       * laplace_transmural on the lv_ellipsoid mesh: the mean angle (degrees)
       * between its fibres and those of Land's analytic rule with the same
       * helix angles, over all quadrature points; -1 otherwise.
       */
      double land_rule_angle_mean = -1;

      /**
       * Write the cell-averaged frames as CSV (cell centre x, y, z in m,
       * f, s, n), rank 0 gathers.
       */
      void
      write_csv(const std::string   &path,
                const DoFHandler<3> &dof_handler,
                const MPI_Comm       comm) const;

    private:
      std::vector<std::vector<FibreFrame>> frames;
    };

    /**
     * The analytic Land et al. 2015 problem-3 fibre at reference point @p x
     * (metres) on their ellipsoid: f = sin(a) e_u + cos(a) e_v with
     * a = a_endo + (a_epi - a_endo) t and t the ellipsoidal transmural
     * coordinate of (rho/(7+3t))^2 + (z/(17+3t))^2 = 1 (lengths in mm).
     */
    FibreFrame
    land_ellipsoid_frame(const Point<3> &x,
                         const double    helix_endo_degrees,
                         const double    helix_epi_degrees);
  } // namespace structure
} // namespace ifed

#endif
