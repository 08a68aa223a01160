// ifed-heart: the explicit-midpoint IFED step with nodal or elemental coupling.
#include <deal.II/base/function_parser.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe_field.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/coupling/fsi_integrator.h>
#include <ifed/coupling/interaction_rules.h>
#include <ifed/structure/mesh.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    namespace
    {
      /** The rule on a boundary face of a simplex with m points per direction.
       */
      template <int dim>
      Quadrature<dim - 1>
      face_rule(const unsigned int m)
      {
        if constexpr (dim == 2)
          return QGauss<1>(m);
        else
          return degree_rule<dim - 1>(m);
      }

      /**
       * f(NN) with the nodes per cell of the simplex elements (P1, P2 in 2D
       * and 3D: 3, 6, 4, 10) known at compile time, so that the loops over
       * a cell's nodes unroll and its sums stay in registers; f(0) (the
       * count at run time) for any other element.
       */
      template <class F>
      void
      with_cell_nodes(const unsigned int n, const F &f)
      {
        switch (n)
          {
            case 3:
              return f(std::integral_constant<unsigned int, 3>());
            case 4:
              return f(std::integral_constant<unsigned int, 4>());
            case 6:
              return f(std::integral_constant<unsigned int, 6>());
            case 10:
              return f(std::integral_constant<unsigned int, 10>());
            default:
              return f(std::integral_constant<unsigned int, 0>());
          }
      }
    } // namespace

    void
    CouplingParameters::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Coupling");
      declare_interaction_parameters(prm);
      declare_structure_and_recording_parameters(prm);
      prm.leave_subsection();
    }

    void
    CouplingParameters::declare_interaction_parameters(ParameterHandler &prm)
    {
      prm.declare_entry(
        "Kernel",
        "BSPLINE_3",
        Patterns::Selection(
          "PIECEWISE_LINEAR|IB_3|IB_4|IB_6|BSPLINE_3|BSPLINE_4"),
        "The regularized delta function of spreading and interpolation "
        "(BSPLINE_3: the paper's).");
      prm.declare_entry(
        "Interaction",
        "nodal",
        Patterns::Selection("nodal|elemental"),
        "nodal: spread the nodal load vector from the nodes and interpolate "
        "the velocity at "
        "the nodes, no mass solve (Wells et al. 2023; the paper's choice). "
        "elemental (Griffith "
        "& Luo 2017): the force density F = M^-1 b spread from Gauss points "
        "chosen per "
        "deformed element (Point density), the velocity by an L2 projection.");
      prm.declare_entry("Point density",
                        "2",
                        Patterns::Double(0),
                        "elemental: Gauss points per fluid cell along an "
                        "element: an element whose deformed "
                        "size is d fluid cells gets max(ceil(density d), "
                        "degree + 1) points per direction "
                        "(IBAMR's IB_point_density).");
      prm.declare_entry("Interaction points",
                        "degree",
                        Patterns::Selection("degree|spacing"),
                        "elemental: the rule of an element with m points per "
                        "direction. degree: the spacing "
                        "of m Gauss points per direction, by a symmetric rule "
                        "exact to degree 2m - 1 (up to "
                        "m = 7 in 2D, 5 in 3D; above, copies of such rules on "
                        "sub-simplices or the collapsed "
                        "Gauss rule), as IBAMR's Gauss rules; spacing: the "
                        "fewest points of a symmetric rule "
                        "(or its copies) exact to degree 2p on the reference "
                        "simplex (the P_p mass matrix of "
                        "affine elements) with at least m^dim / dim! points, "
                        "per reference area (volume) as "
                        "many as m^dim Gauss points on the unit square (cube): "
                        "fewer points than degree.");
      prm.declare_entry("Mass matrix",
                        "consistent",
                        Patterns::Selection("lumped|consistent"),
                        "elemental: the mass matrix of the force-density and "
                        "velocity projections, the "
                        "consistent one (preconditioned CG from the "
                        "extrapolation of the last two steps' "
                        "solutions, tolerance 1e-12) or the nodal-quadrature "
                        "lumped one (a division; P1 only: "
                        "for P2 it is not the row sum of the Gauss-point "
                        "projection, whose vertex functions "
                        "integrate to 0 on triangles, so the vertices would "
                        "not follow the fluid).");
      prm.declare_entry(
        "Split forces",
        "false",
        Patterns::Bool(),
        "elemental: split the elastic force (Griffith & Luo 2017): the "
        "traction -P N of the "
        "boundary is spread from points on the structure's boundary (Gauss "
        "points of each "
        "boundary face, spaced by the Point density over the reference face), "
        "the force "
        "density projected from the weak form without that boundary term (the "
        "divergence of "
        "P). Sharper pressure jumps at the structure's surface. Pointwise "
        "volumetric law only; the "
        "fibre frame of a boundary point is its element's first.");
    }

    void
    CouplingParameters::declare_structure_and_recording_parameters(
      ParameterHandler &prm)
    {
      prm.declare_entry("Initial displacement",
                        "",
                        Patterns::Anything(),
                        "The structure's initial displacement u(x, y[, z]) in "
                        "m (dim expressions separated by "
                        "';', of the reference position); empty: none. E.g. an "
                        "ellipse from a circle: "
                        "0; 0.15*(y-0.5)");
      prm.declare_entry("Series interval",
                        "1",
                        Patterns::Integer(1),
                        "Steps between rows of structure_series.csv.");
      prm.declare_entry("Stability constant",
                        "1.25",
                        Patterns::Double(0),
                        "C of the volumetric stability estimate dt <= C h "
                        "sqrt(rho / Beta) of explicit "
                        "coupling (the paper's 1.25); a Time step above it is "
                        "refused before any work.");
      prm.declare_entry("Wall contact",
                        "",
                        Patterns::Anything(),
                        "Wall sides of the fluid box the structure may touch "
                        "(e.g. 'y-, y+' for a band "
                        "clamped between two walls): its nodes may lie on such "
                        "a wall or up to a quarter "
                        "cell beyond it; the force spread beyond the wall is "
                        "taken by the wall and the "
                        "velocity beyond it is the fluid's ghost values (the "
                        "reflection of the wall's "
                        "velocity). Elsewhere a node must keep the kernel's "
                        "support inside the box.");
      prm.declare_entry(
        "Averages from",
        "-1",
        Patterns::Double(),
        "Time [s] from which the net force of the structure on the fluid "
        "(force_x, ... of "
        "structure_series.csv) and the fluid's force on the structure "
        "(traction_x, ...: its "
        "momentum rate less force_x, the drag and lift of a moving body) are "
        "averaged over "
        "every step, for the summary keys structure_force_x_mean, "
        "structure_traction_x_mean, "
        "... (e.g. the mean drag of a periodic state); < 0: none. "
        "From the series rows (every Series interval steps) at t >= this time "
        "also the "
        "midrange (max + min)/2, amplitude (max - min)/2 and frequency (upward "
        "crossings of "
        "the midrange) of both forces and of every probe's displacement, Turek "
        "& Hron's "
        "mean +- amplitude [frequency]: structure_traction_y_amplitude, "
        "A_uy_frequency, ...");
      prm.declare_entry(
        "Structure density",
        "",
        Patterns::Anything(),
        "Density per material id in kg/m^3, e.g. '1: 10000' (several separated "
        "by ';'); "
        "materials not listed have the fluid's density (the IFED structure is "
        "neutrally "
        "buoyant). A denser material's excess density rho_s - rho_f sits on a "
        "massive copy "
        "of its nodes held to them by springs (penalty immersed boundary, Kim "
        "& Peskin 2007; "
        "Excess mass frequency); lighter than the fluid is not supported.");
      prm.declare_entry(
        "Excess mass frequency",
        "0",
        Patterns::Double(0),
        "Frequency f in Hz of the springs that hold the excess mass to the "
        "structure: the "
        "copy lags by about a / (2 pi f)^2 under an acceleration a; needs "
        "2 pi f Time step < 2 (the copy's explicit step). Required when a "
        "Structure density "
        "exceeds the fluid's.");
      prm.declare_entry("Enclosed boundary id",
                        "-1",
                        Patterns::Integer(-1, 254),
                        "The area (2D) or volume (3D) inside this boundary of "
                        "the structure (e.g. the inner "
                        "surface of a ring) is recorded each step; -1: none.");
    }

    void
    CouplingParameters::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Coupling");
      kernel            = prm.get("Kernel");
      interaction       = prm.get("Interaction");
      point_density     = prm.get_double("Point density");
      points_by_spacing = prm.get("Interaction points") == "spacing";
      consistent_mass   = prm.get("Mass matrix") == "consistent";
      split_forces      = prm.get_bool("Split forces");
      require(!split_forces || interaction == "elemental",
              "Coupling/Split forces = true needs Coupling/Interaction = "
              "elemental (nodal coupling spreads the nodal "
              "loads, boundary terms included)");
      initial_displacement = prm.get("Initial displacement");
      series_interval      = prm.get_integer("Series interval");
      stability_constant   = prm.get_double("Stability constant");
      enclosed_boundary_id = prm.get_integer("Enclosed boundary id");
      average_from         = prm.get_double("Averages from");
      for (const auto &kv : split_map(prm.get("Structure density"),
                                      "Coupling/Structure density"))
        {
          const double rho = to_double(kv.second, "Coupling/Structure density");
          require(rho > 0,
                  "Coupling/Structure density: the density of material " +
                    kv.first + " must be > 0");
          structure_density[to_id(kv.first, "Coupling/Structure density")] =
            rho;
        }
      excess_mass_frequency = prm.get_double("Excess mass frequency");
      for (const std::string &name :
           Utilities::split_string_list(prm.get("Wall contact")))
        {
          const int side = fluid::side_index(name);
          require(side >= 0,
                  "Coupling/Wall contact: <" + name +
                    "> is not a side (x-, x+, y-, y+, z-, z+)");
          wall_contact[side] = true;
        }
      prm.leave_subsection();
    }

    template <int dim>
    FsiIntegrator<dim>::FsiIntegrator(
      const structure::StructureParameters &structure_parameters,
      const fluid::FluidParameters         &fluid_parameters,
      const CouplingParameters             &parameters,
      const MPI_Comm                        comm,
      ConditionalOStream                   &log)
        : sp(structure_parameters)
        , fp(fluid_parameters)
        , prm(parameters)
        , comm(comm)
        , log(log)
        , part(sp, comm)
        , output(part, sp.output_directory)
        , levels(fp,
                 comm,
                 Utilities::MPI::this_mpi_process(comm) == 0 ? log.get_stream()
                                                             : quiet)
        , fluid(levels.finest())
    {
      require(prm.interaction != "elemental" || prm.consistent_mass ||
                sp.degree == 1,
              "Coupling/Mass matrix = lumped with Interaction = elemental "
              "needs Structure/Element degree = 1: the "
              "P2 nodal-quadrature mass is not the row sum of the Gauss-point "
              "projection (a P2 vertex function "
              "integrates to 0 on a triangle, to a negative value on a "
              "tetrahedron), so the vertices would not "
              "follow the fluid; use Mass matrix = consistent");
      require(!sp.mixed_pressure,
              "Structure/Discretisation/Volumetric formulation = mixed is for "
              "quasi-static scenes; the coupling "
              "takes pointwise or mean dilatation");
      // the boundary traction of split forces takes each cell's first fibre
      // frame
      require(!prm.split_forces || (sp.fibre_rule != "land_ellipsoid" &&
                                    sp.fibre_rule != "laplace_transmural"),
              "Coupling/Split forces = true with Structure/Fibres/Rule = " +
                sp.fibre_rule +
                ": the boundary traction takes one fibre frame per cell (exact "
                "for the rules constant and file, "
                "whose frames are constant in a cell), this rule's vary within "
                "it; set Split forces = false");
    }

    template <int dim>
    FsiIntegrator<dim>::~FsiIntegrator() = default;

    template <int dim>
    void
    FsiIntegrator<dim>::setup()
    {
      // explicit coupling is stable only below the volumetric estimate
      double beta = 0;
      for (const auto &m : sp.materials)
        beta = std::max(beta, m.second.beta);
      const double limit = prm.stability_constant * fluid.cell_size() *
                           std::sqrt(fp.density / beta);
      if (fp.time_step > limit)
        {
          std::ostringstream s;
          s << "Fluid/Time/Time step = " << fp.time_step
            << " is above the volumetric stability estimate of explicit "
            << "coupling, Coupling/Stability constant * h * sqrt(rho / Beta) = "
            << prm.stability_constant << " * " << fluid.cell_size()
            << " * sqrt(" << fp.density << " / " << beta << ") = " << limit
            << " s: use a Time step <= " << limit << " or a smaller Beta";
          throw InputError(s.str());
        }

      const bool denser_than_fluid = check_excess_mass();
      {
        Triangulation<dim> serial;
        structure::build_serial_mesh(sp, sp.output_directory, comm, serial);
        structure::check_mesh_against_parameters(
          serial, sp, sp.mesh_file.empty() ? sp.mesh_source : sp.mesh_file);
        part.setup(serial);
      }
      forces.add(std::make_unique<structure::ElasticForce<dim>>(
        part, sp.active_tension, sp.mean_dilatation, false));
      if (!sp.pressure.empty())
        forces.add(
          std::make_unique<structure::FollowerPressure<dim>>(part,
                                                             sp.pressure));
      if (!sp.springs.empty())
        forces.add(
          std::make_unique<structure::NormalSprings<dim>>(part, sp.springs));
      if (!sp.tethers.empty())
        forces.add(std::make_unique<structure::Tether<dim>>(part,
                                                            sp.tethers,
                                                            Tensor<1, dim>()));
      if (!sp.body_damping.empty())
        forces.add(
          std::make_unique<structure::BodyDamping<dim>>(part, sp.body_damping));
      require(sp.dirichlet.empty(),
              "Structure/Boundary conditions/Dirichlet: an immersed structure "
              "has no fixed DoFs (hold it with "
              "Tethers or Normal springs instead)");

      // the owned nodes and their dim DoFs
      {
        std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
        std::set<types::global_dof_index>    seen;
        const unsigned int                   n_nodes = ind.size() / dim;
        for (const auto &cell : part.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(ind);
              for (unsigned int node = 0; node < n_nodes; ++node)
                {
                  std::array<types::global_dof_index, dim> dofs;
                  for (unsigned int c = 0; c < dim; ++c)
                    dofs[c] = ind[part.fe->component_to_system_index(c, node)];
                  if (part.owned.is_element(dofs[0]) &&
                      seen.insert(dofs[0]).second)
                    nodes.push_back(dofs);
                }
            }
        // their local indices in owned vectors (all of the part's owned
        // layout) and in the ghosted reference positions
        const TrilinosWrappers::MPI::Vector owned_layout(part.owned, comm);
        const Epetra_BlockMap &owned_map = owned_layout.trilinos_partitioner(),
                              &reference_map =
                                part.reference_position.trilinos_partitioner();
        for (const auto &dofs : nodes)
          {
            std::array<int, dim> o, r;
            for (unsigned int c = 0; c < dim; ++c)
              {
                o[c] = owned_map.LID(
                  static_cast<TrilinosWrappers::types::int_type>(dofs[c]));
                r[c] = reference_map.LID(
                  static_cast<TrilinosWrappers::types::int_type>(dofs[c]));
              }
            node_owned_lids.push_back(o);
            node_reference_lids.push_back(r);
          }
      }

      levels.setup();
      levels.start_run(true);
      MacGrid grid{fluid.layout(), fluid.lower_corner(), fluid.cell_size()};
      for (unsigned int side = 0; side < 6; ++side)
        if (prm.wall_contact[side])
          {
            require(side < 2 * dim && fp.side_type[side] == "wall",
                    std::string("Coupling/Wall contact: side ") +
                      fluid::side_name(side) +
                      " is not a wall of the fluid box (Fluid/Boundary/" +
                      fluid::side_name(side) + " = " +
                      (side < 2 * dim ? fp.side_type[side]
                                      : std::string("none in 2D")) +
                      ")");
            require(!levels.refined() || levels.box_on_domain_wall()[side],
                    std::string("Coupling/Wall contact: the Fluid/Refinement "
                                "box does not reach side ") +
                      fluid::side_name(side));
            grid.contact[side] = true;
          }
      transfer = std::make_unique<MacTransfer<dim>>(grid, Kernel(prm.kernel));
      const bool touches_wall =
        std::find(prm.wall_contact.begin(), prm.wall_contact.end(), true) !=
        prm.wall_contact.end();
      if (touches_wall && (prm.kernel == "IB_3" || prm.kernel == "IB_4" ||
                           prm.kernel == "IB_6"))
        {
          warning = "kernel " + prm.kernel +
                    " with a structure at a wall (Wall contact): on the "
                    "elastic band clamped between walls the "
                    "explicit coupling with IB_3, IB_4 and IB_6 was unstable "
                    "below the volumetric estimate (down to a "
                    "quarter of it; PIECEWISE_LINEAR and BSPLINE_3 stable "
                    "above it, doc/verification.md); if the run "
                    "stops, take one of those or a smaller Time step";
          log << "Coupling: warning: " << warning << "\n";
        }
      for (unsigned int c = 0; c < dim; ++c)
        mean_velocity[c].assign(fluid.layout().size, 0.0);

      if (prm.interaction == "elemental" && prm.consistent_mass)
        mass_solver.initialize(part, sp.degree + 1);

      displacement.reinit(part.owned, comm);
      velocity.reinit(part.owned, comm);
      half_velocity.reinit(part.owned, comm);
      force_density.reinit(part.owned, comm);
      setup_momentum_weights();
      load.reinit(part.owned, comm);
      ghosted_u.reinit(part.owned, part.relevant, comm);
      ghosted_v.reinit(part.owned, part.relevant, comm);
      ghosted_work.reinit(part.owned, part.relevant, comm);
      load_scratch.reinit(part.owned, comm);
      if (prm.interaction == "elemental")
        setup_elemental();
      if (prm.split_forces)
        {
          require(!sp.mean_dilatation,
                  "Coupling/Split forces = true: the boundary traction is the "
                  "pointwise law's; "
                  "set Structure/Volumetric formulation back to pointwise");
          interior_load.reinit(part.owned, comm);
          setup_boundary_faces();
        }
      if (!trim(prm.initial_displacement).empty())
        {
          FunctionParser<dim> u0(dim);
          try
            {
              u0.initialize(dim == 2 ? "x,y" : "x,y,z",
                            prm.initial_displacement,
                            {});
            }
          catch (...)
            {
              throw InputError("Coupling/Initial displacement: cannot parse <" +
                               prm.initial_displacement + "> as " +
                               std::to_string(dim) + " expressions in x, y" +
                               (dim == 3 ? ", z" : ""));
            }
          VectorTools::interpolate(*part.mapping,
                                   part.dof_handler,
                                   u0,
                                   displacement);
        }

      std::vector<std::string> columns{"step",
                                       "t",
                                       dim == 2 ? "structure_area"
                                                : "structure_volume",
                                       "enclosed",
                                       "kinetic_energy",
                                       "centroid_x",
                                       "centroid_y"};
      if (dim == 3)
        columns.push_back("centroid_z");
      columns.push_back("force_x");
      columns.push_back("force_y");
      if (dim == 3)
        columns.push_back("force_z");
      for (unsigned int d = 0; d < dim; ++d)
        columns.push_back(std::string("traction_") + "xyz"[d]);
      columns.push_back("min_J");
      if (!sp.probes.empty())
        probes = std::make_unique<structure::MeshProbes<dim>>(part, sp.probes);
      for (const auto &probe : sp.probes)
        for (unsigned int d = 0; d < dim; ++d)
          columns.push_back(probe.name + "_u" + std::string(1, "xyz"[d]));
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series =
          CsvSeries(sp.output_directory + "/structure_series.csv", columns);
      prepare_points(displacement, false, checked_node_positions(displacement));
      interpolate_velocity(fluid.state().u, velocity, velocity_history);
      if (denser_than_fluid)
        excess_mass =
          std::make_unique<ExcessMass<dim>>(part,
                                            prm.structure_density,
                                            fp.density,
                                            prm.excess_mass_frequency,
                                            displacement,
                                            velocity);
      initial_measure  = structure_measure();
      initial_enclosed = enclosed_measure();

      record();
      write_structure(vtu_count++);
      log << "Coupling: " << Utilities::MPI::sum(nodes.size(), comm)
          << " nodes, " << prm.interaction << " coupling, kernel " << prm.kernel
          << ", dt = " << fp.time_step << "\n";
    }

    template <int dim>
    bool
    FsiIntegrator<dim>::check_excess_mass() const
    {
      bool denser = false;
      for (const auto &d : prm.structure_density)
        {
          const std::string material =
            "Coupling/Structure density: material " + std::to_string(d.first);
          require(sp.materials.count(d.first) > 0,
                  material + " is not in Structure/Materials/Material ids");
          std::ostringstream s;
          s << material << " has " << d.second
            << " kg/m^3, less than the fluid's Density = " << fp.density
            << ": a structure lighter than the fluid is not supported (its "
               "excess mass would be negative)";
          require(d.second >= fp.density, s.str());
          denser = denser || d.second > fp.density;
        }
      if (!denser)
        return false;
      require(prm.excess_mass_frequency > 0,
              "Coupling/Structure density: a material is denser than the "
              "fluid, and its excess mass needs the "
              "springs that hold it: set Coupling/Excess mass frequency (Hz; "
              "e.g. 50)");
      const double omega_dt =
        2 * M_PI * prm.excess_mass_frequency * fp.time_step;
      if (omega_dt >= 2)
        {
          std::ostringstream s;
          s << "Coupling/Excess mass frequency = " << prm.excess_mass_frequency
            << " Hz: its springs need 2 pi f Time step < 2, here " << omega_dt
            << ": use a frequency below " << 1 / (M_PI * fp.time_step)
            << " Hz or a smaller Fluid/Time/Time step";
          throw InputError(s.str());
        }
      return true;
    }

    template <int dim>
    std::vector<Point<dim>>
    FsiIntegrator<dim>::node_positions(
      const TrilinosWrappers::MPI::Vector &u) const
    {
      AssertThrow(!u.has_ghost_elements() &&
                    u.locally_owned_size() == part.owned.n_elements(),
                  ExcInternalError());
      const double *X0 = part.reference_position.trilinos_vector()[0],
                   *du = u.trilinos_vector()[0];
      std::vector<Point<dim>> X(nodes.size());
      for (std::size_t q = 0; q < nodes.size(); ++q)
        for (unsigned int c = 0; c < dim; ++c)
          X[q][c] = X0[node_reference_lids[q][c]] + du[node_owned_lids[q][c]];
      return X;
    }

    template <int dim>
    void
    FsiIntegrator<dim>::prepare_points(
      const TrilinosWrappers::MPI::Vector &u,
      const bool                           with_surface,
      std::vector<Point<dim>>            &&node_positions_known)
    {
      if (prm.interaction == "elemental")
        {
          part.import_ghosts(u, ghosted_work);
          elemental_points(ghosted_work);
          if (with_surface)
            points.X.insert(points.X.end(), surface.X.begin(), surface.X.end());
        }
      else if (node_positions_known.size() == node_owned_lids.size())
        points.X = std::move(node_positions_known);
      else
        points.X = node_positions(u);
      transfer->prepare(points.X);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::interpolate_velocity(
      const std::array<std::vector<double>, 3> &v,
      TrilinosWrappers::MPI::Vector            &U,
      SolveHistory                             &history)
    {
      Timer timer;
      if (prm.interaction == "elemental")
        interpolate_elemental(v, U, history);
      else
        {
          std::vector<Tensor<1, dim>> values;
          transfer->interpolate(v, values);
          double *Uv = U.trilinos_vector()[0];
          for (std::size_t q = 0; q < nodes.size(); ++q)
            for (unsigned int c = 0; c < dim; ++c)
              Uv[node_owned_lids[q][c]] = values[q][c];
        }
      interpolation_seconds += timer.wall_time();
    }

    template <int dim>
    std::vector<Point<dim>>
    FsiIntegrator<dim>::checked_node_positions(
      const TrilinosWrappers::MPI::Vector &u)
    {
      std::vector<Point<dim>> X        = node_positions(u);
      double                  distance = 0;
      const auto bad = transfer->first_point_off_limits(X, distance);
      if (bad >= 0)
        {
          std::ostringstream s;
          const std::string  box =
            levels.refined() ? "a side of the refined box (Fluid/Refinement)"
                              : "a wall or open side of the fluid box";
          // the fluid's CFL limit bounds how far a node that follows the flow
          // moves in a step
          const double moved =
            half_velocity.linfty_norm() * fp.time_step / fluid.cell_size();
          if (moved > 1)
            s << "Coupling: at step " << n_steps << " (t = " << fluid.time()
              << ") structure nodes moved up to " << moved
              << " cells in one step and one is now " << distance
              << " cells from " << box << ": " << instability_remedy()
              << " (the series so far is kept)";
          else
            s << "Coupling: at step " << n_steps << " (t = " << fluid.time()
              << ") a structure node "
              << (distance >= 0 ? "comes within " : "lies beyond ")
              << std::abs(distance) << " cells of " << box << "; kernel "
              << prm.kernel << " needs "
              << 0.5 * transfer->kernel().support() + 1.0
              << " (-0.25, beyond it, at a Coupling/Wall contact side): the "
                 "structure is leaving "
              << (levels.refined() ? "the refined box (enlarge it"
                                   : "the fluid domain (enlarge the box")
              << " or move the structure; the series so far is kept)";
          stop_run(s.str(), false);
        }
      if (!std::isfinite(u.l2_norm()))
        stop_run(
          "Coupling: the structure's displacement is not finite at step " +
          std::to_string(n_steps) +
          "; reduce Fluid/Time/Time step (the series so far is kept)");
      return X;
    }

    template <int dim>
    void
    FsiIntegrator<dim>::advance()
    {
      const double         dt = levels.next_time_step();
      const double         t  = fluid.time();
      const Tensor<1, dim> momentum_start =
        end_momentum_known ? end_momentum : momentum(velocity);
      // 1. predictor: chi^{n+1/2} = X + u^n + dt/2 U^n
      TrilinosWrappers::MPI::Vector half(displacement);
      half.add(0.5 * dt, velocity);
      part.import_ghosts(half, ghosted_u);
      part.import_ghosts(velocity, ghosted_v);
      // 2. the forces at the midpoint
      Timer timer;
      part.set_time(t + 0.5 * dt);
      try
        {
          forces.compute_force(
            part, ghosted_u, ghosted_v, t + 0.5 * dt, 1.0, load);
          if (prm.split_forces)
            split_boundary_forces(ghosted_u);
        }
      catch (const structure::NonPhysicalDeformation &e)
        {
          stop_run("Coupling: at step " + std::to_string(n_steps) +
                   " (t = " + std::to_string(t) +
                   ") the structure is inverted (" + e.what() +
                   "); reduce Fluid/Time/Time step or raise the resolution "
                   "(the series so far is kept)");
        }
      if (excess_mass)
        excess_mass->step(half, dt, load);
      force_seconds += timer.wall_time();
      // the net force of the structure on the fluid (0 for internal forces)
      load_size = 0;
      for (unsigned int c = 0; c < dim; ++c)
        last_total_force[c] = 0;
      const double *b = load.trilinos_vector()[0];
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          {
            last_total_force[c] += b[node[c]];
            load_size += std::abs(b[node[c]]);
          }
      for (unsigned int c = 0; c < dim; ++c)
        last_total_force[c] = Utilities::MPI::sum(last_total_force[c], comm);
      load_size       = Utilities::MPI::sum(load_size, comm);
      max_total_force = std::max(max_total_force, last_total_force.norm());
      max_load        = std::max(max_load, load.linfty_norm());
      if (prm.average_from >= 0 && t + 0.5 * dt >= prm.average_from)
        {
          force_integral += dt * last_total_force;
          averaged_time += dt;
        }
      // 3. spread the nodal loads from the midpoint positions (their
      // routing and stencils also serve the corrector's interpolation)
      timer.restart();
      prepare_points(half, prm.split_forces);
      routing_seconds += timer.wall_time();
      timer.restart();
      auto &f = fluid.body_force();
      for (unsigned int c = 0; c < dim; ++c)
        std::fill(f[c].begin(), f[c].end(), 0.0);
      if (prm.interaction == "elemental")
        spread_elemental();
      else
        {
          std::vector<Tensor<1, dim>> V(nodes.size());
          for (std::size_t q = 0; q < nodes.size(); ++q)
            for (unsigned int c = 0; c < dim; ++c)
              V[q][c] = b[node_owned_lids[q][c]];
          transfer->spread(V, f);
        }
      spread_seconds += timer.wall_time();
      record_spread_error(f);
      // 4. the fluid
      timer.restart();
      try
        {
          levels.advance(dt);
        }
      catch (const InputError &e)
        {
          stop_run(e.what());
        }
      fluid_seconds += timer.wall_time();
      // 5. U^{n+1/2} at the midpoint, the corrector
      const auto &v0 = fluid.start_of_step_velocity();
      const auto &v1 = fluid.state().u;
      for (unsigned int c = 0; c < dim; ++c)
        for (std::size_t m = 0; m < v1[c].size(); ++m)
          mean_velocity[c][m] = 0.5 * (v0[c][m] + v1[c][m]);
      interpolate_velocity(mean_velocity, half_velocity, half_velocity_history);
      displacement.add(dt, half_velocity);
      ++n_steps;
      std::vector<Point<dim>> end_positions =
        checked_node_positions(displacement);
      // 6. U^{n+1} at the new positions
      timer.restart();
      prepare_points(displacement, false, std::move(end_positions));
      routing_seconds += timer.wall_time();
      interpolate_velocity(v1, velocity, velocity_history);
      recent_kinetic_energy.push_back(kinetic_energy());
      if (recent_kinetic_energy.size() > 16)
        recent_kinetic_energy.pop_front();
      // the structure's momentum balance over the step: the fluid's force on it
      // is its momentum rate less the net force it exerts on the fluid
      // (tethers, loads)
      end_momentum       = momentum(velocity);
      end_momentum_known = true;
      last_traction = (end_momentum - momentum_start) / dt - last_total_force;
      if (prm.average_from >= 0 && t + 0.5 * dt >= prm.average_from)
        traction_integral += dt * last_traction;
      if (n_steps % prm.series_interval == 0 || levels.finished())
        record();
      if (fp.vtu_interval > 0 && n_steps % fp.vtu_interval == 0)
        try
          {
            write_structure(vtu_count++);
          }
        catch (const structure::NonPhysicalDeformation &e)
          {
            stop_run("Coupling: at step " + std::to_string(n_steps) +
                     " (t = " + std::to_string(fluid.time()) +
                     ") the structure is inverted (" + e.what() +
                     "); reduce Fluid/Time/Time step or raise the resolution "
                     "(the series so far is kept)");
          }
    }

    template <int dim>
    typename FsiIntegrator<dim>::ElementRule
    FsiIntegrator<dim>::element_rule(
      const typename DoFHandler<dim>::active_cell_iterator &cell,
      const double                                          size_in_cells)
    {
      const unsigned int m =
        std::max(sp.degree + 1,
                 (unsigned int)std::ceil(prm.point_density * size_in_cells -
                                         1e-12));
      CellRule &entry = cell_rules[cell->active_cell_index()];
      if (entry.m == m)
        return ElementRule{entry.N, &entry.JxW};
      auto &fev = element_rules[m];
      if (!fev)
        {
          const Quadrature<dim> rule = prm.points_by_spacing
                                         ? spacing_rule<dim>(m, 2 * sp.degree)
                                         : degree_rule<dim>(m);
          fev                        = std::make_unique<FEValues<dim>>(
            *part.mapping, *part.fe, rule, update_values | update_JxW_values);
          // the shape values do not depend on the cell (FE_SimplexP)
          fev->reinit(cell);
          std::vector<double> &N = rule_shape_values[m];
          N.resize(fev->n_quadrature_points * n_cell_nodes);
          for (unsigned int q = 0; q < fev->n_quadrature_points; ++q)
            for (unsigned int a = 0; a < n_cell_nodes; ++a)
              N[q * n_cell_nodes + a] = fev->shape_value_component(
                part.fe->component_to_system_index(0, a), q, 0);
        }
      fev->reinit(cell);
      entry.m = m;
      entry.N = &rule_shape_values[m];
      entry.JxW.assign(fev->get_JxW_values().begin(),
                       fev->get_JxW_values().end());
      return ElementRule{entry.N, &entry.JxW};
    }

    template <int dim>
    double
    FsiIntegrator<dim>::deformed_size(const double *x) const
    {
      // the largest vertex distance (vertex nodes come first in FE_SimplexP)
      double size = 0;
      for (unsigned int a = 0; a <= dim; ++a)
        for (unsigned int b = a + 1; b <= dim; ++b)
          {
            double d2 = 0;
            for (unsigned int c = 0; c < dim; ++c)
              d2 += (x[a * dim + c] - x[b * dim + c]) *
                    (x[a * dim + c] - x[b * dim + c]);
            size = std::max(size, std::sqrt(d2));
          }
      return size;
    }

    template <int dim>
    void
    FsiIntegrator<dim>::setup_elemental()
    {
      n_cell_nodes = part.fe->n_dofs_per_cell() / dim;
      ghost_sums   = std::make_unique<Epetra_Vector>(
        part.reference_position.trilinos_partitioner());
      cell_rules.assign(part.tria.n_active_cells(), CellRule());
    }

    template <int dim>
    void
    FsiIntegrator<dim>::elemental_points(const TrilinosWrappers::MPI::Vector &u)
    {
      points.X.clear();
      points.first.resize(part.local.cells.size());
      points.rules.resize(part.local.cells.size());
      const double *X0 = part.reference_position.trilinos_vector()[0];
      const double *du = u.trilinos_vector()[0];
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        std::vector<double>    x(n);
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const int *dofs = &part.local.cell_dofs[k * n];
            for (unsigned int i = 0; i < n; ++i)
              x[i] = X0[dofs[i]] + du[dofs[i]];
            const ElementRule rule =
              element_rule(part.local.cells[k],
                           deformed_size(x.data()) / fluid.cell_size());
            points.first[k]      = points.X.size();
            points.rules[k]      = rule;
            const std::size_t nq = rule.n_points();
            points.X.resize(points.X.size() + nq);
            Point<dim>   *X = &points.X[points.first[k]];
            const double *N = rule.N->data();
            for (unsigned int q = 0; q < nq; ++q, N += nn)
              {
                // summed in registers (X may alias N and x for the compiler)
                double sum[dim] = {};
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    sum[c] += N[a] * x[a * dim + c];
                for (unsigned int c = 0; c < dim; ++c)
                  X[q][c] = sum[c];
              }
          }
      });
    }

    template <int dim>
    void
    FsiIntegrator<dim>::mass_solve(const TrilinosWrappers::MPI::Vector &b,
                                   TrilinosWrappers::MPI::Vector       &x,
                                   SolveHistory                        &history)
    {
      Timer timer;
      if (!prm.consistent_mass)
        {
          for (const auto i : part.owned)
            x[i] = b[i] / part.lumped_mass[i];
          x.compress(VectorOperation::insert);
          return;
        }
      // x comes in as the last step's solution of the same system; with the
      // one before it, the first guess 2 x^n - x^{n-1} is closer by a
      // factor of order dt, so CG needs fewer iterations to the tolerance
      if (history.n_solutions >= 2)
        {
          x.sadd(2.0, -1.0, history.previous); // 2 x^n - x^{n-1}
          history.previous.sadd(0.5, 0.5, x);  // x^n
        }
      else
        {
          if (history.n_solutions == 0)
            history.previous.reinit(x);
          history.previous = x;
        }
      ++history.n_solutions;
      mass_cg_iterations += mass_solver.solve(b, x, 1e-12);
      mass_solve_seconds += timer.wall_time();
      ++mass_solves;
    }

    template <int dim>
    void
    FsiIntegrator<dim>::setup_boundary_faces()
    {
      boundary_faces.clear();
      std::map<unsigned int, std::unique_ptr<FEFaceValues<dim>>>
        rules; // by points per direction
      for (std::size_t k = 0; k < part.local.cells.size(); ++k)
        for (const unsigned int f : part.local.cells[k]->face_indices())
          if (part.local.cells[k]->at_boundary(f))
            {
              const double size = part.local.cells[k]->face(f)->diameter();
              const unsigned int m =
                std::max(sp.degree + 1,
                         (unsigned int)std::ceil(prm.point_density * size /
                                                   fluid.cell_size() -
                                                 1e-12));
              auto &fev = rules[m];
              if (!fev)
                fev = std::make_unique<FEFaceValues<dim>>(
                  *part.mapping,
                  *part.fe,
                  face_rule<dim>(m),
                  update_values | update_gradients | update_normal_vectors |
                    update_JxW_values | update_quadrature_points);
              fev->reinit(part.local.cells[k], f);
              BoundaryFace       face;
              const unsigned int nq = fev->n_quadrature_points;
              face.cell             = k;
              face.N.resize(nq * n_cell_nodes);
              face.grad_N.resize(nq * n_cell_nodes);
              for (unsigned int q = 0; q < nq; ++q)
                {
                  face.normal.push_back(fev->normal_vector(q));
                  face.JxW.push_back(fev->JxW(q));
                  for (unsigned int a = 0; a < n_cell_nodes; ++a)
                    {
                      const unsigned int i =
                        part.fe->component_to_system_index(0, a);
                      face.N[q * n_cell_nodes + a] =
                        fev->shape_value_component(i, q, 0);
                      face.grad_N[q * n_cell_nodes + a] =
                        fev->shape_grad_component(i, q, 0);
                    }
                }
              face.G =
                part.reference_gradients_at(fev->get_quadrature_points());
              boundary_faces.push_back(std::move(face));
            }
    }

    template <int dim>
    void
    FsiIntegrator<dim>::split_boundary_forces(
      const TrilinosWrappers::MPI::Vector &u)
    {
      // b = int (div P) phi - int_boundary (P N) phi: the interior load adds
      // the boundary integral back, the boundary points carry -P N dA
      const double      *X0 = part.reference_position.trilinos_vector()[0];
      const double      *du = u.trilinos_vector()[0];
      const unsigned int n  = n_cell_nodes * dim;
      surface.X.clear();
      surface.V.clear();
      ghost_sums->PutScalar(0.0);
      double             *sums = ghost_sums->Values();
      std::vector<double> x(n), uc(n), local(n);
      structure::on_every_rank(comm, [&]() {
        for (const auto &face : boundary_faces)
          {
            const auto &cell = part.local.cells[face.cell];
            const int  *dofs = &part.local.cell_dofs[face.cell * n];
            for (unsigned int i = 0; i < n; ++i)
              {
                uc[i] = du[dofs[i]];
                x[i]  = X0[dofs[i]] + uc[i];
              }
            const unsigned int           id    = cell->material_id();
            const structure::Material   &mat   = part.material(id);
            const double                 gamma = part.active_fibre_strain(id);
            const structure::FibreFrame &frame = part.fibre_frames(cell)[0];
            std::fill(local.begin(), local.end(), 0.0);
            for (unsigned int q = 0; q < face.JxW.size(); ++q)
              {
                const double         *N  = &face.N[q * n_cell_nodes];
                const Tensor<1, dim> *dN = &face.grad_N[q * n_cell_nodes];
                Tensor<2, dim>        F  = unit_symmetric_tensor<dim>();
                Point<dim>            X;
                for (unsigned int a = 0; a < n_cell_nodes; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    {
                      X[c] += N[a] * x[a * dim + c];
                      F[c] += uc[a * dim + c] * dN[a];
                    }
                Tensor<2, 3> P;
                structure::mesh_stress<dim>(mat,
                                            F,
                                            face.G.empty() ? nullptr
                                                           : &face.G[q],
                                            frame,
                                            gamma,
                                            sp.active_tension,
                                            P,
                                            nullptr,
                                            dim == 2);
                Tensor<1, dim> T;
                for (unsigned int c = 0; c < dim; ++c)
                  for (unsigned int d = 0; d < dim; ++d)
                    T[c] += P[c][d] * face.normal[q][d];
                for (unsigned int a = 0; a < n_cell_nodes; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    local[a * dim + c] += T[c] * N[a] * face.JxW[q];
                surface.X.push_back(X);
                surface.V.push_back(-face.JxW[q] * T);
              }
            for (unsigned int i = 0; i < n; ++i)
              sums[dofs[i]] += local[i];
          }
      });
      part.export_sums(*ghost_sums, interior_load);
      interior_load.add(1.0, load);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::spread_elemental()
    {
      // F = M^-1 b, evaluated at the points, times their JxW (split: b
      // without its boundary term, and the boundary points' tractions)
      mass_solve(prm.split_forces ? interior_load : load,
                 force_density,
                 force_density_history);
      part.import_ghosts(force_density, ghosted_work);
      const double                *F = ghosted_work.trilinos_vector()[0];
      std::vector<Tensor<1, dim>> &V = point_values;
      V.resize(points.X.size());
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const int    *dofs = &part.local.cell_dofs[k * n];
            const auto   &JxW  = *points.rules[k].JxW;
            const double *N    = points.rules[k].N->data();
            for (unsigned int q = 0; q < JxW.size(); ++q, N += nn)
              {
                Tensor<1, dim> v;
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    v[c] += N[a] * F[dofs[a * dim + c]];
                V[points.first[k] + q] = v * JxW[q];
              }
          }
      });
      if (prm.split_forces)
        std::copy(surface.V.begin(),
                  surface.V.end(),
                  V.end() - surface.V.size());
      transfer->spread(V, fluid.body_force());
    }

    template <int dim>
    void
    FsiIntegrator<dim>::interpolate_elemental(
      const std::array<std::vector<double>, 3> &v,
      TrilinosWrappers::MPI::Vector            &U,
      SolveHistory                             &history)
    {
      // U = M^-1 RHS, RHS_i = sum_q phi_i(X_q) u(chi(X_q)) JxW_q, summed on
      // the ghosted layout and exported to the owners
      std::vector<Tensor<1, dim>> &values = point_values;
      transfer->interpolate(v, values);
      ghost_sums->PutScalar(0.0);
      double *sums = ghost_sums->Values();
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        // a cell's sums on the stack when its node count is known
        std::vector<double> local_heap(NN > 0 ? 0 : n);
        double              local_stack[NN > 0 ? NN * dim : 1];
        double             *local = NN > 0 ? local_stack : local_heap.data();
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const auto   &JxW = *points.rules[k].JxW;
            const double *N   = points.rules[k].N->data();
            for (unsigned int i = 0; i < n; ++i)
              local[i] = 0;
            for (unsigned int q = 0; q < JxW.size(); ++q, N += nn)
              {
                const Tensor<1, dim> w = values[points.first[k] + q] * JxW[q];
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    local[a * dim + c] += N[a] * w[c];
              }
            const int *dofs = &part.local.cell_dofs[k * n];
            for (unsigned int i = 0; i < n; ++i)
              sums[dofs[i]] += local[i];
          }
      });
      TrilinosWrappers::MPI::Vector &rhs = load_scratch;
      part.export_sums(*ghost_sums, rhs);
      mass_solve(rhs, U, history);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::record_spread_error(
      const std::array<std::vector<double>, 3> &f)
    {
      // the total force on the grid against the total nodal load (equal for
      // nodal coupling and for the consistent elemental projection)
      double grid_total[3] = {0, 0, 0};
      for (unsigned int c = 0; c < dim; ++c)
        {
          fluid::Index3 b, e;
          fluid.layout().owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                grid_total[c] += f[c][fluid.layout().index(i, j, k)];
          grid_total[c] *= std::pow(fluid.cell_size(), dim);
        }
      MPI_Allreduce(MPI_IN_PLACE, grid_total, 3, MPI_DOUBLE, MPI_SUM, comm);
      double d = 0;
      for (unsigned int c = 0; c < dim; ++c)
        d = std::max(d, std::abs(grid_total[c] - last_total_force[c]));
      if (load_size > 0)
        max_spread_error = std::max(max_spread_error, d / load_size);
    }

    template <int dim>
    double
    FsiIntegrator<dim>::structure_measure(Point<dim> *centroid,
                                          double     *smallest_J) const
    {
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm);
      u            = displacement;
      const auto m = part.deformed_measure(u);
      if (centroid)
        *centroid = m.centroid;
      if (smallest_J)
        *smallest_J = m.min_J;
      return m.measure;
    }

    template <int dim>
    double
    FsiIntegrator<dim>::enclosed_measure() const
    {
      if (prm.enclosed_boundary_id < 0)
        return 0;
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm);
      u = displacement;
      // -(1/dim) int chi . n da over the boundary, n da = J F^-T N dA the
      // structure's outward normal (it points into the enclosed region)
      FEFaceValues<dim>           ffv(*part.mapping,
                            *part.fe,
                            part.face_quadrature(),
                            update_values | update_gradients |
                              update_normal_vectors | update_JxW_values |
                              update_quadrature_points);
      std::vector<Tensor<2, dim>> g(part.face_quadrature().size());
      std::vector<Tensor<1, dim>> v(part.face_quadrature().size());
      double                      A = 0;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() ==
                  static_cast<types::boundary_id>(prm.enclosed_boundary_id))
              {
                ffv.reinit(cell, f);
                ffv[FEValuesExtractors::Vector(0)].get_function_gradients(u, g);
                ffv[FEValuesExtractors::Vector(0)].get_function_values(u, v);
                for (unsigned int q = 0; q < g.size(); ++q)
                  {
                    const Tensor<2, dim> F =
                      unit_symmetric_tensor<dim>() + g[q];
                    const Tensor<1, dim> nda =
                      determinant(F) *
                      (transpose(invert(F)) * ffv.normal_vector(q));
                    const Tensor<1, dim> x = ffv.quadrature_point(q) + v[q];
                    A -= x * nda * ffv.JxW(q) / dim;
                  }
              }
      return Utilities::MPI::sum(A, comm);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::setup_momentum_weights()
    {
      // int phi_i dX on the reference configuration, so that int U_h dX = sum_i
      // w_i U_i exactly
      part.assemble_cell_sums(
        part.quadrature(),
        [&](const auto &, const FEValues<dim> &fev, Vector<double> &local) {
          for (unsigned int i = 0; i < local.size(); ++i)
            for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
              local(i) +=
                fev.shape_value_component(i, q, part.component[i]) * fev.JxW(q);
        },
        momentum_weights);
    }

    template <int dim>
    double
    FsiIntegrator<dim>::kinetic_energy() const
    {
      // with the fluid's density (a neutrally buoyant structure)
      const double *m = part.lumped_mass.trilinos_vector()[0],
                   *U = velocity.trilinos_vector()[0];
      double ke       = 0;
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          ke += 0.5 * fp.density * m[node[c]] * U[node[c]] * U[node[c]];
      return Utilities::MPI::sum(ke, comm) +
             (excess_mass ? excess_mass->kinetic_energy() : 0.0);
    }

    template <int dim>
    std::string
    FsiIntegrator<dim>::instability_diagnosis() const
    {
      // a start from rest grows like a power of t, whose growth per step slows:
      // within the first steps only a growth no start has (1e6 in 16 steps, a
      // thousandfold speed) counts, or a growth that does not slow
      const std::size_t window = recent_kinetic_energy.size();
      if (window < 2)
        return "";
      double last = 0;
      for (const double e : recent_kinetic_energy)
        if (std::isfinite(e))
          last = e;
      const double first = recent_kinetic_energy.front(), growth = last / first;
      if (!(first > 0) ||
          !(growth > (n_steps < 48 ? 1e6 : 100) || exponential_growth()))
        return "";
      std::ostringstream s;
      s << "; the structure's kinetic energy grew " << growth
        << " times over the last " << window - 1 << " steps (to " << last
        << " J): " << instability_remedy();
      return s.str();
    }

    template <int dim>
    bool
    FsiIntegrator<dim>::exponential_growth() const
    {
      // tenfold over the last 8 steps, and not slower than over the 8 steps
      // before (spans of even length, so that an energy alternating from step
      // to step is compared at the same phase)
      const std::size_t window = recent_kinetic_energy.size();
      if (window < 16)
        return false;
      const auto  &e     = recent_kinetic_energy;
      const double early = e[window - 8] / e[window - 16],
                   late  = e[window - 1] / e[window - 9];
      return e[window - 16] > 0 && e[window - 9] > 0 && std::isfinite(late) &&
             late >= 10 && late >= early;
    }

    template <int dim>
    void
    FsiIntegrator<dim>::stop_run(const std::string &message,
                                 const bool         diagnose) const
    {
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series.flush();
      throw InputError(message +
                       (diagnose ? instability_diagnosis() : std::string()));
    }

    template <int dim>
    std::string
    FsiIntegrator<dim>::instability_remedy() const
    {
      std::ostringstream s;
      s << "the explicit coupling went unstable, the structure is too stiff "
           "for Fluid/Time/Time step = "
        << fp.time_step << " at h = " << fluid.cell_size()
        << " (its elastic waves cross a cell in a step); reduce the Time step "
           "(the volumetric estimate "
           "Coupling/Stability constant * h * sqrt(rho / Beta) covers Beta "
           "only, not the shear, fibre or "
           "St Venant-Kirchhoff stiffness)";
      return s.str();
    }

    template <int dim>
    Tensor<1, dim>
    FsiIntegrator<dim>::momentum(const TrilinosWrappers::MPI::Vector &U) const
    {
      const double *w = momentum_weights.trilinos_vector()[0],
                   *u = U.trilinos_vector()[0];
      Tensor<1, dim> P;
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          P[c] += w[node[c]] * u[node[c]];
      return fp.density * Utilities::MPI::sum(P, comm);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::record()
    {
      Point<dim>   centroid;
      double       J_min    = 0;
      const double measure  = structure_measure(&centroid, &J_min);
      const double enclosed = enclosed_measure();
      max_measure_drift =
        std::max(max_measure_drift,
                 std::abs(measure - initial_measure) / initial_measure);
      if (prm.enclosed_boundary_id >= 0)
        max_enclosed_drift =
          std::max(max_enclosed_drift,
                   std::abs(enclosed - initial_enclosed) / initial_enclosed);
      min_J = std::min(min_J, J_min);
      std::vector<double> row{
        double(n_steps), fluid.time(), measure, enclosed, kinetic_energy()};
      for (unsigned int d = 0; d < dim; ++d)
        row.push_back(centroid[d]);
      for (unsigned int c = 0; c < dim; ++c)
        row.push_back(last_total_force[c]);
      for (unsigned int c = 0; c < dim; ++c)
        row.push_back(last_traction[c]);
      row.push_back(J_min);
      if (probes)
        {
          part.import_ghosts(displacement, ghosted_work);
          probe_displacements = probes->displacements(ghosted_work);
          for (const auto &u : probe_displacements)
            for (unsigned int d = 0; d < dim; ++d)
              row.push_back(u[d]);
        }
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          series.add_row(row);
          if (n_steps % (50 * prm.series_interval) == 0)
            series.flush();
        }
      if (!(J_min > 0))
        stop_run("Coupling: at step " + std::to_string(n_steps) +
                 " the smallest J of the structure is " +
                 std::to_string(J_min) +
                 " <= 0 (inverted elements); reduce Fluid/Time/Time step (the "
                 "series so far is kept)");
    }

    template <int dim>
    void
    FsiIntegrator<dim>::write_structure(const unsigned int index)
    {
      if (!sp.write_vtu || !fp.write_vtu)
        return;
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm),
        v(part.owned, part.relevant, comm);
      part.import_ghosts(displacement, u);
      part.import_ghosts(velocity, v);
      output.write(u,
                   fluid.time(),
                   index,
                   true,
                   1.0,
                   sp.active_tension,
                   {{"velocity", &v}});
    }

    template <int dim>
    void
    FsiIntegrator<dim>::finish()
    {
      levels.finish_run();
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series.flush();
      if (fp.vtu_interval == 0 || n_steps % fp.vtu_interval != 0)
        write_structure(vtu_count++);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::add_oscillation_statistics(Summary &s) const
    {
      // the summary key and the series column of the net force and of each
      // probe's displacement
      std::vector<std::pair<std::string, std::string>> columns;
      for (unsigned int d = 0; d < dim; ++d)
        columns.emplace_back(std::string("structure_force_") + "xyz"[d],
                             std::string("force_") + "xyz"[d]);
      for (unsigned int d = 0; d < dim; ++d)
        columns.emplace_back(std::string("structure_traction_") + "xyz"[d],
                             std::string("traction_") + "xyz"[d]);
      for (const auto &probe : sp.probes)
        for (unsigned int d = 0; d < dim; ++d)
          columns.emplace_back(probe.name + "_u" + "xyz"[d],
                               probe.name + "_u" + "xyz"[d]);
      // rank 0 holds the rows; every rank sets the same keys
      std::vector<double> values;
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        for (const auto &column : columns)
          {
            const int time = series.column_index("t"),
                      c    = series.column_index(column.second);
            AssertThrow(time >= 0 && c >= 0,
                        ExcMessage("structure_series.csv has no column " +
                                   column.second));
            std::vector<double> t, y;
            for (const auto &row : series.all_rows())
              if (row[time] >= prm.average_from)
                {
                  t.push_back(row[time]);
                  y.push_back(row[c]);
                }
            const auto o = oscillation_statistics(t, y);
            values.insert(values.end(), {o.midrange, o.amplitude, o.frequency});
          }
      values = Utilities::MPI::broadcast(comm, values, 0);
      for (unsigned int k = 0; k < columns.size() && 3 * k + 2 < values.size();
           ++k)
        {
          s.set(columns[k].first + "_midrange", values[3 * k]);
          s.set(columns[k].first + "_amplitude", values[3 * k + 1]);
          s.set(columns[k].first + "_frequency", values[3 * k + 2]);
        }
    }

    template <int dim>
    void
    FsiIntegrator<dim>::fill_summary(Summary &s) const
    {
      levels.fill_summary(s);
      const std::string measure = dim == 2 ? "area" : "volume";
      s.set("fsi_steps", double(n_steps));
      if (!warning.empty())
        s.set("coupling_warning", warning);
      s.set("structure_nodes", double(Utilities::MPI::sum(nodes.size(), comm)));
      s.set("structure_" + measure + "_initial", initial_measure);
      Point<dim> centroid;
      s.set("structure_" + measure + "_final", structure_measure(&centroid));
      for (unsigned int d = 0; d < dim; ++d)
        s.set(std::string("structure_centroid_") + "xyz"[d] + "_final",
              centroid[d]);
      // the net force of the structure on the fluid at the last step (N; N/m in
      // 2D)
      for (unsigned int d = 0; d < dim; ++d)
        s.set(std::string("structure_force_") + "xyz"[d] + "_final",
              last_total_force[d]);
      if (averaged_time > 0)
        {
          for (unsigned int d = 0; d < dim; ++d)
            {
              s.set(std::string("structure_force_") + "xyz"[d] + "_mean",
                    force_integral[d] / averaged_time);
              s.set(std::string("structure_traction_") + "xyz"[d] + "_mean",
                    traction_integral[d] / averaged_time);
            }
          add_oscillation_statistics(s);
        }
      s.set("structure_" + measure + "_drift_max", max_measure_drift);
      if (excess_mass)
        {
          // kg (kg/m in 2D); the largest distance of the massive copy from the
          // structure, m and in cells
          s.set("excess_mass", excess_mass->total_mass());
          s.set("excess_mass_max_lag", excess_mass->max_lag());
          s.set("excess_mass_max_lag_cells",
                excess_mass->max_lag() / fluid.cell_size());
        }
      if (prm.enclosed_boundary_id >= 0)
        {
          s.set("enclosed_" + measure + "_initial", initial_enclosed);
          s.set("enclosed_" + measure + "_final", enclosed_measure());
          s.set("enclosed_" + measure + "_drift_max", max_enclosed_drift);
        }
      s.set("structure_min_J", min_J);
      // the probes' displacements at the last recorded row (m)
      for (unsigned int i = 0; i < probe_displacements.size(); ++i)
        for (unsigned int d = 0; d < dim; ++d)
          s.set(sp.probes[i].name + "_u" + std::string(1, "xyz"[d]),
                probe_displacements[i][d]);
      s.set("structure_state_checksum", state_checksum());
      if (prm.interaction == "elemental")
        {
          s.set("elemental_points",
                double(Utilities::MPI::sum((unsigned long long)points.X.size(),
                                           comm)));
          if (prm.consistent_mass)
            {
              s.set("elemental_mass_cg_iterations_mean",
                    mass_solves > 0 ? double(mass_cg_iterations) / mass_solves
                                    : 0.0);
              s.set("elemental_mass_preconditioner",
                    mass_solver.uses_factor() ? "factor of the rank's block"
                                              : "diagonal");
            }
        }
      // the net force of the structure on the fluid, relative to the largest
      // nodal load (0 for internal forces: momentum is conserved)
      s.set("structure_net_force_relative_max",
            max_load > 0 ? max_total_force / max_load : 0.0);
      // |sum_x f h^dim - sum_i b_i| / sum_i |b_i|, the largest over the steps
      s.set("spread_force_error_max", max_spread_error);
      double t[6] = {force_seconds,
                     spread_seconds,
                     fluid_seconds,
                     interpolation_seconds,
                     routing_seconds,
                     mass_solve_seconds};
      MPI_Allreduce(MPI_IN_PLACE, t, 6, MPI_DOUBLE, MPI_MAX, comm);
      const double n = std::max(1u, n_steps);
      s.set("fsi_force_seconds_per_step", t[0] / n);
      s.set("fsi_spread_seconds_per_step", t[1] / n);
      s.set("fsi_fluid_seconds_per_step", t[2] / n);
      s.set("fsi_interpolation_seconds_per_step", t[3] / n);
      // the interaction points, their routing and their stencils (twice per
      // step)
      s.set("fsi_routing_seconds_per_step", t[4] / n);
      // elemental: the mass solves (within spread and interpolation)
      s.set("fsi_mass_solve_seconds_per_step", t[5] / n);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::save_state(std::ostream &out) const
    {
      levels.save_state(out);
      using binary::write;
      using binary::write_owned;
      for (const auto *v :
           {&displacement, &velocity, &half_velocity, &force_density})
        write_owned(out, *v);
      for (const auto *h :
           {&force_density_history, &half_velocity_history, &velocity_history})
        {
          write(out, h->n_solutions);
          if (h->n_solutions > 0)
            write_owned(out, h->previous);
        }
      for (const unsigned int v : {n_steps, vtu_count})
        write(out, v);
      for (const unsigned long long v : {mass_cg_iterations, mass_solves})
        write(out, v);
      for (const double v : {initial_measure,
                             initial_enclosed,
                             max_total_force,
                             max_load,
                             max_spread_error,
                             load_size,
                             max_measure_drift,
                             max_enclosed_drift,
                             min_J,
                             averaged_time})
        write(out, v);
      for (const auto *v : {&last_total_force,
                            &force_integral,
                            &last_traction,
                            &traction_integral})
        write(out, *v);
      if (excess_mass)
        excess_mass->save_state(out);
      // rank 0: the series rows and the output records
      binary::write_rows_and_records(out, series.all_rows(), output.records);
    }

    template <int dim>
    void
    FsiIntegrator<dim>::load_state(std::istream &in)
    {
      levels.load_state(in);
      using binary::read;
      using binary::read_owned;
      for (auto *v : {&displacement, &velocity, &half_velocity, &force_density})
        read_owned(in, *v);
      end_momentum_known = false;
      for (auto *h :
           {&force_density_history, &half_velocity_history, &velocity_history})
        {
          read(in, h->n_solutions);
          if (h->n_solutions > 0)
            {
              h->previous.reinit(part.owned, comm);
              read_owned(in, h->previous);
            }
        }
      for (unsigned int *v : {&n_steps, &vtu_count})
        read(in, *v);
      for (unsigned long long *v : {&mass_cg_iterations, &mass_solves})
        read(in, *v);
      for (double *v : {&initial_measure,
                        &initial_enclosed,
                        &max_total_force,
                        &max_load,
                        &max_spread_error,
                        &load_size,
                        &max_measure_drift,
                        &max_enclosed_drift,
                        &min_J,
                        &averaged_time})
        read(in, *v);
      for (auto *v : {&last_total_force,
                      &force_integral,
                      &last_traction,
                      &traction_integral})
        read(in, *v);
      if (excess_mass)
        excess_mass->load_state(in);
      std::vector<std::vector<double>> rows;
      binary::read_rows_and_records(in, rows, output.records);
      series.set_rows(rows);
    }

    template <int dim>
    std::string
    FsiIntegrator<dim>::state_checksum() const
    {
      // the owned entries of each rank, hashed in rank order
      std::uint64_t h = binary::fnv1a(nullptr, 0);
      for (const auto *v : {&displacement, &velocity})
        h = binary::fnv1a(v->trilinos_vector()[0],
                          v->locally_owned_size() * sizeof(double),
                          h);
      return binary::checksum_over_ranks(h, comm);
    }

    template class FsiIntegrator<2>;
    template class FsiIntegrator<3>;
  } // namespace coupling
} // namespace ifed
