// ifed-heart: the parameters of the fluid (subsection Fluid of a scene).
#ifndef ifed_fluid_fluid_parameters_h
#define ifed_fluid_fluid_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <ifed/fluid/flow_meter.h>

#include <array>
#include <string>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    enum class Convection
    {
      none,
      centred,
      upwind,
      cui
    };

    /** An open (traction) region on a side of the box. */
    struct OpenRegion
    {
      std::string  name;
      unsigned int side = 0; // 2 d + (upper ? 1 : 0)
      enum Shape
      {
        whole,
        disc,
        rectangle,
        polygon
      } shape = whole;
      std::array<double, 3> centre{
        {0, 0, 0}};                     // disc, rectangle: centre on the side
      double                radius = 0; // disc
      std::array<double, 3> half_width{{0, 0, 0}}; // rectangle: half widths
      std::vector<std::array<double, 2>>
                  vertices; // polygon (3D): in the two tangential coordinates
      bool        backflow_stabilization = false;
      std::string pressure_expression    = "0";

      bool
      contains(const std::array<double, 3> &x, unsigned int dim) const;
    };

    /** A three-element Windkessel on an open region (SI: Pa s/m^3, m^3/Pa, Pa).
     */
    struct WindkesselSpec
    {
      std::string region;
      double      R_c = 0, R_p = 0, C = 0, p0 = 0;
    };

    /** A pressure-driven source (SI: m, Pa s/m^3, Pa s^2/m^3, Pa, m^3/s). */
    struct PressureSourceSpec
    {
      std::string           name;
      std::array<double, 3> centre{{0, 0, 0}};
      double                radius = 0, R = 0, L = 0, p_source = 0, Q0 = 0;
    };

    /** Fluid/Refinement: a box of the grid refined by an integer ratio (a
     * nested grid). */
    struct RefinementSpec
    {
      unsigned int          ratio = 1; ///< 1: no refinement
      std::array<double, 3> lower{{0, 0, 0}},
        upper{{0, 0, 0}}; ///< the box (m), on faces of the coarse grid
    };

    struct FluidParameters
    {
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      /** @p scene_directory: the folder relative file names refer to. */
      void
      parse_parameters(dealii::ParameterHandler &prm,
                       const std::string        &scene_directory = ".");

      unsigned int          dim = 2;
      std::array<double, 3> lower{{0, 0, 0}}, upper{{1, 1, 1}};
      std::array<int, 3>    cells{{1, 1, 1}};
      double                h       = 1;
      double                density = 1, viscosity = 0.01;
      std::string           constants;
      std::string           initial_velocity, body_force, source;
      Convection            convection = Convection::cui;
      std::string           convection_name;
      int                   ghost = 4;

      // time
      bool   cfl_control = false;
      double time_step = 0.01, cfl = 0.5, max_cfl = 1.0, end_time = 1.0,
             min_time_step   = 1e-8;
      unsigned int max_steps = 0;

      // boundary: per side 2 d + upper
      std::array<std::string, 6> side_type; // wall, periodic, open
      std::array<std::string, 6>
        side_velocity; // wall velocity expressions ("a; b; c")
      std::vector<OpenRegion>     regions;
      std::vector<WindkesselSpec> windkessels;
      std::string windkessel_coupling = "implicit"; ///< or "explicit"
      std::vector<PressureSourceSpec> pressure_sources;
      std::array<bool, 3>             periodic{{false, false, false}};
      double                          backflow_width = 2; // cells

      // solver
      double       tolerance      = 1e-11;
      unsigned int max_iterations = 100, restart = 20;
      unsigned int helmholtz_cycles = 1, poisson_cycles = 1;
      unsigned int smoothing         = 2;
      unsigned int gather_cells      = 8192;
      bool         overlap_exchange  = true;
      bool         extrapolate_guess = true;
      // V-cycles in float (Solver/Multigrid precision)
      bool single_precision_helmholtz = true, single_precision_poisson = false;

      // output
      unsigned int vtu_interval    = 0; // steps; 0: first and last only
      bool         write_vtu       = true;
      bool         hdf5_output     = false;
      unsigned int series_interval = 1;
      bool         progress_line =
        true; ///< Output/Progress = auto (only on a terminal)
      std::vector<std::array<double, 3>> probes;
      std::vector<std::string>   probe_names; ///< "probe<q>" or the name given
      std::vector<FlowMeterSpec> flow_meters;
      std::vector<std::string>   flux_regions;
      bool                       centreline_profiles = false;
      std::string                reference_profiles, reference_column;
      std::string                exact_velocity, exact_pressure;
      RefinementSpec             refinement;
      std::string                output_directory = "output";

    private:
      /** The entries directly in Fluid (the caller has entered it). */
      static void
      declare_fluid_entries(dealii::ParameterHandler &prm);
      static void
      declare_time_parameters(dealii::ParameterHandler &prm);
      static void
      declare_boundary_parameters(dealii::ParameterHandler &prm);
      static void
      declare_solver_parameters(dealii::ParameterHandler &prm);
      static void
      declare_output_parameters(dealii::ParameterHandler &prm);
      static void
      declare_refinement_parameters(dealii::ParameterHandler &prm);
      static void
      declare_exact_solution_parameters(dealii::ParameterHandler &prm);

      /** The entries directly in Fluid (the caller has entered it). */
      void
      parse_fluid_entries(dealii::ParameterHandler &prm);
      void
      parse_time_parameters(dealii::ParameterHandler &prm);
      void
      parse_boundary_parameters(dealii::ParameterHandler &prm);
      /** Side types and velocities, open sides' regions, periodicity. */
      void
      parse_sides(dealii::ParameterHandler &prm);
      /** One entry of Open regions; rejects a name used before. */
      OpenRegion
      parse_open_region(const std::string &entry) const;
      /** Reads the disc, rectangle or polygon of @p r. */
      void
      parse_open_region_shape(const std::string &shape, OpenRegion &r) const;
      /** Puts @p r on its face and checks that it lies inside the face. */
      void
      place_open_region(OpenRegion &r) const;
      void
      parse_open_region_pressures(const std::string &text);
      void
      parse_windkessels(const std::string &text);
      void
      parse_solver_parameters(dealii::ParameterHandler &prm);
      void
      parse_output_parameters(dealii::ParameterHandler &prm,
                              const std::string        &scene_directory);
      void
      parse_probes(const std::string &text);
      void
      parse_flow_meters(const std::string &text);
      void
      parse_flux_regions(const std::string &text);
      /** Centreline profiles and the Reference profiles to compare with. */
      void
      parse_profiles(dealii::ParameterHandler &prm,
                     const std::string        &scene_directory);
      /** Fluid/Pressure sources (after Time: L may be in time steps). */
      void
      parse_pressure_sources(const std::string &text);
      void
      parse_refinement_parameters(dealii::ParameterHandler &prm);
      void
      parse_exact_solution_parameters(dealii::ParameterHandler &prm);
    };
  } // namespace fluid
} // namespace ifed

#endif
