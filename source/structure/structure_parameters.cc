// ifed-heart: declaration and parsing of subsection Structure.
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/structure/structure_parameters.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "parameter_helpers.h"

namespace ifed
{
  namespace structure
  {
    using namespace internal;

    namespace
    {
      Tensor<1, 3>
      to_vector(const std::string &s, const std::string &where)
      {
        const auto parts = Utilities::split_string_list(s, ',');
        require(parts.size() == 3,
                where + ": <" + s + "> must have three components x, y, z");
        Tensor<1, 3> v;
        for (unsigned int d = 0; d < 3; ++d)
          v[d] = to_double(trim(parts[d]), where);
        return v;
      }
    } // namespace

    namespace
    {
      /** Material ids, read inside subsection Structure. */
      std::vector<unsigned int>
      material_ids_from_current(ParameterHandler &prm)
      {
        prm.enter_subsection("Materials");
        const std::string s = prm.get("Material ids");
        prm.leave_subsection();
        std::vector<unsigned int> ids;
        for (const auto &item : Utilities::split_string_list(s, ','))
          ids.push_back(to_id(item, "Structure/Materials/Material ids"));
        require(!ids.empty(), "Structure/Materials/Material ids is empty");
        return ids;
      }
    } // namespace

    std::vector<unsigned int>
    StructureParameters::material_ids_from(ParameterHandler  &prm,
                                           const std::string &part)
    {
      prm.enter_subsection("Structure");
      if (!part.empty())
        prm.enter_subsection(part);
      const auto ids = material_ids_from_current(prm);
      if (!part.empty())
        prm.leave_subsection();
      prm.leave_subsection();
      return ids;
    }

    std::vector<std::string>
    StructureParameters::part_names_from(ParameterHandler &prm)
    {
      prm.enter_subsection("Structure");
      const auto names = Utilities::split_string_list(prm.get("Parts"), ',');
      prm.leave_subsection();
      for (std::size_t k = 0; k < names.size(); ++k)
        {
          const std::string &n = names[k];
          const bool word = !n.empty() && std::isalpha((unsigned char)n[0]) &&
                            std::all_of(n.begin(), n.end(), [](char c) {
                              return std::isalnum((unsigned char)c) || c == '_';
                            });
          require(word,
                  "Structure/Parts: <" + n +
                    "> is not a part name (a letter, then letters, digits "
                    "or _)");
          require(std::find(names.begin(), names.begin() + k, n) ==
                    names.begin() + k,
                  "Structure/Parts: the part name " + n + " is used twice");
          // its summary keys would be the fluid's (fluid_state_checksum)
          require(n != "fluid",
                  "Structure/Parts: a part cannot be called fluid (its "
                  "summary keys would be the fluid's)");
        }
      return names;
    }

