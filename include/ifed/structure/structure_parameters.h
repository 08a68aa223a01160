// ifed-heart: the parameters of the structure component (subsection Structure).
#ifndef ifed_structure_structure_parameters_h
#define ifed_structure_structure_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <ifed/structure/material.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace ifed
{
  namespace structure
  {
    using namespace dealii;

    struct Probe
    {
      std::string name;
      Point<3>    position; ///< reference position, m
    };

    /** Everything the quasi-static structure solver needs, in SI units. */
    struct StructureParameters
    {
      // Mesh
      std::string mesh_source = "beam"; ///< beam|lv_ellipsoid|file
      std::string mesh_file;            ///< resolved path (.msh or .geo)
      std::string
        reference_gradient; ///< G = dX_mesh/dX_ref expressions; empty: identity
      double                gmsh_mesh_size = 2.0; ///< in mesh length units
      std::array<double, 3> beam_size{{10, 1, 1}};
      std::array<unsigned int, 3> beam_subdivisions{{10, 1, 1}};
      std::array<double, 3>       beam_origin{
        {0, 0, 0}}; ///< lower corner, in mesh units
      /** (material id, expression of x, y[, z] in mesh units): cells whose
       * centre makes it nonzero get the id. */
      std::vector<std::pair<unsigned int, std::string>> material_regions;
      std::array<double, 2>                             annulus_radii{{1, 2}};
      std::array<unsigned int, 2> annulus_subdivisions{{4, 8}};
      std::string                 ring_layers =
        "aligned"; ///< ring: aligned | staggered circles of vertices
      std::array<double, 3> annulus_centre{{0, 0, 0}}; ///< in mesh units
      unsigned int          shell_cells        = 6;
      unsigned int          global_refinements = 0;
      unsigned int          layered_refinements =
        1; ///< lv_layered: 2^r hexahedral layers through the wall
      double      length_unit      = 1e-3; ///< metres per mesh unit
      std::string length_unit_name = "mm";

      // Discretisation
      unsigned int degree            = 1;
      unsigned int quadrature_points = 0; ///< QGaussSimplex order, 0: degree+1
      bool         curved_geometry   = true; ///< P2: project boundary nodes
      bool mean_dilatation = false; ///< U(J) of the element's volume ratio
      bool mixed_pressure  = false; ///< Taylor-Hood P2-P1 with a pressure field

      // Materials, by material id
      std::map<unsigned int, MaterialParameters> materials;

      // Fibres
      std::string fibre_rule =
        "constant"; ///< constant|land_ellipsoid|laplace_transmural|file
      Tensor<1, 3> fibre_direction;
      Tensor<1, 3> sheet_direction;
      double       helix_endo = 90; ///< degrees
      double       helix_epi  = -90;
      unsigned int endo_id    = 1;
      unsigned int epi_id     = 2;
      Tensor<1, 3> long_axis;
      std::string  fibre_file; ///< write the per-cell frames here if not empty
      std::string
        fibre_input_file; ///< resolved path of the frames to read (Rule = file)

      // Boundary conditions
      std::map<unsigned int, std::array<bool, 3>> dirichlet;
      std::map<unsigned int, double>              pressure; ///< Pa at load 1
      std::map<unsigned int, double>              springs;  ///< Pa/m
      std::map<unsigned int, double> tethers; ///< per material id, Pa/m^2
      std::map<unsigned int, double>
        body_damping; ///< per material id, Pa s/m^2
      /** Volume control: the cavity volume at load 1, or at each load level
       * (ratios or m^3); empty: pressure control. */
      std::vector<double> cavity_volumes;
      bool                cavity_volume_is_ratio = true;
      double      pressure_unit = 1e3; ///< Pa per unit of the pressure values
      std::string pressure_unit_name = "kPa";

      // Active contraction
      double active_tension     = 0;  ///< Pa at load 1
      double active_strain_time = -1; ///< s; < 0: no active strain

      // Nonlinear solver
      std::vector<double> load_levels{1.0};
      unsigned int        initial_load_steps     = 10;
      double              minimum_load_step      = 1e-4;
      unsigned int        max_newton             = 25;
      double              residual_tolerance     = 1e-9;
      double              displacement_tolerance = 1e-10;
      bool                line_search            = true;
      std::string         linear_solver          = "amg"; ///< amg|direct
      double              linear_tolerance       = 1e-8;
      unsigned int        max_linear             = 2000;
      bool                verbose                = false;

      // Measurements
      std::vector<Probe> probes;
      int                cavity_id      = -1;
      double             cavity_base    = 0; ///< z of the base plane, m
      bool               klotz          = false;
      bool               thick_cylinder = false;
      bool               thick_sphere   = false;

      // Output
      bool        write_vtu = true;
      std::string output_directory;

      unsigned int file_dimension = 3; ///< of a Source = file mesh

      /** 2 for the plane-strain mesh sources (rectangle, annulus, ring, disk,
       * polar_disk, turek_hron), else 3. */
      unsigned int
      dimension() const
      {
        if (mesh_source == "file")
          return file_dimension;
        return (mesh_source == "rectangle" || mesh_source == "annulus" ||
                mesh_source == "ring" || mesh_source == "disk" ||
                mesh_source == "polar_disk" || mesh_source == "turek_hron")
                 ? 2
                 : 3;
      }

      /** What the declaration depends on, read in a first pass: the
       * material ids, and the parts of a scene of several immersed parts
       * (Structure/Parts) with the material ids of each. */
      struct Layout
      {
        std::vector<unsigned int>              material_ids{0};
        std::vector<std::string>               parts;
        std::vector<std::vector<unsigned int>> part_material_ids;
      };

      /** Declare subsection "Structure": with no parts its content for the
       * material ids, else the entry Parts and one subsection per part
       * holding that content. */
      static void
      declare_parameters(ParameterHandler &prm, const Layout &layout);
      /** Declare the content of subsection "Structure" in the current
       * subsection. */
      static void
      declare_content(ParameterHandler                &prm,
                      const std::vector<unsigned int> &material_ids);

      /**
       * Read subsection "Structure". Relative file names are resolved
       * against @p input_directory (the .prm file's folder).
       */
      void
      parse_parameters(ParameterHandler  &prm,
                       const std::string &input_directory);

      /** Read Structure/<@p part>, the content of one part of several. */
      void
      parse_part_parameters(ParameterHandler  &prm,
                            const std::string &part,
                            const std::string &input_directory);

      /** The "Material ids" entry (of Structure/<@p part> if given), read
       * before the full declaration. */
      static std::vector<unsigned int>
      material_ids_from(ParameterHandler &prm, const std::string &part = "");
      /** The names of Structure/Parts, checked (empty: one structure). */
      static std::vector<std::string>
      part_names_from(ParameterHandler &prm);

    private:
      /** The content of subsection Structure, in the current subsection. */
      void
      parse_content(ParameterHandler &prm, const std::string &input_directory);
      static void
      declare_mesh_parameters(ParameterHandler &prm);

      static void
      declare_mesh_source_parameters(ParameterHandler &prm);

      /** Mesh: the entries from Annulus centre to Mesh size (annulus, ring,
       * lv_layered, gmsh file). */
      static void
      declare_annulus_and_file_parameters(ParameterHandler &prm);

      /** Mesh: the entries from Beam size to Length unit. */
      static void
      declare_beam_and_reference_parameters(ParameterHandler &prm);

      /** The entries of Structure itself, from Element degree to Curved
       * geometry. */
      static void
      declare_discretisation_parameters(ParameterHandler &prm);

      /** Materials and one subsection Material <id> per id. */
      static void
      declare_material_parameters(
        ParameterHandler                &prm,
        const std::vector<unsigned int> &material_ids);

      static void
      declare_fibre_parameters(ParameterHandler &prm);

      static void
      declare_boundary_condition_parameters(ParameterHandler &prm);

      static void
      declare_active_contraction_parameters(ParameterHandler &prm);

      static void
      declare_nonlinear_solver_parameters(ParameterHandler &prm);

      static void
      declare_measurement_parameters(ParameterHandler &prm);

      void
      parse_mesh_parameters(ParameterHandler  &prm,
                            const std::string &input_directory);

      /** The built-in .geo file of lv_ellipsoid and turek_hron, the length
       * unit they need, and a readable mesh file where one is needed. */
      void
      complete_and_check_mesh_file();

      void
      parse_discretisation_parameters(ParameterHandler &prm);

      void
      parse_material_parameters(ParameterHandler &prm);

      void
      parse_fibre_parameters(ParameterHandler  &prm,
                             const std::string &input_directory);

      void
      parse_boundary_condition_parameters(ParameterHandler &prm);

      void
      parse_active_contraction_parameters(ParameterHandler &prm);

      void
      parse_nonlinear_solver_parameters(ParameterHandler &prm);

      void
      parse_measurement_parameters(ParameterHandler &prm);
    };
  } // namespace structure
} // namespace ifed

#endif
