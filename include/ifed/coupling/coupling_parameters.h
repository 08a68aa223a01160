#ifndef ifed_coupling_coupling_parameters_h
#define ifed_coupling_coupling_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace ifed
{
  namespace coupling
  {
    /** Subsection Coupling. */
    struct CouplingParameters
    {
      std::string kernel      = "BSPLINE_3";
      std::string interaction = "nodal";
      double      point_density =
        2; ///< elemental: points per fluid cell along an element
      bool points_by_spacing = false; ///< elemental: the rule by point count,
                                      ///< not degree (Interaction points)
      bool consistent_mass =
        true; ///< elemental: consistent (CG) or lumped mass solves
      bool split_forces =
        false; ///< elemental: the boundary traction spread from the boundary
      std::string
        initial_displacement; ///< dim expressions in X, Y, Z (m); empty: none
      unsigned int series_interval = 1;
      double stability_constant    = 1.25; ///< C of dt <= C h sqrt(rho / beta)
      int    enclosed_boundary_id =
        -1; ///< the area/volume inside this boundary is recorded
      std::array<bool, 6> wall_contact{
        {false, false, false, false, false, false}}; ///< per side 2 d + upper
      double average_from =
        -1; ///< the net force is averaged from this time on (< 0: not)
      std::map<unsigned int, double>
        structure_density; ///< kg/m^3 per material id (others: the fluid's)
      double excess_mass_frequency =
        0; ///< Hz, of the springs that hold the excess mass

      /** Subsection Coupling; with @p parts (Structure/Parts) the part's
       * entries in each Structure/<part>/Coupling and only the scheme's
       * (Series interval, Stability constant, Averages from) in Coupling. */
      static void
      declare_parameters(dealii::ParameterHandler       &prm,
                         const std::vector<std::string> &parts = {});
      /** The one structure's coupling, from subsection Coupling. */
      void
      parse_parameters(dealii::ParameterHandler &prm);
      /** The coupling of part @p part: the scheme's entries of Coupling, the
       * part's of Structure/<part>/Coupling. */
      void
      parse_part_parameters(dealii::ParameterHandler &prm,
                            const std::string        &part);

    private:
      /** Kernel to Split forces: how forces are spread and velocities
       * interpolated. */
      static void
      declare_interaction_parameters(dealii::ParameterHandler &prm);

      /** Initial displacement, Wall contact, Structure density, Excess mass
       * frequency, Enclosed boundary id: the part's initial state, density,
       * walls and recorded enclosure. */
      static void
      declare_part_state_parameters(dealii::ParameterHandler &prm);
      /** Series interval, Stability constant, Averages from: the time-step
       * bound and the recording, common to every part. */
      static void
      declare_scheme_parameters(dealii::ParameterHandler &prm);
      void
      parse_scheme_parameters(dealii::ParameterHandler &prm);
      /** The part's entries, in the current subsection. */
      void
      parse_part_entries(dealii::ParameterHandler &prm);
    };
  } // namespace coupling
} // namespace ifed

#endif