    void
    StructureParameters::declare_parameters(ParameterHandler &prm,
                                            const Layout     &layout)
    {
      prm.enter_subsection("Structure");
      prm.declare_entry(
        "Parts",
        "",
        Patterns::Anything(),
        "Names of several immersed parts (e.g. 'myocardium, mitral, "
        "chordae'), each with a subsection of that name inside Structure "
        "holding what Structure holds for one part (Mesh, Materials, ...) "
        "and its own subsection Coupling (Kernel, Interaction, ...); their "
        "series, VTU files and summary keys carry the part's name. Empty: "
        "one structure, described by Structure itself.");
      if (layout.parts.empty())
        declare_content(prm, layout.material_ids);
      for (std::size_t k = 0; k < layout.parts.size(); ++k)
        {
          prm.enter_subsection(layout.parts[k]);
          declare_content(prm,
                          k < layout.part_material_ids.size()
                            ? layout.part_material_ids[k]
                            : std::vector<unsigned int>{0});
          prm.leave_subsection();
        }
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_content(
      ParameterHandler                &prm,
      const std::vector<unsigned int> &material_ids)
    {
      {
        declare_mesh_parameters(prm);
        declare_discretisation_parameters(prm);
        declare_material_parameters(prm, material_ids);
        declare_fibre_parameters(prm);
        declare_boundary_condition_parameters(prm);
        declare_active_contraction_parameters(prm);
        declare_nonlinear_solver_parameters(prm);
        declare_measurement_parameters(prm);

        prm.declare_entry("Write VTU",
                          "true",
                          Patterns::Bool(),
                          "Write the displacement at each load level as "
                          "VTU/PVTU with a PVD record.");
      }
    }

    void
    StructureParameters::declare_discretisation_parameters(
      ParameterHandler &prm)
    {
      prm.declare_entry("Element degree",
                        "1",
                        Patterns::Integer(1, 2),
                        "Polynomial degree of the displacement (P1 or P2 "
                        "FE_SimplexP).");
      prm.declare_entry("Quadrature order",
                        "0",
                        Patterns::Integer(0, 4),
                        "QGaussSimplex order 1..4 (the log prints the number "
                        "of points); 0: the element degree.");
      prm.declare_entry(
        "Volumetric formulation",
        "pointwise",
        Patterns::Selection("pointwise|mean dilatation|mixed"),
        "How U(J) = Beta (J ln J - J + 1) enters: pointwise, at every "
        "quadrature point; or mean dilatation, U of the element's "
        "volume ratio theta = (1/V_e) int J dV times V_e (the P2/P0 "
        "mixed method with the pressure condensed per element: the "
        "isochoric part stays pointwise, one volume constraint per "
        "tetrahedron instead of one per quadrature point, against "
        "volumetric locking at large Beta). The same for P1 (J is "
        "constant on a straight tet). Or mixed: Taylor-Hood P2-P1, an "
        "independent continuous pressure p with the energy "
        "int W_iso + p J - Beta (exp(p/Beta) - 1), which is U(J) "
        "again once p is eliminated (p = Beta ln J); inf-sup stable, "
        "second-order pressure, needs Element degree = 2; its "
        "linear systems are solved by MUMPS (Linear solver = direct) "
        "or by FGMRES with a block-triangular preconditioner (one AMG "
        "V-cycle on the displacement block, a weighted pressure mass "
        "matrix for the Schur complement; Linear solver = amg).");
      prm.declare_entry("Curved geometry",
                        "true",
                        Patterns::Bool(),
                        "P2 on lv_ellipsoid: move the mid-edge nodes of the "
                        "endo- and epicardium onto the exact ellipsoids "
                        "(isoparametric position field).");
    }

    void
    StructureParameters::declare_material_parameters(
      ParameterHandler                &prm,
      const std::vector<unsigned int> &material_ids)
    {
      prm.enter_subsection("Materials");
      prm.declare_entry("Material ids",
                        "0",
                        Patterns::Anything(),
                        "Comma-separated material ids of the mesh; each "
                        "needs a subsection 'Material <id>'.");
      prm.leave_subsection();
      for (const unsigned int id : material_ids)
        {
          prm.enter_subsection("Material " + std::to_string(id));
          Material::declare_parameters(prm);
          prm.leave_subsection();
        }
    }

    void
    StructureParameters::declare_fibre_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Fibres");
      prm.declare_entry(
        "Rule",
        "constant",
        Patterns::Selection("constant|land_ellipsoid|laplace_transmural|file"),
        "constant: <Fibre direction>, <Sheet direction>; land_ellipsoid: "
        "the analytic rule of Land 2015 problem 3 (f = sin a e_u + cos a "
        "e_v, a linear in the ellipsoidal transmural coordinate); "
        "laplace_transmural: a Laplace solve phi = 0 on the endocardium, 1 "
        "on the epicardium, helix angle linear in phi; file: per-cell "
        "frames read from <Input file> (the CSV that <Output file> writes), "
        "matched to the cells by their centres.");
      prm.declare_entry("Input file",
                        "",
                        Patterns::Anything(),
                        "CSV of per-cell frames (x_m,y_m,z_m,fx,fy,fz,sx,sy,sz,"
                        "nx,ny,nz; cell centres in m) for Rule = file, "
                        "relative to the parameter file's folder. Every cell "
                        "of the mesh needs a row whose centre matches its "
                        "centre to 1e-6 of the mesh size.");
      prm.declare_entry("Fibre direction",
                        "1, 0, 0",
                        Patterns::Anything(),
                        "Constant fibre direction (normalised).");
      prm.declare_entry("Sheet direction",
                        "0, 1, 0",
                        Patterns::Anything(),
                        "Constant sheet direction (orthogonalised).");
      prm.declare_entry("Helix angle endocardium",
                        "90",
                        Patterns::Double(-90, 90),
                        "Helix angle at the endocardium, degrees.");
      prm.declare_entry("Helix angle epicardium",
                        "-90",
                        Patterns::Double(-90, 90),
                        "Helix angle at the epicardium, degrees.");
      prm.declare_entry("Endocardium boundary id",
                        "1",
                        Patterns::Integer(0, 254),
                        "Boundary id of the endocardium.");
      prm.declare_entry("Epicardium boundary id",
                        "2",
                        Patterns::Integer(0, 254),
                        "Boundary id of the epicardium.");
      prm.declare_entry("Long axis",
                        "0, 0, 1",
                        Patterns::Anything(),
                        "Apex-to-base direction for laplace_transmural.");
      prm.declare_entry("Output file",
                        "",
                        Patterns::Anything(),
                        "Write the per-cell fibre frames (cell centre, f, s, "
                        "n) as CSV into the output directory under this name.");
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_boundary_condition_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Boundary conditions");
      prm.declare_entry("Dirichlet",
                        "",
                        Patterns::Anything(),
                        "Fixed displacement components per boundary id, e.g. "
                        "'1: xyz; 3: z'.");
      prm.declare_entry("Pressure",
                        "",
                        Patterns::Anything(),
                        "Follower pressure per boundary id at full load, in "
                        "<Pressure unit>, e.g. '1: 10'. It pushes against "
                        "the outward normal of the solid.");
      prm.declare_entry("Pressure unit",
                        "kPa",
                        Patterns::Selection("kPa|mmHg|Pa"),
                        "Unit of the Pressure values.");
      prm.declare_entry("Normal springs",
                        "",
                        Patterns::Anything(),
                        "Normal spring stiffness per boundary id, kPa/mm, "
                        "e.g. '2: 1.0' (the quasi-static pericardium).");
      prm.declare_entry("Tethers",
                        "",
                        Patterns::Anything(),
                        "Tether stiffness kappa per material id, kPa/<Length "
                        "unit>^2, e.g. '1: 1e3' or '1: 1e3; 2: 5e2': the "
                        "cells of that material are pulled to their "
                        "reference positions by the force "
                        "density kappa (X - x) (a held body: the blocks of "
                        "the elastic band, the cylinder "
                        "of Turek & Hron 2006).");
      prm.declare_entry(
        "Body damping",
        "",
        Patterns::Anything(),
        "Damping eta per material id, kPa s/<Length unit>^2, e.g. '0: 0.1' "
        "(several separated by ';'): the force "
        "density -eta U on the cells of that material (immersed scenes).");
      prm.declare_entry("Cavity volume",
                        "",
                        Patterns::Anything(),
                        "Volume control: the volume of the cavity "
                        "(Measurements/Cavity boundary id "
                        "and Cavity base z) at load 1, in <Cavity volume "
                        "unit>; at load factor s the "
                        "prescribed volume is V0 + s (V1 - V0), V0 the "
                        "unloaded one. Or a list, one "
                        "volume per load level (Nonlinear solver/Load "
                        "levels), linear in s between "
                        "them. The cavity pressure is then an unknown (a "
                        "Lagrange multiplier acting as a follower "
                        "pressure on the cavity surface), solved with the "
                        "displacement: the way past "
                        "a limit point of pressure loading. Empty: pressure "
                        "control (Pressure).");
      prm.declare_entry(
        "Cavity volume unit",
        "ratio",
        Patterns::Selection("ratio|mL"),
        "ratio: Cavity volume is V1 / V0; mL: V1 in millilitres.");
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_active_contraction_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Active contraction");
      prm.declare_entry("Active tension",
                        "0",
                        Patterns::Double(0),
                        "T_a of the active stress S_a = T_a f0 (x) f0 at full "
                        "load, kPa (Land 2015 problem 3).");
      prm.declare_entry("Active strain time",
                        "-1",
                        Patterns::Double(),
                        "If >= 0: materials with an Activation waveform "
                        "contract with the active strain gamma_f(t) of the "
                        "paper at this time (s), ramped with the load.");
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_nonlinear_solver_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Nonlinear solver");
      prm.declare_entry("Load levels",
                        "1",
                        Patterns::List(Patterns::Double(0, 1)),
                        "Increasing load factors in (0, 1] at which results "
                        "are recorded; the last must be 1.");
      prm.declare_entry("Initial load steps",
                        "10",
                        Patterns::Integer(1),
                        "The first load increment is 1/<this>; it grows "
                        "after easy steps and is halved when Newton fails.");
      prm.declare_entry("Minimum load step",
                        "1e-4",
                        Patterns::Double(0),
                        "The run stops with a message when the load "
                        "increment would fall below this.");
      prm.declare_entry("Maximum Newton iterations",
                        "25",
                        Patterns::Integer(1),
                        "Per load step.");
      prm.declare_entry("Residual tolerance",
                        "1e-9",
                        Patterns::Double(0),
                        "Newton stops when the residual norm falls below "
                        "this times the reference residual (that of the "
                        "full external load).");
      prm.declare_entry("Displacement tolerance",
                        "1e-10",
                        Patterns::Double(0),
                        "Newton also stops when a full step changes the "
                        "displacement by less than this times its norm "
                        "(the residual has a round-off floor when Beta is "
                        "large against the load).");
      prm.declare_entry("Line search",
                        "true",
                        Patterns::Bool(),
                        "Backtracking on the residual norm.");
      prm.declare_entry(
        "Linear solver",
        "amg",
        Patterns::Selection("amg|direct|direct distributed"),
        "amg: GMRES with Trilinos ML and the rigid-body "
        "near-null space; direct: MUMPS (through Amesos) on rank 0, the "
        "matrix gathered there, the same bits on any number of ranks; "
        "direct distributed: MUMPS on all ranks, faster on large meshes "
        "but its dynamic scheduling changes the round-off run to run.");
      prm.declare_entry("Linear tolerance",
                        "1e-8",
                        Patterns::Double(0),
                        "Relative tolerance of the Krylov solve.");
      prm.declare_entry("Maximum linear iterations",
                        "2000",
                        Patterns::Integer(1),
                        "Krylov iteration limit.");
      prm.declare_entry("Verbose",
                        "false",
                        Patterns::Bool(),
                        "Log every Newton iteration and line-search trial.");
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_measurement_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Measurements");
      prm.declare_entry("Probes",
                        "",
                        Patterns::Anything(),
                        "Named reference points whose deformed position is "
                        "reported, 'name: x, y, z; ...' in <Length unit>. "
                        "Summary keys <name>_x_mm, <name>_y_mm, <name>_z_mm.");
      prm.declare_entry("Cavity boundary id",
                        "-1",
                        Patterns::Integer(-1, 254),
                        "Boundary id of the surface enclosing a cavity "
                        "(endocardium) with the base plane; -1: none.");
      prm.declare_entry("Cavity base z",
                        "5",
                        Patterns::Double(),
                        "z of the plane that caps the cavity, <Length unit>.");
      prm.declare_entry("Klotz",
                        "false",
                        Patterns::Bool(),
                        "Compare the pressure-volume curve at the load "
                        "levels with Klotz et al. 2006 (needs the cavity and "
                        "a 30 mmHg level).");
      prm.declare_entry("Thick sphere",
                        "false",
                        Patterns::Bool(),
                        "Compare with the closed form of an incompressible "
                        "neo-Hookean thick sphere "
                        "(Source = shell_octant, material 0 neo_hookean, the "
                        "first probe on the inner "
                        "surface): under pressure control (Pressure on id 1) "
                        "the inner radius at every "
                        "level, summary keys thick_sphere_radius_error_max "
                        "(relative to the exact "
                        "radial displacement), thick_sphere_inner_radius_mm "
                        "and its _exact; under "
                        "volume control (Cavity volume, cavity id 1) the "
                        "cavity pressure against p(a) "
                        "at the measured inner radius, "
                        "thick_sphere_pressure_error_max (relative to "
                        "the limit pressure), and the largest pressure of "
                        "the levels refined by a "
                        "parabola through its neighbours, "
                        "thick_sphere_limit_pressure_kpa and "
                        "thick_sphere_limit_radius_mm with their _exact.");
      prm.declare_entry("Thick cylinder",
                        "false",
                        Patterns::Bool(),
                        "Compare the inner radius at every load level with "
                        "the closed form of an incompressible neo-Hookean "
                        "thick cylinder in plane strain (Source = annulus, "
                        "material 0 neo_hookean, Pressure on id 1; the first "
                        "probe on the inner surface). Summary keys "
                        "thick_cylinder_radius_error_max (relative to the "
                        "exact radial displacement), "
                        "thick_cylinder_inner_radius_mm and its _exact.");
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_parameters(ParameterHandler  &prm,
                                          const std::string &input_directory)
    {
      prm.enter_subsection("Structure");
      parse_content(prm, input_directory);
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_part_parameters(
      ParameterHandler  &prm,
      const std::string &part,
      const std::string &input_directory)
    {
      prm.enter_subsection("Structure");
      prm.enter_subsection(part);
      try
        {
          parse_content(prm, input_directory);
        }
      catch (const InputError &e)
        {
          throw InputError("Structure/" + part + ": " + e.what());
        }
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_content(ParameterHandler  &prm,
                                       const std::string &input_directory)
    {
      parse_mesh_parameters(prm, input_directory);
      parse_discretisation_parameters(prm);
      parse_material_parameters(prm);
      parse_fibre_parameters(prm, input_directory);
      parse_boundary_condition_parameters(prm);
      parse_active_contraction_parameters(prm);
      parse_nonlinear_solver_parameters(prm);
      parse_measurement_parameters(prm);

      write_vtu = prm.get_bool("Write VTU");
      require(!materials.empty(), "Structure: no material is defined");
    }

    void
    StructureParameters::parse_discretisation_parameters(ParameterHandler &prm)
    {
      degree            = prm.get_integer("Element degree");
      quadrature_points = prm.get_integer("Quadrature order");
      // Default: QGaussSimplex(degree): 1 point for P1 (F is constant on a
      // straight tet, so the energy is integrated exactly), 6 points for
      // P2 (exact for the quadratic integrand of the linearised
      // stiffness).
      if (quadrature_points == 0)
        quadrature_points = degree;
      curved_geometry = prm.get_bool("Curved geometry");
      mean_dilatation = prm.get("Volumetric formulation") == "mean dilatation";
      mixed_pressure  = prm.get("Volumetric formulation") == "mixed";
      require(reference_gradient.empty() ||
                (!mean_dilatation && !mixed_pressure),
              "Structure/Mesh/Reference gradient works with "
              "Structure/Volumetric formulation = "
              "pointwise only");
      require(
        !mixed_pressure || degree == 2,
        "Structure/Volumetric formulation = mixed needs Structure/Element "
        "degree = 2 (Taylor-Hood P2-P1); P1-P1 is not inf-sup stable. Use "
        "pointwise or mean dilatation for P1");
    }

    void
    StructureParameters::parse_material_parameters(ParameterHandler &prm)
    {
      for (const unsigned int id : material_ids_from_current(prm))
        {
          const std::string name = "Material " + std::to_string(id);
          prm.enter_subsection(name);
          materials[id] = Material::parse_parameters(prm, "Structure/" + name);
          prm.leave_subsection();
        }
    }

    void
    StructureParameters::parse_fibre_parameters(
      ParameterHandler  &prm,
      const std::string &input_directory)
    {
      prm.enter_subsection("Fibres");
      fibre_rule      = prm.get("Rule");
      fibre_direction = to_vector(prm.get("Fibre direction"),
                                  "Structure/Fibres/Fibre direction");
      sheet_direction = to_vector(prm.get("Sheet direction"),
                                  "Structure/Fibres/Sheet direction");
      require(fibre_direction.norm() > 0,
              "Structure/Fibres/Fibre direction must not be zero");
      fibre_direction /= fibre_direction.norm();
      sheet_direction -= (sheet_direction * fibre_direction) * fibre_direction;
      require(sheet_direction.norm() > 1e-12,
              "Structure/Fibres/Sheet direction must not be parallel to the "
              "fibre direction");
      sheet_direction /= sheet_direction.norm();
      helix_endo = prm.get_double("Helix angle endocardium");
      helix_epi  = prm.get_double("Helix angle epicardium");
      endo_id    = prm.get_integer("Endocardium boundary id");
      epi_id     = prm.get_integer("Epicardium boundary id");
      long_axis = to_vector(prm.get("Long axis"), "Structure/Fibres/Long axis");
      require(long_axis.norm() > 0, "Structure/Fibres/Long axis is zero");
      long_axis /= long_axis.norm();
      fibre_file = prm.get("Output file");
      fibre_input_file.clear();
      if (fibre_rule == "file")
        {
          require(!prm.get("Input file").empty(),
                  "Structure/Fibres/Input file: empty, but Rule = file");
          fibre_input_file = resolve(prm.get("Input file"), input_directory);
          require(std::ifstream(fibre_input_file).good(),
                  "Structure/Fibres/Input file: cannot open <" +
                    fibre_input_file + ">");
        }
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_boundary_condition_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Boundary conditions");
      const std::string pu = prm.get("Pressure unit");
      pressure_unit_name   = pu;
      pressure_unit =
        (pu == "kPa" ? units::kPa : (pu == "mmHg" ? units::mmHg : 1.0));
      const std::string where = "Structure/Boundary conditions/";
      for (const auto &kv :
           split_map(prm.get("Dirichlet"), where + "Dirichlet"))
        {
          std::array<bool, 3> mask{{false, false, false}};
          for (const char c : kv.second)
            {
              require(c == 'x' || c == 'y' || c == 'z',
                      where + "Dirichlet: components <" + kv.second +
                        "> must be letters of xyz");
              mask[c - 'x'] = true;
            }
          dirichlet[to_id(kv.first, where + "Dirichlet")] = mask;
        }
      for (const auto &kv : split_map(prm.get("Pressure"), where + "Pressure"))
        pressure[to_id(kv.first, where + "Pressure")] =
          to_double(kv.second, where + "Pressure") * pressure_unit;
      for (const auto &kv :
           split_map(prm.get("Normal springs"), where + "Normal springs"))
        {
          const double k = to_double(kv.second, where + "Normal springs");
          require(k >= 0, where + "Normal springs: stiffness must be >= 0");
          springs[to_id(kv.first, where + "Normal springs")] =
            k * units::kPa / units::mm;
        }
      // per material id, >= 0, in kPa / <Length unit>^2 (times s)
      const auto per_material = [&](const std::string &name) {
        auto values = values_per_id(prm.get(name), where + name, false);
        for (auto &v : values)
          v.second = v.second * units::kPa / (length_unit * length_unit);
        return values;
      };
      tethers                = per_material("Tethers");
      body_damping           = per_material("Body damping");
      cavity_volume_is_ratio = prm.get("Cavity volume unit") == "ratio";
      for (const auto &v :
           Utilities::split_string_list(prm.get("Cavity volume")))
        {
          const double V = to_double(v, where + "Cavity volume");
          require(V > 0,
                  where + "Cavity volume = " + prm.get("Cavity volume") +
                    ": a prescribed volume must be positive");
          cavity_volumes.push_back(cavity_volume_is_ratio ? V : V * units::mL);
        }
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_active_contraction_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Active contraction");
      active_tension     = prm.get_double("Active tension") * units::kPa;
      active_strain_time = prm.get_double("Active strain time");
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_nonlinear_solver_parameters(
      ParameterHandler &prm)
    {
      prm.enter_subsection("Nonlinear solver");
      load_levels.clear();
      for (const auto &s : Utilities::split_string_list(prm.get("Load levels")))
        load_levels.push_back(std::stod(s));
      require(!load_levels.empty(),
              "Structure/Nonlinear solver/Load levels is empty");
      for (unsigned int i = 0; i < load_levels.size(); ++i)
        require(load_levels[i] > 0 &&
                  (i == 0 || load_levels[i] > load_levels[i - 1]),
                "Structure/Nonlinear solver/Load levels must increase "
                "strictly within (0, 1]");
      require(std::abs(load_levels.back() - 1.0) < 1e-14,
              "Structure/Nonlinear solver/Load levels: the last level "
              "must be 1");
      initial_load_steps     = prm.get_integer("Initial load steps");
      minimum_load_step      = prm.get_double("Minimum load step");
      max_newton             = prm.get_integer("Maximum Newton iterations");
      residual_tolerance     = prm.get_double("Residual tolerance");
      displacement_tolerance = prm.get_double("Displacement tolerance");
      line_search            = prm.get_bool("Line search");
      linear_solver          = prm.get("Linear solver");
      linear_tolerance       = prm.get_double("Linear tolerance");
      max_linear             = prm.get_integer("Maximum linear iterations");
      verbose                = prm.get_bool("Verbose");
      prm.leave_subsection();
    }

    void
    StructureParameters::parse_measurement_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Measurements");
      for (const auto &kv :
           split_map(prm.get("Probes"), "Structure/Measurements/Probes"))
        {
          Probe p;
          p.name = kv.first;
          const Tensor<1, 3> x =
            to_vector(kv.second, "Structure/Measurements/Probes");
          p.position = Point<3>(x * length_unit);
          probes.push_back(p);
        }
      cavity_id      = prm.get_integer("Cavity boundary id");
      cavity_base    = prm.get_double("Cavity base z") * length_unit;
      klotz          = prm.get_bool("Klotz");
      thick_cylinder = prm.get_bool("Thick cylinder");
      require(
        !thick_cylinder || (mesh_source == "annulus" && !probes.empty() &&
                            pressure.count(1) > 0 && materials.count(0) > 0 &&
                            materials.at(0).law == Law::neo_hookean),
        "Structure/Measurements/Thick cylinder = true needs Mesh/Source = "
        "annulus, a probe on the inner "
        "surface, a Pressure on boundary id 1 and material 0 neo_hookean");
      thick_sphere = prm.get_bool("Thick sphere");
      require(!thick_sphere ||
                (mesh_source == "shell_octant" && !probes.empty() &&
                 materials.count(0) > 0 &&
                 materials.at(0).law == Law::neo_hookean &&
                 (pressure.count(1) > 0 || !cavity_volumes.empty())),
              "Structure/Measurements/Thick sphere = true needs Mesh/Source "
              "= shell_octant, a probe on the inner "
              "surface, material 0 neo_hookean and a Pressure on boundary id "
              "1 or a Cavity volume");
      if (!cavity_volumes.empty())
        {
          require(cavity_volumes.size() == 1 ||
                    cavity_volumes.size() == load_levels.size(),
                  "Structure/Boundary conditions/Cavity volume: " +
                    std::to_string(cavity_volumes.size()) + " volumes for " +
                    std::to_string(load_levels.size()) +
                    " Load levels: give one (at load 1) or one per load level");
          require(
            cavity_id >= 0,
            "Structure/Boundary conditions/Cavity volume needs a closed "
            "cavity: set "
            "Structure/Measurements/Cavity boundary id (and Cavity base z)");
          require(pressure.count(static_cast<unsigned int>(cavity_id)) == 0,
                  "Structure/Boundary conditions/Cavity volume: the cavity "
                  "boundary " +
                    std::to_string(cavity_id) +
                    " also carries a Pressure; under volume control the "
                    "cavity pressure is the unknown: "
                    "remove it from Pressure");
        }
      require(!klotz || cavity_id >= 0,
              "Structure/Measurements/Klotz = true needs a Cavity boundary "
              "id");
      prm.leave_subsection();
    }
  } // namespace structure
} // namespace ifed
